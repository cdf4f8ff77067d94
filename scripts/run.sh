#!/usr/bin/env bash
# Installs, builds and runs the main job: inspects the real Bench2Drive fixtures
# (a frame, the route file, the split) with `dmoe inspect`, synthesizes the mini
# world (`dmoe synth --preset mini`), inspects it, annotates it (`dmoe annotate`:
# router labels under $OUT/labels) and builds and verifies the training shards
# (`dmoe dataset build|verify`: $OUT/shards; the last two clips are the val split),
# audits the labels (`dmoe audit`: $OUT/audit/index.html), and trains the tiny
# two-stage DriveMoE recipe on the shards (`dmoe train`: stage 1 teacher-forced,
# stage 2 router-driven; curves in $OUT/train/report.html).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=$(bash scripts/build.sh | tail -n 1)
DMOE="$BUILD_DIR/app/dmoe"
FIX=../shared/fixtures/bench2drive
OUT=${OUT:-out/run}
mkdir -p "$OUT"
"$DMOE" --version
"$DMOE" inspect "$FIX/KimMinwoo1214_Bench2Drive_dataset_manage/Scenario/Accident_Town03_Route24816_Weather25/00093.json" >"$OUT/frame.json"
"$DMOE" inspect "$FIX/Thinklab-SJTU_Bench2Drive/leaderboard/data/bench2drive220.xml" >"$OUT/routes.json"
"$DMOE" inspect "$FIX/Thinklab-SJTU_Bench2DriveZoo/data/splits/bench2drive_base_train_val_split.json" >"$OUT/split.json"
# The synthetic Bench2Drive world (issue 3): every scenario type, then inspect it.
"$DMOE" synth --out "$OUT/synth" --preset mini --seed 1 >"$OUT/synth.json"
"$DMOE" inspect "$OUT/synth" >"$OUT/synth_root.json"
CLIP=$(ls -d "$OUT"/synth/*_Route*_Weather* | head -n 1)
"$DMOE" inspect "$CLIP" >"$OUT/synth_clip.json"
"$DMOE" inspect "$OUT/synth/maps/Town12_HD_map.npz" >"$OUT/synth_map.json"
# Router labels for the mini world (issue 4): camera views, skills, provenance, manifest.
"$DMOE" annotate "$OUT/synth" --out "$OUT/labels" --no-progress >"$OUT/annotate.json"
# Training shards (issue 5): WebDataset tars + manifest + normalization stats, then verified.
# The mini world's clips are not in the official Bench2Drive split: the last two are val.
ls -d "$OUT"/synth/*_Route*_Weather* | xargs -n 1 basename | sort | tail -n 2 >"$OUT/val_clips.txt"
"$DMOE" dataset build "$OUT/synth" --labels "$OUT/labels" --out "$OUT/shards" --val-list "$OUT/val_clips.txt" \
  --no-progress >"$OUT/dataset.json"
"$DMOE" dataset verify "$OUT/shards" >"$OUT/verify.json"
# Label audit (issue 7): balance, rules, consistency, agreement with the truth; open audit/index.html.
"$DMOE" audit "$OUT/labels" --data "$OUT/synth" --truth --out "$OUT/audit" >"$OUT/audit.json"
# Two-stage training (issues 16-17): the tiny DriveMoE recipe, both stages end to end.
rm -rf "$OUT/train"
"$DMOE" train train/configs/drivemoe.yaml --shards "$OUT/shards" --out "$OUT/train" --no-progress >"$OUT/train.json"
echo "run: summaries written to $OUT/ (frame.json, routes.json, split.json, synth*.json, annotate.json," \
  "dataset.json, verify.json, audit.json, train.json; labels/, shards/, audit/index.html, train/report.html)" >&2
