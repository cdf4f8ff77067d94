#!/usr/bin/env bash
# Closed-loop harness benchmark: ticks/s of `dmoe eval-closed-loop` and the
# share of time in world stepping, rendering, the agent and recording, for the
# sanity agents on a preset (the model agent's share comes with the Planner).
#   scripts/bench/closed_loop.sh [DMOE] [PRESET] [SEED] [WORKERS]
set -euo pipefail
DMOE=${1:-build/app/dmoe}
PRESET=${2:-mini}
SEED=${3:-1}
WORKERS=${4:-2}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
for agent in expert constant-velocity do-nothing; do
  "$DMOE" eval-closed-loop "$agent" --out "$WORK/$agent" --preset "$PRESET" --seed "$SEED" \
    --workers "$WORKERS" --no-progress > "$WORK/$agent.json"
  python3 - "$agent" "$WORK/$agent.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[2]))
e, sh = s["eval"], s["time_share"]
print(f"{sys.argv[1]:18} DS {e['driving_score']:6.2f} SR {100*e['success_rate']:5.1f}% "
      f"(DS/220 {e['driving_score_220']:.2f}) routes {e['records']} ticks {s['ticks']} "
      f"{s['ticks_per_s']:.0f} ticks/s  world {100*sh['world']:.0f}% render {100*sh['render']:.0f}% "
      f"agent {100*sh['agent']:.0f}% record {100*sh['record']:.0f}%")
PY
done
