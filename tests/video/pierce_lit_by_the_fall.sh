#!/usr/bin/env bash
# A cut trial of the independent generator (seed 114, scene 2) whose light
# through the stem is faint (a sudden step under exit_min_rise) and whose
# exit region lights fully only on the frame the fruit is seen falling. That
# light is the fall's, not a pierce's: stemcut time must report the faint
# pierce before it, within one frame of the truth, and the detach within one
# frame, rather than a pierce 280 ms late on the fall.
#
#   pierce_lit_by_the_fall.sh STEMCUT WORK_DIR
set -euo pipefail
stemcut=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"
/usr/bin/python3 "$here/independent/gen_scenes.py" --out "$work" --seed 114 --count 40 --only 2 >/dev/null
"$stemcut" time "$work/s114_002.avi" --no-cache -o "$work/t.json" 2>/dev/null
/usr/bin/python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
v = json.load(open(work + "/t.json"))["videos"][0]
truth = json.load(open(work + "/s114_002.truth.json"))["expected_frame"]
pierce, detach = v["events"]["pierce"], v["events"]["detach"]
if pierce is None:
    sys.exit("FAIL: no pierce (%r); the truth's is frame %d, before the fall"
             % (v["reasons"].get("pierce"), truth["pierce"]["index"]))
if abs(pierce["frame"] - truth["pierce"]["index"]) > 1:
    sys.exit("FAIL: pierce at frame %d (%.4f s); the truth's is frame %d, and the exit lit fully only as the fruit fell"
             % (pierce["frame"], pierce["time_s"], truth["pierce"]["index"]))
if detach is None or abs(detach["frame"] - truth["detach"]["index"]) > 1:
    sys.exit("FAIL: detach %r, truth frame %d" % (detach, truth["detach"]["index"]))
print("PASS: the fall's light is no pierce; the faint pierce before it is found")
PY
