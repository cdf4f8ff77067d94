# Action-MoE ablation: top_k 5 of 6 skill experts.
# An overlay: applied onto a preset (load_model_config(preset, overrides, {overlay})).
version: 1
action_moe: {top_k: 5, skill_experts: 6}
