# Drive-pi0, the baseline: front + previous front only, a dense action expert, one stage
# (drivemoe-implementation.md §5.5: LR 5e-5, cycle 1e7 = about constant, global batch 1024).
version: 1
name: drivepi0
preset: tiny
model: {extra_views: none, action_moe: {routing: none}}
skill_scheme: drivemoe7
seed: 42
data: {micro_batch: 4, global_batch: 8, workers: 2, shuffle_buffer: 64, augment: true, prefetch: true}
log: {every: 10}
validation: {every: 100, batches: 4}
checkpoint: {every: 100, keep_last: 2}
stages:
  - name: main
    steps: 300
    view_mode: ground_truth
    teacher_force_skill: false
    lambda_cam: 0
    lambda_act: 0
    lr: {vlm: 1.0e-3, action: 1.0e-3}
    warmup: 20
    cycle: 600
    min_lr: 1.0e-8
    clip: 1.0
presets:
  tiny: []
  small: ["data.micro_batch=8", "data.global_batch=16", "stages.main.steps=900", "stages.main.cycle=1800",
          "stages.main.lr.vlm=3.0e-4", "stages.main.lr.action=3.0e-4", "validation.every=200",
          "checkpoint.every=200"]
  paper: ["data.micro_batch=8", "data.global_batch=1024", "data.shuffle_buffer=1024", "stages.main.steps=2640",
          "stages.main.warmup=200", "stages.main.cycle=10000000", "stages.main.lr.vlm=5.0e-5",
          "stages.main.lr.action=5.0e-5", "validation.every=500", "checkpoint.every=500", "log.every=20"]
