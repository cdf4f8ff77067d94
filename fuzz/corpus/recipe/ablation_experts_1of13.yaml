# Ablation: 1 of 13 experts (scenario13, DM-old's 13-expert map).
version: 1
base: ../drivemoe.yaml
name: experts-1of13
set: ["skill_scheme=scenario13", "model.action_moe.top_k=1"]
