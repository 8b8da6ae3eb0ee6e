# Uniaxial compression of a 20 x 40 mm specimen of the calibrated sandstone (a few hundred balls): the base
# case of the quick validation suite (validation/suites/quick.yaml), seconds per run.
#   rockcreep run validation/cases/ucs_20x40.yaml --out runs/ucs_20x40
name: ucs_20x40
engine: dem
specimen:
  diameter: 20 mm
  height: 40 mm
  resolution: 1
  seed: 7
material: ../materials/xu2024_sandstone.yaml
protocol:
  - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7, max_axial_strain: 0.02}
dem:
  solver: {sample_interval: 100, creep_scheme: fast}
output:
  snapshots: 0
