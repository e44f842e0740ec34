#!/usr/bin/env bash
# The firmware's harvest build under QEMU: boots, loads its parameters from
# the store, homes, harvests the shipped scene and exits through
# semihosting. Its UART report must match the host simulator's, line for
# line: the same controller and plant code, compiled for the Cortex-M3.
#   qemu_harvest.sh QEMU FIRMWARE_ELF STEMCUT SCENE WORK_DIR
set -euo pipefail
qemu=$1 elf=$2 stemcut=$3 scene=$4 work=$5
mkdir -p "$work"
status=0
timeout 120 "$qemu" -M lm3s6965evb -nographic -semihosting-config enable=on,target=native \
  -kernel "$elf" > "$work/uart.txt" 2> "$work/qemu.err" || status=$?
cat "$work/uart.txt"
if [ "$status" -ne 0 ]; then
  echo "FAIL: firmware exited with status $status (124: timed out)" >&2
  cat "$work/qemu.err" >&2
  exit 1
fi
grep -q '^params: slot [01], sequence 1' "$work/uart.txt" || { echo "FAIL: parameters not loaded from the store" >&2; exit 1; }
grep -q '^link: write params reply 0, store now slot 1 sequence 2' "$work/uart.txt" ||
  { echo "FAIL: the parameter write over the link was not stored" >&2; exit 1; }
grep -E '^(fruit [0-9]+|run):' "$work/uart.txt" | tr -d '\r' > "$work/firmware.txt"
"$stemcut" sim "$scene" --report-lines > "$work/host.txt"
if ! diff -u "$work/host.txt" "$work/firmware.txt"; then
  echo "FAIL: the firmware's report differs from the host simulator's" >&2
  exit 1
fi
echo "PASS: $(wc -l < "$work/firmware.txt") report lines identical to the host simulator's; exit status 0"
