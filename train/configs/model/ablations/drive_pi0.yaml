# Drive-pi0: front + front_prev only, dense action expert (no routers).
# An overlay: applied onto a preset (load_model_config(preset, overrides, {overlay})).
version: 1
extra_views: none
action_moe: {routing: none}
