#!/usr/bin/env bash
# Start-up cost of the `dmoe` binary: shared libraries loaded (LD_DEBUG=files:
# every one mapped, dlopen'ed ones included; not the vDSO nor ld.so itself),
# median and min wall time over N runs, and peak RSS (GNU time's %M, when
# /usr/bin/time is there), of `dmoe --version` and of
# `dmoe inspect` of a real anno frame; `python3 -c pass` (Debian's) as a
# reference. With two binaries (e.g. before/after a change) their runs are
# interleaved so that both see the same load.
#
# usage: scripts/bench/startup.sh [DMOE [DMOE_B]] [RUNS]   (default build/app/dmoe, 50 runs)
set -euo pipefail
cd "$(dirname "$0")/../.."
BINS=()
RUNS=50
for a in "$@"; do
  if [[ "$a" =~ ^[0-9]+$ ]]; then RUNS=$a; else BINS+=("$a"); fi
done
[ ${#BINS[@]} -gt 0 ] || BINS=(build/app/dmoe)
for b in "${BINS[@]}"; do
  [ -x "$b" ] || { echo "startup.sh: $b is not an executable (scripts/build.sh)" >&2; exit 66; }
done
FRAME=../shared/fixtures/bench2drive/KimMinwoo1214_Bench2Drive_dataset_manage/Scenario/Accident_Town03_Route24816_Weather25/00093.json
[ -f "$FRAME" ] || { echo "startup.sh: fixture $FRAME missing" >&2; exit 66; }

/usr/bin/python3 - "$RUNS" "$FRAME" "${BINS[@]}" <<'PY'
import os, re, statistics, subprocess, sys, time
runs, frame, bins = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
cases = [("--version", ["--version"]), ("inspect", ["inspect", frame])]

def objects(cmd):
    env = dict(os.environ, LD_DEBUG="files")
    p = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    return len(set(re.findall(r"file=(\S+) \[\d+\];\s+generating link map", p.stderr)))

def once(cmd):
    t = time.perf_counter()
    if subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode != 0:
        sys.exit(f"startup.sh: {' '.join(cmd)} failed")
    return time.perf_counter() - t

def rss_mb(cmd):
    # Not getrusage of our own child: its peak counts this Python process,
    # which it is a copy of until exec.
    if not os.access("/usr/bin/time", os.X_OK):
        return float("nan")
    p = subprocess.run(["/usr/bin/time", "-f", "%M"] + cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                       text=True)
    return int(p.stderr.strip().splitlines()[-1]) / 1024

rows = {}
for label, args in cases:
    cmds = [(b, [b] + args) for b in bins] + [("python3 -c pass", ["/usr/bin/python3", "-c", "pass"])]
    for _, c in cmds:
        once(c)  # warm the page cache
    t = {n: [] for n, _ in cmds}
    for _ in range(runs):
        for n, c in cmds:
            t[n].append(once(c))
    for n, c in cmds:
        if n.startswith("python3") and label != "--version":
            continue
        rows[(n, label)] = (objects(c), statistics.median(t[n]) * 1e3, min(t[n]) * 1e3, rss_mb(c))

print(f"{'binary':<40} {'command':<10} {'objects':>7} {'median ms':>10} {'min ms':>8} {'RSS MB':>7}   ({runs} runs)")
for (n, label), (objs, med, mn, rss) in rows.items():
    print(f"{n:<40} {label:<10} {objs:>7} {med:>10.1f} {mn:>8.1f} {rss:>7.1f}")
if len(bins) == 2:
    for _, label in [(None, l) for l, _ in cases]:
        a, b = rows[(bins[0], label)], rows[(bins[1], label)]
        print(f"{label}: {b[1] / a[1]:.2f}x the median time of {bins[0]}, {b[0]} vs {a[0]} objects")
PY
