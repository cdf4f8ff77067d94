# Action-MoE ablation: top_k 1 of 13 skill experts.
# An overlay: applied onto a preset (load_model_config(preset, overrides, {overlay})).
version: 1
action_moe: {top_k: 1, skill_experts: 13}
