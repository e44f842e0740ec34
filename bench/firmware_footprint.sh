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
arm-none-eabi-size "$fw"/stemcut-fw.elf "$fw"/stemcut-fw-harvest.elf "$fw"/stemcut-fw-serve.elf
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
max=$(sed -E 's/.*max ([0-9]+) \(storing.*/\1/' <<< "$line")
run=$(sed -E 's/.*max ([0-9]+) harvesting.*/\1/' <<< "$line")
mean=$(sed -E 's/.*mean ([0-9]+).*/\1/' <<< "$line")
echo "worst tick ≈ $((max * 20)) instructions (the tick that stores a parameter set sent over the link)"
echo "worst harvesting tick ≈ $((run * 20)) instructions, mean ≈ $((mean * 20)) (±20: one SysTick count)"
