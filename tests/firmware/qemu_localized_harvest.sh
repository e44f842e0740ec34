#!/usr/bin/env bash
# Camera to harvest in one chain: the shipped 11-fruit scene rendered as two
# RGB-D frames (`stemcut synth scene --from-sim`), localized (`stemcut
# localize`), and the targets it finds sent over the serial link to the serve
# image under QEMU, whose plant holds the scene's true fruit. The plant cuts a
# stem only where it really hangs, so this passes only if the localized
# targets are close enough for the groove to catch every stem. The same
# targets drive `stemcut sim --targets` on the host first.
#   qemu_localized_harvest.sh QEMU SERVE_ELF STEMCUT SOURCE_DIR WORK_DIR
set -euo pipefail
qemu=$1 elf=$2 stemcut=$3 src=$4 work=$5
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

scene=$src/data/sim/scene.yaml
"$stemcut" synth scene --from-sim "$scene" --lighting low_indoor "$work/clouds" > "$work/synth.txt"
"$stemcut" localize "$work/clouds/cam1.yaml" "$work/clouds/cam2.yaml" --rig "$work/clouds/rig.yaml" \
  --scene-template "$scene" --targets-out "$work/targets.csv" > "$work/localize.txt"
[ "$(tail -n +2 "$work/targets.csv" | wc -l)" -eq 11 ] || fail "localize found $(tail -n +2 "$work/targets.csv" | wc -l) targets, not 11"

"$stemcut" sim "$scene" --targets "$work/targets.csv" > "$work/sim.txt" || fail "stemcut sim --targets exited $?"
grep -q "^11/11 harvested" "$work/sim.txt" || { cat "$work/sim.txt" >&2; fail "the host simulation did not harvest 11 of 11"; }
grep -q "safety invariants held on every tick" "$work/sim.txt" || fail "the host simulation broke a safety rule"

bash "$here/qemu_link_harvest.sh" "$qemu" "$elf" "$stemcut" "$work/targets.csv" "$work/qemu"
echo "PASS: rendered clouds -> localize -> 11 of 11 harvested under QEMU"
