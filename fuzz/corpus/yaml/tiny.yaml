# tiny: the test preset (a forward + backward in milliseconds on one core).
version: 1
image_size: 32
patch_size: 8
vision: {width: 32, depth: 2, heads: 2, mlp: 64, ln_eps: 1.0e-6}
vlm: {width: 32, depth: 3, heads: 2, kv_heads: 1, head_dim: 16, mlp: 64, rms_eps: 1.0e-6}
action: {width: 16, mlp: 32}
prompt_tokens: 2
pad_to: 0
rope_theta: 10000
attn_softcap: 50.0
proprio_dim: 10
cond_steps: 5
action_dim: 2
horizon: 10
tie_action_proprio: true
extra_views: routed
camera_router: {waypoint_hidden: 8, heads: 2, hidden: 16, dropout: 0.1}
action_moe: {routing: trajectory, moe_layers: 1, shared_experts: 1, skill_experts: 7, top_k: 2, router_noise: 0.0}
flow: {sigma: 0.001, beta_alpha: 1.5, beta_beta: 1.0, steps: 10, clip: 1.0}
