#!/usr/bin/env bash
# Two scenes of the independent generator whose exit light lies beside the
# glow's halo, each of which stemcut time once missed:
#   - seed 112, scene 23 (640x480, 25 fps, a wide halo): the halo's cells at
#     the threshold crossed it by noise after laser_on and were taken for the
#     automatic exit region, on the far side of the glow from the exit;
#   - seed 113, scene 18 (513x387, 120 fps, a fruit 20 px across): a 3 px
#     exit in a cell it shares with the halo climbs over a few frames, and in
#     a region given by hand the halo's brighter cell hid its step.
# Each pierce must be within one frame of the truth's first frame that shows
# it, with automatic regions and with the truth's regions given.
#
#   exit_beside_the_halo.sh STEMCUT WORK_DIR
set -euo pipefail
stemcut=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"
/usr/bin/python3 "$here/independent/gen_scenes.py" --out "$work" --seed 112 --count 40 --only 23 >/dev/null
/usr/bin/python3 "$here/independent/gen_scenes.py" --out "$work" --seed 113 --count 40 --only 18 >/dev/null
for name in s112_023 s113_018; do
  video=$(ls "$work/$name".* | grep -v '\.json$')
  "$stemcut" time "$video" --no-cache -o "$work/$name.auto.json" 2>/dev/null
  rois=$(/usr/bin/python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))["regions"]
print(" ".join("--roi %s=%s" % (k, ",".join(str(int(x)) for x in r[k])) for k in ("spot", "exit", "fruit")))' \
    "$work/$name.truth.json")
  # shellcheck disable=SC2086
  "$stemcut" time "$video" $rois --no-cache -o "$work/$name.given.json" 2>/dev/null
done
/usr/bin/python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
failures = []
for name in ("s112_023", "s113_018"):
    truth = json.load(open(f"{work}/{name}.truth.json"))
    want = truth["expected_frame"]["pierce"]["index"]
    ex, ey = truth["layout"]["exit_center"]
    for mode in ("auto", "given"):
        v = json.load(open(f"{work}/{name}.{mode}.json"))["videos"][0]
        pierce = v["events"]["pierce"]
        if pierce is None:
            failures.append(f"{name} ({mode} regions): no pierce: {v['reasons'].get('pierce')}")
            continue
        if abs(pierce["frame"] - want) > 1:
            failures.append(f"{name} ({mode} regions): pierce at frame {pierce['frame']}, truth {want}")
        r = v["rois"]["exit"]
        if mode == "auto" and not (r["x"] <= ex < r["x"] + r["w"] and r["y"] <= ey < r["y"] + r["h"]):
            failures.append(f"{name}: automatic exit region {r} does not hold the exit at ({ex:.0f}, {ey:.0f})")
if failures:
    sys.exit("FAIL: " + "; ".join(failures))
print("PASS: exits beside the halo are found and timed within one frame")
PY
