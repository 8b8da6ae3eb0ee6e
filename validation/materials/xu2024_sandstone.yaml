# Written by `rockcreep calibrate validation/calibration/xu2024_sandstone.yaml`: the base material with the calibrated
# micro-parameters; `calibration` records the targets, the values reached (means over the seeds) and how.
name: xu2024_sandstone
reference_ucs: 47.27 MPa
density: 2650 kg/m^3
dem:
  radius_min: 2.0 mm
  radius_ratio: 1.25
  contact_modulus: 18.46 GPa
  contact_kratio: 5.089
  friction: 0.3
  platen_friction: 0.15
  lateral_wall_friction: 0
  bond_modulus: 18.46 GPa
  bond_kratio: 5.089
  bond_radius_multiplier: 1
  bond_tensile_strength: 36.43 MPa
  bond_shear_strength: 45.97 MPa
  bond_friction_angle: 56.14 deg
psc:
  beta1: 9.903e-12 m/s
  beta2: 13
  activation_stress: 22.5 MPa
fem:
  youngs_modulus: 12.4 GPa
  poisson_ratio: 0.29
  stress_law: exponential
  creep_rate: 1.355e-8 1/s
  stress_sensitivity: 15
  creep_exponent: 3
  creep_threshold: 22 MPa
  pressure_sensitivity: 0.6
  dilatancy: 1.875
  primary_modulus: 60 GPa
  primary_viscosity: 1e15 Pa s
  damage_rate: 0.0035 1/s
  damage_exponent: 4
  damage_power: 2
  critical_damage: 0.9
  damage_enabled: true
calibration:
  tool: rockcreep 0.1.0 (git a43e76fa8f83+dirty.3f30eb937f38, GNU 12.2.0 Release  -O3 -DNDEBUG) calibrate
  date: 2026-12-21
  calibration_file: validation/calibration/xu2024_sandstone.yaml
  base_case: validation/calibration/ucs_table2.yaml
  specimen: 50 x 100 mm, resolution 1
  seeds:
    - 1
    - 2
    - 3
  free:
    - dem.contact_modulus+dem.bond_modulus
    - dem.contact_kratio+dem.bond_kratio
    - dem.bond_tensile_strength
    - dem.bond_shear_strength
    - dem.bond_friction_angle
  targets:
    ucs: 47.27 MPa
    youngs_modulus: 12.4 GPa
    poisson_ratio: 0.29
    friction_angle: 35 deg
    tensile_crack_share: 0.7
  fitted_targets:
    - ucs
    - youngs_modulus
    - poisson_ratio
    - friction_angle
    - tensile_crack_share
  reached:
    ucs: 46.98 MPa (sd 1.64)
    youngs_modulus: 12.58 GPa (sd 0.39)
    poisson_ratio: 0.284 (sd 0.003)
    friction_angle: 32.2 deg (sd 0.2)
    cohesion: 12.97 MPa
    tensile_crack_share: 0.67
    triaxial_peaks:
      10 MPa: 79.77 MPa
  strength_targets_met: true
  reached_per_seed:
    - seed: 1
      ucs: 46.02 MPa
      youngs_modulus: 12.19 GPa
      poisson_ratio: 0.285
      friction_angle: 32.0 deg
    - seed: 2
      ucs: 48.87 MPa
      youngs_modulus: 12.98 GPa
      poisson_ratio: 0.281
      friction_angle: 32.3 deg
    - seed: 3
      ucs: 46.05 MPa
      youngs_modulus: 12.57 GPa
      poisson_ratio: 0.287
      friction_angle: 32.3 deg
  evaluations: 1
  jacobian_evaluations: 0
  coarse_evaluations: 0
  creep:
    levels:
      - level: 0.70 UCS
        target_axial_rate: 5.79e-09 1/s
        axial_rate: 3.566e-09 1/s
        lateral_rate: 3.166e-08 1/s
        lateral_to_axial: 8.88
        time_to_failure: 1.331e+05 s
      - level: 0.80 UCS
        target_axial_rate: 3.32e-08 1/s
        axial_rate: 3.26e-08 1/s
        lateral_rate: 1.135e-07 1/s
        lateral_to_axial: 3.48
        time_to_failure: 1.865e+04 s
      - level: 0.90 UCS
        target_axial_rate: 1.1e-07 1/s
        axial_rate: 1.819e-07 1/s
        lateral_rate: 5.126e-07 1/s
        lateral_to_axial: 2.82
        time_to_failure: 2462 s
    seeds:
      - 1
    rate: secondary
    beta1_relative_to_start: 1238
    targets_met: true
    checks:
      - level: 0.50 UCS
        seed: 1
        status: stable
        creep_time: 7.982e+04 s
        axial_rate: 1.341e-10 1/s
      - level: 0.60 UCS
        seed: 1
        status: stable
        creep_time: 1.83e+05 s
        axial_rate: 1.8e-10 1/s
  wall_time: 464 s
