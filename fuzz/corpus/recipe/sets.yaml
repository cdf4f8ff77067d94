# DriveMoE, both stages end to end (drivemoe-implementation.md §5.5 and its table):
#   stage 1: teacher-forced: ground-truth camera view, ground-truth-skill experts
#            (the paper's stage 1; upstream lacks the skill part), lambda 10 / 10;
#   stage 2: router-driven: Gumbel-hard view over all candidates, router top-k
#            experts, from stage 1's final weights, LR / 10, lambda 5 / 5.
# Presets: tiny (tests, seconds), small (2 cores, minutes), paper (the upstream run:
# global batch 128, 12 + 6 epochs of 225,348 samples, cycles 45,000 / 22,500).
#   dmoe train train/configs/drivemoe.yaml --shards SHARDS --out RUN [--set preset=small]
version: 1
name: drivemoe
preset: tiny
model: {extra_views: routed, action_moe: {routing: trajectory}}
skill_scheme: drivemoe7
seed: 42
data: {micro_batch: 4, global_batch: 8, workers: 2, shuffle_buffer: 64, augment: true, prefetch: true}
log: {every: 10}
validation: {every: 100, batches: 4}
checkpoint: {every: 100, keep_last: 2}
stages:
  - name: stage1
    steps: 200
    view_mode: ground_truth
    teacher_force_skill: true
    lambda_cam: 10
    lambda_act: 10
    lr: {vlm: 1.0e-3, action: 1.0e-3}
    warmup: 20
    cycle: 400
    min_lr: 1.0e-8
    clip: 1.0
  - name: stage2
    init: "stage:stage1"
    steps: 100
    view_mode: gumbel
    teacher_force_skill: false
    lambda_cam: 5
    lambda_act: 5
    lr: {vlm: 1.0e-4, action: 1.0e-4}
    warmup: 10
    cycle: 200
    min_lr: 1.0e-8
    clip: 1.0
presets:
  tiny: []
  small: ["data.micro_batch=8", "data.global_batch=16", "stages.stage1.steps=600", "stages.stage1.cycle=1200",
          "stages.stage2.steps=300", "stages.stage2.cycle=600", "stages.stage1.lr.vlm=3.0e-4",
          "stages.stage1.lr.action=3.0e-4", "stages.stage2.lr.vlm=3.0e-5", "stages.stage2.lr.action=3.0e-5",
          "validation.every=200", "checkpoint.every=200"]
  paper: ["data.micro_batch=8", "data.global_batch=128", "data.shuffle_buffer=1024",
          "stages.stage1.steps=21120", "stages.stage1.warmup=200", "stages.stage1.cycle=45000",
          "stages.stage1.lr.vlm=5.0e-5", "stages.stage1.lr.action=5.0e-5",
          "stages.stage2.steps=10560", "stages.stage2.warmup=200", "stages.stage2.cycle=22500",
          "stages.stage2.lr.vlm=5.0e-6", "stages.stage2.lr.action=5.0e-6",
          "validation.every=1000", "validation.batches=50", "checkpoint.every=1000", "log.every=20"]

#set preset=small
#set stages.stage2.lr.vlm=1e-6
#set model.num_layers=2
#set data.micro_batch=4
