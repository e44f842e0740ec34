#!/usr/bin/env bash
# A cut trial of the independent generator (seed 114, scene 2) whose light
# through the stem is too faint to find: its exit region first lights on the
# frame the fruit is seen falling. That light is the fall's, not a pierce's:
# stemcut time must report no pierce, with a reason naming the fall, and the
# detach within one frame of the truth, rather than a pierce 280 ms late.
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
if pierce is not None:
    sys.exit("FAIL: pierce at %.4f s (frame %d); the truth's is %.4f s, and the exit lit only as the fruit fell"
             % (pierce["time_s"], pierce["frame"], truth["pierce"]["time_s"]))
if "as the fruit fell" not in v["reasons"].get("pierce", ""):
    sys.exit("FAIL: the missing pierce's reason does not name the fall: %r" % v["reasons"])
if detach is None or abs(detach["frame"] - truth["detach"]["index"]) > 1:
    sys.exit("FAIL: detach %r, truth frame %d" % (detach, truth["detach"]["index"]))
print("PASS: an exit lit by the fall is no pierce")
PY
