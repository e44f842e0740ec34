#!/bin/sh
# CTest wrapper: the independent safety and protocol oracle on the serve image.
#   qemu_oracle.sh QEMU SERVE_ELF SCENE WORK_DIR [extra qemu_oracle.py options]
# Runs tests/firmware/qemu_oracle.py with /usr/bin/python3 and forwards its
# exit status; on failure prints its log and the violations it recorded.
set -u
if [ $# -lt 4 ]; then
  echo "usage: $0 QEMU SERVE_ELF SCENE WORK_DIR [options]" >&2
  exit 2
fi
QEMU=$1; ELF=$2; SCENE=$3; WORK=$4
shift 4
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$WORK" || exit 2
LOG="$WORK/qemu_oracle.log"
export PYTHONDONTWRITEBYTECODE=1
/usr/bin/python3 "$HERE/qemu_oracle.py" "$QEMU" "$ELF" "$SCENE" "$WORK" "$@" >"$LOG" 2>&1
rc=$?
if [ $rc -ne 0 ]; then
  echo "qemu_oracle failed (exit $rc); its log:"
  cat "$LOG"
  if [ -f "$WORK/violations.txt" ]; then
    echo "--- violations (first 40) ---"
    head -n 40 "$WORK/violations.txt"
  fi
  if [ -f "$WORK/uart1.log" ]; then
    echo "--- last 40 lines of the UART1 trace ($WORK/uart1.log) ---"
    tail -n 40 "$WORK/uart1.log"
  fi
else
  cat "$LOG"
fi
exit $rc
