# paper: the DriveMoE sizes (drivemoe-implementation.md 5.1-5.3): SigLIP So400m/14 at 224,
# Gemma-2B, a 1024-wide action expert, the last 4 layers MoE with 1 shared + 7 skill
# experts, top-3; the VLM sequence padded to 788.
version: 1
image_size: 224
patch_size: 14
vision: {width: 1152, depth: 27, heads: 16, mlp: 4304, ln_eps: 1.0e-6}
vlm: {width: 2048, depth: 18, heads: 8, kv_heads: 1, head_dim: 256, mlp: 16384, rms_eps: 1.0e-6}
action: {width: 1024, mlp: 4096}
prompt_tokens: 4
pad_to: 788
rope_theta: 10000
attn_softcap: 50.0
proprio_dim: 10
cond_steps: 5
action_dim: 2
horizon: 10
tie_action_proprio: true
extra_views: routed
camera_router: {waypoint_hidden: 128, heads: 8, hidden: 1024, dropout: 0.1}
action_moe: {routing: trajectory, moe_layers: 4, shared_experts: 1, skill_experts: 7, top_k: 3, router_noise: 0.0}
flow: {sigma: 0.001, beta_alpha: 1.5, beta_beta: 1.0, steps: 10, clip: 1.0}
