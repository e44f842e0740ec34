
# `stemcut localize --config`: every setting of the localization, here at its
# default (a file may give any subset). Windows are open intervals [lo, hi] in
# the base frame, metres; colour thresholds are 8-bit levels. The paper
# (section IV-A) gives the two windows; it does not publish r_th, g_th, b_th,
# t, s_min or s_max: those are chosen here (see lib/localize/include/stemcut/localize/localize.h).
workspace_x_m: [-0.3, 0.3]      # EXTR window of the workspace (paper)
workspace_y_m: [-0.2, 0.2]
workspace_z_m: [0.5, 0.7]
palette_x_m: [-0.09, -0.07]     # EXTR window of the calibration palette on the lever (paper)
palette_y_m: [0.10, 0.11]
palette_z_m: [0.30, 0.35]
r_threshold: 50                 # r_th: |R - palette mean R| < r_th
g_threshold: 30                 # g_th
b_threshold: 40                 # b_th
cluster_tolerance_m: 0.005      # t: neighbours are closer than t
cluster_min_points: 100         # s_min: smaller clusters are dropped
cluster_max_points: 200000      # s_max: larger clusters are dropped
palette_min_points: 20          # fewer palette points in a camera is an error
centre: equator                 # equator (fitted in depth) or box (the box's centre, as the paper)
harvest_order: base_y           # base_y (ascending base-frame y, as the paper) or gantry_x
