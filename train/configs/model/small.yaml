# small: trains on 2 CPU cores in minutes (synthetic world, 64x64 images).
version: 1
image_size: 64
patch_size: 8
vision: {width: 96, depth: 4, heads: 4, mlp: 384, ln_eps: 1.0e-6}
vlm: {width: 128, depth: 4, heads: 4, kv_heads: 1, head_dim: 32, mlp: 384, rms_eps: 1.0e-6}
action: {width: 64, mlp: 192}
prompt_tokens: 4
pad_to: 0
rope_theta: 10000
attn_softcap: 50.0
proprio_dim: 10
cond_steps: 5
action_dim: 2
horizon: 10
tie_action_proprio: true
extra_views: routed
camera_router: {waypoint_hidden: 32, heads: 4, hidden: 128, dropout: 0.1}
action_moe: {routing: trajectory, moe_layers: 2, shared_experts: 1, skill_experts: 7, top_k: 3, router_noise: 0.0}
flow: {sigma: 0.001, beta_alpha: 1.5, beta_beta: 1.0, steps: 10, clip: 1.0}
