#!/usr/bin/env bash
# Model benchmarks (issue 16): prints all figures as one JSON document on stdout.
#   scripts/bench/model.sh [--quick] [--paper]
# 1. Training step (forward + backward + AdamW) of the small preset, C++ (build/bench/model_bench,
#    on the dmoe allocator like dmoe-train) vs the PyTorch reference (scripts/bench/model_train.py,
#    stock /usr/bin/python3; and once more with jemalloc preloaded, like for like), same config
#    JSON, weights and batch, 1 and 2 threads, PAIRS alternating C++/Python process pairs of
#    ROUNDS rounds of STEPS steps; medians over all rounds. 2 threads run with
#    OMP_WAIT_POLICY=passive on both sides (on a loaded 2-core machine OpenMP's spinning makes
#    both sides 5-10x slower and the figures noise).
# 2. Inference (flow.steps Euler steps, KV cache, batch 1) latency and peak RSS, one process per
#    variant: extra_views routed (3 images encoded) vs all (7 images), small and medium sizes
#    (--paper: also the paper preset, ~12.5 GB and 2-4 minutes each, 2 threads, OMP_WAIT_POLICY=passive).
# 3. Loader samples/s at the small preset's image size over shards of the synthetic mini world
#    vs the training step's samples/s (micro-batch 8, 2 threads).
# Each figure carries the load average (/proc/loadavg) sampled before its runs.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD_DIR=${BUILD_DIR:-build}
PY=${DMOE_PYTHON:-/usr/bin/python3}
PAIRS=${PAIRS:-3} ROUNDS=${ROUNDS:-3} STEPS=${STEPS:-2} INFER_ROUNDS=${INFER_ROUNDS:-5}
PAPER=0
for a in "$@"; do
  case $a in
    --quick) PAIRS=1 ROUNDS=2 INFER_ROUNDS=2 ;;
    --paper) PAPER=1 ;;
    *) echo "usage: $0 [--quick] [--paper]" >&2; exit 64 ;;
  esac
done
cmake --build "$BUILD_DIR" --target model_bench dmoe >/dev/null
BENCH=$BUILD_DIR/bench/model_bench
SMALL=train/configs/model/small.yaml
JEMALLOC=$(ls /lib/x86_64-linux-gnu/libjemalloc.so.2 2>/dev/null || true)
W=$(mktemp -d /tmp/dmoe-model-bench.XXXXXX)
trap 'rm -rf "$W"' EXIT
R="$W/results.jsonl"
load() { cut -d' ' -f1 /proc/loadavg; }
emit() { # section tag json...
  local sec=$1 tag=$2 ld
  ld=$(load)
  shift 2
  "$@" | sed "s/^{/{\"section\":\"$sec\",\"tag\":\"$tag\",\"load\":$ld,/" >>"$R"
}

# 1. training step
for T in 1 2; do
  env_omp=()
  [ "$T" = 2 ] && env_omp=(OMP_WAIT_POLICY=passive)
  for p in $(seq "$PAIRS"); do
    emit train "cpp_t$T" env "${env_omp[@]}" "$BENCH" train --config $SMALL --threads "$T" --batch 8 \
      --rounds "$ROUNDS" --steps "$STEPS" --out "$W/train"
    emit train "py_t$T" env "${env_omp[@]}" "$PY" scripts/bench/model_train.py "$W/train" "$T" "$ROUNDS" "$STEPS" 2
    if [ -n "$JEMALLOC" ]; then
      emit train "pyjem_t$T" env "${env_omp[@]}" LD_PRELOAD="$JEMALLOC" MALLOC_CONF=thp:always,metadata_thp:auto \
        "$PY" scripts/bench/model_train.py "$W/train" "$T" "$ROUNDS" "$STEPS" 2
    fi
  done
done

# 2. inference
MEDIUM=(--set image_size=96 --set vision.width=256 --set vision.depth=6 --set vision.mlp=1024
  --set vlm.width=512 --set vlm.depth=6 --set vlm.heads=8 --set vlm.head_dim=64 --set vlm.mlp=2048
  --set action.width=256 --set action.mlp=1024 --set camera_router.hidden=256)
