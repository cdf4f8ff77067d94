"""Runs the PyTorch reference model on a batch written by the C++ parity test.

usage: parity.py CONFIG.json WEIGHTS.safetensors BATCH.safetensors OPTIONS.json OUT.safetensors

WEIGHTS must name exactly the reference's parameters (both ways: a missing or an unexpected
name fails). OUT holds loss.{total,fm,cam,act}, grad.<name> for every parameter that got a
gradient, and sample.traj (10 Euler steps from batch's sample_x0) when the batch has it.
"""
import json
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import drivemoe_ref  # noqa: E402
import st_np  # noqa: E402


def main(cfg_path, weights_path, batch_path, opt_path, out_path):
    torch.set_num_threads(int(os.environ.get("DMOE_PARITY_THREADS", "1")))
    with open(cfg_path) as f:
        cfg = json.load(f)
    with open(opt_path) as f:
        opt = json.load(f)
    model = drivemoe_ref.DriveMoE(cfg)
    weights, _ = st_np.read(weights_path)
    own = dict(model.named_parameters())
    missing = sorted(set(own) - set(weights))
    extra = sorted(set(weights) - set(own))
    if missing or extra:
        sys.exit(f"parity.py: parameter names differ: missing {missing[:8]} unexpected {extra[:8]}")
    with torch.no_grad():
        for name, p in own.items():
            w = torch.from_numpy(weights[name])
            if tuple(w.shape) != tuple(p.shape):
                sys.exit(f"parity.py: {name}: shape {tuple(w.shape)} != {tuple(p.shape)}")
            p.copy_(w)
    model.train(opt.get("train", False))
    batch = {k: torch.from_numpy(v) for k, v in st_np.read(batch_path)[0].items()}
    inp = {k: batch[k] for k in ("images", "state", "nav", "camera_id", "skill_id")}
    noise = {k: batch[k] for k in ("x0", "t", "gumbel", "router_noise") if k in batch}
    lopt = dict(opt)
    lopt["camera_alpha"] = batch["camera_alpha"]
    lopt["skill_alpha"] = batch["skill_alpha"]
    out = model.loss(inp, batch["traj"], noise, lopt)
    out["total"].backward()
    res = {f"loss.{k}": np.array(out[k].detach().numpy(), dtype=np.float32)
           for k in ("total", "fm", "cam", "act")}
    for k in ("cam_logits", "skill_logits", "view"):
        if out[k] is not None:
            res[f"out.{k}"] = out[k].detach().numpy()
    for name, p in model.named_parameters():
        if p.grad is not None:
            res[f"grad.{name}"] = p.grad.numpy()
    if "sample_x0" in batch:
        model.eval()
        traj, aux = model.sample(inp, batch["sample_x0"], opt.get("steps"))
        res["sample.traj"] = traj.numpy()
    st_np.write(out_path, res)


if __name__ == "__main__":
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    main(*sys.argv[1:])
