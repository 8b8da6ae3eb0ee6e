# The smallest specimen the DEM accepts (diameter >= 6 largest radii), loaded a little: a few seconds of
# the real engine, for the end-to-end test of `rockcreep run`.
name: tiny_real
specimen: {diameter: 16 mm, height: 32 mm, seed: 3}
material: ../../../validation/materials/xu2024_sandstone_table2.yaml
protocol:
  - ramp: {axial_strain_rate: 0.05 1/s, max_axial_strain: 0.001}
dem: {solver: {sample_interval: 500}}
output: {snapshots: 1}
