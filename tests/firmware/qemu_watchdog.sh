#!/usr/bin/env bash
# The board image's watchdog under QEMU (lm3s6965evb models the Stellaris
# watchdog, WDTLOCK included; with -no-reboot a watchdog reset ends QEMU).
# QEMU runs with -icount shift=0,sleep=off: the firmware's clock is counted
# in instructions, not taken from the host's, so a busy host cannot starve
# it past a watchdog deadline, and minutes of firmware time pass in seconds.
#   - the board image runs past 5 s of its own time (the status reply's
#     uptime) with no reset, twice in a row (uptime only grows), and never
#     writes a locked watchdog register;
#   - the same image built without the feed is reset (QEMU ends).
#   qemu_watchdog.sh QEMU BOARD_ELF NOFEED_ELF STEMCUT WORK_DIR
set -euo pipefail
qemu=$1 board=$2 nofeed=$3 stemcut=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

source "$(dirname "$0")/qemu_pty.sh"
run_board() {  # run_board ELF NAME: starts QEMU in the background, sets qemu_pid and pty
  start_qemu 60 "$qemu" "$1" "$work/$2.out" -serial null -no-reboot -icount shift=0,sleep=off \
    -d guest_errors -D "$work/$2.log"
}
uptime_of() {  # uptime_of FILE: the "up N s" of a status line, in ms
  grep -o 'up [0-9.]* s' "$1" | head -n1 | awk '{ printf "%d", $2 * 1000 }'
}

# 1. The board image: alive past 5 s of its own time, and still counting up.
run_board "$board" board
trap 'kill $qemu_pid 2>/dev/null || true' EXIT
sleep 1
"$stemcut" status --port "$pty" --timeout-ms 1000 --attempts 3 > "$work/status1.txt" 2>&1 ||
  fail "the board image did not answer status: $(cat "$work/status1.txt")"
first=$(uptime_of "$work/status1.txt")
for _ in $(seq 40); do
  [ "$first" -ge 5000 ] && break
  sleep 0.25
  "$stemcut" status --port "$pty" --timeout-ms 1000 --attempts 3 > "$work/status1.txt" 2>&1 ||
    fail "the board image stopped answering: $(cat "$work/status1.txt")"
  first=$(uptime_of "$work/status1.txt")
done
[ "$first" -ge 5000 ] || fail "the board image's uptime did not reach 5 s ($first ms)"
sleep 0.5
"$stemcut" status --port "$pty" --timeout-ms 1000 --attempts 3 > "$work/status2.txt" 2>&1 ||
  fail "the board image stopped answering after $first ms: $(cat "$work/status2.txt")"
second=$(uptime_of "$work/status2.txt")
cat "$work/status2.txt"
[ "$second" -gt "$first" ] || fail "uptime went from $first to $second ms: the board image was reset"
kill -0 $qemu_pid 2>/dev/null || fail "QEMU ended: the board image was reset by its watchdog"
kill $qemu_pid; wait $qemu_pid 2>/dev/null || true
trap - EXIT
if grep -q "locked watchdog" "$work/board.log"; then fail "the firmware wrote a locked watchdog register: $(grep -m1 'locked watchdog' "$work/board.log")"; fi

# 2. Without the feed: reset (QEMU exits with -no-reboot) almost at once.
rc=0
timeout 30 "$qemu" -M lm3s6965evb -display none -monitor none -no-reboot -icount shift=0,sleep=off \
  -serial null -serial null -kernel "$nofeed" > "$work/nofeed.out" 2>&1 || rc=$?
[ "$rc" -ne 124 ] || fail "the image without the watchdog feed was not reset within 30 s of wall time"
echo "PASS: the board image ran $second ms of its own time without a reset; without the feed it was reset (QEMU status $rc)"
