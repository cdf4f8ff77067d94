# train/: the LibTorch side. dmoe_model (model/) is the model library (DriveMoE,
# Drive-pi0, flow matching, losses, safetensors weights); the trainer library
# and the dmoe-train executable come on top of it. Nothing here is linked into
# `dmoe` itself (a lean start: app/dispatch.h runs dmoe-train).
add_subdirectory(model)
