# Ablation: a dynamic view without router supervision (Gumbel-hard in both stages, lambda_cam 0).
version: 1
base: ../drivemoe.yaml
name: view-unsupervised
set: ["stages.stage1.view_mode=gumbel", "stages.stage1.lambda_cam=0", "stages.stage2.lambda_cam=0"]
