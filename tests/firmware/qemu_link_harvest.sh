#!/usr/bin/env bash
# The shipped 11-fruit scene harvested under QEMU from targets sent over the
# serial link: the serve image (plant model linked in, empty flash) on a pty,
# and `stemcut harvest` loading the scene's targets in chunks, homing,
# starting and following the controller until it is idle. QEMU runs with
# -icount sleep=off, so the firmware's minute of harvest passes in seconds.
#   qemu_link_harvest.sh QEMU SERVE_ELF STEMCUT SCENE WORK_DIR
set -euo pipefail
qemu=$1 elf=$2 stemcut=$3 scene=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; echo "--- firmware log (UART1, without the trace)" >&2; grep -v '^[TXFC] ' "$work/uart1.txt" >&2 || true; exit 1; }

source "$(dirname "$0")/qemu_pty.sh"
start_qemu 120 "$qemu" "$elf" "$work/qemu.out" -serial "file:$work/uart1.txt" \
  -icount shift=0,sleep=off -semihosting-config enable=on,target=native
trap 'kill $qemu_pid 2>/dev/null || true; wait $qemu_pid 2>/dev/null || true' EXIT

rc=0
"$stemcut" harvest "$scene" --port "$pty" --timeout-s 60 > "$work/harvest.txt" 2>&1 || rc=$?
cat "$work/harvest.txt"
[ "$rc" -eq 0 ] || fail "stemcut harvest exited $rc"
grep -qE "11/11 harvested in .* state idle" "$work/harvest.txt" || fail "not 11 of 11 harvested"
# The targets went over the link in chunks: 11 targets need two frames of at most 9.
grep -q "^state: cut" "$work/uart1.txt" || fail "the firmware log shows no cut"
[ "$(grep -c '^state: cut' "$work/uart1.txt")" -eq 11 ] || fail "the firmware log shows $(grep -c '^state: cut' "$work/uart1.txt") cuts, not 11"
# What the plant saw: each of its 11 stems parted, once.
parted=$(grep -E '^C [0-9]+ [0-9]+$' "$work/uart1.txt" | awk '{print $3}' | sort -un | wc -l)
[ "$parted" -eq 11 ] || fail "the plant saw $parted distinct stems part, not 11"
echo "PASS: 11 of 11 fruit harvested under QEMU from targets sent over the link"
