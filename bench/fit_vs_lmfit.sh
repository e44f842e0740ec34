#!/usr/bin/env bash
# Side-by-side benchmark: a full `stemcut fit --model auto --bootstrap 2000` on a
# 130-trial study against the same fit in Python lmfit, both pinned to one core.
# Needs a release build (scripts/main.sh or cmake --preset release) and installs
# python3-lmfit and hyperfine (Debian) for this benchmark only.
set -euo pipefail
cd "$(dirname "$0")/.."
stemcut=build/release/stemcut
[ -x "$stemcut" ] || { echo "bench: build the release preset first" >&2; exit 2; }
if ! /usr/bin/python3 -c "import lmfit" 2>/dev/null || ! command -v hyperfine >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends python3-lmfit hyperfine >&2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$stemcut" synth study --curve lognormal:c_star_mm2_s=1.6,d_star_mm=0.85,s=0.7 \
  --spots 0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0,1.2,1.5,1.9,2.4 --noise 0.15 --seed 42 \
  -o "$work/study.csv" 2>/dev/null
echo "study: $(($(grep -vc '^#' "$work/study.csv") - 1)) trials" >&2

for noise in additive multiplicative; do
  echo "== noise model: $noise"
  echo "== stemcut (results)"
  taskset -c 0 "$stemcut" fit "$work/study.csv" --model auto --bootstrap 2000 --no-profile --noise "$noise" \
    | grep -E "^ +[0-9]+  |95% CI, bootstrap" | head -8
  echo "== lmfit (results)"
  taskset -c 0 /usr/bin/python3 bench/lmfit_fit.py "$work/study.csv" 2000 "$noise" | tee "$work/lmfit.txt"

  echo "== timing, side by side (hyperfine, median)"
  hyperfine -N --warmup 1 --runs "${RUNS_STEMCUT:-10}" --export-json "$work/stemcut.json" \
    "taskset -c 0 $stemcut fit $work/study.csv --model auto --bootstrap 2000 --no-profile --noise $noise --format json -o $work/out.json" >&2
  hyperfine -N --warmup 0 --runs "${RUNS_LMFIT:-3}" --export-json "$work/lmfit.json" \
    "taskset -c 0 /usr/bin/python3 bench/lmfit_fit.py $work/study.csv 2000 $noise" >&2
  /usr/bin/python3 - "$work/stemcut.json" "$work/lmfit.json" "$noise" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["results"][0]["median"]
l = json.load(open(sys.argv[2]))["results"][0]["median"]
print(f"{sys.argv[3]}: stemcut median {s:.3f} s, lmfit median {l:.3f} s, ratio {l / s:.1f}x")
PY
done
