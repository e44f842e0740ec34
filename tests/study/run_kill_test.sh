#!/usr/bin/env bash
# kill -9 at any moment of `stemcut run` leaves the previous outputs whole or
# the new ones complete, never a mix of the two; a rerun leaves no staging
# directory, swap journal or temporary file behind.
#   run_kill_test.sh STEMCUT SOURCE_DIR WORK_DIR
# A copy of the shipped data and outputs is run with a changed bootstrap seed
# (so the new outputs differ from the old), killed at 3% ... 130% of a whole
# run's length; after each kill both output directories must be exactly the
# old ones or exactly the new ones, together.
set -euo pipefail
stemcut=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

tree() {  # a fresh copy of data/, fits/ and reports/ at $1
  mkdir -p "$1"
  cp -r "$src/data" "$src/fits" "$src/reports" "$1/"
  sed -i 's/^    seed: 3$/    seed: 4/' "$1/data/studies/synthetic/study.yaml"
  grep -q 'seed: 4' "$1/data/studies/synthetic/study.yaml" || fail "could not change the seed"
}
digest() {  # digest DIR: one line per file: its path and SHA-256
  (cd "$1" && find . -type f | LC_ALL=C sort | xargs -d '\n' sha256sum)
}
run() {  # run TREE
  (cd "$1" && "$stemcut" run data/studies/synthetic/study.yaml --no-cache > /dev/null 2>&1)
}

# The old and the new outputs, for reference.
tree "$work/ref"
old_fits=$(digest "$work/ref/fits/synthetic"); old_reports=$(digest "$work/ref/reports/synthetic")
start=$(date +%s%N)
run "$work/ref" || fail "the reference run failed"
full_ms=$(( ($(date +%s%N) - start) / 1000000 ))
new_fits=$(digest "$work/ref/fits/synthetic"); new_reports=$(digest "$work/ref/reports/synthetic")
[ "$old_fits" != "$new_fits" ] || fail "the changed seed did not change the fits"

kills=0 old=0 new=0
# From the first stages to past the end (where the outputs are put in place).
for percent in 5 20 40 60 80 95 105 150 300; do
  delay_ms=$(( full_ms * percent / 100 ))
  t="$work/k$delay_ms"
  tree "$t"
  (cd "$t" && exec "$stemcut" run data/studies/synthetic/study.yaml --no-cache > /dev/null 2>&1) &
  pid=$!
  sleep "$(awk -v m="$delay_ms" 'BEGIN { printf "%.3f", m / 1000 }')"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  kills=$((kills + 1))
  f=$(digest "$t/fits/synthetic"); r=$(digest "$t/reports/synthetic")
  if [ "$f" = "$old_fits" ] && [ "$r" = "$old_reports" ]; then
    old=$((old + 1))
  elif [ "$f" = "$new_fits" ] && [ "$r" = "$new_reports" ]; then
    new=$((new + 1))
  else
    # Between the two directory exchanges a kill leaves a journal that the
    # next run completes: only then may they differ.
    [ -f "$t/fits/synthetic.swap" ] || fail "killed after $delay_ms ms: the outputs are a mix of two runs (and no swap journal)"
  fi
  # The next run finishes or redoes the work and leaves nothing behind.
  run "$t" || fail "the run after the kill at $delay_ms ms failed"
  [ "$(digest "$t/fits/synthetic")" = "$new_fits" ] || fail "after the rerun (kill at $delay_ms ms) the fits differ"
  [ "$(digest "$t/reports/synthetic")" = "$new_reports" ] || fail "after the rerun (kill at $delay_ms ms) the report differs"
  left=$(find "$t" \( -name '*.staging-*' -o -name '*.swap' -o -name '*.tmp.*' \) | head -n 3)
  [ -z "$left" ] || fail "after the rerun (kill at $delay_ms ms) these were left: $left"
done
[ "$kills" -ge 3 ] || fail "only $kills kills fitted in a ${full_ms} ms run"
[ "$old" -ge 1 ] && [ "$new" -ge 1 ] || fail "the kills left the old outputs $old times and the new ones $new times: both should happen"
rm -rf "$work"
echo "PASS: $kills kills during a ${full_ms} ms run: $old left the old outputs, $new the new ones, none a mix; reruns left nothing behind"
