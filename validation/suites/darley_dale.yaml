# Darley Dale sandstone, 14 triaxial peaks at total confinements of 35, 70 and 110 MPa with pore pressure
# (digitised from Jaeger et al. 2007; about 1-2 MPa reading error), as effective stresses (Terzaghi). The
# three tests at an effective confinement below 1 MPa count as uniaxial (their mean, 67.4 MPa, is the UCS
# target; they scatter from 52.9 to 78.8 MPa); the DEM is calibrated on it with one free scale on the bond
# strengths and predicts the eleven confined peaks (9.9-110 MPa) and the envelope. The FEM is fitted to
# the calibrated DEM's creep at 80% and 90% of its UCS and predicts the peaks at 1e-5 1/s.
#   rockcreep validate validation/suites/darley_dale.yaml --out runs/validate_darley_dale
name: darley_dale
title: Darley Dale sandstone, triaxial peaks (digitised, Jaeger et al. 2007), 50 x 100 mm, seed 1
base_case: ../cases/ucs.yaml
datasets:
  darley_dale:
    file: ../data/lab/darley_dale_murrell_peak_stress_vs_pore_pressure_digitized.csv
    kind: strength
    columns: {sigma3: sig3_eff_MPa, sigma1_peak: sig1_eff_MPa}
uniaxial_up_to: 1 MPa
calibrate_on:
  strength: {dataset: darley_dale, sigma3_max: 1 MPa}
predict:
  strength: {dataset: darley_dale}
calibration:
  seeds: [1]
  free: [[dem.bond_tensile_strength, dem.bond_shear_strength]]
  start: {dem.bond_tensile_strength: 54.7 MPa, dem.bond_shear_strength: 88.2 MPa}
  optimizer: {max_evaluations: 6, jobs: 2}
seeds: [1]
fem_fit: {levels: [0.8, 0.9], max_evaluations: 150, damage_law: exponential}
tolerances: {ucs: 0.03, triaxial_peak: 0.10, friction_angle: 3 deg, cohesion: 0.25}
