# Sourced by the QEMU tests. start_qemu starts QEMU's lm3s6965evb on a
# firmware image in the background, UART0 on a pseudo-terminal, and waits
# until QEMU names it; it sets qemu_pid and pty, and calls the caller's
# fail when QEMU names none.
#   start_qemu SECONDS QEMU ELF OUT_FILE [QEMU ARGS...]
# SECONDS bounds the run; the QEMU ARGS follow UART0's -serial pty (UART1's
# -serial, -icount, -semihosting-config, ...).
start_qemu() {
  local seconds=$1 qemu=$2 elf=$3 out=$4
  shift 4
  timeout "$seconds" "$qemu" -M lm3s6965evb -display none -monitor none -serial pty "$@" \
    -kernel "$elf" > "$out" 2>&1 &
  qemu_pid=$!
  pty=""
  for _ in $(seq 200); do
    pty=$(grep -o '/dev/pts/[0-9]*' "$out" | head -n1 || true)
    [ -n "$pty" ] && break
    sleep 0.05
  done
  [ -n "$pty" ] || fail "QEMU did not report its serial pty: $(cat "$out")"
}
