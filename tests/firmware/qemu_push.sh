#!/usr/bin/env bash
# `stemcut push` and `stemcut status` against the firmware's serve build
# under QEMU, its UART0 on a pseudo-terminal: the firmware boots on its
# compiled-in defaults (empty flash), stores and uses each set pushed, and
# refuses a corrupted blob, keeping the set it had.
#   qemu_push.sh QEMU FIRMWARE_ELF STEMCUT SOURCE_DIR WORK_DIR
set -euo pipefail
qemu=$1 elf=$2 stemcut=$3 src=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; echo "--- firmware log (UART1)" >&2; cat "$work/uart1.txt" >&2 || true; exit 1; }

source "$(dirname "$0")/qemu_pty.sh"
start_qemu 120 "$qemu" "$elf" "$work/qemu.out" -serial "file:$work/uart1.txt" \
  -semihosting-config enable=on,target=native
trap 'kill $qemu_pid 2>/dev/null || true; wait $qemu_pid 2>/dev/null || true' EXIT

expect() {  # expect RC PATTERN -- stemcut args...
  local want_rc=$1 pattern=$2; shift 3
  local rc=0
  "$stemcut" "$@" > "$work/out.txt" 2>&1 || rc=$?
  cat "$work/out.txt"
  [ "$rc" -eq "$want_rc" ] || fail "stemcut $* exited $rc, expected $want_rc"
  grep -qE "$pattern" "$work/out.txt" || fail "stemcut $* did not print /$pattern/"
}

zeros=00000000000000000000000000000000
expect 0 "state alarm, alarm 1 .*" -- status --port "$pty"
expect 0 "params \(compiled-in defaults: no valid set in flash\): .*provenance $zeros" -- status --port "$pty"

# The tuned set exported from the paper's tables.
tuned=$src/fits/paper/params.bin
tuned_prov=$("$stemcut" params show "$tuned" --format json | grep -o '"provenance": "[0-9a-f]*"' | grep -o '[0-9a-f]\{32\}')
# It was tuned with placeholder optics (values_confirmed 0): refused unless allowed.
expect 2 "values_confirmed is 0" -- push "$tuned" --port "$pty"
expect 0 "params \(compiled-in defaults: no valid set in flash\)" -- status --port "$pty"
expect 0 "stored in flash and in use: spot 0.7657 mm.*provenance $tuned_prov" -- push "$tuned" --port "$pty" --allow-unconfirmed
expect 0 "params: spot 0.7657 mm.*provenance $tuned_prov" -- status --port "$pty"

# A corrupted blob: one payload byte changed, its CRC left as it was. The
# host would refuse it; --unchecked sends it anyway, and the firmware must.
cp "$tuned" "$work/corrupted.bin"
printf '\x55' | dd of="$work/corrupted.bin" bs=1 seek=20 conv=notrunc status=none
expect 2 "CRC" -- push "$work/corrupted.bin" --port "$pty"
expect 3 "refused .*reply 6 .*unchanged" -- push "$work/corrupted.bin" --port "$pty" --unchecked
expect 0 "params: spot 0.7657 mm.*provenance $tuned_prov" -- status --port "$pty"

# A second set replaces it (the store's other slot), in any file form.
expect 0 "stored in flash and in use: spot 0.9 mm" -- push "$src/data/sim/paper_demo_params.json" --port "$pty"
expect 0 "params: spot 0.9 mm" -- status --port "$pty"

grep -q "compiled-in defaults (no valid record in flash: fault)" "$work/uart1.txt" || fail "no boot fault logged"
grep -q "params stored and in use: spot 766 um" "$work/uart1.txt" || fail "the firmware did not log the stored set"
grep -q "params stored and in use: spot 900 um" "$work/uart1.txt" || fail "the firmware did not log the second set"
echo "PASS: defaults at boot, two sets stored and in use, a corrupted blob refused"
