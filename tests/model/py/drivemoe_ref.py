"""The PyTorch reference of the DriveMoE / Drive-pi0 model (train/README.md, "Model").

Written from the same spec as the C++ model (train/model), independently of it, so that the
parity test (tests/model/parity_test.cpp) can load one set of weights into both and compare
losses and gradients. Plain torch.nn with Debian's python3-torch 1.13 (the same build as
LibTorch). Facts: ../shared/reference/drivemoe-implementation.md §5 and
training-reference.md §2-3; nothing here is copied from upstream code.

The config is the C++ canonical JSON (dmoe::model::config_json): the keys of the YAML presets.
"""
import math

import torch
import torch.nn as nn
import torch.nn.functional as F

F32_MIN = torch.finfo(torch.float32).min  # the additive mask value (spec: Mask)
VIEW_NAMES = ("FL", "FR", "B", "BL", "BR")


class RMSNorm(nn.Module):
    """Gemma RMSNorm in float32, scaled by (1 + w)."""

    def __init__(self, dim, eps):
        super().__init__()
        self.weight = nn.Parameter(torch.zeros(dim))
        self.eps = eps

    def forward(self, x):
        xf = x.float()
        y = xf * torch.rsqrt(xf.pow(2).mean(-1, keepdim=True) + self.eps)
        return (y * (1.0 + self.weight.float())).type_as(x)


class GemmaMLP(nn.Module):
    def __init__(self, width, hidden):
        super().__init__()
        self.gate_proj = nn.Linear(width, hidden, bias=False)
        self.up_proj = nn.Linear(width, hidden, bias=False)
        self.down_proj = nn.Linear(hidden, width, bias=False)

    def forward(self, x):
        return self.down_proj(F.gelu(self.gate_proj(x), approximate="tanh") * self.up_proj(x))


class GemmaAttention(nn.Module):
    def __init__(self, width, heads, kv_heads, head_dim):
        super().__init__()
        self.q_proj = nn.Linear(width, heads * head_dim, bias=False)
        self.k_proj = nn.Linear(width, kv_heads * head_dim, bias=False)
        self.v_proj = nn.Linear(width, kv_heads * head_dim, bias=False)
        self.o_proj = nn.Linear(heads * head_dim, width, bias=False)


class MoEMLP(nn.Module):
    def __init__(self, width, hidden, shared, skills):
        super().__init__()
        self.shared_experts = nn.ModuleList([GemmaMLP(width, hidden) for _ in range(shared)])
        self.skill_experts = nn.ModuleList([GemmaMLP(width, hidden) for _ in range(skills)])


class MixtureLayer(nn.Module):
    def __init__(self, width, mlp, heads, kv_heads, head_dim, eps, moe=None):
        super().__init__()
        self.self_attn = GemmaAttention(width, heads, kv_heads, head_dim)
        self.mlp = GemmaMLP(width, mlp) if moe is None else MoEMLP(width, mlp, *moe)
        self.input_layernorm = RMSNorm(width, eps)
        self.post_attention_layernorm = RMSNorm(width, eps)


class SiglipAttention(nn.Module):
    def __init__(self, width, heads):
        super().__init__()
        self.heads = heads
        self.q_proj = nn.Linear(width, width)
        self.k_proj = nn.Linear(width, width)
        self.v_proj = nn.Linear(width, width)
        self.out_proj = nn.Linear(width, width)

    def forward(self, x):
        n, t, w = x.shape
        hd = w // self.heads

        def split(y):
            return y.view(n, t, self.heads, hd).transpose(1, 2)

        q, k, v = split(self.q_proj(x)), split(self.k_proj(x)), split(self.v_proj(x))
        p = torch.softmax((q @ k.transpose(-1, -2)) * hd ** -0.5, dim=-1)
        return self.out_proj((p @ v).transpose(1, 2).reshape(n, t, w))


