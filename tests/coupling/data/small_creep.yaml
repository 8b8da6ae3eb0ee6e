# A small, fast creep case for the checkpoint tests: the 20 x 40 mm specimen of small_ucs.yaml, ramped to
# 22 MPa (60% of its 37 MPa strength; near 45% the creep of some packings arrests) and held under stress
# corrosion until it fails (fast scheme).
name: small_creep
engine: dem
specimen:
  diameter: 20 mm
  height: 40 mm
  seed: 7
material: ../../../validation/materials/xu2024_sandstone_table2.yaml
protocol:
  - ramp: {axial_stress: 22 MPa, rate: 1 MPa/s}
  - hold: {until: failure, max_duration: 1e12 s}
dem:
  solver:
    creep_scheme: fast
    checkpoint_interval: 0.5 s
    threads: 1
output:
  snapshots: 2
