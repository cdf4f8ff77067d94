#!/usr/bin/env bash
# Training benchmarks (issue 17, train/README.md "Benchmarks"):
#  1. steady-state samples/s of `dmoe train` (small preset, stage 1 of drivemoe.yaml, data from
#     shards) vs the same model and loop in PyTorch (scripts/bench/train.py: drivemoe_ref +
#     AdamW, tarfile + numpy + PIL), same micro / global batch, same threads; target >= 1.2x;
#  2. DDP on one machine: 2 processes x 1 thread (scripts/train_ddp.sh 2) vs 1 process x 2 threads.
# Each round runs every side once (interleaved, so they see the same machine load); a side's
# figure for a round is the median over its log windows after the warm-up steps; the result is
# the median over rounds. Both sides run without augmentation (train.py has none).
#   scripts/bench/train.sh [--rounds 3] [--steps 60] [--warmup 20] [--threads 2] [--no-ddp]
# Env: BUILD_DIR (build), WORK (a scratch folder, default /tmp/dmoe-bench-train-$USER).
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
BUILD_DIR=${BUILD_DIR:-build}
PY=/usr/bin/python3
WORK=${WORK:-/tmp/dmoe-bench-train-${USER:-$(id -un)}}
ROUNDS=3 STEPS=60 WARMUP=20 THREADS=2 DDP=1
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) ROUNDS=$2; shift 2 ;;
    --steps) STEPS=$2; shift 2 ;;
    --warmup) WARMUP=$2; shift 2 ;;
    --threads) THREADS=$2; shift 2 ;;
    --no-ddp) DDP=0; shift ;;
    *) sed -n '2,11p' "$0" >&2; exit 64 ;;
  esac
done
LOG=10 # steps per timed window (log.every)
[ $(((STEPS - WARMUP) % LOG)) -eq 0 ] && [ "$STEPS" -gt "$WARMUP" ] ||
  { echo "train.sh: --steps minus --warmup must be a positive multiple of $LOG" >&2; exit 64; }
cmake --build "$BUILD_DIR" --target dmoe dmoe-synth dmoe-dataset dmoe-train >/dev/null
DMOE=$ROOT/$BUILD_DIR/app/dmoe
mkdir -p "$WORK"
# The bench world: synthetic clips at 400x225 (JPEGs passed through; the loader scales them
# to the model's 64x64), horizon 10 (the small preset's).
if [ ! -f "$WORK/shards/manifest.json" ]; then
  rm -rf "$WORK/synth" "$WORK/labels" "$WORK/shards"
  "$DMOE" synth --out "$WORK/synth" --preset mini --clips 8 --frames 80 --seed 3 --no-maps --no-progress >/dev/null
  "$DMOE" annotate "$WORK/synth" --out "$WORK/labels" --no-progress >/dev/null
  ls "$WORK/synth" | grep _Route | head -n 1 >"$WORK/val.txt"
  "$DMOE" dataset build "$WORK/synth" --labels "$WORK/labels" --out "$WORK/shards" --val-list "$WORK/val.txt" \
    --shard-size 8 --no-fsync --no-progress >/dev/null
fi
RECIPE=train/configs/drivemoe.yaml
SETS=(--set preset=small --set data.augment=false --set validation.every=0 --set checkpoint.every=0
  --set log.every=$LOG --set stages.stage1.steps="$STEPS" --set stages.stage2.steps=1)
# steady state of a run: the median of its log windows after the warm-up
cpp_rate() {
  $PY -c '
import json, statistics, sys
w = int(sys.argv[2]); r = [json.loads(l) for l in open(sys.argv[1])]
r = [x["samples_per_s"] for x in r if x.get("kind") == "train" and x["stage_step"] > w]
print(statistics.median(r))' "$1/metrics.jsonl" "$WARMUP"
}
load() { cut -d' ' -f1 /proc/loadavg; }
results=$WORK/results.jsonl
: >"$results"
for r in $(seq 1 "$ROUNDS"); do
  rm -rf "$WORK/cpp" "$WORK/ddp" "$WORK/cpp2"
  l0=$(load)
  OMP_NUM_THREADS=$THREADS "$BUILD_DIR/app/dmoe-train" $RECIPE --shards "$WORK/shards" --out "$WORK/cpp" \
    "${SETS[@]}" --set threads="$THREADS" --no-progress >/dev/null 2>"$WORK/cpp.log"
  cpp=$(cpp_rate "$WORK/cpp")
  l1=$(load)
  py=$($PY scripts/bench/train.py --run "$WORK/cpp" --shards "$WORK/shards" --steps "$STEPS" --warmup "$WARMUP" \
    --window $LOG --threads "$THREADS" | $PY -c 'import json,sys; print(json.load(sys.stdin)["samples_per_s"])')
  l2=$(load)
  ddp=null cpp2=null
  if [ "$DDP" = 1 ]; then
    DMOE_TRAIN=$ROOT/$BUILD_DIR/app/dmoe-train scripts/train_ddp.sh 2 $RECIPE --shards "$WORK/shards" \
      --out "$WORK/ddp" "${SETS[@]}" --no-progress >/dev/null 2>"$WORK/ddp.log"
    ddp=$(cpp_rate "$WORK/ddp")
    cpp2=$cpp
    if [ "$THREADS" != 2 ]; then # the 1 process x 2 threads side
      OMP_NUM_THREADS=2 "$BUILD_DIR/app/dmoe-train" $RECIPE --shards "$WORK/shards" --out "$WORK/cpp2" \
        "${SETS[@]}" --set threads=2 --no-progress >/dev/null 2>"$WORK/cpp2.log"
      cpp2=$(cpp_rate "$WORK/cpp2")
    fi
  fi
  l3=$(load)
  echo "{\"round\": $r, \"cpp\": $cpp, \"python\": $py, \"ddp_2x1\": $ddp, \"cpp_1x2\": $cpp2, \"load\": [$l0, $l1, $l2, $l3]}" |
    tee -a "$results" >&2
done
$PY - "$results" "$THREADS" <<'EOF'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
med = lambda k: statistics.median(r[k] for r in rows) if rows[0][k] is not None else None
cpp, py, ddp, cpp2 = med("cpp"), med("python"), med("ddp_2x1"), med("cpp_1x2")
out = {"threads": int(sys.argv[2]), "rounds": rows, "cpp_samples_per_s": cpp, "python_samples_per_s": py,
       "cpp_vs_python": cpp / py, "ddp_2x1_samples_per_s": ddp, "cpp_1x2_samples_per_s": cpp2,
       "ddp_2x1_vs_1x2": (ddp / cpp2) if ddp else None,
       "load_range": [min(min(r["load"]) for r in rows), max(max(r["load"]) for r in rows)]}
print(json.dumps(out, indent=2))
print("%s thread(s): dmoe train %.1f samples/s vs PyTorch %.1f -> %.2fx (target >= 1.2x)" % (
    sys.argv[2], cpp, py, cpp / py), file=sys.stderr)
if ddp:
    print("DDP 2 processes x 1 thread %.1f samples/s vs 1 x 2 threads %.1f -> %.2fx" % (ddp, cpp2, ddp / cpp2),
          file=sys.stderr)
print("load average (1 min) during the rounds: %.2f..%.2f on %d cores" % (*out["load_range"], __import__("os").cpu_count()),
      file=sys.stderr)
EOF
