#!/usr/bin/env bash
# The test command's sanitizer leg: the unit and server tiers (protocol, assets, geometry, server,
# the fuzz regressions: every test that needs neither a GL context nor the trompe binary) built with
# clang, AddressSanitizer and UndefinedBehaviorSanitizer, and run; any report fails its test.
# It builds in build-fuzz/, whose libraries bench/fuzz.sh instruments the same way for its harnesses,
# so the two share every object but the tests'. The whole suite under sanitizers, GL, integration
# and hostile tiers included, is bench/sanitize.sh (gcc; far longer than CI's budget).
#   scripts/sanitize-short.sh [CTEST ARGS...]
set -euo pipefail
cd "$(dirname "$0")/.."
tiers=(protocol_tests assets_tests geometry_tests server_tests fuzz_regression_tests)
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTROMPE_FUZZ=ON > build-fuzz.log 2>&1 || { cat build-fuzz.log; exit 1; }
start=$(date +%s)
cmake --build build-fuzz --target "${tiers[@]}" 2>&1 | tail -n 1
echo "sanitize-short: built ${tiers[*]} in $(( $(date +%s) - start )) s"
# halt_on_error: the first report ends the test, which fails. Leaks are reported too (LeakSanitizer).
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
labels=$(IFS='|'; echo "^(${tiers[*]})\$")
(cd build-fuzz && ctest -L "$labels" --output-on-failure -j "$(nproc)" --timeout 600 "$@")
