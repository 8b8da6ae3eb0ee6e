# The reference study's whole programme (Xu et al. 2024, sections 3-4; validation/data/seed/protocols.csv)
# on the default 50 x 100 mm specimen of the default material (the base case, ../cases/ucs.yaml). Creep
# levels are fractions of the specimen's own UCS: the `ucs` case runs first, and its result (summary.json
# `ucs_pa`) becomes the `ucs` of every case that gives stresses as "x UCS".
#   rockcreep study validation/studies/xu2024.yaml --dry-run
#   rockcreep study validation/studies/xu2024.yaml --out runs/xu2024 -j 2
#   rockcreep study validation/studies/xu2024.yaml --quick --out runs/quick -j 2
name: xu2024
base: ../cases/ucs.yaml
ucs_case: ucs
quick: quick.yaml
cases:
  # Uniaxial compression (seed section 3.2) on five packing seeds: the scatter of UCS, E and nu, and the
  # strength each seed's creep levels refer to (ucs_s1 for the single-seed cases).
  - name: ucs
    seeds: [1, 2, 3, 4, 5]

  # Triaxial compression (seed Figs. 6-7): the strength envelope; 0 MPa is the uniaxial point with the
  # triaxial runs' strain cap.
  - name: triaxial_{confining}
    vary: {confining: [0 MPa, 5 MPa, 10 MPa, 20 MPa, 30 MPa, 40 MPa]}
    protocol:
      - confine: {pressure: $confining}
      - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7, max_axial_strain: 0.03}

  # PSC sensitivity (seed Table 1, validation/data/seed/table1_psc_sensitivity.csv): 18 schemes of
  # sigma_a, beta1 and beta2, each held at 70% of UCS until failure. Schemes 3, 9 and 15 are the same
  # values (the centre of each series), as in the seed's table.
  - name: psc_scheme_{scheme}
    rows:
      - {scheme: 1, sigma_a: 10 MPa, beta1: 10e-15 m/s, beta2: 15}
      - {scheme: 2, sigma_a: 10 MPa, beta1: 10e-15 m/s, beta2: 18}
      - {scheme: 3, sigma_a: 10 MPa, beta1: 10e-15 m/s, beta2: 21}
      - {scheme: 4, sigma_a: 10 MPa, beta1: 10e-15 m/s, beta2: 24}
      - {scheme: 5, sigma_a: 10 MPa, beta1: 10e-15 m/s, beta2: 27}
      - {scheme: 6, sigma_a: 10 MPa, beta1: 10e-15 m/s, beta2: 30}
      - {scheme: 7, sigma_a: 10 MPa, beta1: 1e-15 m/s, beta2: 21}
      - {scheme: 8, sigma_a: 10 MPa, beta1: 5e-15 m/s, beta2: 21}
      - {scheme: 9, sigma_a: 10 MPa, beta1: 10e-15 m/s, beta2: 21}
      - {scheme: 10, sigma_a: 10 MPa, beta1: 15e-15 m/s, beta2: 21}
      - {scheme: 11, sigma_a: 10 MPa, beta1: 20e-15 m/s, beta2: 21}
      - {scheme: 12, sigma_a: 10 MPa, beta1: 25e-15 m/s, beta2: 21}
      - {scheme: 13, sigma_a: 1 MPa, beta1: 10e-15 m/s, beta2: 21}
      - {scheme: 14, sigma_a: 5 MPa, beta1: 10e-15 m/s, beta2: 21}
      - {scheme: 15, sigma_a: 10 MPa, beta1: 10e-15 m/s, beta2: 21}
      - {scheme: 16, sigma_a: 15 MPa, beta1: 10e-15 m/s, beta2: 21}
      - {scheme: 17, sigma_a: 20 MPa, beta1: 10e-15 m/s, beta2: 21}
      - {scheme: 18, sigma_a: 25 MPa, beta1: 10e-15 m/s, beta2: 21}
    set:
      material.psc.activation_stress: $sigma_a
      material.psc.beta1: $beta1
      material.psc.beta2: $beta2
      dem.solver.creep_scheme: fast
    protocol:
      - ramp: {axial_stress: 0.7 UCS}
      - hold: {until: failure, max_duration: 1000 yr}

  # Uniaxial creep (seed section 4, Figs. 8-15): ramp to the level, hold until failure or stability; the
  # seed's three rate levels on five seeds (each at its own seed's UCS), the others on seed 1.
  - name: creep_uniaxial_{level%}
    vary: {level: [0.5 UCS, 0.6 UCS, 0.75 UCS, 0.85 UCS]}
    set: {dem.solver.creep_scheme: fast}
    protocol:
      - ramp: {axial_stress: $level}
      - hold: {until: failure, max_duration: 1000 yr}
  - name: creep_uniaxial_{level%}
    vary: {level: [0.7 UCS, 0.8 UCS, 0.9 UCS]}
    seeds: [1, 2, 3, 4, 5]
    set: {dem.solver.creep_scheme: fast}
    protocol:
      - ramp: {axial_stress: $level}
      - hold: {until: failure, max_duration: 1000 yr}

  # Multistage step creep: 60 -> 70 -> 80 -> 90% of UCS, 4 h at each level.
  - name: multistage_step
    set: {dem.solver.creep_scheme: fast, output.snapshots: 8}
    protocol:
      - ramp: {axial_stress: 0.6 UCS}
      - hold: {duration: 4 h}
      - ramp: {axial_stress: 0.7 UCS}
      - hold: {duration: 4 h}
      - ramp: {axial_stress: 0.8 UCS}
      - hold: {duration: 4 h}
      - ramp: {axial_stress: 0.9 UCS}
      - hold: {until: failure, max_duration: 4 h}

  # Multistage loading-unloading creep: the same levels with 1 h at 50% between them.
  - name: multistage_load_unload
    set: {dem.solver.creep_scheme: fast, output.snapshots: 8}
    protocol:
      - ramp: {axial_stress: 0.6 UCS}
      - hold: {duration: 4 h}
      - unload: {axial_stress: 0.5 UCS}
      - hold: {duration: 1 h}
      - ramp: {axial_stress: 0.7 UCS}
      - hold: {duration: 4 h}
      - unload: {axial_stress: 0.5 UCS}
      - hold: {duration: 1 h}
      - ramp: {axial_stress: 0.8 UCS}
      - hold: {duration: 4 h}
      - unload: {axial_stress: 0.5 UCS}
      - hold: {duration: 1 h}
      - ramp: {axial_stress: 0.9 UCS}
      - hold: {until: failure, max_duration: 4 h}

  # Triaxial creep (seed section 4, series A and B): sigma_3 by the servo lateral wall, sigma_1 held until
  # failure. A sigma_1 above the specimen's triaxial strength fails during the ramp (reported).
  - name: triaxial_creep_5_{sigma1}
    vary: {sigma1: [40 MPa, 45 MPa, 50 MPa, 55 MPa, 60 MPa]}
    set: {dem.solver.creep_scheme: fast}
    protocol:
      - confine: {pressure: 5 MPa}
      - ramp: {axial_stress: $sigma1}
      - hold: {until: failure, max_duration: 1000 yr}
  - name: triaxial_creep_10_{sigma1}
    vary: {sigma1: [45 MPa, 50 MPa, 55 MPa, 60 MPa, 65 MPa]}
    set: {dem.solver.creep_scheme: fast}
    protocol:
      - confine: {pressure: 10 MPa}
      - ramp: {axial_stress: $sigma1}
      - hold: {until: failure, max_duration: 1000 yr}
