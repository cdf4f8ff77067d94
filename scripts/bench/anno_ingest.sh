#!/usr/bin/env bash
# Anno-frame ingest benchmark: C++ (zlib floor, libdeflate, full AnnoReader
# ingest, parse / conversion splits) against Python's json.load(gzip.open(p)),
# on the real fixture frame gzipped like Bench2Drive writes it (Python
# gzip.open, compresslevel 9). Prints the ratios against the targets:
#   ingest / zlib inflate floor  <= 1.5  (both from the .gz bytes in memory)
#   python / ingest              >= 3    (both reading the file)
# Usage: scripts/bench/anno_ingest.sh [BUILD_DIR]   (default: build; built if needed)
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD_DIR=${1:-build}
PY=/usr/bin/python3
FRAME=../shared/fixtures/bench2drive/KimMinwoo1214_Bench2Drive_dataset_manage/Scenario/Accident_Town03_Route24816_Weather25/00093.json

if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDMOE_WERROR=ON >/dev/null
fi
cmake --build "$BUILD_DIR" --target anno_ingest_bench >/dev/null

TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
GZ="$TMP/00093.json.gz"
"$PY" - "$FRAME" "$GZ" <<'PYEOF'
import gzip, shutil, sys
with open(sys.argv[1], "rb") as src, gzip.open(sys.argv[2], "wb", compresslevel=9) as dst:
    shutil.copyfileobj(src, dst)
PYEOF

echo "frame: $FRAME ($(stat -c %s "$FRAME") bytes JSON, $(stat -c %s "$GZ") bytes gzip -9)"
echo "host: $(nproc) CPUs, load average $(cut -d' ' -f1-3 /proc/loadavg)"

DMOE_BENCH_ANNO_GZ="$GZ" "$BUILD_DIR/bench/anno_ingest_bench" --benchmark_min_time=0.5 \
  --benchmark_repetitions=5 --benchmark_format=json >"$TMP/cpp.json" 2>/dev/null
"$PY" scripts/bench/anno_ingest.py "$GZ" --seconds 3 --json >"$TMP/py.json"

"$PY" - "$TMP/cpp.json" "$TMP/py.json" <<'PYEOF'
import json, sys
cpp = json.load(open(sys.argv[1]))
py = json.load(open(sys.argv[2]))
runs = {}
for b in cpp["benchmarks"]:
    if b.get("run_type") == "iteration":
        runs.setdefault(b["run_name"], []).append(b["cpu_time"] / 1000.0)  # ns -> us
med = {k: sorted(v)[len(v) // 2] for k, v in runs.items()}
print(f"{'benchmark (CPU time, median of 5)':40s} {'us/frame':>10s}")
for k, v in med.items():
    print(f"  {k:38s} {v:10.1f}")
print(f"  {'Python json.load(gzip.open(p))':38s} {py['median_us']:10.1f}")
zlib = med["BM_ZlibInflate"]
ingest = med["BM_AnnoReaderDecodeInto"]  # inflate + parse + typed frame, from the same .gz bytes as the floor
ingest_file = med["BM_AnnoReaderRead"]   # the same plus reading the file (what Python's number includes)
r1, r1f, r2 = ingest / zlib, ingest_file / zlib, py["median_us"] / ingest_file
ok1, ok2 = r1 <= 1.5, r2 >= 3.0
print(f"ingest (bytes in memory) / zlib inflate floor = {r1:.2f}  (target <= 1.5: {'ok' if ok1 else 'MISSED'})")
print(f"ingest incl. file read   / zlib inflate floor = {r1f:.2f}  (for information)")
print(f"python / ingest incl. file read               = {r2:.1f}  (target >= 3: {'ok' if ok2 else 'MISSED'})")
sys.exit(0 if ok1 and ok2 else 1)
PYEOF
