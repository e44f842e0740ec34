#!/usr/bin/env bash
# Coverage-guided fuzzing of the serial link (tests/fuzz/link_fuzz.cc) with
# clang's libFuzzer, AddressSanitizer and UBSan, from the seed corpus.
#   bench/fuzz_link.sh [SECONDS]    (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
out=build/fuzz
mkdir -p "$out/corpus"
cp -n tests/fuzz/corpus/* "$out/corpus/" 2>/dev/null || true
clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -Ilib/params/include -Ilib/controller/include -Ilib/plant/include -Itests/controller \
  tests/fuzz/link_fuzz.cc lib/params/src/schema.cc lib/controller/src/*.cc lib/plant/src/*.cc \
  -o "$out/link_fuzz"
"$out/link_fuzz" -max_total_time="$seconds" -max_len=4096 -print_final_stats=1 "$out/corpus" 2>&1 | tail -n 25
