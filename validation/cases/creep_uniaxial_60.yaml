# Uniaxial creep at 60% of UCS (seed section 4, Figs. 8-12): servo platens ramp the axial stress to
# 0.6 x UCS, then PSC stress corrosion runs until the specimen fails or no bond corrodes any more (stable).
# UCS here is the default material's own DEM strength (47.0 MPa, the mean of its calibration seeds), as
# the seed holds its model at fractions of the model's UCS.
#   rockcreep run validation/cases/creep_uniaxial_60.yaml --out runs/creep_uniaxial_60
name: creep_uniaxial_60
engine: dem
specimen: {diameter: 50 mm, height: 100 mm, seed: 1}
material: ../materials/xu2024_sandstone.yaml
ucs: 47.0 MPa
protocol:
  - ramp: {axial_stress: 0.6 UCS}
  - hold: {until: failure, max_duration: 1000 yr}
dem:
  solver: {creep_scheme: fast}
output:
  snapshots: 5
