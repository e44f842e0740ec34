#!/usr/bin/env bash
# Regenerates the synthetic trial videos of this directory (and their
# .truth.json files) with the release build. Deterministic: same bytes each run.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
stemcut=${STEMCUT:-"$here/../../build/release/stemcut"}
"$stemcut" synth video "$here/trial01_pierce_30fps.mp4" --fps 30 --duration 2 --laser-on 0.4123 \
  --pierce-time 0.9 --smoke --seed 11
"$stemcut" synth video "$here/trial02_pierce_60fps_vfr.mp4" --fps 60 --vfr --duration 2 --laser-on 0.3517 \
  --pierce-time 1.1 --noise 4 --flicker 0.06 --shake 2 --smoke --exposure-dip --seed 12
"$stemcut" synth video "$here/trial03_cut_120fps.mp4" --fps 120 --duration 1.6 --laser-on 0.3031 \
  --pierce-time 0.35 --cut-time 0.95 --smoke --seed 13
"$stemcut" synth video "$here/trial04_nopierce_30fps.mkv" --codec mjpeg --fps 30 --duration 2 \
  --laser-on 0.5127 --no-pierce --flicker 0.08 --flicker-hz 120 --seed 14
