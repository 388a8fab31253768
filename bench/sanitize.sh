#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer:
#   bench/sanitize.sh [CTEST ARGS...]
# Builds build-asan/ (-DTROMPE_SANITIZE=ON, Debug: assertions on) and runs ctest there, so the
# integration tests start the sanitized trompe serve and its workers too. Any report fails the
# test that caused it (halt_on_error). Leaks are reported separately (Mesa and OpenImageIO keep
# process-wide allocations), not as failures.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DTROMPE_SANITIZE=ON > build-asan.log 2>&1 || { cat build-asan.log; exit 1; }
cmake --build build-asan 2>&1 | tail -n 1
export ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd build-asan
ctest --output-on-failure -j "$(nproc)" --timeout 1200 "$@"
