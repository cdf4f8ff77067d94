# Action-MoE ablation: top_k 3 of 6 skill experts.
# An overlay: applied onto a preset (load_model_config(preset, overrides, {overlay})).
version: 1
action_moe: {top_k: 3, skill_experts: 6}
