#!/usr/bin/env bash
# Fresh machine to results: installs what is missing, builds the release
# preset, and runs the main job, `stemcut run`, on the shipped studies, then
# simulates the shipped harvest scene.
# Outputs are written under fits/ and reports/ (committed; a rerun changes nothing).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release

stemcut=build/release/stemcut
# The shipped studies (data/studies/*/study.yaml): the paper's published
# tables (the default study), and a synthetic per-trial study whose videos are
# timed and joined to its table. Each writes fits/<study>/ and
# reports/<study>/ (index.html, report.md).
"$stemcut" run
"$stemcut" run data/studies/synthetic/study.yaml
# The harvest on the controller and the plant model: the demo's parameters
# and the tuned ones, with and without overlapped motions.
"$stemcut" sim data/sim/scene.yaml --compare
echo "main: open reports/paper/index.html and reports/synthetic/index.html" >&2
