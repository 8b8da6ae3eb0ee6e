# Written by `rockcreep calibrate validation/calibration/xu2024_sandstone.yaml`: the base material with the calibrated
# micro-parameters; `calibration` records the targets, the values reached (means over the seeds) and how.
name: xu2024_sandstone
reference_ucs: 47.27 MPa
density: 2650 kg/m^3
dem:
  radius_min: 2.0 mm
  radius_ratio: 1.25
  contact_modulus: 19.1 GPa
  contact_kratio: 6.35
  friction: 0.3
  platen_friction: 0.15
  lateral_wall_friction: 0
  bond_modulus: 19.1 GPa
  bond_kratio: 6.35
  bond_radius_multiplier: 1
  bond_tensile_strength: 38.5 MPa
  bond_shear_strength: 62.1 MPa
  bond_friction_angle: 62.8 deg
psc:
  beta1: 5.615e-12 m/s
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
  tool: rockcreep 0.1.0 calibrate
  date: 2026-12-16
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
  reached:
    ucs: 47.40 MPa (sd 1.82)
    youngs_modulus: 12.31 GPa (sd 0.25)
    poisson_ratio: 0.300 (sd 0.003)
    friction_angle: 32.8 deg (sd 0.4)
    cohesion: 12.93 MPa
    tensile_crack_share: 0.70
    triaxial_peaks:
      10 MPa: 81.02 MPa
  strength_targets_met: true
  reached_per_seed:
    - seed: 1
      ucs: 47.17 MPa
      youngs_modulus: 12.20 GPa
      poisson_ratio: 0.299
      friction_angle: 33.3 deg
    - seed: 2
      ucs: 49.33 MPa
      youngs_modulus: 12.60 GPa
      poisson_ratio: 0.298
      friction_angle: 32.5 deg
    - seed: 3
      ucs: 45.72 MPa
      youngs_modulus: 12.14 GPa
      poisson_ratio: 0.303
      friction_angle: 32.5 deg
  evaluations: 1
  jacobian_evaluations: 0
  coarse_evaluations: 1
  creep:
    levels:
      - level: 0.70 UCS
        target_axial_rate: 5.79e-09 1/s
        axial_rate: 4.261e-09 1/s
        lateral_rate: 2.555e-08 1/s
        lateral_to_axial: 6.00
        time_to_failure: 1.149e+05 s
      - level: 0.80 UCS
        target_axial_rate: 3.32e-08 1/s
        axial_rate: 2.424e-08 1/s
        lateral_rate: 7.81e-08 1/s
        lateral_to_axial: 3.22
        time_to_failure: 2.33e+04 s
      - level: 0.90 UCS
        target_axial_rate: 1.1e-07 1/s
        axial_rate: 2.047e-07 1/s
        lateral_rate: 1.12e-06 1/s
        lateral_to_axial: 5.47
        time_to_failure: 2969 s
    seeds:
      - 1
    beta1_relative_to_start: 701.9
    targets_met: true
    checks:
      - level: 0.50 UCS
        seed: 1
        status: stable
        creep_time: 3.372e+05 s
        axial_rate: 3.747e-11 1/s
      - level: 0.60 UCS
        seed: 1
        status: stable
        creep_time: 1.026e+06 s
        axial_rate: 2.569e-11 1/s
  wall_time: 918 s
