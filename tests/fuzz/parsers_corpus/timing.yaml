baseline_s: 0.2
on_min_rise: 40
exit_min_rise: 30
threshold_sigmas: 8
capture_fps: 0
