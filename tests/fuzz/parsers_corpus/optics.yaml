# Optics of the harvester's laser cutter.
laser:
  wavelength_nm: 1064       # fiber laser (Raycus RFL-P50QB class)
  # The next two are PLACEHOLDERS: confirm them from the laser unit's datasheet.
  # With them the focused waist is 0.087 mm, the smallest spot of the paper's Table II.
  m2: 1.5                   # beam quality factor M^2
  beam_diameter_mm: 7.0     # collimated input beam diameter at the lens
  values_confirmed: false   # set true once m2 and beam_diameter_mm come from the datasheet
lens:
  focal_length_mm: 300      # plano-convex lens
  focal_length_tolerance: 0.01   # 1%: the focus may sit anywhere within +/-3 mm
placement:
  lens_distance_min_mm: 250 # mechanical range of the lens-to-stem distance
  lens_distance_max_mm: 350
  groove_width_mm: 4        # the stem may sit anywhere across the trapping groove
