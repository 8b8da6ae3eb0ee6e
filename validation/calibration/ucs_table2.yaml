# The base case of validation/calibration/xu2024_sandstone.yaml: the default 50 x 100 mm specimen and
# validation/cases/ucs.yaml's loading, with seed Table 2's micro-parameters verbatim (the calibration's
# starting point; its `start` and `free` keys say what it changes).
name: ucs_table2
engine: dem
specimen: {diameter: 50 mm, height: 100 mm, resolution: 1, seed: 1}
material: ../materials/xu2024_sandstone_table2.yaml
protocol:
  - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7, max_axial_strain: 0.02}
output:
  snapshots: 0
