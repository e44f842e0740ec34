# The paper's published tables (Tables I-III) and its harvest demo.
study: paper
title: "Laser stem cutting: the paper's published tables"
tables:
  - ../../paper/table1_lateral_speed.csv
  - ../../paper/table2_spot_coarse.csv
  - ../../paper/table3_spot_fine.csv
lateral:
  tables: [../../paper/table1_lateral_speed.csv]
  alpha: 0.05
fits:
  - name: table2_lognormal
    tables: [../../paper/table2_spot_coarse.csv]
    model: lognormal
    bootstrap: 1000
    seed: 1
  - name: joint
    tables: [../../paper/table2_spot_coarse.csv, ../../paper/table3_spot_fine.csv]
    model: auto
    joint: true
    bootstrap: 1000
    seed: 1
tune:
  fit: joint
  optics: ../../config/optics.yaml
  harvester: ../../config/harvester.yaml
  cut_tables: [../../paper/table1_lateral_speed.csv, ../../paper/harvest_demo.csv]
  objective: worst_case
outputs:
  fits: ../../../fits/paper
  reports: ../../../reports/paper
