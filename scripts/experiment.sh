#!/usr/bin/env bash
# The issue-17 experiment (train/README.md "Experiment"): on a synthetic world with a val split,
# Drive-pi0, DriveMoE trajectory-level and DriveMoE token-level (stage 1 + stage 2), the MoE ones
# with and without ground-truth-skill teacher forcing in stage 1, two seeds each, equal steps
# (Drive-pi0's single stage = stage 1 + stage 2). Prints a markdown table shaped like the paper's
# (open-loop ADE / FDE / L2 at 1 s and 2 s on val, camera- and skill-router accuracy on val,
# training samples/s; mean ± half the seed range) and writes OUT/results.json and OUT/table.md.
#   scripts/experiment.sh [--quick] [--out DIR] [--threads N] [--seeds "1 2"] [--steps S1,S2] [--model-preset P]
#     --quick    tiny model preset, a small world, few steps: a few minutes on 2 cores
#     (default)  small preset on `dmoe synth --preset small`, the recipes' small step counts
#                (600 + 300; Drive-pi0 900), each run well under 30 minutes on 2 cores
#     --threads  torch threads per run (default 0: all cores)
#     --model-preset  the model/recipe preset (tiny | small | paper) on the chosen world
#                (default: small; --quick: tiny), e.g. the tiny model on the small world
# Horizon 20 (`dmoe dataset build` allows 10 or 20): 10 Hz waypoints with traj[0] = the current
# position, so index 10 is 1 s and the last point (FDE) is 1.9 s; L2@2s (index 20) needs H >= 21
# and is reported as null ("—").
# Reruns reuse OUT/world (delete it to rebuild) and skip runs whose summary exists.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD_DIR=${BUILD_DIR:-build}
PY=/usr/bin/python3
QUICK=0 OUT="" THREADS=0 SEEDS="1 2" STEPS="" MODEL_PRESET=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) QUICK=1; shift ;;
    --out) OUT=$2; shift 2 ;;
    --threads) THREADS=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --steps) STEPS=$2; shift 2 ;;
    --model-preset) MODEL_PRESET=$2; shift 2 ;;
    *) sed -n '2,17p' "$0" >&2; exit 64 ;;
  esac
done
HORIZON=20
if [ "$QUICK" = 1 ]; then
  OUT=${OUT:-out/experiment-quick}
  PRESET=tiny STEPS=${STEPS:-200,100}
  SYNTH=(--preset mini --clips 10 --frames 80) NVAL=2 SHARD_MB=4
else
  OUT=${OUT:-out/experiment}
  PRESET=small STEPS=${STEPS:-600,300}
  SYNTH=(--preset small) NVAL=6 SHARD_MB=32
fi
PRESET=${MODEL_PRESET:-$PRESET}
S1=${STEPS%,*} S2=${STEPS#*,}
cmake --build "$BUILD_DIR" --target dmoe dmoe-synth dmoe-dataset dmoe-train >/dev/null
DMOE=$ROOT/$BUILD_DIR/app/dmoe
mkdir -p "$OUT/runs"
W=$OUT/world
if [ ! -f "$W/shards/manifest.json" ]; then
  rm -rf "$W"
  mkdir -p "$W"
  echo "experiment: building the world in $W" >&2
  "$DMOE" synth --out "$W/synth" "${SYNTH[@]}" --seed 17 --no-maps --no-progress >"$W/synth.json"
  "$DMOE" annotate "$W/synth" --out "$W/labels" --no-progress >"$W/annotate.json"
  # val: every k-th clip (sorted names), NVAL clips
  ls "$W/synth" | grep _Route | sort | awk -v n="$NVAL" '{a[NR]=$0} END {k=int(NR/n); for (i=1;i<=n;i++) print a[(i-1)*k+1]}' \
    >"$W/val.txt"
  "$DMOE" dataset build "$W/synth" --labels "$W/labels" --out "$W/shards" --horizon $HORIZON --val-list "$W/val.txt" \
    --shard-size $SHARD_MB --no-fsync --no-progress >"$W/dataset.json"
fi
# name | recipe | --set options
VARIANTS=(
  "drivepi0|train/configs/drivepi0.yaml|--set stages.main.steps=$((S1 + S2)) --set stages.main.cycle=$((2 * (S1 + S2)))"
  "traj_tf|train/configs/drivemoe.yaml|"
  "traj_notf|train/configs/ablations/no_skill_teacher_forcing.yaml|"
  "token_tf|train/configs/ablations/routing_token.yaml|"
  "token_notf|train/configs/ablations/routing_token.yaml|--set stages.stage1.teacher_force_skill=false"
)
MOE_SETS="--set stages.stage1.steps=$S1 --set stages.stage1.cycle=$((2 * S1)) --set stages.stage2.steps=$S2 --set stages.stage2.cycle=$((2 * S2))"
COMMON="--set preset=$PRESET --set model.horizon=$HORIZON --set threads=$THREADS --set validation.batches=1000000"
for v in "${VARIANTS[@]}"; do
  IFS='|' read -r name recipe sets <<<"$v"
  [ "$name" = drivepi0 ] || sets="$sets $MOE_SETS"
  for seed in $SEEDS; do
    run=$OUT/runs/$name-seed$seed
    [ -f "$run.json" ] && continue
    rm -rf "$run"
    echo "experiment: $name seed $seed (load $(cut -d' ' -f1 /proc/loadavg))" >&2
    # validation once, at the end of each stage (validate also runs at a stage's last step)
    # shellcheck disable=SC2086
    "$BUILD_DIR/app/dmoe-train" "$recipe" --shards "$W/shards" --out "$run" $COMMON $sets --set seed="$seed" \
      --set validation.every=1000000 --set checkpoint.every=0 --no-progress >"$run.json.tmp" 2>"$run.log"
    mv "$run.json.tmp" "$run.json"
  done
done
$PY scripts/experiment_table.py "$OUT" --seeds $SEEDS --preset $PRESET --steps "$S1+$S2" --threads "$THREADS" \
  --world "$W"
