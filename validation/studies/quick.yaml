# The quick variant of xu2024.yaml, for CI (`rockcreep study validation/studies/xu2024.yaml --quick`):
# the 20 x 40 mm specimen of tests/coupling/data/small_ucs.yaml (a few hundred balls) of the default
# material; UCS on two packing seeds, one triaxial test, creep at 70% (both seeds, each at its own UCS)
# and 80% of UCS.
#   rockcreep study validation/studies/quick.yaml --out runs/quick -j 2
name: quick
base:
  name: quick_ucs
  specimen: {diameter: 20 mm, height: 40 mm, seed: 8}
  material: ../materials/xu2024_sandstone.yaml
  protocol:
    - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7, max_axial_strain: 0.02}
  dem:
    solver: {sample_interval: 100, creep_scheme: fast}
  output: {snapshots: 2}
ucs_case: ucs
cases:
  - name: ucs
    seeds: [8, 9]
  - name: triaxial_{confining}
    vary: {confining: [10 MPa]}
    protocol:
      - confine: {pressure: $confining}
      - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7, max_axial_strain: 0.03}
  - name: creep_uniaxial_70
    seeds: [8, 9]
    protocol:
      - ramp: {axial_stress: 0.7 UCS}
      - hold: {until: failure, max_duration: 1000 yr}
  - name: creep_uniaxial_80
    protocol:
      - ramp: {axial_stress: 0.8 UCS}
      - hold: {until: failure, max_duration: 1000 yr}
