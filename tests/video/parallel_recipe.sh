#!/usr/bin/env bash
# The sharded timing recipe of docs/timing.md ("Many machines"), run as
# written: GNU parallel times N shards at once, time-merge joins them, and
# the merged document must equal the unsharded one byte for byte.
# Usage: parallel_recipe.sh STEMCUT WORKDIR
set -euo pipefail
stemcut=$1
work=$2
rm -rf "$work" && mkdir -p "$work/videos" && cd "$work"
for i in 1 2 3 4 5; do
  "$stemcut" synth video "videos/t$i.mp4" --duration 1.0 --seed "$i" --pierce-time "0.$((i + 2))" 2>/dev/null
done

# The recipe (docs/timing.md), with the cache off so each shard times anew:
N=3
parallel --will-cite -j $N "$stemcut" time --no-cache --shard {}/$N -o shard{}.json videos/*.mp4 ::: $(seq $N)
"$stemcut" time-merge shard*.json -o timing.json

"$stemcut" time --no-cache videos/*.mp4 -o whole.json 2>/dev/null
cmp timing.json whole.json
echo "parallel recipe: $N shards merged to the unsharded document"
