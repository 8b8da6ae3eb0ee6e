# The strength part of xu2024_sandstone.yaml started from seed Table 2 as it stands (the bond modulus and
# stiffness ratio equal to the contact's, no bond friction angle): what a user without a good first guess
# runs, and what `scripts/bench_calibrate.sh build OUT validation/calibration/xu2024_sandstone_from_table2.yaml`
# times. Phase 1 fits seed 1 alone (a third of the cost per evaluation), phase 2 all three seeds from its
# best point with its Jacobian.
#   rockcreep calibrate validation/calibration/xu2024_sandstone_from_table2.yaml --out runs/from_table2.yaml
name: xu2024_sandstone_from_table2
base_case: ucs_table2.yaml
seeds: [1, 2, 3]
free:
  - [dem.contact_modulus, dem.bond_modulus]
  - [dem.contact_kratio, dem.bond_kratio]
  - dem.bond_tensile_strength
  - dem.bond_shear_strength
  - dem.bond_friction_angle
targets: {ucs: 47.27 MPa, youngs_modulus: 12.4 GPa, poisson_ratio: 0.29, friction_angle: 35 deg,
          tensile_crack_share: 0.7}
tolerances: {ucs: 0.02, youngs_modulus: 0.03, poisson_ratio: 0.02, friction_angle: 3 deg,
             tensile_crack_share: 0.1}
confinements: [10 MPa]
optimizer: {small_specimen: {diameter: 30 mm, height: 60 mm}, small_design: 10, small_max_evaluations: 40, jacobian_step: 0.2,
            coarse_max_evaluations: 8, max_evaluations: 5, jobs: 2}
