# Ablation: 3 of 6 skill experts (drivemoe6).
version: 1
base: ../drivemoe.yaml
name: experts-3of6
set: ["skill_scheme=drivemoe6", "model.action_moe.top_k=3"]
