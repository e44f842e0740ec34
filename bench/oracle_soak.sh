#!/usr/bin/env bash
# The independent safety and protocol oracle (tests/firmware/qemu_oracle.py)
# over many seeded sessions against the serve image, one after another (each
# runs in real time and wants a core of its own).  CTest runs one fixed seed;
# this is the long version.
#   bench/oracle_soak.sh [SESSIONS] [SECONDS] [FIRST_SEED]   (default 20 20 1)
# Needs a configured release build (build/release).  Prints one line per
# session and, at the end, the seeds that failed; exits 1 if any did.
set -uo pipefail
cd "$(dirname "$0")/.."
sessions=${1:-20}
seconds=${2:-20}
first=${3:-1}
qemu=$(command -v qemu-system-arm) || { echo "oracle_soak: qemu-system-arm not found" >&2; exit 2; }
elf=build/release/firmware/build/stemcut-fw-serve.elf
[ -f "$elf" ] || { echo "oracle_soak: $elf not found: build the release preset first" >&2; exit 2; }
failed=()
for ((i = 0; i < sessions; i++)); do
  seed=$((first + i))
  work=build/oracle_soak/seed-$seed
  rm -rf "$work"; mkdir -p "$work"
  if /usr/bin/python3 tests/firmware/qemu_oracle.py "$qemu" "$elf" data/sim/scene.yaml "$work" \
       --seconds "$seconds" --seed "$seed" >"$work/log" 2>&1; then
    echo "seed $seed: ok    $(grep -o '[0-9]* rule checks' "$work/log")"
  else
    echo "seed $seed: FAIL  $(grep -m1 'FAIL\|failed' "$work/log")"
    failed+=("$seed")
  fi
done
echo "oracle_soak: $((sessions - ${#failed[@]}))/$sessions sessions passed${failed:+; failed seeds: ${failed[*]}}"
[ ${#failed[@]} -eq 0 ]
