# The seed's sandstone (Xu et al. 2024): the DEM calibrated on the lab's uniaxial test (UCS, E, nu at 50%
# of the peak) and PSC on the seed's DEM creep rates at 70% and 90% of the UCS; the 80% level (axial rate)
# and every lateral rate are predicted, by the DEM and by the FEM fitted to the DEM's 70% and 90% runs.
# The lab gives no triaxial peak of this rock, so its friction angle is not checked here (the default
# material's calibration used a sandstone-typical 35 deg: README, "The calibrated sandstone").
#   rockcreep validate validation/suites/xu2024_sandstone.yaml --out runs/validate_xu2024
#   rockcreep validate validation/suites/xu2024_sandstone.yaml --quick --out runs/validate_quick
name: xu2024_sandstone
title: The seed's sandstone (Xu et al. 2024), 50 x 100 mm, seeds 1-3
base_case: ../cases/ucs.yaml
quick: quick.yaml
datasets:
  strength: {file: ../data/lab/xu2024_sandstone_strength.csv}
  creep: {file: ../data/lab/xu2024_sandstone_dem_creep_summary.csv, rates: secondary}   # the seed's steady rates
calibrate_on:
  strength: {dataset: strength}
  creep: {dataset: creep, tests: [creep_70, creep_90]}
predict:
  creep: {dataset: creep}
calibration:
  seeds: [1, 2, 3]
  free:                     # the default material's keys, from its calibrated values
    - [dem.contact_modulus, dem.bond_modulus]
    - [dem.contact_kratio, dem.bond_kratio]
    - [dem.bond_tensile_strength, dem.bond_shear_strength]
  optimizer: {max_evaluations: 6, jobs: 2, jacobian_seeds: 1, coarse_seeds: 0}   # the default material is near: all seeds at once
  creep: {free: [psc.beta1, psc.beta2], seeds: [1], max_evaluations: 4, rate_factor: 1.3}   # within x1.3, so that beta2 is fitted
seeds: [1]                  # the DEM's prediction runs
fem_fit: {max_evaluations: 200, damage_law: exponential}
tolerances: {ucs: 0.02, youngs_modulus: 0.03, poisson_ratio: 0.02, creep_rate_factor: 2, lateral_rate_factor: 3}
