#!/usr/bin/env bash
# A multi-node DriveMoE training job under Slurm: one dmoe-train task per GPU
# (or per CPU socket), every task a rank of one Gloo/NCCL process group.
# dmoe-train reads SLURM_PROCID / SLURM_NTASKS / SLURM_LOCALID / SLURM_NTASKS_PER_NODE
# itself (train/include/dmoe/train/launch_env.h); MASTER_ADDR defaults to the
# first host of SLURM_JOB_NODELIST and MASTER_PORT to 15000 + the job id's last
# four digits, so nothing else is needed. The run folder must be on a file system
# that every node sees (only rank 0 writes it; --resume reads it on every rank).
#
#   sbatch scripts/slurm/train.sbatch train/configs/drivemoe.yaml /shared/shards /shared/runs/moe --set preset=paper
#
#SBATCH --job-name=dmoe-train
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=4
#SBATCH --cpus-per-task=8
#SBATCH --time=48:00:00
#SBATCH --output=%x-%j.out
set -euo pipefail
CONFIG=$1 SHARDS=$2 RUN=$3
shift 3
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# --resume continues a preempted run from its last checkpoint (the same task count).
RESUME=""
[ -f "$RUN/config.json" ] && RESUME="--resume"
srun --kill-on-bad-exit=1 "${DMOE_TRAIN:-build/app/dmoe-train}" "$CONFIG" --shards "$SHARDS" --out "$RUN" \
  --no-progress $RESUME "$@"
