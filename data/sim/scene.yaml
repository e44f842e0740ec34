# The shipped harvest scene for `stemcut sim`: 11 table-top strawberries in
# one row, as in the paper's indoor demonstration (11 fruit, mean cycle
# 5.56 s, mean cut 2.88 s). The paper publishes neither the fruit positions
# nor the axis limits: the positions below are a plausible row within the
# 480 mm stroke, and every limit is an assumption, stated here.
seed: 1

# The baseline: the demo's settings (0.9 mm spot, the fine sweep's choice;
# lens distance from the Gaussian-beam optics, before focus; 96 mm/s over a
# 4 mm stroke as in Table I; approach 30 mm below, 20 mm above; trapper 90/120°).
params: paper_demo_params.json
# The set `stemcut run` tuned and exported from the paper's tables.
tuned_params: ../../fits/paper/params.json

gantry:
  # The axes' speed and acceleration limits are the controller's own
  # (lib/controller/include/stemcut/controller/config.h: belt-driven axes on
  # closed-loop steppers, z slower as it carries the tool against gravity);
  # max_speed_mm_s and max_accel_mm_s2 here would model other axes.
  start_mm: [0, 100, 100]
  in_position_tolerance_mm: 0.05

plant:
  fall_height_mm: 60       # groove to the photo-interrupter beams (assumed)
  fruit_length_mm: 30      # a strawberry along its fall
  servo_speed_deg_s: 600   # mini servo, 60° in 0.1 s
  lens_start_mm: 2.0       # where the lens stage sits at power-up
  # Where the groove catches a stem: within 12.5 mm across the row (half the
  # groove's 25 mm width: the V-shaped trapper funnels it into the 4 mm
  # notch), 3 mm along the approach, 5 mm (the calyx) to 60 mm (the stem's
  # length) above the fruit's top. A localized target a few mm off still
  # catches its stem.
  trapper_capture_mm: 12.5
  depth_capture_mm: 3
  cut_clearance_mm: 5
  stem_length_mm: 60

cut_time:
  # Anchored at the demo: a mean cut of 2.88 s at the 0.9 mm spot; its stems
  # are not published, 2.24 mm is the mean stem of Tables I–III (as in
  # data/paper/harvest_demo.csv). Other spots scale by C_p(0.9) / C_p(D),
  # other stems by (φ_s / 2.24)².
  reference_s: 2.88
  reference_spot_diameter_mm: 0.9
  reference_stem_diameter_mm: 2.24
  log_sd: 0.15             # fruit-to-fruit spread of ln t at one setting (assumed)
  # C_p(D): the paper fit's curve (the joint lognormal fit of the coarse
  # sweep, `curve` in fits/paper/tuned.json), written out here so that the
  # scene, and the firmware emulation compiled from it, depend on no output.
  # tests/sim/sim_test.cc fails when the fit moves more than 0.1% away.
  curve:
    model: lognormal
    params: [1.6267336665617675, 0.7569398820920338, 0.8149664237857526]

# Bounding boxes in the gantry frame (groove centre), mm, and stem diameters.
fruit:
  - {x_mm:  40, y_mm: 150, z_bottom_mm: 180, z_top_mm: 218, stem_diameter_mm: 2.2}
  - {x_mm:  78, y_mm: 162, z_bottom_mm: 172, z_top_mm: 212, stem_diameter_mm: 2.4}
  - {x_mm: 115, y_mm: 147, z_bottom_mm: 185, z_top_mm: 221, stem_diameter_mm: 2.1}
  - {x_mm: 152, y_mm: 158, z_bottom_mm: 176, z_top_mm: 216, stem_diameter_mm: 2.3}
  - {x_mm: 190, y_mm: 151, z_bottom_mm: 182, z_top_mm: 219, stem_diameter_mm: 2.2}
  - {x_mm: 231, y_mm: 166, z_bottom_mm: 170, z_top_mm: 211, stem_diameter_mm: 2.5}
  - {x_mm: 268, y_mm: 149, z_bottom_mm: 184, z_top_mm: 220, stem_diameter_mm: 2.0}
  - {x_mm: 307, y_mm: 155, z_bottom_mm: 179, z_top_mm: 217, stem_diameter_mm: 2.3}
  - {x_mm: 345, y_mm: 160, z_bottom_mm: 174, z_top_mm: 213, stem_diameter_mm: 2.2}
  - {x_mm: 384, y_mm: 146, z_bottom_mm: 186, z_top_mm: 222, stem_diameter_mm: 2.1}
  - {x_mm: 422, y_mm: 157, z_bottom_mm: 178, z_top_mm: 216, stem_diameter_mm: 2.3}
