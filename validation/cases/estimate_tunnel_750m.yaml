# A 6 m tunnel at about 750 m depth in the calibrated sandstone: how far do its walls converge in
# 1 month, 1 year and 10 years, and do they start to spall? The tunnel runs across sigma_H (azimuth 90
# deg), so the section carries sigma_H across, sigma_v up and sigma_h along the tunnel. Kirsch's elastic
# hoop stress at the springline, 3 x 19 - 16 = 41 MPa, is 0.87 of the sandstone's UCS (47.3 MPa).
name: estimate_tunnel_750m
structure:
  type: opening
  radius: 3 m
  domain: 20                 # the disc's radius, in tunnel radii
  axis: horizontal
  azimuth: 90 deg            # from sigma_H to the tunnel axis
  mesh: {circumferential_cells: 32, degree: 2}
  damage_threshold: 0.3
in_situ: {sigma_v: 19 MPa, sigma_H: 16 MPa, sigma_h: 7 MPa}
material: ../materials/xu2024_sandstone_fem_fit.yaml
protocol:
  - excavate: {duration: 1 d}                    # unsupported
  - hold: {duration: 30 d}
  - support: {pressure: 0.3 MPa, duration: 1 d}  # shotcrete and bolts
  - hold: {duration: 10 yr}
output:
  fields_at: [30 d, 1 yr, 10 yr]
  report_times: [1 d, 30 d, 1 yr, 10 yr]
