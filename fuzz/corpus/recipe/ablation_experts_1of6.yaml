# Ablation: 1 of 6 skill experts (drivemoe6: 5 skills + ParkingExit).
version: 1
base: ../drivemoe.yaml
name: experts-1of6
set: ["skill_scheme=drivemoe6", "model.action_moe.top_k=1"]
