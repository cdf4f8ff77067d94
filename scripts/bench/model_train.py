"""The Python side of the training-step benchmark (scripts/bench/model.sh).

usage: model_train.py DIR THREADS ROUNDS STEPS WARMUP

DIR is what `model_bench train --out DIR` wrote: config.json (model::to_json), the weights
before the first step, the batch and options.json. Runs the PyTorch reference model
(tests/model/py/drivemoe_ref.py) through the same steps (forward + backward + AdamW) and
prints one JSON line like model_bench's.
"""
import json
import os
import statistics
import sys
import time

import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tests", "model", "py"))
import drivemoe_ref  # noqa: E402
import st_np  # noqa: E402


def main(d, threads, rounds, steps, warmup):
    torch.set_num_threads(threads)
    with open(os.path.join(d, "config.json")) as f:
        cfg = json.load(f)
    with open(os.path.join(d, "options.json")) as f:
        opt = json.load(f)
    model = drivemoe_ref.DriveMoE(cfg)
    weights, _ = st_np.read(os.path.join(d, "weights.safetensors"))
    own = dict(model.named_parameters())
    if set(own) != set(weights):
        sys.exit("model_train.py: parameter names differ from the C++ model's")
    with torch.no_grad():
        for name, p in own.items():
            p.copy_(torch.from_numpy(weights[name]))
    model.train()
    batch = {k: torch.from_numpy(v) for k, v in st_np.read(os.path.join(d, "batch.safetensors"))[0].items()}
    inp = {k: batch[k] for k in ("images", "state", "nav", "camera_id", "skill_id")}
    noise = {k: batch[k] for k in ("x0", "t")}
    n_skill = max(1, cfg["action_moe"]["skill_experts"])
    lopt = dict(opt)
    lopt["camera_alpha"] = torch.ones(5)
    lopt["skill_alpha"] = torch.ones(n_skill)
    adam = torch.optim.AdamW(model.parameters(), lr=opt["lr"], weight_decay=opt["weight_decay"])

    def step():
        adam.zero_grad()
        out = model.loss(inp, batch["traj"], noise, lopt)
        out["total"].backward()
        adam.step()
        return float(out["total"])

    for _ in range(warmup):
        step()
    times, loss = [], 0.0
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(steps):
            loss = step()
        times.append((time.perf_counter() - t0) / steps)
    med = statistics.median(times)
    b = int(batch["images"].shape[0])
    print(json.dumps({"impl": "python", "threads": threads, "batch": b, "steps_per_round": steps,
                      "rounds_s": times, "median_s": med, "samples_per_s": b / med, "last_loss": loss}))


if __name__ == "__main__":
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    main(sys.argv[1], *map(int, sys.argv[2:]))
