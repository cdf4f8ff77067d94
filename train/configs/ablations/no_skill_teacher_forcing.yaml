# Ablation: no ground-truth-skill teacher forcing in stage 1 (the upstream release's behaviour).
version: 1
base: ../drivemoe.yaml
name: no-skill-tf
set: ["stages.stage1.teacher_force_skill=false"]
