# Uniaxial creep at 70% of UCS until failure (seed section 4, Figs. 8-12): servo platens ramp the axial
# stress to 0.7 x 47.27 MPa, then PSC stress corrosion runs until the specimen fails (or 30 days pass).
#   rockcreep run validation/cases/creep_70.yaml --out runs/creep_70
name: creep_70
engine: dem
specimen: {diameter: 50 mm, height: 100 mm, seed: 1}
material: ../materials/xu2024_sandstone.yaml
protocol:
  - ramp: {axial_stress: 0.7 UCS, rate: 1 MPa/s}
  - hold: {until: failure, max_duration: 30 d}
output:
  snapshots: 5
