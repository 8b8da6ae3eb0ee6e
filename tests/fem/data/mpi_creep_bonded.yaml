# Creep to failure of a coarse cylinder with bonded ends (a non-homogeneous stress field), run by
# tests/fem/test_fem_cli.cc on 1 and on 2 MPI ranks: the histories must agree within solver tolerance.
# The creep law is fast (power law, strong damage) and the step caps loose, so that failure comes after
# about 50 steps: every step on 2 ranks costs many collectives, slow on a loaded machine. The damage drive
# is nonlocal (fem/LAW.md §2a), so the Helmholtz smoothing runs on 2 ranks too. Backward Euler: with the
# trapezoidal rule and these loose caps a step-size decision near failure (99% of t_f) falls differently on
# the two partitions, and t_f differs by 2e-4 (the comparison wants the same step sequence).
name: mpi_creep_bonded
engine: fem
specimen: {diameter: 50 mm, height: 100 mm}
material:
  reference_ucs: 47.27 MPa
  fem:
    youngs_modulus: 12.4 GPa
    poisson_ratio: 0.29
    stress_law: power
    creep_rate: 5e-6 1/s
    creep_exponent: 3
    creep_threshold: 20 MPa
    pressure_sensitivity: 0.6
    dilatancy: 0.3
    primary_modulus: 60 GPa
    primary_viscosity: 1e15 Pa s
    damage_rate: 0.1 1/s
    damage_exponent: 6
    damage_power: 2
    critical_damage: 0.9
    nonlocal_length: 15 mm
protocol:
  - ramp: {axial_stress: 0.8 UCS, rate: 1 MPa/s}
  - hold: {until: failure, max_duration: 10 d}
fem:
  mesh: {refinements: 1, axial_subdivisions: 2, bonded_ends: true}
  solver: {initial_timestep: 100 s, max_timestep: 2000 s, max_inelastic_increment: 1e-3,
           max_damage_increment: 0.05, time_integration: backward_euler}
