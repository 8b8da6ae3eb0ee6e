# Made by scripts/fit_fem_default.sh build runs/fit_fem_default (the run folders below are that script's).
# Written by `rockcreep fit-fem`: the material of runs/fit_fem_default/runs/creep_uniaxial_70 with the FEM law fitted to the DEM runs in `fem_fit`.
name: xu2024_sandstone_fem_fit
reference_ucs: 4.727e7 Pa
density: 2650 kg/m^3
dem:
  radius_min: 0.002 m
  radius_ratio: 1.25
  contact_modulus: 1.846e10 Pa
  contact_kratio: 5.089
  friction: 0.3
  platen_friction: 0.15
  lateral_wall_friction: 0
  bond_modulus: 1.846e10 Pa
  bond_kratio: 5.089
  bond_radius_multiplier: 1
  bond_tensile_strength: 3.643e7 Pa
  bond_shear_strength: 4.597e7 Pa
  bond_tensile_strength_sd: 0 Pa
  bond_shear_strength_sd: 0 Pa
  bond_strength_truncation: 2
  bond_friction_angle: 0.9798278420696166 rad
psc:
  beta1: 9.903e-12 m/s
  beta2: 13
  activation_stress: 2.25e7 Pa
fem:
  youngs_modulus: 12.238 GPa
  poisson_ratio: 0.2774
  stress_law: exponential
  creep_rate: 4.43848e-11 1/s
  stress_sensitivity: 28.4264
  creep_exponent: 3
  creep_threshold: 8.66367 MPa
  pressure_sensitivity: 1.41293
  dilatancy: 2.44015
  primary_modulus: 176.435 GPa
  primary_viscosity: 1.14302e+14 Pa s
  damage_law: exponential
  damage_rate: 3.98313e-10 1/s
  damage_exponent: 35.7453
  damage_power: 9.37149
  critical_damage: 0.9
  damage_enabled: true
  nonlocal_length: 0 m
