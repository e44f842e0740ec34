#!/usr/bin/env bash
# Benchmark: a 10-minute 1280x720 30 fps recording with 10 laser cycles,
# split into trials (`stemcut time --split-trials`), against a 1-minute clip
# with one: peak RSS (GNU time) and speed, each beside FFmpeg decoding the
# same file to nowhere on one thread. Each is split windowed (the default for
# a stream with B-frames: a skim, then every frame around each cycle) and
# whole (`--decode whole`), and the two documents compared. The 10-minute
# recording is also re-encoded with libx264's defaults (preset medium,
# keyframes every 250 frames). Medians of RUNS runs, side by side.
#
#   bash bench/long_recording.sh [RUNS]      (default 3)
#
# Needs the release build and ffmpeg (scripts/setup.sh installs it).
set -euo pipefail
runs=${1:-3}
top=$(cd "$(dirname "$0")/.." && pwd)
stemcut="$top/build/release/stemcut"
[ -x "$stemcut" ] || { echo "bench: build the release preset first" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Two one-minute trials (a pierce and a cut), the laser at 20 s, camera-like
# noise; the recording is ten of them, alternating, joined by stream copy.
"$stemcut" synth video "$work/p.mp4" --size 1280x720 --fps 30 --duration 60 --laser-on 20 --pierce-time 0.9 \
  --noise 4 --seed 1 >/dev/null 2>&1
"$stemcut" synth video "$work/c.mp4" --size 1280x720 --fps 30 --duration 60 --laser-on 20 --pierce-time 0.7 \
  --cut-time 2.6 --noise 4 --seed 2 >/dev/null 2>&1
for i in 1 2 3 4 5; do printf "file 'p.mp4'\nfile 'c.mp4'\n"; done > "$work/list.txt"
(cd "$work" && ffmpeg -nostdin -hide_banner -loglevel error -f concat -safe 0 -i list.txt -c copy long.mp4)

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
measure() {  # prints "seconds max_rss_kb" of a command
  /usr/bin/time -f "%e %M" -o "$work/t" "$@" >/dev/null 2>&1
  cat "$work/t"
}
frames() { ffprobe -v error -count_packets -select_streams v:0 -show_entries stream=nb_read_packets -of csv=p=0 "$1"; }

(cd "$work" && ffmpeg -nostdin -hide_banner -loglevel error -i long.mp4 -c:v libx264 long_x264.mp4)

echo "clip frames: 1 min $(frames "$work/p.mp4"), 10 min $(frames "$work/long.mp4")"
for clip in p long long_x264; do
  ff=() st=() rss=() wh=() wh_rss=() whole=() whole_rss=()
  for _ in $(seq "$runs"); do
    read -r s _ < <(measure ffmpeg -nostdin -threads 1 -i "$work/$clip.mp4" -f null -)
    ff+=("$s")
    read -r s m < <(measure "$stemcut" time "$work/$clip.mp4" --split-trials --no-cache -o "$work/$clip.windowed.json")
    st+=("$s"); rss+=("$m")
    read -r s m < <(measure "$stemcut" time "$work/$clip.mp4" --split-trials --no-cache --decode whole -o "$work/$clip.whole.json")
    wh+=("$s"); wh_rss+=("$m")
    if [ "$clip" = p ]; then
      read -r s m < <(measure "$stemcut" time "$work/$clip.mp4" --no-cache)
      whole+=("$s"); whole_rss+=("$m")
    fi
  done
  n=$(frames "$work/$clip.mp4")
  f=$(printf '%s\n' "${ff[@]}" | median)
  s=$(printf '%s\n' "${st[@]}" | median); r=$(printf '%s\n' "${rss[@]}" | median)
  w=$(printf '%s\n' "${wh[@]}" | median); wr=$(printf '%s\n' "${wh_rss[@]}" | median)
  same=$(cmp -s "$work/$clip.windowed.json" "$work/$clip.whole.json" && echo same || echo DIFFERENT)
  echo "$clip: $n frames; ffmpeg null decode ${f} s ($(echo "$n / $f" | bc -l | xargs printf '%.0f') fps)"
  echo "  split, default: ${s} s ($(echo "$f / $s" | bc -l | xargs printf '%.2f')x the null decode), peak RSS ${r} kB"
  echo "  split, --decode whole: ${w} s ($(echo "$f / $w" | bc -l | xargs printf '%.2f')x), peak RSS ${wr} kB"
  echo "  documents: ${same}; $("$stemcut" time "$work/$clip.mp4" --split-trials --no-cache -o /dev/null 2>&1 | head -1)"
  if [ "$clip" = p ]; then
    echo "p: whole-video timing $(printf '%s\n' "${whole[@]}" | median) s, peak RSS $(printf '%s\n' "${whole_rss[@]}" | median) kB"
  fi
done
"$stemcut" time "$work/long.mp4" --split-trials --no-cache --format csv | cut -d, -f2,7,9,11,15-17
