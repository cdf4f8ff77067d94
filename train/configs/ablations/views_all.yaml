# Ablation: all five extra views (7 images per sample), no camera router.
version: 1
base: ../drivemoe.yaml
name: views-all
set: ["model.extra_views=all", "stages.stage1.lambda_cam=0", "stages.stage2.lambda_cam=0"]
