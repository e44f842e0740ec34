#!/usr/bin/env bash
# docs/your-own-study.md, followed step by step: every ```sh block, in order,
# in an empty directory, with the built stemcut first on PATH; then the
# outputs the page promises are checked.
#   walkthrough_test.sh STEMCUT PAGE WORK_DIR
set -euo pipefail
stemcut=$1 page=$2 work=$3
rm -rf "$work" && mkdir -p "$work/bin"
ln -s "$(readlink -f "$stemcut")" "$work/bin/stemcut"
awk '/^```sh$/ {on=1; next} /^```$/ {on=0} on' "$page" > "$work/steps.sh"
blocks=$(grep -c '^```sh$' "$page")
[ "$blocks" -ge 8 ] || { echo "FAIL: only $blocks sh blocks in $page" >&2; exit 1; }
export XDG_CACHE_HOME="$work/cache"
(cd "$work" && PATH="$work/bin:$PATH" bash -euo pipefail steps.sh) > "$work/out.txt" 2> "$work/err.txt" || {
  echo "FAIL: the walkthrough's commands stopped" >&2; tail -20 "$work/err.txt" >&2; exit 1; }
fail() { echo "FAIL: $*" >&2; exit 1; }
s=$work/bench1
for f in out/fits/params.bin out/fits/params.json out/fits/params.h out/fits/tuned.json out/fits/pierce.json \
         out/report/index.html out/report/report.md review/index.html; do
  [ -s "$s/$f" ] || fail "the walkthrough promises $f"
done
grep -q ': ok ' "$work/out.txt" || fail "params check did not say ok"
# Confirmed optics: no placeholder warning, and the set is not marked unconfirmed.
grep -q "placeholder" "$work/err.txt" && fail "a placeholder warning with confirmed optics"
grep -q "values_confirmed is 0" "$work/out.txt" && fail "the set is marked unconfirmed"
# The three videos were timed and their t_p joined to the table: each within
# a frame of the renderer's truth (pierce_s - laser_on_s), and the joined
# table's video paths lead to the videos from the table's own folder.
python3 - "$s" <<'PY' || fail "joined pierce times or video paths"
import csv, json, os, sys
s = sys.argv[1]
table = os.path.join(s, "out/fits/tables/pierce.csv")
rows = {r["trial_id"]: r for r in csv.DictReader(open(table))}
for trial in ("p0009", "p0010", "p0011"):
    r = rows[trial]
    video = os.path.normpath(os.path.join(os.path.dirname(table), r["video"]))
    truth = json.load(open(video[:-len(".mp4")] + ".truth.json"))
    want = truth["pierce_s"] - truth["laser_on_s"]
    got = float(r["pierce_time_s"])
    assert abs(got - want) <= 1.0 / truth["fps"] + 1e-6, (trial, got, want)
    assert os.path.isfile(video), video
PY
echo "ok: $blocks blocks of docs/your-own-study.md run; outputs in place"
