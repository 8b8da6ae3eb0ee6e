# Dry sandstone of the reference study with the PSC rate constant beta1 calibrated for rockcreep's DEM.
# Everything but beta1 is xu2024_sandstone.yaml (keep the two in step). With the seed's beta1 = 8e-15
# m/s the default DEM specimen (seed 1) creeps ~1.8e4 times slower than the seed's PFC model: secondary
# axial rates 3.2e-13, 1.25e-12, 8.9e-12 1/s at 70/80/90% of UCS against the seed's 5.79e-9, 3.32e-8,
# 1.10e-7 1/s (our bonds carry lower stresses than PFC's at the same UCS). In the PSC loop creep time
# scales exactly as 1/beta1 (the mechanical equilibria do not depend on it), so beta1 x 1.81e4 (the
# geometric mean of the three ratios) gives the seed's rates within a factor 1.5 at all three levels;
# beta2 = 18.5 already gives the seed's stress sensitivity (x 28 from 70 to 90% UCS against x 19).
name: xu2024_sandstone_calibrated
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

psc:                              # seed Eq. 5; beta2 and sigma_a of seed section 3.3
  beta1: 1.45e-10 m/s            # seed 8e-15 x 1.81e4 (header)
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
