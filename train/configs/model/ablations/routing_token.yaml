# Action-MoE ablation: token-level routing (one decision per action token per MoE layer).
# An overlay: applied onto a preset (load_model_config(preset, overrides, {overlay})).
version: 1
action_moe: {routing: token}
