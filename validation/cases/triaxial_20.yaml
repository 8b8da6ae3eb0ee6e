# Triaxial compression at sigma_3 = 20 MPa (seed Fig. 6-7): confine isotropically, then strain-controlled
# platens to the post-peak drop; the confining pressure is kept through the ramp.
#   rockcreep run validation/cases/triaxial_20.yaml --out runs/triaxial_20
name: triaxial_20
engine: dem
specimen:
  diameter: 50 mm
  height: 100 mm
  seed: 1
material: ../materials/xu2024_sandstone.yaml
protocol:
  - confine: {pressure: 20 MPa}
  - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7, max_axial_strain: 0.03}
output:
  snapshots: 5
