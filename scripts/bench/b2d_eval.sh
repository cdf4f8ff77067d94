#!/usr/bin/env bash
# Whole 220-route Bench2Drive evaluation (merge of the 4 PDM-Lite shards + DS/SR +
# abilities + efficiency, writing merged.json and merged_ability.json):
# `dmoe eval bench2drive` vs scripts/bench/b2d_eval.py (the official scripts'
# approach in plain Python 3, Debian's /usr/bin/python3) on the same files, in
# the same run. Prints per-run times and the ratio; checks that both agree.
#
# usage: scripts/bench/b2d_eval.sh [REPEAT]     (default 20)
#   DMOE=path/to/dmoe (default build/app/dmoe)  PYTHON=... (default /usr/bin/python3)
set -euo pipefail
cd "$(dirname "$0")/../.."
REPEAT="${1:-20}"
DMOE="${DMOE:-build/app/dmoe}"
PYTHON="${PYTHON:-/usr/bin/python3}"
FIX=../shared/fixtures/bench2drive
SHARDS="$FIX/carla_garage_pdm_lite_b2d_traj/Bench2Drive/pdm_lite_b2d_traj"
XML="$FIX/Thinklab-SJTU_Bench2Drive/leaderboard/data/bench2drive220.xml"
[ -x "$DMOE" ] || { echo "b2d_eval.sh: $DMOE not built (scripts/build.sh)" >&2; exit 66; }

WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$WORK/in" "$WORK/dmoe" "$WORK/py"
cp "$SHARDS"/eval_bench2drive220_{0,1,2,3}.json "$WORK/in/"   # the 4 raw shards only

# Timing driver (stdlib Python): wall clock and CPU (user+sys of the child, from
# getrusage) per run, the two commands interleaved so both see the same load.
"$PYTHON" - "$WORK" "$REPEAT" "$DMOE" "$PYTHON" "$XML" <<'PY'
import json, os, resource, statistics, subprocess, sys, time
work, repeat, dmoe, python, xml = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
cmds = {
    "dmoe": [dmoe, "--log-level", "error", "eval", "bench2drive", f"{work}/in", "--routes", xml,
             "--out", f"{work}/dmoe", "--json"],
    "python": [python, "scripts/bench/b2d_eval.py", f"{work}/in", "--routes", xml, "--out", f"{work}/py"],
}
out = {k: os.path.join(work, k + ".json") for k in cmds}

def run(name):
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    with open(out[name], "w") as f:
        subprocess.run(cmds[name], stdout=f, check=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall * 1e3, (r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime) * 1e3

for k in cmds:  # warm-up (page cache), not timed
    run(k)
wall = {k: [] for k in cmds}
cpu = {k: [] for k in cmds}
for _ in range(repeat):
    for k in cmds:
        w, c = run(k)
        wall[k].append(w)
        cpu[k].append(c)

dm = json.load(open(out["dmoe"]))
py = json.load(open(out["python"]))
md = json.load(open(os.path.join(work, "dmoe", "merged.json")))
mp = json.load(open(os.path.join(work, "py", "merged.json")))
ok = md["_checkpoint"]["records"] == mp["_checkpoint"]["records"]
ok &= abs(dm["driving_score"] - py["driving score"]) < 1e-12 and dm["success_rate"] == py["success rate"]
off = dm["official"]["ability"]
for k in ("Overtaking", "Merging", "Emergency_Brake", "Give_Way", "Traffic_Signs", "mean", "Driving Efficiency"):
    ok &= off[k] == py[k]

med = statistics.median
print(f"{repeat} runs each (interleaved): merge 4 PDM-Lite shards (220 routes) + DS/SR + abilities + efficiency,")
print("writing merged.json + merged_ability.json; times per run in ms (median, min-max)")
for k, label in (("dmoe", "dmoe eval bench2drive"), ("python", "python3 b2d_eval.py  ")):
    print(f"  {label}  wall {med(wall[k]):7.1f} ({min(wall[k]):.1f}-{max(wall[k]):.1f})"
          f"   cpu {med(cpu[k]):7.1f} ({min(cpu[k]):.1f}-{max(cpu[k]):.1f})")
print(f"  ratio python/dmoe   wall {med(wall['python']) / med(wall['dmoe']):6.1f}x"
      f"        cpu {med(cpu['python']) / med(cpu['dmoe']):6.1f}x")
print("  per-run wall dmoe  :", " ".join(f"{x:.1f}" for x in wall["dmoe"]))
print("  per-run wall python:", " ".join(f"{x:.1f}" for x in wall["python"]))
print("outputs agree (records, DS, SR, abilities, efficiency):", "yes" if ok else "NO")
sys.exit(0 if ok else 1)
PY
