# Ablation: token-level Action-MoE routing (one decision per action token per MoE layer).
version: 1
base: ../drivemoe.yaml
name: routing-token
set: ["model.action_moe.routing=token"]
