# Vision-MoE ablation: no extra view (front + front_prev).
# An overlay: applied onto a preset (load_model_config(preset, overrides, {overlay})).
version: 1
extra_views: none