class SiglipMLP(nn.Module):
    def __init__(self, width, hidden):
        super().__init__()
        self.fc1 = nn.Linear(width, hidden)
        self.fc2 = nn.Linear(hidden, width)

    def forward(self, x):
        return self.fc2(F.gelu(self.fc1(x), approximate="tanh"))


class SiglipLayer(nn.Module):
    def __init__(self, width, heads, mlp, eps):
        super().__init__()
        self.self_attn = SiglipAttention(width, heads)
        self.layer_norm1 = nn.LayerNorm(width, eps=eps)
        self.mlp = SiglipMLP(width, mlp)
        self.layer_norm2 = nn.LayerNorm(width, eps=eps)

    def forward(self, x):
        x = x + self.self_attn(self.layer_norm1(x))
        return x + self.mlp(self.layer_norm2(x))


class SiglipEmbeddings(nn.Module):
    def __init__(self, width, patch, n_img):
        super().__init__()
        self.patch_embedding = nn.Conv2d(3, width, patch, stride=patch)
        self.position_embedding = nn.Embedding(n_img, width)


class SiglipEncoder(nn.Module):
    def __init__(self, v, eps):
        super().__init__()
        self.layers = nn.ModuleList(
            [SiglipLayer(v["width"], v["heads"], v["mlp"], eps) for _ in range(v["depth"])])


