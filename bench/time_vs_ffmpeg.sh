#!/usr/bin/env bash
# Benchmark: `stemcut time` on one 1280x720 H.264 video (and the same clip as
# x264 ultrafast and as Motion JPEG) against FFmpeg decoding
# the same file to nowhere on one thread, and -j 2 on two videos against one
# thread. Medians of RUNS runs, measured side by side in one go.
#
#   bash bench/time_vs_ffmpeg.sh [RUNS]      (default 5)
#
# Needs the release build (cmake --workflow --preset release) and ffmpeg
# (installed here if missing).
set -euo pipefail
runs=${1:-5}
top=$(cd "$(dirname "$0")/.." && pwd)
stemcut="$top/build/release/stemcut"
[ -x "$stemcut" ] || { echo "bench: build the release preset first" >&2; exit 2; }
if ! command -v ffmpeg >/dev/null; then
  [ "$(id -u)" -eq 0 ] || { echo "bench: ffmpeg missing and not root" >&2; exit 2; }
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends ffmpeg >/dev/null
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Camera-like clips: sensor noise keeps the bitrate up (about 5 Mb/s).
for name in a b; do
  "$stemcut" synth video "$work/$name.mp4" --size 1280x720 --fps 30 --duration 20 --laser-on 2 \
    --pierce-time 9 --noise 5 --flicker 0.04 --smoke --seed "$([ $name = a ] && echo 1 || echo 2)" 2>/dev/null
done
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames \
  -of csv=p=0 "$work/a.mp4")
bitrate=$(ffprobe -v error -show_entries format=bit_rate -of csv=p=0 "$work/a.mp4")

seconds() {  # wall-clock seconds of a command
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null 2>&1
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

ff=() st=() j1=() j2=()
for ((i = 0; i < runs; i++)); do
  ff+=("$(seconds ffmpeg -nostdin -threads 1 -i "$work/a.mp4" -f null -)")
  st+=("$(seconds "$stemcut" time "$work/a.mp4" --no-cache -j 1)")
  j1+=("$(seconds "$stemcut" time "$work/a.mp4" "$work/b.mp4" --no-cache -j 1)")
  j2+=("$(seconds "$stemcut" time "$work/a.mp4" "$work/b.mp4" --no-cache -j 2)")
done
m_ff=$(printf '%s\n' "${ff[@]}" | median)
m_st=$(printf '%s\n' "${st[@]}" | median)
m_j1=$(printf '%s\n' "${j1[@]}" | median)
m_j2=$(printf '%s\n' "${j2[@]}" | median)
printf 'clip: 1280x720 H.264, %s frames, %s b/s; %s runs each, medians\n' "$frames" "$bitrate" "$runs"
printf 'ffmpeg -threads 1 -f null : %6.3f s  %7.1f fps\n' "$m_ff" "$(echo "$frames / $m_ff" | bc -l)"
printf 'stemcut time -j 1         : %6.3f s  %7.1f fps  (%.2fx the decode-only rate)\n' "$m_st" \
  "$(echo "$frames / $m_st" | bc -l)" "$(echo "$m_ff / $m_st" | bc -l)"
printf 'two videos -j 1           : %6.3f s\n' "$m_j1"
printf 'two videos -j 2           : %6.3f s  (%.2fx -j 1)\n' "$m_j2" "$(echo "$m_j1 / $m_j2" | bc -l)"

# The same clip in other encodings, each beside FFmpeg's null decode of it:
# x264 -preset ultrafast (no B-frames, CAVLC: cheap to decode, so the cell
# grid weighs more) and Motion JPEG in AVI.
ffmpeg -nostdin -hide_banner -loglevel error -i "$work/a.mp4" -c:v libx264 -preset ultrafast -crf 18 "$work/ultrafast.mp4"
ffmpeg -nostdin -hide_banner -loglevel error -i "$work/a.mp4" -c:v mjpeg -q:v 3 "$work/mjpeg.avi"
for clip in ultrafast.mp4 mjpeg.avi; do
  ff=() st=()
  for ((i = 0; i < runs; i++)); do
    ff+=("$(seconds ffmpeg -nostdin -threads 1 -i "$work/$clip" -f null -)")
    st+=("$(seconds "$stemcut" time "$work/$clip" --no-cache -j 1)")
  done
  m_ff=$(printf '%s\n' "${ff[@]}" | median)
  m_st=$(printf '%s\n' "${st[@]}" | median)
  printf '%-14s ffmpeg %6.3f s %7.1f fps; stemcut time %6.3f s %7.1f fps (%.2fx)\n' "$clip" "$m_ff" \
    "$(echo "$frames / $m_ff" | bc -l)" "$m_st" "$(echo "$frames / $m_st" | bc -l)" "$(echo "$m_ff / $m_st" | bc -l)"
done