fem_fit:
  tool: rockcreep 0.1.0 (git a43e76fa8f83+dirty.3f30eb937f38, GNU 12.2.0 Release  -O3 -DNDEBUG) fit-fem
  date: 2026-12-21
  driver: 0-D material point (SUNDIALS ARKODE), PETSc TAO pounders
  fitted_runs:
    - runs/fit_fem_default/runs/creep_uniaxial_70
    - runs/fit_fem_default/runs/creep_uniaxial_90
    - runs/fit_fem_default/runs/triaxial_creep_5_60
  predicted_runs:
    - runs/fit_fem_default/runs/creep_uniaxial_75
    - runs/fit_fem_default/runs/creep_uniaxial_80
    - runs/fit_fem_default/runs/creep_uniaxial_85
    - runs/fit_fem_default/runs/triaxial_creep_5_55
    - runs/fit_fem_default/runs/triaxial_creep_10_65
  elastic_from_ramps: E 12.24 GPa, nu 0.2774
  damage_tolerance: 1
  damage_map: d_DEM = bonds broken since the hold's start / bonds broken in the hold before the collapse; compared with the FEM's damage grown since the hold's start / grown by its failure
  residuals: 87
  evaluations: 215
  tao_reason: CONVERGED_GATOL
  residual_norm_start: 27.52
  residual_norm: 4.479
  residual_rms: 0.4802
  parameters:
    - key: fem.creep_rate
      material: 1.355e-08 1/s
      start: 6.43538e-12 1/s
      value: 4.43848e-11 1/s
      standard_error: x/ 2.22
      determined: true
    - key: fem.stress_sensitivity
      material: 15
      start: 40.8775
      value: 28.4264
      standard_error: x/ 1.129
      determined: true
    - key: fem.creep_exponent
      start: 3
      value: 3
      held: not used by this stress law
    - key: fem.creep_threshold
      material: 22 MPa
      start: 8.66367 MPa
      value: 8.66367 MPa
      held: not fitted (name it in --fit to fit it)
    - key: fem.pressure_sensitivity
      material: 0.6
      start: 1.42
      value: 1.41293
      standard_error: 0.0253761
      determined: true
    - key: fem.dilatancy
      material: 1.875
      start: 2.15419
      value: 2.44015
      standard_error: 0.228981
      determined: true
    - key: fem.primary_modulus
      start: 60 GPa
      value: 176.435 GPa
      standard_error: x/ 1.181
      determined: true
    - key: fem.primary_viscosity
      start: 1e+15 Pa s
      value: 1.14302e+14 Pa s
      standard_error: x/ 1.309
      determined: true
    - key: fem.damage_rate
      material: 0.0035 1/s
      start: 2.2554e-09 1/s
      value: 3.98313e-10 1/s
      standard_error: x/ 2.222
      determined: true
    - key: fem.damage_exponent
      material: 4
      start: 38.0189
      value: 35.7453
      standard_error: x/ 1.081
      determined: true
    - key: fem.damage_power
      start: 2
      value: 9.37149
      standard_error: x/ 2.371
      determined: true
    - key: fem.critical_damage
      start: 0.9
      value: 0.9
      held: not fitted (name it in --fit to fit it)
  singular_values:
    - 174.8
    - 54.38
    - 10.48
    - 7.401
    - 4.355
    - 3.242
    - 2.746
    - 1.279
    - 0.8317
  correlation:
    creep_rate:
      creep_rate: 1.00
      stress_sensitivity: -0.93
      dilatancy: 0.39
      primary_modulus: -0.11
      primary_viscosity: 0.14
      damage_rate: 0.74
      damage_exponent: -0.71
      damage_power: -0.16
      pressure_sensitivity: -0.03
    stress_sensitivity:
      creep_rate: -0.93
      stress_sensitivity: 1.00
      dilatancy: -0.47
      primary_modulus: 0.15
      primary_viscosity: -0.20
      damage_rate: -0.74
      damage_exponent: 0.82
      damage_power: 0.27
      pressure_sensitivity: 0.32
    dilatancy:
      creep_rate: 0.39
      stress_sensitivity: -0.47
      dilatancy: 1.00
      primary_modulus: -0.39
      primary_viscosity: 0.04
      damage_rate: 0.53
      damage_exponent: -0.31
      damage_power: -0.65
      pressure_sensitivity: -0.04
    primary_modulus:
      creep_rate: -0.11
      stress_sensitivity: 0.15
      dilatancy: -0.39
      primary_modulus: 1.00
      primary_viscosity: -0.21
      damage_rate: 0.04
      damage_exponent: 0.07
      damage_power: -0.23
      pressure_sensitivity: 0.06
    primary_viscosity:
      creep_rate: 0.14
      stress_sensitivity: -0.20
      dilatancy: 0.04
      primary_modulus: -0.21
      primary_viscosity: 1.00
      damage_rate: 0.23
      damage_exponent: -0.35
      damage_power: 0.04
      pressure_sensitivity: -0.01
    damage_rate:
      creep_rate: 0.74
      stress_sensitivity: -0.74
      dilatancy: 0.53
      primary_modulus: 0.04
      primary_viscosity: 0.23
      damage_rate: 1.00
      damage_exponent: -0.82
      damage_power: -0.57
      pressure_sensitivity: -0.01
    damage_exponent:
      creep_rate: -0.71
      stress_sensitivity: 0.82
      dilatancy: -0.31
      primary_modulus: 0.07
      primary_viscosity: -0.35
      damage_rate: -0.82
      damage_exponent: 1.00
      damage_power: 0.19
      pressure_sensitivity: 0.46
    damage_power:
      creep_rate: -0.16
      stress_sensitivity: 0.27
      dilatancy: -0.65
      primary_modulus: -0.23
      primary_viscosity: 0.04
      damage_rate: -0.57
      damage_exponent: 0.19
      damage_power: 1.00
      pressure_sensitivity: -0.04
    pressure_sensitivity:
      creep_rate: -0.03
      stress_sensitivity: 0.32
      dilatancy: -0.04
      primary_modulus: 0.06
      primary_viscosity: -0.01
      damage_rate: -0.01
      damage_exponent: 0.46
      damage_power: -0.04
      pressure_sensitivity: 1.00
  fitted:
    - run: creep_uniaxial_70
      axial_stress: 32.9 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 1.384e+05 s
      fem_time_to_failure: 1.405e+05 s
      time_to_failure_error: +1.5%
      dem_min_axial_rate: 2.57e-09 1/s
      fem_min_axial_rate: 2.597e-09 1/s
      min_rate_ratio: 1.010
      dem_secondary_axial_rate: 3.221e-09 1/s
      fem_secondary_axial_rate: 3.933e-09 1/s
      dem_secondary_lateral_rate: 2.918e-08 1/s
      fem_secondary_lateral_rate: 1.574e-08 1/s
      rms_log_creep_strain: 0.118
    - run: creep_uniaxial_90
      axial_stress: 42.3 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 2625 s
      fem_time_to_failure: 2804 s
      time_to_failure_error: +6.8%
      dem_min_axial_rate: 1.233e-07 1/s
      fem_min_axial_rate: 1.774e-07 1/s
      min_rate_ratio: 1.439
      dem_secondary_axial_rate: 1.957e-07 1/s
      fem_secondary_axial_rate: 1.825e-07 1/s
      dem_secondary_lateral_rate: 5.847e-07 1/s
      fem_secondary_lateral_rate: 3.619e-07 1/s
      rms_log_creep_strain: 0.094
    - run: triaxial_creep_5_60
      axial_stress: 60 MPa
      confining_stress: 5 MPa
      dem_time_to_failure: 3594 s
      fem_time_to_failure: 3677 s
      time_to_failure_error: +2.3%
      dem_min_axial_rate: 1.568e-07 1/s
      fem_min_axial_rate: 1.582e-07 1/s
      min_rate_ratio: 1.008
      dem_secondary_axial_rate: 2.004e-07 1/s
      fem_secondary_axial_rate: 1.64e-07 1/s
      dem_secondary_lateral_rate: 1.829e-07 1/s
      fem_secondary_lateral_rate: 2.914e-07 1/s
      rms_log_creep_strain: 0.075
  predicted:
    - run: creep_uniaxial_75
      axial_stress: 35.25 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 4.835e+04 s
      fem_time_to_failure: 5.273e+04 s
      time_to_failure_error: +9.1%
      dem_min_axial_rate: 8.044e-09 1/s
      fem_min_axial_rate: 6.257e-09 1/s
      min_rate_ratio: 0.778
      dem_secondary_axial_rate: 1.179e-08 1/s
      fem_secondary_axial_rate: 9.46e-09 1/s
      dem_secondary_lateral_rate: 7.187e-08 1/s
      fem_secondary_lateral_rate: 3.392e-08 1/s
      rms_log_creep_strain: 0.181
    - run: creep_uniaxial_80
      axial_stress: 37.6 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 1.853e+04 s
      fem_time_to_failure: 1.983e+04 s
      time_to_failure_error: +7.0%
      dem_min_axial_rate: 2.722e-08 1/s
      fem_min_axial_rate: 1.659e-08 1/s
      min_rate_ratio: 0.610
      dem_secondary_axial_rate: 3.263e-08 1/s
      fem_secondary_axial_rate: 2.278e-08 1/s
      dem_secondary_lateral_rate: 8.569e-08 1/s
      fem_secondary_lateral_rate: 7.266e-08 1/s
      rms_log_creep_strain: 0.220
    - run: creep_uniaxial_85
      axial_stress: 39.95 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 7246 s
      fem_time_to_failure: 7459 s
      time_to_failure_error: +2.9%
      dem_min_axial_rate: 5.169e-08 1/s
      fem_min_axial_rate: 5.105e-08 1/s
      min_rate_ratio: 0.988
      dem_secondary_axial_rate: 7.186e-08 1/s
      fem_secondary_axial_rate: 5.709e-08 1/s
      dem_secondary_lateral_rate: 1.67e-07 1/s
      fem_secondary_lateral_rate: 1.567e-07 1/s
      rms_log_creep_strain: 0.222
    - run: triaxial_creep_5_55
      axial_stress: 55 MPa
      confining_stress: 5 MPa
      dem_time_to_failure: 3.469e+04 s
      fem_time_to_failure: 2.949e+04 s
      time_to_failure_error: -15.0%
      dem_min_axial_rate: 2.476e-08 1/s
      fem_min_axial_rate: 1.324e-08 1/s
      min_rate_ratio: 0.535
      dem_secondary_axial_rate: 3.362e-08 1/s
      fem_secondary_axial_rate: 1.96e-08 1/s
      dem_secondary_lateral_rate: 2.907e-08 1/s
      fem_secondary_lateral_rate: 5.376e-08 1/s
      rms_log_creep_strain: 0.372
    - run: triaxial_creep_10_65
      axial_stress: 65 MPa
      confining_stress: 10 MPa
      dem_time_to_failure: none
      fem_time_to_failure: none
      dem_min_axial_rate: 7.395e-12 1/s
      fem_min_axial_rate: 6.192e-10 1/s
      min_rate_ratio: 83.733
      dem_secondary_axial_rate: 1.122e-10 1/s
      fem_secondary_axial_rate: 7.228e-10 1/s
      dem_secondary_lateral_rate: 7.208e-11 1/s
      fem_secondary_lateral_rate: 2.899e-09 1/s
      rms_log_creep_strain: 0.308
  check_3d:
    run: creep_uniaxial_70
    axial_stress: 32.9 MPa
    confining_stress: 0 MPa
    dem_time_to_failure: 1.384e+05 s
    fem_time_to_failure: 1.401e+05 s
    time_to_failure_error: +1.2%
    dem_min_axial_rate: 2.57e-09 1/s
    fem_min_axial_rate: 2.642e-09 1/s
    min_rate_ratio: 1.028
    dem_secondary_axial_rate: 3.221e-09 1/s
    fem_secondary_axial_rate: 4.042e-09 1/s
    dem_secondary_lateral_rate: 2.918e-08 1/s
    fem_secondary_lateral_rate: 1.603e-08 1/s
    rms_log_creep_strain: 0.118
    refinements: 1
    fem_0d_time_to_failure: 1.405e+05 s
  wall_time: 24.8 s
