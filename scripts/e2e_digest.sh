#!/usr/bin/env bash
# End-to-end digest: synth -> annotate -> dataset build -> verify -> audit with one
# `dmoe` binary, then the SHA-256 of every output file, one line each, on stdout.
# Two binaries (before and after a refactor) must print the same lines:
#
#   scripts/e2e_digest.sh build/app/dmoe /tmp/e2e-new 1 7 > new.txt
#   scripts/e2e_digest.sh /tmp/old/dmoe  /tmp/e2e-old 1 7 > old.txt && diff old.txt new.txt
#
# Usage: scripts/e2e_digest.sh DMOE WORKDIR SEED [SEED ...]
# Files whose content records the machine or the clock (wall times, absolute
# paths of the work folder) are normalised first: each is listed with the
# fields that were dropped, so nothing is left out silently.
set -euo pipefail
DMOE=$(readlink -f "$1")
WORK=$2
shift 2
[ $# -gt 0 ] || set -- 1
rm -rf "$WORK"
mkdir -p "$WORK"
for seed in "$@"; do
  W="$WORK/seed$seed"
  mkdir -p "$W"
  "$DMOE" synth --out "$W/synth" --preset mini --seed "$seed" -j 2 >"$W/synth.json" 2>/dev/null
  "$DMOE" annotate "$W/synth" --out "$W/labels" --no-progress -j 2 >"$W/annotate.json" 2>/dev/null
  "$DMOE" dataset build "$W/synth" --labels "$W/labels" --out "$W/shards" --no-progress -j 2 \
    >"$W/dataset.json" 2>/dev/null
  "$DMOE" dataset verify "$W/shards" >"$W/verify.json" 2>/dev/null
  "$DMOE" audit "$W/labels" --data "$W/synth" --truth --out "$W/audit" >"$W/audit.json" 2>/dev/null || true
done
cd "$WORK"
# Volatile fields (found by diffing two runs with different worker counts): the
# wall-clock and CPU figures of the stdout summaries, the worker count, and the
# absolute work folder. Every other byte of every file is hashed as written.
python3 - <<'EOF'
import hashlib, json, os, re, sys
VOLATILE = {'wall_s', 'cpu_s', 'time_s', 'frames_per_s', 'frames_per_cpu_s', 'profile', 'workers'}
def scrub(x, dropped, path=''):
    if isinstance(x, dict):
        out = {}
        for k, v in x.items():
            if VOLATILE_FILE and k in VOLATILE:
                dropped.add(path + '.' + k)
                continue
            out[k] = scrub(v, dropped, path + '.' + k)
        return out
    if isinstance(x, list):
        return [scrub(v, dropped, path + '[]') for v in x]
    if isinstance(x, str):
        return x.replace(os.getcwd(), '$WORK')
    return x
for root, dirs, files in sorted(os.walk('.')):
    dirs.sort()
    for f in sorted(files):
        p = os.path.join(root, f)[2:]
        data = open(p, 'rb').read()
        note = ''
        VOLATILE_FILE = root == '.' or os.path.dirname(root) == '.'  # seed<N>/<summary>.json only
        if f.endswith('.json') or f.endswith('.jsonl'):
            try:
                dropped = set()
                if f.endswith('.jsonl'):
                    objs = [scrub(json.loads(l), dropped) for l in data.decode().splitlines() if l.strip()]
                else:
                    objs = scrub(json.loads(data), dropped)
                data = json.dumps(objs, sort_keys=True).encode()
                if dropped:
                    note = '  (dropped ' + ','.join(sorted(dropped)) + ')'
            except (ValueError, UnicodeDecodeError):
                pass
        elif f.endswith('.html') or f.endswith('.svg'):
            data = data.replace(os.getcwd().encode(), b'$WORK')
        print(hashlib.sha256(data).hexdigest(), p + note)
EOF
