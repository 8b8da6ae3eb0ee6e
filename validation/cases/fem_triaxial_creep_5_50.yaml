# FEM counterpart of triaxial_creep_5_50.yaml (same specimen and protocol), with the viscoplastic-damage law
# (fem/LAW.md) fitted by hand to the seed's reported DEM creep rates (DESIGN.md "DEM": 5.79e-9, 3.32e-8,
# 1.10e-7 1/s axial at 70/80/90% UCS, no failure at 50/60%), t_f of hours at 90%. Not a calibration to our
# DEM (a later issue). Every fem_*.yaml case carries the same material block.
#   rockcreep run validation/cases/fem_triaxial_creep_5_50.yaml --out runs/fem_triaxial_creep_5_50
#   mpirun -np 2 rockcreep run validation/cases/fem_triaxial_creep_5_50.yaml --out runs/fem_triaxial_creep_5_50_np2
name: fem_triaxial_creep_5_50
engine: fem
specimen: {diameter: 50 mm, height: 100 mm}
material:                         # inline: the FEM law fitted by hand to the seed (see header)
  name: xu2024_sandstone_fem_seed_fit
  reference_ucs: 47.27 MPa
  fem:
    youngs_modulus: 12.4 GPa        # lab (seed section 3.2)
    poisson_ratio: 0.29
    stress_law: exponential
    creep_rate: 1.355e-8 1/s        # secondary axial rates 7.3e-9, 3.3e-8, 1.13e-7 1/s at 70/80/90%
    stress_sensitivity: 15          #   (seed: 5.79e-9, 3.32e-8, 1.10e-7)
    creep_threshold: 22 MPa         # s = 0.8 sigma_1 uniaxial: 0.62 UCS, so 50% and 60% stabilise
    pressure_sensitivity: 0.6
    dilatancy: 1.875                # lateral rate 3x the axial one (seed: 2.6x to 6.5x)
    primary_modulus: 60 GPa
    primary_viscosity: 1e15 Pa s
    damage_rate: 0.0035 1/s         # t_f ~ 1e4 s at 90% (measured on refinements 2)
    damage_exponent: 4
    damage_power: 2
    critical_damage: 0.9
    damage_enabled: true
protocol:
  - confine: {pressure: 5 MPa}
  - ramp: {axial_stress: 50 MPa}
  - hold: {until: failure, max_duration: 1000 yr}
fem:
  mesh: {refinements: 2, degree: 1}
  solver: {initial_timestep: 1 s, max_timestep: 1 d}
