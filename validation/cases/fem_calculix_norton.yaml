# The CalculiX comparison problem of issue 5 (scripts/bench_fem.sh times it and checks it against the closed
# form): a 50 x 100 mm cylinder, 33 MPa uniaxial (frictionless ends), elastic + Norton creep
# eps_dot = A (sigma/sigma_ref)^3, damage and primary creep off, held 1e5 s. CalculiX 2.20 (SPOOLES, one
# core) takes 137 s on a 27,027-DoF C3D8 mesh in 28 increments; this Q1 mesh has 33,363 DoFs.
# Closed form: eps_axial(t) = sigma/E + A (sigma/sigma_ref)^3 t, eps_lateral = -nu sigma/E - eps_creep/2.
#   rockcreep run validation/cases/fem_calculix_norton.yaml --out runs/fem_calculix_norton
name: fem_calculix_norton
engine: fem
specimen: {diameter: 50 mm, height: 100 mm}
material:
  name: norton_n3
  reference_ucs: 47.27 MPa          # sigma_ref of the power law
  fem:
    youngs_modulus: 12.4 GPa
    poisson_ratio: 0.29
    stress_law: power
    creep_rate: 1e-7 1/s            # A: 3.40e-8 1/s at 33 MPa, creep strain 3.4e-3 after 1e5 s
    creep_exponent: 3
    creep_threshold: 0 MPa
    pressure_sensitivity: 0         # von Mises (Norton)
    dilatancy: 0                    # isochoric creep
    primary_modulus: 60 GPa
    primary_viscosity: 1e30 Pa s    # primary creep off
    damage_enabled: false
protocol:
  - ramp: {axial_stress: 33 MPa, rate: 1000 MPa/s}
  - hold: {duration: 1e5 s}
fem:
  mesh: {refinements: 3, axial_subdivisions: 4, degree: 1}
  solver: {initial_timestep: 10 s, max_timestep: 1e5 s, max_inelastic_increment: 2e-4}
