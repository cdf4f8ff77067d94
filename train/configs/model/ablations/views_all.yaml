# Vision-MoE ablation: all five extra views, each with its view embedding.
# An overlay: applied onto a preset (load_model_config(preset, overrides, {overlay})).
version: 1
extra_views: all
pad_to: 0  # 7 images do not fit a preset's pad_to (788 in paper)
