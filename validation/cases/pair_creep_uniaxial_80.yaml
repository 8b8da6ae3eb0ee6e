# Uniaxial creep at 80% of UCS on both engines (`rockcreep pair`): the DEM of creep_uniaxial_80.yaml and
# the FEM cylinder with the law fitted to the DEM by `rockcreep fit-fem` (xu2024_sandstone_fem_fit.yaml:
# fitted at 70%, 90% and triaxial 5/60 on seed 1, so 80% is a prediction).
#   rockcreep pair validation/cases/pair_creep_uniaxial_80.yaml --out runs/pair_creep_uniaxial_80
name: pair_creep_uniaxial_80
engine: both
specimen: {diameter: 50 mm, height: 100 mm, seed: 1}
material: ../materials/xu2024_sandstone_fem_fit.yaml
ucs: 47.0 MPa
protocol:
  - ramp: {axial_stress: 0.8 UCS}
  - hold: {until: failure, max_duration: 1000 yr}
dem:
  solver: {creep_scheme: fast}
fem:
  mesh: {refinements: 1, degree: 1}
output:
  snapshots: 5
