#!/usr/bin/env bash
# Every fuzz target under libFuzzer, one after the other: the serial link
# (bench/fuzz_link.sh: frame decoder, message handlers, controller, plant)
# for SECONDS, then the input readers (bench/fuzz_parsers.sh: 16 readers
# behind one target, the first byte choosing) for SECONDS per reader.
#   bench/fuzz_all.sh [SECONDS]    (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
readers=$(sed -n 's/.*kReaders = \([0-9]*\);.*/\1/p' tests/fuzz/parsers_fuzz.h)
echo "== link: ${seconds} s"
bash bench/fuzz_link.sh "$seconds"
echo "== parsers: $readers readers × ${seconds} s"
bash bench/fuzz_parsers.sh $((seconds * readers))
