# Made by scripts/fit_fem_default.sh build runs/fit_fem_default (the run folders below are that script's).
# Written by `rockcreep fit-fem`: the material of runs/fit_fem_default/runs/creep_uniaxial_70 with the FEM law fitted to the DEM runs in `fem_fit`.
name: xu2024_sandstone_fem_fit
reference_ucs: 4.727e7 Pa
density: 2650 kg/m^3
dem:
  radius_min: 0.002 m
  radius_ratio: 1.25
  contact_modulus: 1.91e10 Pa
  contact_kratio: 6.35
  friction: 0.3
  platen_friction: 0.15
  lateral_wall_friction: 0
  bond_modulus: 1.91e10 Pa
  bond_kratio: 6.35
  bond_radius_multiplier: 1
  bond_tensile_strength: 3.85e7 Pa
  bond_shear_strength: 6.21e7 Pa
  bond_tensile_strength_sd: 0 Pa
  bond_shear_strength_sd: 0 Pa
  bond_strength_truncation: 2
  bond_friction_angle: 1.096066770252439 rad
psc:
  beta1: 5.615e-12 m/s
  beta2: 13
  activation_stress: 2.25e7 Pa
fem:
  youngs_modulus: 12.2591 GPa
  poisson_ratio: 0.2936
  stress_law: exponential
  creep_rate: 5.62412e-11 1/s
  stress_sensitivity: 29.9106
  creep_exponent: 3
  creep_threshold: 7.9632 MPa
  pressure_sensitivity: 1.56669
  dilatancy: 2.55298
  primary_modulus: 180.303 GPa
  primary_viscosity: 3.73565e+14 Pa s
  damage_law: exponential
  damage_rate: 9.84087e-10 1/s
  damage_exponent: 37.1183
  damage_power: 4.16705
  critical_damage: 0.9
  damage_enabled: true
  nonlocal_length: 0 m
