# Uniaxial compression of the dry 50 x 100 mm sandstone (seed section 3.2, calibration test):
# strain-controlled platens until the stress drops to 70% of the peak. 0.5/s is quasi-static: at 0.25/s
# the peak moved by 0.07% on the default specimen (40.96 vs 40.99 MPa).
#   rockcreep check validation/cases/ucs.yaml
#   rockcreep run validation/cases/ucs.yaml --out runs/ucs
name: ucs
engine: dem
specimen:
  shape: cylinder
  diameter: 50 mm
  height: 100 mm
  resolution: 1
  seed: 1
material: ../materials/xu2024_sandstone.yaml
protocol:
  - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7, max_axial_strain: 0.02}
output:
  snapshots: 5
