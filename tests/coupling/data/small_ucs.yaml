# A small, fast uniaxial compression case for tests: 20 x 40 mm, a few hundred balls.
name: small_ucs
engine: dem
specimen:
  diameter: 20 mm
  height: 40 mm
  resolution: 1
  seed: 7
material: ../../../validation/materials/xu2024_sandstone_table2.yaml
protocol:
  - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7}
dem:
  solver:
    sample_interval: 100
output:
  snapshots: 2
