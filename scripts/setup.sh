#!/usr/bin/env bash
# Installs every Debian package stemcut needs to build, test and run, if missing.
# Idempotent: does nothing when all packages are already present. Needs root.
set -euo pipefail

packages=(
  # toolchain
  cmake ninja-build g++ git pkg-config clang-format
  # numerical and vision dependencies (design card)
  libceres-dev libeigen3-dev libopencv-dev libnlopt-cxx-dev
  # small, well-kept helper libraries (see README, "Dependencies")
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libfmt-dev libboost-dev libssl-dev
  # tests (GNU parallel: the documented sharded timing recipe is run in CTest)
  libgtest-dev libgmock-dev parallel
  # video: FFmpeg libraries for decoding/encoding, PLplot (+ cairo driver, fonts) for figures
  libavformat-dev libavcodec-dev libavutil-dev libswscale-dev
  libplplot-dev plplot-driver-cairo fonts-dejavu-core libpng-dev
  # the review page's frames (JPEG)
  libjpeg-dev
  # the report's browser test
  chromium
  # the Cortex-M firmware: cross compiler, newlib and libstdc++ headers, and QEMU to run it
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
  # the serial-link fuzz target (clang's libFuzzer)
  clang libclang-rt-14-dev
  # the independent link client and safety checker the QEMU tests run, the review
  # page's browser driver, and the independent trial-video generator (numpy, the
  # ffmpeg command line)
  python3 python3-yaml python3-numpy ffmpeg
  # the Debian package (cpack -G DEB runs dpkg-shlibdeps) and the man-page test (groff)
  dpkg-dev groff-base
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present" >&2
  exit 0
fi

echo "setup: installing ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: error: installing packages needs root (run as root or with sudo)" >&2
  exit 2
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
