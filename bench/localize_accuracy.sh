#!/usr/bin/env bash
# The localization's accuracy on the full synthetic suite (BENCHMARKS.md):
# 30 scenes at 1280×720, ten per lighting preset, seed 2 (the thresholds were
# chosen on seed 1), rendered into a scratch directory.
#
#   bash bench/localize_accuracy.sh [SCENES] [SEED]
set -euo pipefail
cd "$(dirname "$0")/.."
scenes=${1:-30}
seed=${2:-2}
stemcut=build/release/stemcut
[ -x "$stemcut" ] || { echo "localize_accuracy: build first (cmake --build build/release --target stemcut)" >&2; exit 2; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$stemcut" synth scene --suite "$dir" --scenes "$scenes" --seed "$seed" 2> /dev/null
"$stemcut" localize-accuracy "$dir" --strict
