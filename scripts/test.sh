#!/usr/bin/env bash
# Installs, builds and runs every test.   scripts/test.sh [--sanitize]
#   --sanitize   build in build-sanitize/ with ASan + UBSan and run the whole suite there
# Then the fuzz targets' smoke tests (clang, build-fuzz/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# The audit tests screenshot index.html with headless Chromium (tests/audit/): install
# Debian's chromium only when it is missing (it is not in setup.sh's base list).
if ! command -v chromium >/dev/null 2>&1; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "test: installing chromium for the audit screenshot test" >&2
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends chromium >/dev/null \
    || { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq \
         --no-install-recommends chromium >/dev/null; } \
    || echo "test: chromium could not be installed; the screenshot test will be skipped" >&2
fi
ARGS=()
[ "${1:-}" = "--sanitize" ] && ARGS+=(--sanitize)
BUILD_DIR=$(bash scripts/build.sh "${ARGS[@]}" | tail -n 1)
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)"
# The libFuzzer targets (fuzz/README.md), built with clang in build-fuzz/: each runs
# once over its seed corpus (a smoke test; scripts/fuzz.sh SECONDS is the search).
bash scripts/fuzz.sh --build-only
ctest --test-dir build-fuzz -L fuzz --output-on-failure -j "$(nproc)"
