# Creep to failure of a coarse cylinder with bonded ends and a nonlocal damage drive, trapezoidal, with
# tight step caps (about 250 steps): tests/fem/test_fem_cli.cc stops it after a second of wall time
# (--max-wall-time), resumes it from its checkpoint and compares the histories bit for bit with an
# uninterrupted run, on 1 and on 2 MPI ranks. The law is mpi_creep_bonded.yaml's.
name: resume_creep_bonded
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
  solver: {initial_timestep: 10 s, max_timestep: 2000 s, max_inelastic_increment: 1e-4,
           max_damage_increment: 0.005, time_integration: trapezoidal, checkpoint_interval: 0 s}