class SiglipVisionModel(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        v = cfg["vision"]
        n_img = (cfg["image_size"] // cfg["patch_size"]) ** 2
        self.embeddings = SiglipEmbeddings(v["width"], cfg["patch_size"], n_img)
        self.encoder = SiglipEncoder(v, v["ln_eps"])
        self.post_layernorm = nn.LayerNorm(v["width"], eps=v["ln_eps"])

    def forward(self, images):
        x = self.embeddings.patch_embedding(images).flatten(2).transpose(1, 2)
        x = x + self.embeddings.position_embedding.weight
        for layer in self.encoder.layers:
            x = layer(x)
        return self.post_layernorm(x)


class VisionTower(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.vision_model = SiglipVisionModel(cfg)


class Projector(nn.Module):
    def __init__(self, v, w):
        super().__init__()
        self.linear = nn.Linear(v, w)


class CameraRouter(nn.Module):
    def __init__(self, w, c):
        super().__init__()
        self.waypoint_projector = nn.Sequential(
            nn.Linear(2, c["waypoint_hidden"]), nn.ReLU(), nn.Linear(c["waypoint_hidden"], w))
        self.router_query = nn.Parameter(torch.randn(1, 1, w))
        self.cross_attn = nn.MultiheadAttention(w, c["heads"], batch_first=True)
        self.ln = nn.LayerNorm(w)
        self.mlp = nn.Sequential(nn.Linear(w, c["hidden"]), nn.ReLU(), nn.Dropout(c["dropout"]),
                                 nn.Linear(c["hidden"], 5))

    def forward(self, front_tokens, nav):
        b = front_tokens.shape[0]
        kv = torch.cat([self.waypoint_projector(nav).unsqueeze(1), front_tokens], dim=1)
        o, _ = self.cross_attn(self.router_query.expand(b, -1, -1), kv, kv, need_weights=False)
        return self.mlp(self.ln(o)).squeeze(1)


class ActionEncoder(nn.Module):
    def __init__(self, a, action_dim):
        super().__init__()
        self.linear_1 = nn.Linear(action_dim, a)
        self.linear_2 = nn.Linear(2 * a, a)
        self.linear_3 = nn.Linear(a, a)


class SkillRouter(nn.Module):
    def __init__(self, a, k):
        super().__init__()
        self.router_linear = nn.Linear(a, k, bias=False)
        self.temperature = nn.Parameter(torch.ones(1))

    def forward(self, h):  # [..., A] -> [..., K]
        return self.router_linear(h) / self.temperature.abs()


class Mixture(nn.Module):
    pass


class JointModel(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        vl, ac, moe = cfg["vlm"], cfg["action"], cfg["action_moe"]
        depth, heads, kv, hd, eps = vl["depth"], vl["heads"], vl["kv_heads"], vl["head_dim"], vl["rms_eps"]
        routing = moe["routing"]
        n_moe = moe["moe_layers"] if routing != "none" else 0
        self.first_moe = depth - n_moe
        self.mixtures = nn.Module()
        vlm = Mixture()
        vlm.layers = nn.ModuleList(
            [MixtureLayer(vl["width"], vl["mlp"], heads, kv, hd, eps) for _ in range(depth)])
        action = Mixture()
        expert_shape = (moe["shared_experts"], moe["skill_experts"])
        action.layers = nn.ModuleList([
            MixtureLayer(ac["width"], ac["mlp"], heads, kv, hd, eps,
                         moe=expert_shape if i >= self.first_moe else None) for i in range(depth)])
        action.norm = RMSNorm(ac["width"], eps)
        proprio = Mixture()
        proprio.layers = nn.ModuleDict()
        self.tie = cfg["tie_action_proprio"]
        for i in range(depth):
            if not self.tie or i >= self.first_moe:
                proprio.layers[str(i)] = MixtureLayer(ac["width"], ac["mlp"], heads, kv, hd, eps)
        self.mixtures.vlm = vlm
        self.mixtures.proprio = proprio
        self.mixtures.action = action
        self.routing = routing
        self.n_moe = n_moe
        if routing == "trajectory":
            self.action_router = SkillRouter(ac["width"], moe["skill_experts"])
        elif routing == "token":
            self.action_routers = nn.ModuleList(
                [SkillRouter(ac["width"], moe["skill_experts"]) for _ in range(n_moe)])

    def proprio_layer(self, i):
        key = str(i)
        if key in self.mixtures.proprio.layers:
            return self.mixtures.proprio.layers[key]
        return self.mixtures.action.layers[i]


class ScaleGradient(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, scale):
        ctx.scale = scale
        return x.view_as(x)

    @staticmethod
    def backward(ctx, g):
        return g * ctx.scale, None


def rotate_half(x):
    h = x.shape[-1] // 2
    return torch.cat([-x[..., h:], x[..., :h]], dim=-1)


def rope(x, pos, theta):
    """x [B, heads, T, hd], pos [T] (1-based): HF Gemma's rotate-half RoPE."""
    hd = x.shape[-1]
    inv_freq = 1.0 / (theta ** (torch.arange(0, hd, 2, dtype=torch.float32) / hd))
    ang = pos.float()[:, None] * inv_freq[None, :]
    emb = torch.cat([ang, ang], dim=-1)
    return x * emb.cos() + rotate_half(x) * emb.sin()


def sinusoidal(t, dim):
    half = dim // 2
    f = torch.exp(torch.arange(half, dtype=torch.float32) * (-math.log(10000.0) / (half - 1)))
    a = t.float()[:, None] * f[None, :]
    return torch.cat([a.sin(), a.cos()], dim=-1)


def focal_loss(logits, target, alpha, gamma):
    valid = target >= 0
    if not bool(valid.any()):
        return logits.sum() * 0.0
    lg, y = logits[valid].float(), target[valid]
    logp = torch.log_softmax(lg, dim=-1).gather(1, y[:, None]).squeeze(1)
    loss = -alpha[y] * (1.0 - logp.exp()).pow(gamma) * logp
    return loss.mean()


def ce_loss(logits, target):
    valid = target >= 0
    if not bool(valid.any()):
        return logits.sum() * 0.0
    return F.cross_entropy(logits[valid].float(), target[valid])


class DriveMoE(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        self.cfg = cfg
        w = cfg["vlm"]["width"]
        self.vision_tower = VisionTower(cfg)
        self.multi_modal_projector = Projector(cfg["vision"]["width"], w)
        self.prompt_embeddings = nn.Parameter(torch.zeros(cfg["prompt_tokens"], w))
        self.joint_model = JointModel(cfg)
        a = cfg["action"]["width"]
        self.action_encoder = ActionEncoder(a, cfg["action_dim"])
        self.proprio_encoder = nn.Linear(cfg["proprio_dim"], a)
        self.action_decoder = nn.Linear(a, cfg["action_dim"])
        self.extra = cfg["extra_views"]
        if self.extra == "routed":
            self.camera_router = CameraRouter(w, cfg["camera_router"])
        if self.extra in ("routed", "all", "back"):
            self.view_embeddings = nn.Embedding(5, w)

    # -- the prefix: images, prompt, proprio ------------------------------------------------
    def encode(self, images):
        n = images.shape[0]
        x = self.vision_tower.vision_model(images)
        return self.multi_modal_projector.linear(x) / math.sqrt(self.cfg["vlm"]["width"])

    def vlm_tokens(self, inp, view_mode, gumbel):
        """The VLM sequence (before the sqrt(W) scaling) and the camera logits / view."""
        images, b = inp["images"], inp["images"].shape[0]
        front = self.encode(images[:, 0])
        prev = self.encode(images[:, 1])
        parts = [front, prev]
        cam_logits, view = None, None
        if self.extra == "routed":
            cam_logits = self.camera_router(front, inp["nav"])
            if view_mode == "gumbel":
                cands = torch.stack([self.encode(images[:, 2 + c]) for c in range(5)], dim=1)
                y = torch.softmax((cam_logits + gumbel) / 1.0, dim=-1)
                hard = F.one_hot(y.argmax(-1), 5).to(y.dtype)
                wsel = hard - y.detach() + y
                sel = (wsel[:, :, None, None] * cands).sum(1)
                view = cam_logits.argmax(-1)
            else:
                view = inp["camera_id"] if view_mode == "ground_truth" else cam_logits.argmax(-1)
                sel = self.encode(images[torch.arange(b), 2 + view])
            parts.append(sel + self.view_embeddings(view)[:, None, :])
        elif self.extra == "back":
            parts.append(self.encode(images[:, 4]) + self.view_embeddings.weight[2])
        elif self.extra == "all":
            for c in range(5):
                parts.append(self.encode(images[:, 2 + c]) + self.view_embeddings.weight[c])
        parts.append(self.prompt_embeddings[None].expand(b, -1, -1))
        x = torch.cat(parts, dim=1)
        n_valid = x.shape[1]
        pad_to = self.cfg["pad_to"]
        if pad_to and pad_to > n_valid:
            x = torch.cat([x, x.new_zeros(b, pad_to - n_valid, x.shape[2])], dim=1)
        return x, n_valid, cam_logits, view

    def mask(self, n_vlm, n_valid, n_prop, n_act):
        n = n_vlm + n_prop + n_act
        allow = torch.zeros(n, n, dtype=torch.bool)
        allow[:n_vlm, :n_valid] = True                       # VLM (and padding) rows: valid VLM keys
        allow[n_vlm:n_vlm + n_prop, :n_valid] = True        # proprio: valid VLM + all proprio
        allow[n_vlm:n_vlm + n_prop, n_vlm:n_vlm + n_prop] = True
        allow[n_vlm + n_prop:, :n_valid] = True             # action: valid VLM + proprio + action
        allow[n_vlm + n_prop:, n_vlm:] = True
        m = torch.zeros(n, n)
        m[~allow] = F32_MIN
        return m

    # -- the joint forward --------------------------------------------------------------------
    def velocity(self, inp, x_t, t, view_mode="ground_truth", teacher_force=False, gumbel=None,
                 router_noise=None, want_aux=False):
        cfg = self.cfg
        vl, ac = cfg["vlm"], cfg["action"]
        heads, kv, hd = vl["heads"], vl["kv_heads"], vl["head_dim"]
        depth = vl["depth"]
        jm = self.joint_model
        b, h_steps = x_t.shape[0], x_t.shape[1]

        xv, n_valid, cam_logits, view = self.vlm_tokens(inp, view_mode, gumbel)
        xv = xv * math.sqrt(vl["width"])
        xp = self.proprio_encoder(inp["state"]) * math.sqrt(ac["width"])
        temb = sinusoidal(t, ac["width"])[:, None, :].expand(-1, h_steps, -1)
        ae = self.action_encoder
        xa = ae.linear_3(F.silu(ae.linear_2(torch.cat([temb, ae.linear_1(x_t)], dim=-1))))
        xa = xa * math.sqrt(ac["width"])

        n_vlm, n_prop, n_act = xv.shape[1], xp.shape[1], xa.shape[1]
        mask = self.mask(n_vlm, n_valid, n_prop, n_act)
        pos = [torch.arange(1, n_vlm + 1), torch.arange(1, n_prop + 1),
               torch.arange(n_prop + 1, n_prop + 1 + n_act)]
        theta, cap = cfg["rope_theta"], cfg["attn_softcap"]
        moe = cfg["action_moe"]
        k_top = moe["top_k"]
        n_skill = moe["skill_experts"]
        gt = inp["skill_id"]
        tf_rows = (gt >= 0) if teacher_force else torch.zeros(b, dtype=torch.bool)
        noise_std = moe["router_noise"]

        traj_weights = None
        skill_logits = None
        token_logits = []
        weights_report = None
        for i in range(depth):
            layers = [jm.mixtures.vlm.layers[i], jm.proprio_layer(i), jm.mixtures.action.layers[i]]
            xs = [xv, xp, xa]
            qs, ks, vs = [], [], []
            for x, layer, p in zip(xs, layers, pos):
                xn = layer.input_layernorm(x)
                at = layer.self_attn
                tt = x.shape[1]
                q = at.q_proj(xn).view(b, tt, heads, hd).transpose(1, 2)
                k = at.k_proj(xn).view(b, tt, kv, hd).transpose(1, 2)
                v = at.v_proj(xn).view(b, tt, kv, hd).transpose(1, 2)
                qs.append(rope(q, p, theta))
                ks.append(rope(k, p, theta))
                vs.append(v)
            q, k, v = torch.cat(qs, 2), torch.cat(ks, 2), torch.cat(vs, 2)
            k = k.repeat_interleave(heads // kv, dim=1)
            v = v.repeat_interleave(heads // kv, dim=1)
            s = (q @ k.transpose(-1, -2)) * hd ** -0.5
            if cap > 0:
                s = cap * torch.tanh(s / cap)
            s = s + mask
            o = (torch.softmax(s.float(), dim=-1).type_as(q) @ v).transpose(1, 2)
            o = o.reshape(b, -1, heads * hd)
            outs = torch.split(o, [n_vlm, n_prop, n_act], dim=1)
            new = []
            for m, (x, layer, om) in enumerate(zip(xs, layers, outs)):
                if m == 0 and i == depth - 1:
                    new.append(x)  # the VLM's last layer: only its K/V are used
                    continue
                x = x + layer.self_attn.o_proj(om)
                hn = layer.post_attention_layernorm(x)
                if m == 2 and i >= jm.first_moe:
                    j = i - jm.first_moe
                    if jm.routing == "trajectory":
                        wts = ScaleGradient.apply(traj_weights, 1.0 / jm.n_moe)
                        y = self.moe_mix(layer.mlp, hn, wts[:, None, :].expand(-1, n_act, -1))
                    else:
                        lg = jm.action_routers[j](hn)
                        if noise_std > 0 and router_noise is not None:
                            lg = lg + noise_std * router_noise[:, None, :]
                        token_logits.append(lg)
                        wts = self.route(lg, k_top, tf_rows, gt, n_skill)
                        weights_report = wts
                        y = self.moe_mix(layer.mlp, hn, ScaleGradient.apply(wts, 1.0 / jm.n_moe))
                    x = x + y
                else:
                    if m == 2 and jm.routing == "trajectory" and i == jm.first_moe - 1:
                        lg = jm.action_router(hn).mean(1)
                        if noise_std > 0 and router_noise is not None:
                            lg = lg + noise_std * router_noise
                        skill_logits = lg
                        traj_weights = self.route(lg, k_top, tf_rows, gt, n_skill)
                        weights_report = traj_weights
                    x = x + layer.mlp(hn)
                new.append(x)
            xv, xp, xa = new
        if jm.routing == "token":
            skill_logits = torch.stack(token_logits, 0).mean(0).mean(1)
        v_pred = self.action_decoder(jm.mixtures.action.norm(xa))
        if want_aux:
            return v_pred, dict(cam_logits=cam_logits, view=view, skill_logits=skill_logits,
                                expert_weights=weights_report)
        return v_pred

    @staticmethod
    def route(logits, k_top, tf_rows, gt, n_skill):
        """Top-k renormalised weights over the last dim (float32); teacher-forced rows one-hot."""
        p = torch.softmax(logits.float(), dim=-1)
        top, idx = p.topk(k_top, dim=-1)
        w = torch.zeros_like(p).scatter(-1, idx, top / top.sum(-1, keepdim=True))
        if bool(tf_rows.any()):
            oh = F.one_hot(gt.clamp(min=0), n_skill).to(w.dtype)
            shape = [tf_rows.shape[0]] + [1] * (w.dim() - 1)
            if w.dim() == 3:
                oh = oh[:, None, :].expand_as(w)
            w = torch.where(tf_rows.view(shape), oh, w)
        return w

    @staticmethod
    def moe_mix(mlp, x, w):
        """y = sum_k w_k E_k(x) over the tokens with w_k > 0, plus the shared experts."""
        b, t, a = x.shape
        xf = x.reshape(b * t, a)
        wf = w.reshape(b * t, -1)
        out = torch.zeros_like(xf)
        for k, expert in enumerate(mlp.skill_experts):
            rows = (wf[:, k] > 0).nonzero().squeeze(1)
            if rows.numel() == 0:
                continue
            out = out.index_add(0, rows, wf[rows, k][:, None] * expert(xf[rows]))
        for shared in mlp.shared_experts:
            out = out + shared(xf)
        return out.view(b, t, a)

    # -- losses and sampling --------------------------------------------------------------
    def loss(self, inp, traj, noise, opt):
        sigma = self.cfg["flow"]["sigma"]
        x0, t = noise["x0"], noise["t"]
        tt = t[:, None, None]
        x_t = (1.0 - (1.0 - sigma) * tt) * x0 + tt * traj
        u = traj - (1.0 - sigma) * x0
        v, aux = self.velocity(inp, x_t, t, opt["view_mode"], opt["teacher_force_skill"],
                               noise.get("gumbel"), noise.get("router_noise"), want_aux=True)
        fm = ((v - u) ** 2).mean()
        zero = fm * 0.0
        cam = act = zero
        if aux["cam_logits"] is not None:
            cam = (focal_loss(aux["cam_logits"], inp["camera_id"], opt["camera_alpha"], opt["gamma"])
                   if opt["focal"] else ce_loss(aux["cam_logits"], inp["camera_id"]))
        if aux["skill_logits"] is not None:
            act = (focal_loss(aux["skill_logits"], inp["skill_id"], opt["skill_alpha"], opt["gamma"])
                   if opt["focal"] else ce_loss(aux["skill_logits"], inp["skill_id"]))
        total = fm + opt["lambda_cam"] * cam + opt["lambda_act"] * act
        return dict(total=total, fm=fm, cam=cam, act=act, **aux)

    @torch.no_grad()
    def sample(self, inp, x0, steps=None):
        fl = self.cfg["flow"]
        steps = steps or fl["steps"]
        x, dt = x0.clone(), 1.0 / steps
        aux = {}
        for s in range(steps):
            t = torch.full((x.shape[0],), s * dt)
            v, aux = self.velocity(inp, x, t, "argmax", False, want_aux=True)
            x = x + dt * v
        return x.clamp(-fl["clip"], fl["clip"]), aux


def alpha_from_counts(counts):
    inv = torch.tensor([1.0 / max(int(c), 1) for c in counts], dtype=torch.float32)
    return inv / inv.sum()
