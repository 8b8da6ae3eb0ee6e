# A coarse FEM creep run of a few steps, for the end-to-end test of `rockcreep run --engine fem`.
name: tiny_fem
engine: fem
specimen: {diameter: 50 mm, height: 100 mm}
material: ../../../validation/materials/xu2024_sandstone_table2.yaml
protocol:
  - ramp: {axial_stress: 0.7 UCS, rate: 1 MPa/s}
  - hold: {duration: 1 h}
fem:
  mesh: {refinements: 1}
  solver: {initial_timestep: 10 s, max_timestep: 600 s}
