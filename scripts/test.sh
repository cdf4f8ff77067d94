#!/usr/bin/env bash
# Installs, builds and runs every test.   scripts/test.sh [--sanitize]
#   --sanitize   build in build-sanitize/ with ASan + UBSan and run the whole suite there
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ARGS=()
[ "${1:-}" = "--sanitize" ] && ARGS+=(--sanitize)
BUILD_DIR=$(bash scripts/build.sh "${ARGS[@]}" | tail -n 1)
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)"
