# Calibration of the bonded-particle sandstone to the lab's dry 50 x 100 mm specimen (seed section 3.2:
# UCS 47.27 MPa, E 12.4 GPa, nu 0.29) and a sandstone friction angle of 35 degrees, then of the PSC
# parameters to the seed's secondary axial creep rates at 70/80/90% of UCS (seed section 4).
#   rockcreep calibrate validation/calibration/xu2024_sandstone.yaml --out validation/materials/xu2024_sandstone.yaml
# Table 2 does not list the bond modulus, stiffness ratio or friction angle; they are free here, with the
# contact's modulus and stiffness ratio tied to the bond's (PFC practice). The bond tensile strength and
# cohesion are free apart, for the fifth target: the seed's tensile cracks dominate (section 4), so the
# share of tensile cracks up to the uniaxial peak is held at 0.7 +- 0.1. The friction angle is that of the
# line through the uniaxial peak and the peak at 10 MPa of confinement.
# PSC: the seed's beta2 = 18.5 makes the rate rise about twice as fast with stress as the seed's (90%
# 3.3x too fast once 70% fits): the calibrated bonds are weaker (38.5 against 55 MPa) and
# beta2 sigma/sigma_c steeper in absolute stress, so beta2 starts at 13 (18.5 x 38.5/55). sigma_a = 10 MPa
# lets 50% and 60% fail after weeks; 22.5 MPa (0.58 sigma_c, the seed's advice: sigma_a first, large)
# leaves them stable, as the seed's are (check_levels records what they do). beta1 follows in closed form.
name: xu2024_sandstone
base_case: ucs_table2.yaml
seeds: [1, 2, 3]
free:
  - [dem.contact_modulus, dem.bond_modulus]
  - [dem.contact_kratio, dem.bond_kratio]
  - dem.bond_tensile_strength
  - dem.bond_shear_strength
  - dem.bond_friction_angle
start:                      # near the optimum (see README, "The calibrated sandstone": how it was found)
  dem.contact_modulus: 18.46 GPa
  dem.bond_modulus: 18.46 GPa
  dem.contact_kratio: 5.089
  dem.bond_kratio: 5.089
  dem.bond_tensile_strength: 36.43 MPa
  dem.bond_shear_strength: 45.97 MPa
  dem.bond_friction_angle: 56.14 deg
  psc.beta2: 13
  psc.activation_stress: 22.5 MPa
targets: {ucs: 47.27 MPa, youngs_modulus: 12.4 GPa, poisson_ratio: 0.29, friction_angle: 35 deg,
          tensile_crack_share: 0.7}
tolerances: {ucs: 0.02, youngs_modulus: 0.03, poisson_ratio: 0.02, friction_angle: 3 deg,
             tensile_crack_share: 0.1}
confinements: [10 MPa]
optimizer: {max_evaluations: 8, jobs: 2, jacobian_seeds: 1, coarse_seeds: 0}   # the start is near: all seeds at once
creep:
  levels: [0.7, 0.8, 0.9]
  axial_rates: [5.79e-9 1/s, 3.32e-8 1/s, 1.10e-7 1/s]   # seed section 4 (its DEM)
  free: [psc.beta1, psc.beta2]
  seeds: [1]
  max_evaluations: 4
  check_levels: [0.5, 0.6]
