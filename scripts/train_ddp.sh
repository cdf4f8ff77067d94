#!/usr/bin/env bash
# Data-parallel training on this machine: N dmoe-train processes on 127.0.0.1,
# started with torchrun's variables (RANK, WORLD_SIZE, LOCAL_RANK,
# LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT), one Gloo process group.
# Rank 0 prints the summary and writes the run folder; the cores are shared
# (OMP threads = cores / N). The first failing rank's exit code is returned.
#   scripts/train_ddp.sh 2 train/configs/drivemoe.yaml --shards S --out R [--set ...]
# Same with torchrun, if installed:
#   torchrun --no-python --nproc-per-node 2 build/app/dmoe-train CONFIG --shards S --out R
# Across machines: scripts/slurm/train.sbatch.
set -euo pipefail
if [ $# -lt 2 ]; then
  sed -n '2,10p' "$0" >&2
  exit 64
fi
N=$1
shift
case "$N" in '' | *[!0-9]* | 0) echo "train_ddp.sh: N must be a positive integer, got '$N'" >&2; exit 64 ;; esac
HERE=$(cd "$(dirname "$0")/.." && pwd)
BIN=${DMOE_TRAIN:-$HERE/build/app/dmoe-train}
[ -x "$BIN" ] || { echo "train_ddp.sh: no $BIN (build first, or set DMOE_TRAIN)" >&2; exit 69; }
PORT=${MASTER_PORT:-$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')}
# dmoe-train sets OMP_WAIT_POLICY=PASSIVE itself when unset (app/dispatch.h).
THREADS=$(( $(nproc) / N ))
[ "$THREADS" -ge 1 ] || THREADS=1
pids=()
for r in $(seq 0 $((N - 1))); do
  if [ "$r" -eq 0 ]; then
    RANK=$r WORLD_SIZE=$N LOCAL_RANK=$r LOCAL_WORLD_SIZE=$N MASTER_ADDR=127.0.0.1 MASTER_PORT=$PORT \
      OMP_NUM_THREADS=$THREADS "$BIN" "$@" --set threads=$THREADS &
  else
    RANK=$r WORLD_SIZE=$N LOCAL_RANK=$r LOCAL_WORLD_SIZE=$N MASTER_ADDR=127.0.0.1 MASTER_PORT=$PORT \
      OMP_NUM_THREADS=$THREADS "$BIN" "$@" --set threads=$THREADS --no-progress >/dev/null &
  fi
  pids+=($!)
done
rc=0
for p in "${pids[@]}"; do
  if ! wait "$p"; then
    code=$?
    [ "$rc" -ne 0 ] || rc=$code
  fi
done
exit "$rc"
