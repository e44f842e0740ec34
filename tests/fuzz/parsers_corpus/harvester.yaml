# Harvester settings that do not come from a fit.
lateral_speed_mm_s: 96          # lens sweep speed (Table I: speed has no detectable effect)
lateral_stroke_mm: 4            # lens sweep stroke
max_stem_diameter_mm: 3.0       # the laser on-time limit must cut a stem this thick
typical_stem_diameter_mm: 2.25  # for the expected cut time (the paper's stems: 2.0-2.4 mm)
on_time_safety_margin: 1.5      # on-time limit = upper 95% prediction bound x this
approach_below_mm: 30           # start 30 mm below the fruit's lower bound
approach_above_mm: 20           # rise to 20 mm above its top
trapper_open_deg: 90
trapper_closed_deg: 120
beam_debounce_ms: 5             # photo-interrupter debounce
