#!/usr/bin/env bash
# Localization and Euclidean clustering, stemcut against PCL (and an exact
# nanoflann k-d tree clustering), side by side in one run on the 11-fruit demo
# scene rendered as two 1280×720 RGB-D frames. BENCHMARKS.md records the output.
#
#   bash bench/localize_vs_pcl.sh [RUNS] [PCL_RUNS]
#
# Builds bench/localize_bench in its own build directory (build/bench) with
# -DSTEMCUT_BENCH=ON; PCL and nanoflann are needed only here (as root, missing
# Debian packages are installed). The one-core figures run pinned to core 0;
# the -j 2 figures run a second time unpinned.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-21}
pcl_runs=${2:-3}

missing=()
for p in libpcl-dev libnanoflann-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "localize_vs_pcl: needs ${missing[*]} (apt-get install them as root)" >&2
    exit 2
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DSTEMCUT_BENCH=ON -DSTEMCUT_BUILD_TESTS=OFF \
  -DSTEMCUT_FIRMWARE=OFF > /dev/null
cmake --build build/bench --target localize_bench > /dev/null

echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), $(uname -r)"
echo
echo "## pinned to one core (taskset -c 0): the -j 2 rows have one core to share"
taskset -c 0 build/bench/bench/localize_bench "$runs" "$pcl_runs"
echo
echo "## unpinned (both cores): for the -j 2 rows"
build/bench/bench/localize_bench "$runs" 1
