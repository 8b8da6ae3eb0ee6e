# Room-and-pillar workings at about 400 m depth in the calibrated sandstone: 8 m square pillars, 4 m
# high (width / height 2), with 65% of the seam mined. Tributary-area theory puts sigma_v / (1 - 0.65)
# = 10 / 0.35 = 28.6 MPa on each pillar, 0.60 of the sandstone's UCS (47.3 MPa). How much do the pillars
# shorten and bulge in 1 month, 1 year and 10 years, when do their sides start to spall, and do they
# last? The roof and floor are rigid and grip the pillar with a Coulomb friction of 0.5.
name: estimate_pillar_400m
structure:
  type: pillar
  shape: square
  width: 8 m
  height: 4 m
  platen_friction: 0.5
  extraction_ratio: 0.65
  mesh: {refinements: 2, degree: 1, axial_cells: 2}
  damage_threshold: 0.3
in_situ: {sigma_v: 10 MPa}
material: ../materials/xu2024_sandstone_fem_fit.yaml
protocol:
  - excavate: {duration: 30 d}   # the rooms around the pillar are mined out
  - hold: {duration: 10 yr}
output:
  fields_at: [1 yr]
  report_times: [30 d, 1 yr, 10 yr]