fem_fit:
  tool: rockcreep 0.1.0 (git 63bdecefbdc0+dirty.667af54db627, GNU 12.2.0 Release  -O3 -DNDEBUG) fit-fem
  date: 2026-12-17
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
  elastic_from_ramps: E 12.26 GPa, nu 0.2936
  damage_tolerance: 1
  damage_map: d_DEM = bonds broken since the hold's start / bonds broken in the hold before the collapse; compared with the FEM's damage grown since the hold's start / grown by its failure
  residuals: 87
  evaluations: 247
  tao_reason: CONVERGED_GATOL
  residual_norm_start: 23.9
  residual_norm: 5.716
  residual_rms: 0.6128
  parameters:
    - key: fem.creep_rate
      material: 1.355e-08 1/s
      start: 1.61962e-11 1/s
      value: 5.62412e-11 1/s
      standard_error: x/ 2.35
      determined: true
    - key: fem.stress_sensitivity
      material: 15
      start: 40.8775
      value: 29.9106
      standard_error: x/ 1.139
      determined: true
    - key: fem.creep_exponent
      start: 3
      value: 3
      held: not used by this stress law
    - key: fem.creep_threshold
      material: 22 MPa
      start: 7.9632 MPa
      value: 7.9632 MPa
      held: not fitted (name it in --fit to fit it)
    - key: fem.pressure_sensitivity
      material: 0.6
      start: 1.56
      value: 1.56669
      standard_error: 0.0220264
      determined: true
    - key: fem.dilatancy
      material: 1.875
      start: 2.07786
      value: 2.55298
      standard_error: 0.296744
      determined: true
    - key: fem.primary_modulus
      start: 60 GPa
      value: 180.303 GPa
      standard_error: x/ 1.177
      determined: true
    - key: fem.primary_viscosity
      start: 1e+15 Pa s
      value: 3.73565e+14 Pa s
      standard_error: x/ 1.286
      determined: true
    - key: fem.damage_rate
      material: 0.0035 1/s
      start: 3.86187e-09 1/s
      value: 9.84087e-10 1/s
      standard_error: x/ 2.138
      determined: true
    - key: fem.damage_exponent
      material: 4
      start: 39.355
      value: 37.1183
      standard_error: x/ 1.076
      determined: true
    - key: fem.damage_power
      start: 2
      value: 4.16705
      standard_error: x/ 3.796
      determined: false
    - key: fem.critical_damage
      start: 0.9
      value: 0.9
      held: not fitted (name it in --fit to fit it)
  singular_values:
    - 163.1
    - 48.07
    - 9.889
    - 9.423
    - 4.581
    - 2.714
    - 2.664
    - 0.9856
    - 0.6762
  correlation:
    creep_rate:
      creep_rate: 1.00
      stress_sensitivity: -0.93
      dilatancy: 0.19
      primary_modulus: -0.00
      primary_viscosity: 0.03
      damage_rate: 0.65
      damage_exponent: -0.70
      damage_power: 0.04
      pressure_sensitivity: 0.16
    stress_sensitivity:
      creep_rate: -0.93
      stress_sensitivity: 1.00
      dilatancy: -0.35
      primary_modulus: 0.11
      primary_viscosity: -0.06
      damage_rate: -0.64
      damage_exponent: 0.77
      damage_power: 0.10
      pressure_sensitivity: 0.11
    dilatancy:
      creep_rate: 0.19
      stress_sensitivity: -0.35
      dilatancy: 1.00
      primary_modulus: -0.43
      primary_viscosity: -0.04
      damage_rate: 0.58
      damage_exponent: -0.37
      damage_power: -0.76
      pressure_sensitivity: -0.04
    primary_modulus:
      creep_rate: -0.00
      stress_sensitivity: 0.11
      dilatancy: -0.43
      primary_modulus: 1.00
      primary_viscosity: 0.03
      damage_rate: -0.11
      damage_exponent: 0.22
      damage_power: -0.03
      pressure_sensitivity: 0.19
    primary_viscosity:
      creep_rate: 0.03
      stress_sensitivity: -0.06
      dilatancy: -0.04
      primary_modulus: 0.03
      primary_viscosity: 1.00
      damage_rate: 0.24
      damage_exponent: -0.27
      damage_power: -0.09
      pressure_sensitivity: 0.15
    damage_rate:
      creep_rate: 0.65
      stress_sensitivity: -0.64
      dilatancy: 0.58
      primary_modulus: -0.11
      primary_viscosity: 0.24
      damage_rate: 1.00
      damage_exponent: -0.82
      damage_power: -0.46
      pressure_sensitivity: 0.32
    damage_exponent:
      creep_rate: -0.70
      stress_sensitivity: 0.77
      dilatancy: -0.37
      primary_modulus: 0.22
      primary_viscosity: -0.27
      damage_rate: -0.82
      damage_exponent: 1.00
      damage_power: 0.09
      pressure_sensitivity: 0.12
    damage_power:
      creep_rate: 0.04
      stress_sensitivity: 0.10
      dilatancy: -0.76
      primary_modulus: -0.03
      primary_viscosity: -0.09
      damage_rate: -0.46
      damage_exponent: 0.09
      damage_power: 1.00
      pressure_sensitivity: -0.09
    pressure_sensitivity:
      creep_rate: 0.16
      stress_sensitivity: 0.11
      dilatancy: -0.04
      primary_modulus: 0.19
      primary_viscosity: 0.15
      damage_rate: 0.32
      damage_exponent: 0.12
      damage_power: -0.09
      pressure_sensitivity: 1.00
  fitted:
    - run: creep_uniaxial_70
      axial_stress: 33.18 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 1.132e+05 s
      fem_time_to_failure: 1.133e+05 s
      time_to_failure_error: +0.1%
      dem_min_axial_rate: 3.719e-09 1/s
      fem_min_axial_rate: 3.026e-09 1/s
      min_rate_ratio: 0.814
      dem_secondary_axial_rate: 4.262e-09 1/s
      fem_secondary_axial_rate: 4.733e-09 1/s
      dem_secondary_lateral_rate: 2.626e-08 1/s
      fem_secondary_lateral_rate: 1.746e-08 1/s
      rms_log_creep_strain: 0.090
    - run: creep_uniaxial_90
      axial_stress: 42.66 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 2575 s
      fem_time_to_failure: 2679 s
      time_to_failure_error: +4.1%
      dem_min_axial_rate: 1.001e-07 1/s
      fem_min_axial_rate: 1.868e-07 1/s
      min_rate_ratio: 1.865
      dem_secondary_axial_rate: 2.115e-07 1/s
      fem_secondary_axial_rate: 2.15e-07 1/s
      dem_secondary_lateral_rate: 9.532e-07 1/s
      fem_secondary_lateral_rate: 3.632e-07 1/s
      rms_log_creep_strain: 0.187
    - run: triaxial_creep_5_60
      axial_stress: 60 MPa
      confining_stress: 5 MPa
      dem_time_to_failure: 1.242e+04 s
      fem_time_to_failure: 1.327e+04 s
      time_to_failure_error: +6.8%
      dem_min_axial_rate: 5.059e-08 1/s
      fem_min_axial_rate: 5.003e-08 1/s
      min_rate_ratio: 0.989
      dem_secondary_axial_rate: 6.62e-08 1/s
      fem_secondary_axial_rate: 5.289e-08 1/s
      dem_secondary_lateral_rate: 6.436e-08 1/s
      fem_secondary_lateral_rate: 9.856e-08 1/s
      rms_log_creep_strain: 0.089
  predicted:
    - run: creep_uniaxial_75
      axial_stress: 35.55 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 5.003e+04 s
      fem_time_to_failure: 4.435e+04 s
      time_to_failure_error: -11.4%
      dem_min_axial_rate: 9.425e-09 1/s
      fem_min_axial_rate: 8.302e-09 1/s
      min_rate_ratio: 0.881
      dem_secondary_axial_rate: 1.094e-08 1/s
      fem_secondary_axial_rate: 1.111e-08 1/s
      dem_secondary_lateral_rate: 4.194e-08 1/s
      fem_secondary_lateral_rate: 3.608e-08 1/s
      rms_log_creep_strain: 0.115
    - run: creep_uniaxial_80
      axial_stress: 37.92 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 2.341e+04 s
      fem_time_to_failure: 1.74e+04 s
      time_to_failure_error: -25.7%
      dem_min_axial_rate: 1.963e-08 1/s
      fem_min_axial_rate: 2.615e-08 1/s
      min_rate_ratio: 1.332
      dem_secondary_axial_rate: 2.435e-08 1/s
      fem_secondary_axial_rate: 2.87e-08 1/s
      dem_secondary_lateral_rate: 7.961e-08 1/s
      fem_secondary_lateral_rate: 7.674e-08 1/s
      rms_log_creep_strain: 0.092
    - run: creep_uniaxial_85
      axial_stress: 40.29 MPa
      confining_stress: 0 MPa
      dem_time_to_failure: 8281 s
      fem_time_to_failure: 6830 s
      time_to_failure_error: -17.5%
      dem_min_axial_rate: 3.87e-08 1/s
      fem_min_axial_rate: 8.262e-08 1/s
      min_rate_ratio: 2.135
      dem_secondary_axial_rate: 7.776e-08 1/s
      fem_secondary_axial_rate: 8.616e-08 1/s
      dem_secondary_lateral_rate: 3.062e-07 1/s
      fem_secondary_lateral_rate: 1.704e-07 1/s
      rms_log_creep_strain: 0.075
    - run: triaxial_creep_5_55
      axial_stress: 55 MPa
      confining_stress: 5 MPa
      dem_time_to_failure: 7.204e+04 s
      fem_time_to_failure: 9.58e+04 s
      time_to_failure_error: +33.0%
      dem_min_axial_rate: 1.26e-08 1/s
      fem_min_axial_rate: 4.711e-09 1/s
      min_rate_ratio: 0.374
      dem_secondary_axial_rate: 1.35e-08 1/s
      fem_secondary_axial_rate: 7.369e-09 1/s
      dem_secondary_lateral_rate: 1.289e-08 1/s
      fem_secondary_lateral_rate: 2.017e-08 1/s
      rms_log_creep_strain: 0.332
    - run: triaxial_creep_10_65
      axial_stress: 65 MPa
      confining_stress: 10 MPa
      dem_time_to_failure: 2.032e+06 s
      fem_time_to_failure: 9.787e+06 s
      time_to_failure_error: +381.6%
      dem_min_axial_rate: 2.253e-10 1/s
      fem_min_axial_rate: 7.805e-11 1/s
      min_rate_ratio: 0.346
      dem_secondary_axial_rate: 5.209e-10 1/s
      fem_secondary_axial_rate: 1.288e-10 1/s
      dem_secondary_lateral_rate: 3.612e-10 1/s
      fem_secondary_lateral_rate: 5.038e-10 1/s
      rms_log_creep_strain: 0.377
  check_3d:
    run: creep_uniaxial_70
    axial_stress: 33.18 MPa
    confining_stress: 0 MPa
    dem_time_to_failure: 1.132e+05 s
    fem_time_to_failure: 1.067e+05 s
    time_to_failure_error: -5.8%
    dem_min_axial_rate: 3.719e-09 1/s
    fem_min_axial_rate: 3.45e-09 1/s
    min_rate_ratio: 0.928
    dem_secondary_axial_rate: 4.262e-09 1/s
    fem_secondary_axial_rate: 4.898e-09 1/s
    dem_secondary_lateral_rate: 2.626e-08 1/s
    fem_secondary_lateral_rate: 1.803e-08 1/s
    rms_log_creep_strain: 0.086
    refinements: 1
    fem_0d_time_to_failure: 1.133e+05 s
  wall_time: 11.2 s
