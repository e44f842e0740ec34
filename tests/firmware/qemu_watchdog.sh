#!/usr/bin/env bash
# The board image's watchdog under QEMU (lm3s6965evb models the Stellaris
# watchdog, WDTLOCK included; with -no-reboot a watchdog reset ends QEMU):
#   - the board image runs for 8 s without a reset, never writes a locked
#     watchdog register, and still answers `stemcut status` over its UART0
#     link after 5 s (its main loop, and the feed in it, are running);
#   - the same image built without the feed is reset within 2 s.
#   qemu_watchdog.sh QEMU BOARD_ELF NOFEED_ELF STEMCUT WORK_DIR
set -euo pipefail
qemu=$1 board=$2 nofeed=$3 stemcut=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. The board image: alive after 8 s.
start=$(date +%s%N)
timeout 8 "$qemu" -M lm3s6965evb -display none -monitor none -no-reboot -serial pty -serial null \
  -d guest_errors -D "$work/board.log" -kernel "$board" > "$work/board.out" 2>&1 &
qemu_pid=$!
trap 'kill $qemu_pid 2>/dev/null || true' EXIT
pty=""
for _ in $(seq 100); do
  pty=$(grep -o '/dev/pts/[0-9]*' "$work/board.out" | head -n1 || true)
  [ -n "$pty" ] && break
  sleep 0.05
done
[ -n "$pty" ] || fail "QEMU did not report its serial pty: $(cat "$work/board.out")"
sleep_until() { while [ $(( ($(date +%s%N) - start) / 1000000 )) -lt "$1" ]; do sleep 0.05; done; }
sleep_until 5000
"$stemcut" status --port "$pty" --timeout-ms 1000 --attempts 2 > "$work/status.txt" 2>&1 ||
  fail "the board image did not answer status after 5 s: $(cat "$work/status.txt")"
cat "$work/status.txt"
rc=0
wait $qemu_pid || rc=$?
trap - EXIT
elapsed=$(( ($(date +%s%N) - start) / 1000000 ))
[ "$rc" -eq 124 ] || fail "the board image ended after $elapsed ms with status $rc: a watchdog reset (expected to run until the 8 s timeout)"
if grep -q "locked watchdog" "$work/board.log"; then fail "the firmware wrote a locked watchdog register: $(grep -m1 'locked watchdog' "$work/board.log")"; fi

# 2. Without the feed: reset (QEMU exits) within 2 s.
start=$(date +%s%N)
rc=0
timeout 5 "$qemu" -M lm3s6965evb -display none -monitor none -no-reboot -serial null -serial null \
  -kernel "$nofeed" > "$work/nofeed.out" 2>&1 || rc=$?
elapsed=$(( ($(date +%s%N) - start) / 1000000 ))
[ "$rc" -ne 124 ] || fail "the image without the watchdog feed was not reset within 5 s"
[ "$elapsed" -lt 2000 ] || fail "the image without the feed took $elapsed ms to be reset (expected under 2 s)"
echo "PASS: the board image ran 8 s without a reset and answered status at 5 s; without the feed it was reset after $elapsed ms"
