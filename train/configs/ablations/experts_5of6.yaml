# Ablation: 5 of 6 skill experts (drivemoe6).
version: 1
base: ../drivemoe.yaml
name: experts-5of6
set: ["skill_scheme=drivemoe6", "model.action_moe.top_k=5"]
