#!/usr/bin/env bash
# Shard benchmarks: `dmoe dataset build` vs `tar cf`, loader vs full OpenCV decode.
#   scripts/bench/shards.sh [--clips N] [--frames N] [--threads T]
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD_DIR=${BUILD_DIR:-build}
cmake --build "$BUILD_DIR" --target shards_bench >/dev/null
"$BUILD_DIR/bench/shards_bench" "$@" | tee /dev/stderr | /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
print("build: %.1f samples/s vs tar cf %.1f samples/s -> %.2fx (target >= 0.7x); vs tar cf + sync %.1f -> %.2fx" % (
    j["build"]["samples_per_s"], j["tar_cf"]["samples_per_s"], j["build_vs_tar"],
    j["tar_cf_sync"]["samples_per_s"], j["build_vs_tar_sync"]))
print("build --no-fsync (like tar cf, no fsync): %.1f samples/s -> %.2fx tar cf" % (
    j["build_no_fsync"]["samples_per_s"], j["build_no_fsync_vs_tar"]))
print("loader 224x224, 2 threads: %.1f samples/s vs OpenCV full decode + resize %.1f -> %.2fx (target >= 2x)" % (
    j["loader_224"]["samples_per_s"], j["opencv_full_decode_resize_224"]["samples_per_s"], j["loader_vs_opencv"]))'
