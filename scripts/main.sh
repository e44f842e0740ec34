#!/usr/bin/env bash
# Fresh machine to results: installs what is missing, builds the release
# preset, and runs the main job on the shipped data (the paper's tables).
# Outputs are written under reports/ (committed; a rerun changes nothing).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release

stemcut=build/release/stemcut
paper=(data/paper/table1_lateral_speed.csv data/paper/table2_spot_coarse.csv data/paper/table3_spot_fine.csv)
"$stemcut" tabulate "${paper[@]}" --format md --output reports/paper/tables.md
"$stemcut" tabulate "${paper[@]}" --format csv --output reports/paper/tables.csv
"$stemcut" lateral data/paper/table1_lateral_speed.csv --format md --output reports/paper/lateral.md
# C_p(D) fits: Table II alone (lognormal), and Tables II + III jointly (every
# model, ranked), each with 1000 seeded bootstrap resamples.
"$stemcut" fit data/paper/table2_spot_coarse.csv --model lognormal --bootstrap 1000 --seed 1 \
  --format json --output fits/paper/table2_lognormal.json
"$stemcut" fit data/paper/table2_spot_coarse.csv data/paper/table3_spot_fine.csv --joint \
  --model auto --bootstrap 1000 --seed 1 --format json --output fits/paper/joint.json
"$stemcut" fit data/paper/table2_spot_coarse.csv data/paper/table3_spot_fine.csv --joint \
  --model auto --bootstrap 1000 --seed 1 --format text --output reports/paper/fit_joint.txt 2>/dev/null
# Tune: robust lens placement, cut-time model, laser on-time limit; export the
# parameter set in the three forms the controller reads.
tune_args=(--fit fits/paper/joint.json --optics data/config/optics.yaml
  --harvester data/config/harvester.yaml
  --cut data/paper/table1_lateral_speed.csv data/paper/harvest_demo.csv)
"$stemcut" tune "${tune_args[@]}" --format json --output fits/paper/tuned.json 2>/dev/null
"$stemcut" tune "${tune_args[@]}" --format text --output reports/paper/tune.md 2>/dev/null
"$stemcut" export fits/paper/tuned.json --out-dir fits/paper
"$stemcut" params check fits/paper/params.bin
# Trial videos: time laser_on, pierce, detach and laser_off in the shipped
# synthetic videos and check the result against their truth files.
videos=(data/videos/trial01_pierce_30fps.mp4 data/videos/trial02_pierce_60fps_vfr.mp4
  data/videos/trial03_cut_120fps.mp4 data/videos/trial04_nopierce_30fps.mkv)
"$stemcut" time "${videos[@]}" -j 2 --no-cache --output reports/videos/timing.json
"$stemcut" time "${videos[@]}" -j 2 --no-cache --format csv --output reports/videos/timing.csv 2>/dev/null
"$stemcut" time-accuracy reports/videos/timing.json --strict --output reports/videos/accuracy.md
echo "main: wrote reports/videos/ (timing.json, timing.csv, accuracy.md)" >&2
echo "main: wrote reports/paper/ (tables, lateral, fit_joint.txt) and fits/paper/ (table2_lognormal.json, joint.json)" >&2
cat reports/paper/tables.md reports/paper/lateral.md reports/paper/fit_joint.txt reports/paper/tune.md \
  reports/videos/accuracy.md
