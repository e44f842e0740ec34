#!/usr/bin/env bash
# Scenes of the independent generator that stemcut time once got wrong, each
# rendered again and timed with automatic regions and with the truth's
# regions given. In each, the pierce must be within one frame of the
# truth's first frame that shows it, and the automatic exit region must hold
# the exit; in a row marked "detach", the release time must also be within
# one frame interval of the truth's. One row per scene: seed, index (and
# "detach"), what went wrong.
#
#   scene_regressions.sh STEMCUT WORK_DIR
set -euo pipefail
stemcut=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
scenes=(
  # 640x480, 25 fps, a wide halo: halo cells at the threshold crossed it by
  # noise after laser_on and were taken for the exit, across the glow.
  "112 23"
  # 513x387, 120 fps, a fruit 20 px across: a 3 px exit in a cell it shares
  # with the halo climbs over a few frames; in a given region the halo's
  # brighter cell hid its step.
  "113 18"
  # 513x387 Motion JPEG, 30 fps: the cells the fall lit, between the glow and
  # the fruit, were taken for the exit (pierce missed).
  "119 19"
  # 480x270, 120 fps: a faint pierce (a sudden step under exit_min_rise)
  # was hidden by the full step the fall made in the exit region 38 frames
  # later.
  "119 15"
  # 320x240 FFV1, 150 fps: the fall lit cells below the glow a frame before
  # the detach frame, taken for the exit and the pierce (447 ms late).
  "119 23"
  # 427x241 VP9, 60 fps: the exit light stepped by 25 levels, under
  # exit_min_rise, and crossed it only on its climb 7 frames later.
  "128 3"
  # 640x360, 25 fps: a faint exit just beside the spot's box rose 28 levels
  # over its spill (under exit_min_rise), and was not taken for the exit.
  "127 0"
  # 480x270, 120 fps: the exit region, grown into the glow's halo, held a
  # halo cell whose level hid the exit's step (pierce missed).
  "123 14"
  # 854x480 H.264, 25 fps: the exit's cells never rose exit_min_rise over
  # the baseline, and no automatic exit region was found (pierce missed).
  "115 35"
  # 480x270 MPEG-4 in AVI, 25 fps: the fruit sagged half a pixel as the stem
  # gave way; those frames joined the release fit and put it 74 ms early.
  "125 12 detach"
)
rm -rf "$work" && mkdir -p "$work"
for row in "${scenes[@]}"; do
  read -r seed index _ <<<"$row"
  /usr/bin/python3 "$here/independent/gen_scenes.py" --out "$work" --seed "$seed" --count 40 --only "$index" >/dev/null
done
names=()
for row in "${scenes[@]}"; do
  read -r seed index check <<<"$row"
  name=$(printf 's%s_%03d' "$seed" "$index")
  names+=("$name${check:+:$check}")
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
/usr/bin/python3 - "$work" "${names[@]}" <<'PY'
import json, sys
work, names = sys.argv[1], sys.argv[2:]
failures = []
for row in names:
    name, _, check = row.partition(":")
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
        if check == "detach":
            detach, want_s = v["events"]["detach"], truth["events"]["detach"]
            got_s = detach and (detach.get("refined_time_s") or detach["time_s"])
            if got_s is None or abs(got_s - want_s) > v["median_frame_interval_s"]:
                failures.append(f"{name} ({mode} regions): release at {got_s} s, truth {want_s:.3f} s")
        r = v["rois"]["exit"]
        if mode == "auto" and not (r["x"] <= ex < r["x"] + r["w"] and r["y"] <= ey < r["y"] + r["h"]):
            failures.append(f"{name}: automatic exit region {r} does not hold the exit at ({ex:.0f}, {ey:.0f})")
if failures:
    sys.exit("FAIL: " + "; ".join(failures))
print(f"PASS: {len(names)} scenes once timed wrong, each pierce within one frame")
PY
