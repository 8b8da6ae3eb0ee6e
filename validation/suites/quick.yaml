# The quick variant of xu2024_sandstone.yaml, for CI (`rockcreep validate validation/suites/xu2024_sandstone.yaml
# --quick`): the 20 x 40 mm specimen (validation/cases/ucs_20x40.yaml) on one seed, few evaluations. The
# small specimen is weaker than the 50 x 100 mm one, so the calibration moves the bond strengths.
#   rockcreep validate validation/suites/quick.yaml --out runs/validate_quick
name: quick
title: The seed's sandstone, quick (20 x 40 mm specimen, one seed)
base_case: ../cases/ucs_20x40.yaml
datasets:
  strength: {file: ../data/lab/xu2024_sandstone_strength.csv}
  creep: {file: ../data/lab/xu2024_sandstone_dem_creep_summary.csv, rates: secondary}   # the seed's steady rates
calibrate_on:
  strength: {dataset: strength}                     # UCS, E and nu of the lab's uniaxial test
  creep: {dataset: creep, tests: [creep_70, creep_90]}
predict:
  creep: {dataset: creep}                           # creep_80, and every lateral rate
calibration:
  seeds: [7]
  free: [[dem.bond_tensile_strength, dem.bond_shear_strength]]
  optimizer: {max_evaluations: 3, jobs: 2}
  creep: {free: [psc.beta1, psc.beta2], max_evaluations: 5, rate_factor: 1.3}
fem_fit: {max_evaluations: 40, damage_law: exponential}
tolerances: {ucs: 0.05, youngs_modulus: 0.3, poisson_ratio: 0.08}
