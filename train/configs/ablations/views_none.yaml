# Ablation: no extra view (front + previous front only), DriveMoE's Action MoE kept.
version: 1
base: ../drivemoe.yaml
name: views-none
set: ["model.extra_views=none", "stages.stage1.lambda_cam=0", "stages.stage2.lambda_cam=0"]