for v in routed all; do
  emit infer "small_$v" "$BENCH" infer --config $SMALL --set extra_views=$v --threads 1 --batch 1 \
    --rounds "$INFER_ROUNDS" --warmup 1
  emit infer "medium_$v" "$BENCH" infer --config $SMALL "${MEDIUM[@]}" --set extra_views=$v --threads 1 \
    --batch 1 --rounds "$INFER_ROUNDS" --warmup 1
done
if [ "$PAPER" = 1 ]; then
  # pad_to 788 is the routed sequence (3 x 256 + 4 prompt tokens, padded); all views are 1796 tokens.
  for v in routed all; do
    pad=()
    [ $v = all ] && pad=(--set pad_to=0)
    emit infer "paper_$v" env OMP_WAIT_POLICY=passive timeout 900 "$BENCH" infer --config train/configs/model/paper.yaml --set extra_views=$v \
      "${pad[@]}" --threads 2 --batch 1 --rounds 1 --warmup 0 || echo "model.sh: paper $v did not finish" >&2
  done
fi

# 3. loader vs step
"$BUILD_DIR/app/dmoe" synth --out "$W/world" --preset mini --seed 1 >/dev/null
"$BUILD_DIR/app/dmoe" annotate "$W/world" --out "$W/labels" >/dev/null
"$BUILD_DIR/app/dmoe" dataset build "$W/world" --labels "$W/labels" --out "$W/shards" >/dev/null
S=$(sed -n 's/^image_size: *//p' $SMALL)
emit loader "small" "$BENCH" loader --shards "$W/shards" --image-size "$S" --batch 8 --workers 2 --epochs 3

"$PY" - "$R" <<'PYEOF'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
def pick(sec, tag):
    return [r for r in rows if r["section"] == sec and r["tag"] == tag]
def agg(sec, tag):
    rs = pick(sec, tag)
    if not rs:
        return None
    rounds = [x for r in rs for x in r["rounds_s"]]
    return {"median_s": statistics.median(rounds), "rounds": len(rounds), "processes": len(rs),
            "load": [r["load"] for r in rs], "rounds_s": rounds}
out = {"train": {}, "infer": {}, "loader": {}}
for t in (1, 2):
    c, p, j = agg("train", f"cpp_t{t}"), agg("train", f"py_t{t}"), agg("train", f"pyjem_t{t}")
    e = {"cpp": c, "python": p, "cpp_vs_python": c["median_s"] / p["median_s"]}
    if j:
        e["python_jemalloc"] = j
        e["cpp_vs_python_jemalloc"] = c["median_s"] / j["median_s"]
    out["train"][f"threads_{t}"] = e
for size in ("small", "medium", "paper"):
    r, a = pick("infer", f"{size}_routed"), pick("infer", f"{size}_all")
    if not r or not a:
        continue
    r, a = r[0], a[0]
    keep = ("median_s", "rounds_s", "images_encoded", "vlm_tokens", "parameters", "threads", "rss_after_build_mb",
            "peak_rss_mb", "inference_increment_mb", "load")
    out["infer"][size] = {"routed": {k: r[k] for k in keep}, "all": {k: a[k] for k in keep},
                          "latency_ratio": r["median_s"] / a["median_s"],
                          "peak_rss_ratio": r["peak_rss_mb"] / a["peak_rss_mb"],
                          "inference_increment_ratio": r["inference_increment_mb"] / max(a["inference_increment_mb"], 1e-9)}
l = pick("loader", "small")[0]
step = out["train"]["threads_2"]["cpp"]
step_sps = 8 / step["median_s"]
out["loader"] = {"image_size": l["image_size"], "samples_per_s": l["samples_per_s"],
                 "rounds_samples_per_s": l["rounds_samples_per_s"], "load": l["load"],
                 "step_samples_per_s": step_sps, "loader_vs_step": l["samples_per_s"] / step_sps}
print(json.dumps(out, indent=1))
PYEOF
