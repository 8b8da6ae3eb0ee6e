# Dry sandstone of the reference study (Xu et al. 2024, ../../shared/seed): seed Table 2 micro-parameters
# (validation/data/seed/table2_micro_parameters.csv), PSC values of seed section 3.3, lab UCS/E/nu.
# `rockcreep case-keys` documents every key.
name: xu2024_sandstone_table2
reference_ucs: 47.27 MPa          # lab UCS, dry 50 x 100 mm (seed section 3.2)
density: 2650 kg/m^3

dem:
  radius_min: 2.0 mm              # Table 2 "d_min" (read as a radius)
  radius_ratio: 1.25              # Table 2 d_max/d_min
  contact_modulus: 9.0 GPa        # Table 2 particle modulus E_c
  contact_kratio: 2.2             # Table 2 k_ratio
  friction: 0.3                   # Table 2 particle friction
  platen_friction: 0.15           # Table 2 wall friction
  lateral_wall_friction: 0        # confining wall kept frictionless (not in Table 2)
  bond_modulus: 9.0 GPa           # parallel-bond modulus taken equal to E_c (PFC practice)
  bond_kratio: 2.2
  bond_radius_multiplier: 1
  bond_tensile_strength: 55 MPa   # Table 2
  bond_shear_strength: 30 MPa     # Table 2

psc:                              # seed Eq. 5, calibrated in seed section 3.3
  beta1: 8e-15 m/s
  beta2: 18.5
  activation_stress: 10 MPa

fem:                              # FEM law fitted by hand to the seed's reported DEM creep rates (as in
                                  # validation/cases/fem_*.yaml); calibration to our DEM is a later issue
  youngs_modulus: 12.4 GPa          # lab (seed section 3.2)
  poisson_ratio: 0.29
  stress_law: exponential
  creep_rate: 1.355e-8 1/s          # secondary axial rates 7.3e-9, 3.3e-8, 1.13e-7 1/s at 70/80/90%
  stress_sensitivity: 15            #   (seed: 5.79e-9, 3.32e-8, 1.10e-7)
  creep_exponent: 3
  creep_threshold: 22 MPa           # s = 0.8 sigma_1 uniaxial: 0.62 UCS, so 50% and 60% stabilise
  pressure_sensitivity: 0.6
  dilatancy: 1.875                  # lateral rate 3x the axial one (seed: 2.6x to 6.5x)
  primary_modulus: 60 GPa
  primary_viscosity: 1e15 Pa s
  damage_rate: 0.0035 1/s           # t_f ~ 1e4 s at 90% UCS
  damage_exponent: 4
  damage_power: 2
  critical_damage: 0.9
  damage_enabled: true
