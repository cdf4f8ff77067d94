#!/usr/bin/env bash
# Benchmark of `dmoe synth`: frames per second of --preset mini at the default
# 400x225 and at Bench2Drive's 1600x900, with the time split simulate / render /
# encode / write (seconds summed over the workers) from the JSON summary.
#   scripts/bench/synth.sh [BUILD_DIR]      env: WORKERS (default 2), CLIPS_HD (clips at 1600x900, default all)
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD_DIR=${1:-build}
DMOE="$BUILD_DIR/app/dmoe"
WORKERS=${WORKERS:-2}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
run() {  # name resolution extra-args...
  local name=$1 res=$2
  shift 2
  "$DMOE" synth --out "$TMP/$name" --preset mini --seed 1 --resolution "$res" --workers "$WORKERS" \
    --no-progress "$@" >"$TMP/$name.json"
  /usr/bin/python3 - "$TMP/$name.json" "$name" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
t = s['time_s']
print(f"{sys.argv[2]:>10} {s['resolution']:>9}: {s['clips']} clips, {s['frames']} frames in {s['wall_s']:.1f} s "
      f"= {s['frames_per_s']:.1f} frames/s ({s['workers']} workers) | simulate {t['simulate']:.1f} s, "
      f"render {t['render']:.1f} s, encode {t['encode']:.1f} s, write {t['write']:.1f} s, maps {t['maps']:.1f} s")
PY
}
run mini 400x225
if [ -n "${CLIPS_HD:-}" ]; then
  run mini-hd 1600x900 --no-maps --clips "$CLIPS_HD"
else
  run mini-hd 1600x900 --no-maps
fi
