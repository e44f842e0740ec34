#!/usr/bin/env bash
# Coverage-guided fuzzing of the input readers (tests/fuzz/parsers_fuzz.cc:
# trial tables, the three parameter forms, manifests, timing configs) with
# clang's libFuzzer, AddressSanitizer and UBSan, from the seed corpus. Every
# library the readers use is built instrumented, in build/fuzz-parsers.
#   bench/fuzz_parsers.sh [SECONDS]    (default 300)
# A crash or an exception other than InputError leaves crash-* in
# build/fuzz-parsers/artifacts; replay it with
#   build/fuzz-parsers/tests/parsers_fuzz build/fuzz-parsers/artifacts/crash-...
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-300}
out=build/fuzz-parsers
flags="-O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
cmake -S . -B "$out" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DSTEMCUT_FIRMWARE=OFF -DSTEMCUT_LIBFUZZER=ON > "$out.configure.log"
cmake --build "$out" --target parsers_fuzz
mkdir -p "$out/corpus" "$out/artifacts"
cp -n tests/fuzz/parsers_corpus/* "$out/corpus/" 2>/dev/null || true
"$out/tests/parsers_fuzz" -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
  -artifact_prefix="$out/artifacts/" -print_final_stats=1 "$out/corpus" 2>&1 | tail -n 30
