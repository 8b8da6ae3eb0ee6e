# Berea sandstone, 12 triaxial peaks (Bernabe & Brace 1990, with pore pressure; effective stresses,
# Terzaghi): the DEM, dry, at the effective confinement. The data hold no uniaxial test, so the DEM is
# calibrated on the two least confined peaks (10 and 12 MPa) with one free scale on the bond strengths
# (tensile and shear together; the moduli and the bond friction angle stay the calibrated sandstone's),
# and predicts the other ten peaks (13-67 MPa) and the envelope's friction angle and cohesion. The FEM is
# fitted to the calibrated DEM's creep at 80% and 90% of its UCS and predicts the peaks at 1e-5 1/s.
#   rockcreep validate validation/suites/berea.yaml --out runs/validate_berea
name: berea
title: Berea sandstone, triaxial peaks (Bernabe & Brace 1990), 50 x 100 mm, seed 1
base_case: ../cases/ucs.yaml
datasets:
  berea:
    file: ../data/lab/berea_sandstone_triaxial_bernabe_brace1990.csv
    kind: strength
    columns: {sigma3: sig3_eff_MPa, sigma1_peak: sig1_eff_MPa}
calibrate_on:
  strength: {dataset: berea, sigma3_max: 12 MPa}
predict:
  strength: {dataset: berea}
calibration:
  seeds: [1]
  free: [[dem.bond_tensile_strength, dem.bond_shear_strength]]
  start: {dem.bond_tensile_strength: 60 MPa, dem.bond_shear_strength: 96.8 MPa}
  optimizer: {max_evaluations: 6, jobs: 2}
seeds: [1]
fem_fit: {levels: [0.8, 0.9], max_evaluations: 150, damage_law: exponential}
tolerances: {triaxial_peak: 0.10, friction_angle: 3 deg, cohesion: 0.25}
