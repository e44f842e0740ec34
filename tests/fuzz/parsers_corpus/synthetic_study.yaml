# A synthetic per-trial study (stemcut synth study, truth lognormal with
# D* = 0.85 mm) in which three trials are timed from their videos.
study: synthetic
title: "Synthetic per-trial study with timed videos"
tables: [pierce.csv, cut.csv]
videos:
  timing: {baseline_s: 0.2}
  files: [../../videos/trial04_nopierce_30fps.mkv]  # timed and reported, not joined
fits:
  - name: lognormal
    tables: [pierce.csv]
    model: auto
    loss: none
    bootstrap: 400
    seed: 3
tune:
  fit: lognormal
  optics: ../../config/optics.yaml
  harvester: ../../config/harvester.yaml
  cut_tables: [cut.csv]
  objective: worst_case
outputs:
  fits: ../../../fits/synthetic
  reports: ../../../reports/synthetic
