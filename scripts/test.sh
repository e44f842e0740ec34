#!/usr/bin/env bash
# Fresh machine to a full test run: installs what is missing, then builds and
# runs every test twice, optimised (release) and under AddressSanitizer and
# UBSan (asan). Any failure fails the script.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake --workflow --preset release
cmake --workflow --preset asan
