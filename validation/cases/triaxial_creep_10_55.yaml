# Triaxial creep (seed section 4, series B): sigma_3 = 10 MPa, sigma_1 = 55 MPa held until failure.
#   rockcreep run validation/cases/triaxial_creep_10_55.yaml --out runs/triaxial_creep_10_55
name: triaxial_creep_10_55
engine: dem
specimen: {diameter: 50 mm, height: 100 mm, seed: 1}
material: ../materials/xu2024_sandstone.yaml
protocol:
  - confine: {pressure: 10 MPa}
  - ramp: {axial_stress: 55 MPa, rate: 1 MPa/s}
  - hold: {until: failure, max_duration: 30 d}
output:
  snapshots: 5
