#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang, ASan and UBSan in build-fuzz/
# and runs each for SECONDS on a copy of its seed corpus (fuzz/README.md).
#   scripts/fuzz.sh [SECONDS] [TARGET...]    (default: 60 s, every target)
#   scripts/fuzz.sh --build-only             (configure and build; scripts/test.sh then
#                                             runs the smoke tests: ctest -L fuzz)
# Prints per target the runs, the coverage of libFuzzer's last status line
# (cov = edges, ft = features), the corpus size and the findings. Exits 1 on any
# crash, leak, timeout, out-of-memory or sanitizer report; the inputs and logs
# stay in build-fuzz/artifacts/<target>/.
#   DMOE_FUZZ_JOBS=N   build jobs (default: all cores)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_ONLY=0
if [ "${1:-}" = "--build-only" ]; then
  BUILD_ONLY=1
  shift
fi
SECS=${1:-60}
[ $# -gt 0 ] && shift
case "$SECS" in '' | *[!0-9]*) echo "fuzz: SECONDS must be a whole number, got '$SECS'" >&2; exit 64 ;; esac
BUILD=build-fuzz
CC_FUZZ=${CC_FUZZ:-clang-14}
CXX_FUZZ=${CXX_FUZZ:-clang++-14}
command -v "$CXX_FUZZ" >/dev/null || { echo "fuzz: $CXX_FUZZ not found (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 69; }

# A cache made with another compiler would make CMake drop the -D options below when
# it resets itself: start the configuration afresh instead.
cxx_path=$(command -v "$CXX_FUZZ")
if [ -f "$BUILD/CMakeCache.txt" ] && ! grep -qx "CMAKE_CXX_COMPILER:[A-Z]*=$cxx_path" "$BUILD/CMakeCache.txt"; then
  rm -rf "$BUILD/CMakeCache.txt" "$BUILD/CMakeFiles"
fi
LAUNCHER=()
if command -v ccache >/dev/null; then
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER="$CC_FUZZ" \
  -DCMAKE_CXX_COMPILER="$CXX_FUZZ" -DDMOE_FUZZ=ON -DDMOE_WERROR=ON -DDMOE_BUILD_TESTS=OFF \
  -DDMOE_BUILD_BENCH=OFF "${LAUNCHER[@]}" >/dev/null
cmake --build "$BUILD" -j "${DMOE_FUZZ_JOBS:-$(nproc)}" >&2
[ "$BUILD_ONLY" -eq 1 ] && exit 0

if [ $# -gt 0 ]; then
  TARGETS=("$@")
else
  mapfile -t TARGETS < "$BUILD/fuzz_targets.txt"
fi

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=0
printf '%-12s %10s %7s %7s %7s  %s\n' target runs cov ft corpus findings
for t in "${TARGETS[@]}"; do
  bin="$BUILD/fuzz/fuzz_$t"
  [ -x "$bin" ] || { echo "fuzz: no target '$t' (see $BUILD/fuzz_targets.txt)" >&2; exit 64; }
  work="$BUILD/fuzz-work/$t"
  art="$BUILD/artifacts/$t"
  rm -rf "$work" "$art"
  mkdir -p "$work" "$art"
  cp -r "fuzz/corpus/$t" "$work/corpus"
  dict=()
  [ -f "fuzz/dict/$t.dict" ] && dict=(-dict="fuzz/dict/$t.dict")
  rc=0
  # The outer timeout only guards against a wedged process (libFuzzer's own
  # -timeout catches a slow input).
  timeout --signal=KILL $((SECS + 120)) "$bin" "$work/corpus" "${dict[@]}" -max_total_time="$SECS" \
    -timeout=10 -rss_limit_mb=2048 -detect_leaks=1 -print_final_stats=1 \
    -artifact_prefix="$art/" > "$art/log.txt" 2>&1 || rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$art/log.txt" | tail -n 1)
  last=$(grep -E '^#[0-9]+' "$art/log.txt" | grep ' cov: ' | tail -n 1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corpus=$(find "$work/corpus" -type f | wc -l)
  findings=$(find "$art" -type f ! -name log.txt | wc -l)
  report=""
  if [ "$rc" -ne 0 ] || [ "$findings" -ne 0 ] || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' "$art/log.txt"; then
    failed=1
    report="FAILED (exit $rc): $(grep -m1 -E 'ERROR:|runtime error:|SUMMARY:' "$art/log.txt" || true)"
  fi
  printf '%-12s %10s %7s %7s %7s  %s %s\n' "$t" "${runs:-?}" "${cov:-?}" "${ft:-?}" "$corpus" "$findings" "$report"
done
if [ "$failed" -ne 0 ]; then
  echo "fuzz: findings; inputs and logs in $BUILD/artifacts/" >&2
  exit 1
fi
