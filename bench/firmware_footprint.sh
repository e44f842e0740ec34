#!/usr/bin/env bash
# Firmware footprint and cost per control tick.
#   bench/firmware_footprint.sh [BUILD_DIR]   (default build/release; build it first)
# Flash = .text + .data (the initial values live in flash), RAM = .data + .bss
# (including the 2 KiB stack the linker script reserves). The tick cost is
# the harvest emulation build's own measurement of Machine::Step() (the
# controller's work, without the plant's), run under `-icount shift=0` so that
# one instruction takes 1 ns of virtual time; SysTick counts at the 50 MHz
# core clock, so one count is 20 instructions.
set -euo pipefail
cd "$(dirname "$0")/.."
fw=${1:-build/release}/firmware/build
echo "## arm-none-eabi-size"
arm-none-eabi-size "$fw"/stemcut-fw.elf "$fw"/stemcut-fw-nofeed.elf "$fw"/stemcut-fw-harvest.elf "$fw"/stemcut-fw-serve.elf
for elf in stemcut-fw.elf stemcut-fw-harvest.elf stemcut-fw-serve.elf; do
  read -r text data bss _ < <(arm-none-eabi-size "$fw/$elf" | tail -n1)
  echo "$elf: flash $((text + data)) B, RAM $((data + bss)) B"
done
echo "## tick cost (qemu -icount shift=0,sleep=off), 3 runs"
for run in 1 2 3; do
  line=$(timeout 120 qemu-system-arm -M lm3s6965evb -nographic -icount shift=0,sleep=off \
    -semihosting-config enable=on,target=native -kernel "$fw/stemcut-fw-harvest.elf" 2>/dev/null | grep '^tick cost')
  echo "$line"
done
# "tick cost: max M, storing a set S, harvesting max H, with a reply in flight max F over N ticks, mean A SysTick counts over T ticks"
store=$(sed -E 's/.*storing a set ([0-9]+).*/\1/' <<< "$line")
run=$(sed -E 's/.*harvesting max ([0-9]+).*/\1/' <<< "$line")
inflight=$(sed -E 's/.*reply in flight max ([0-9]+) over ([0-9]+).*/\1/' <<< "$line")
inflight_ticks=$(sed -E 's/.*reply in flight max ([0-9]+) over ([0-9]+).*/\2/' <<< "$line")
mean=$(sed -E 's/.*mean ([0-9]+).*/\1/' <<< "$line")
echo "the tick that stores a parameter set sent over the link ≈ $((store * 20)) instructions ($((store * 20 / 50)) µs at 50 MHz)"
echo "worst harvesting tick ≈ $((run * 20)) instructions; worst with a reply in flight ≈ $((inflight * 20)) (over $inflight_ticks ticks)"
echo "mean tick ≈ $((mean * 20)) instructions (±20: one SysTick count)"
