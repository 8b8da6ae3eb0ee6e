# The tunnel of estimate_tunnel_750m.yaml (6 m wide, about 750 m deep in the calibrated sandstone, across
# sigma_H), now D-shaped: a flat floor, straight walls and a semicircular roof, meshed in gmsh
# (../meshes/horseshoe_half.geo). Half of it: x = 0 is a symmetry plane (a roller), the bottom of the block
# a roller too, its right and top sides carry the in-situ traction. The floor's corners concentrate the
# stress where the circular opening has none.
name: estimate_horseshoe_mesh
structure:
  type: mesh
  mesh: {file: ../meshes/horseshoe_half.msh, degree: 2}
  boundaries: {excavation: [1], far_field: [2], roller: [3, 4]}
  points:
    - {name: crown, at: [0, 3]}
    - {name: wall, at: [3, -1.5]}
    - {name: invert, at: [0, -3]}
  axis: horizontal
  azimuth: 90 deg
  damage_threshold: 0.3
in_situ: {sigma_v: 19 MPa, sigma_H: 16 MPa, sigma_h: 7 MPa}
material: ../materials/xu2024_sandstone_fem_fit.yaml
protocol:
  - excavate: {duration: 1 d}
  - hold: {duration: 30 d}
  - support: {pressure: 0.3 MPa, duration: 1 d}
  - hold: {duration: 1 yr}
output:
  fields_at: [30 d, 1 yr]
  report_times: [1 d, 30 d, 1 yr]
