#!/usr/bin/env bash
# Generate an independent trial set, time it twice with BIN (automatic regions,
# then the truth's regions given per video with --roi) and score both.
#
#   run_heldout.sh BIN OUTDIR [seed] [count] [--small]
#
# seed defaults to 100 (held out: never tune the detector on seeds >= 100),
# count to 40.  Extra gen_scenes.py options can be passed in GEN_ARGS (e.g.
# GEN_ARGS="--no-pierce-every 5" for a set with trials that never pierce).
# Extra score.py threshold options can be passed in SCORE_ARGS,
# e.g. SCORE_ARGS="--min-within1 0.8 --max-false 0"; the exit status is then
# non-zero when either scoring fails them.
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
small=""
args=()
for a in "$@"; do
  if [ "$a" = "--small" ]; then small="--small"; else args+=("$a"); fi
done
if [ "${#args[@]}" -lt 2 ]; then
  echo "usage: $0 BIN OUTDIR [seed] [count] [--small]" >&2
  exit 2
fi
bin="${args[0]}"
out="${args[1]}"
seed="${args[2]:-100}"
count="${args[3]:-40}"

# a Python 3 with numpy (the pyenv shim may lack it; Debian's has it)
py=""
for cand in "${PYTHON:-}" python3 /usr/bin/python3 python3.11; do
  [ -n "$cand" ] || continue
  if "$cand" -c 'import numpy' >/dev/null 2>&1; then py="$cand"; break; fi
done
if [ -z "$py" ]; then echo "$0: no python3 with numpy found" >&2; exit 2; fi

mkdir -p "$out"
vids="$out/videos"
rm -rf "$vids" "$out/given"
mkdir -p "$vids" "$out/given"

t0=$(date +%s.%N)
# shellcheck disable=SC2086
"$py" "$here/gen_scenes.py" --out "$vids" --seed "$seed" --count "$count" $small ${GEN_ARGS:-} 2>"$out/gen.log" || {
  cat "$out/gen.log" >&2; echo "$0: generation failed" >&2; exit 2; }
t1=$(date +%s.%N)

mapfile -t videos < <("$py" -c 'import json,sys; d=json.load(open(sys.argv[1])); print("\n".join(v["video"] for v in d["videos"]))' "$vids/index.json")
paths=()
for v in "${videos[@]}"; do paths+=("$vids/$v"); done

# 1. automatic regions, all videos in one run (a video the tool rejects is
#    reported in the document with an "error"; the tool then exits non-zero)
"$bin" time "${paths[@]}" -o "$out/auto.json" --no-cache 2>"$out/auto.log"
echo "auto run: exit $? ($(grep -c . "$out/auto.log") lines on stderr, see $out/auto.log)"
t2=$(date +%s.%N)

# 2. the truth's regions, one run per video
: >"$out/given.log"
for v in "${videos[@]}"; do
  name="${v%.*}"
  rois=$("$py" -c '
import json,sys
r=json.load(open(sys.argv[1]))["regions"]
print(" ".join("--roi %s=%s" % (k, ",".join(str(int(x)) for x in r[k])) for k in ("spot","exit","fruit")))' "$vids/$name.truth.json")
  # shellcheck disable=SC2086
  "$bin" time "$vids/$v" $rois -o "$out/given/$name.json" --no-cache 2>>"$out/given.log" || true
done
t3=$(date +%s.%N)

rc=0
# shellcheck disable=SC2086
"$py" "$here/score.py" --truth "$vids" "$out/auto.json" --label "seed $seed, automatic regions" \
  --json "$out/score_auto.json" ${SCORE_ARGS:-} || rc=1
echo
# shellcheck disable=SC2086
"$py" "$here/score.py" --truth "$vids" "$out"/given/*.json --label "seed $seed, given regions" \
  --json "$out/score_given.json" ${SCORE_ARGS:-} || rc=1
t4=$(date +%s.%N)
"$py" -c 'import sys; a=[float(x) for x in sys.argv[1:]]; print("\ntimes: generate %.1f s, time (auto) %.1f s, time (given) %.1f s, score %.1f s, total %.1f s" % (a[1]-a[0], a[2]-a[1], a[3]-a[2], a[4]-a[3], a[4]-a[0]))' "$t0" "$t1" "$t2" "$t3" "$t4"
exit $rc
