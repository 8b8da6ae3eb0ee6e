# Triaxial creep (seed section 4, series A): sigma_3 = 5 MPa by the servo lateral wall, sigma_1 = 40 MPa
# held until failure. A sigma_1 above the specimen's triaxial strength fails during the ramp (reported).
#   rockcreep run validation/cases/triaxial_creep_5_40.yaml --out runs/triaxial_creep_5_40
name: triaxial_creep_5_40
engine: dem
specimen: {diameter: 50 mm, height: 100 mm, seed: 1}
material: ../materials/xu2024_sandstone.yaml
protocol:
  - confine: {pressure: 5 MPa}
  - ramp: {axial_stress: 40 MPa}
  - hold: {until: failure, max_duration: 1000 yr}
dem:
  solver: {creep_scheme: fast}
output:
  snapshots: 5
