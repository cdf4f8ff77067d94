# Ablation: 1 of 44 experts (scenario44, one per Bench2Drive scenario).
version: 1
base: ../drivemoe.yaml
name: experts-1of44
set: ["skill_scheme=scenario44", "model.action_moe.top_k=1"]
