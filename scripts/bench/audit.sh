#!/usr/bin/env bash
# `dmoe audit` benchmark: the synthetic `small` preset (60 clips x 150 frames,
# `dmoe synth --preset small --seed 1`) is generated and labelled first
# (`dmoe annotate`); only the audits are timed: the plain audit, one with
# --truth, and one with --truth --against (a copy of the labels) and pictures.
# Prints one JSON line per run: wall seconds (best of REPEAT), frames, frames/s.
# Usage: scripts/bench/audit.sh [BUILD_DIR]   env: REPEAT (3), WORKERS (2), KEEP=1 keeps the temp folder
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD_DIR=${1:-build}
REPEAT=${REPEAT:-3}
WORKERS=${WORKERS:-2}
if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDMOE_WERROR=ON >/dev/null
fi
cmake --build "$BUILD_DIR" --target dmoe >/dev/null
DMOE="$BUILD_DIR/app/dmoe"
TMP=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] && echo "kept $TMP" >&2 || rm -rf "$TMP"' EXIT

echo "data: dmoe synth --preset small --seed 1 (not timed)" >&2
"$DMOE" synth --out "$TMP/data" --preset small --seed 1 --resolution 160x90 --progress never \
  --workers "$WORKERS" >/dev/null
echo "labels: dmoe annotate (not timed)" >&2
"$DMOE" annotate "$TMP/data" --out "$TMP/labels" --workers "$WORKERS" --no-progress --compact >/dev/null
cp -r "$TMP/labels" "$TMP/other"

run() {  # name, extra args: best wall time of REPEAT runs (python3 for the clock; exit 3 = a failed threshold is fine)
  local name=$1; shift
  python3 - "$name" "$REPEAT" "$WORKERS" "$DMOE" "$TMP" "$@" <<'PYEOF'
import json, shutil, subprocess, sys, time
name, repeat, workers, dmoe, tmp, extra = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6:]
best, summary = None, None
for _ in range(repeat):
    shutil.rmtree(tmp + "/report", ignore_errors=True)
    cmd = [dmoe, "--log-level", "warn", "audit", tmp + "/labels", "--data", tmp + "/data", "--out", tmp + "/report",
           "--workers", workers, "--compact"] + extra
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.PIPE)
    dt = time.perf_counter() - t0
    if r.returncode not in (0, 3):
        sys.exit("audit failed (exit %d): %s" % (r.returncode, " ".join(cmd)))
    summary = json.loads(r.stdout)
    best = dt if best is None else min(best, dt)
f = summary["frames"]
print(json.dumps({"run": name, "args": " ".join(extra), "clips": summary["clips"], "frames": f,
                  "wall_s": round(best, 3), "frames_per_s": round(f / best, 1), "workers": int(workers),
                  "repeat": repeat, "exit_code": summary["exit_code"]}))
PYEOF
}

run plain --no-pictures
run truth --no-pictures --truth
run full --truth --against "$TMP/other"
