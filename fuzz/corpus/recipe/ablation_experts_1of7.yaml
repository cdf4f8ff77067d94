# Ablation: 1 of 7 skill experts (drivemoe7, top-1).
version: 1
base: ../drivemoe.yaml
name: experts-1of7
set: ["model.action_moe.top_k=1"]
