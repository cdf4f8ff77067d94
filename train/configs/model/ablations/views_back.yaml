# Vision-MoE ablation: always the back view.
# An overlay: applied onto a preset (load_model_config(preset, overrides, {overlay})).
version: 1
extra_views: back
