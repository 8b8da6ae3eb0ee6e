# Multistage step creep (seed section 4): 60 -> 70 -> 80 -> 90% of UCS, 4 h at each level.
#   rockcreep run validation/cases/multistage_step.yaml --out runs/multistage_step
name: multistage_step
engine: dem
specimen: {diameter: 50 mm, height: 100 mm, seed: 1}
material: ../materials/xu2024_sandstone.yaml
ucs: 47.0 MPa  # the default material's UCS (mean of its calibration seeds 1-3, validation/materials/xu2024_sandstone.yaml)
protocol:
  - ramp: {axial_stress: 0.6 UCS}
  - hold: {duration: 4 h}
  - ramp: {axial_stress: 0.7 UCS}
  - hold: {duration: 4 h}
  - ramp: {axial_stress: 0.8 UCS}
  - hold: {duration: 4 h}
  - ramp: {axial_stress: 0.9 UCS}
  - hold: {until: failure, max_duration: 4 h}
output:
  snapshots: 8
dem:
  solver: {creep_scheme: fast}
