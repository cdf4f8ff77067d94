#!/usr/bin/python3
"""The Python side of the training benchmark (scripts/bench/train.sh, train/README.md "Benchmarks").

The same model and loop as `dmoe train` in PyTorch: tests/model/py/drivemoe_ref.DriveMoE built from
the `model` section of a dmoe run's config.json (the effective config: preset, --set, the shards'
class count), torch.optim.AdamW, the same micro / global batch (gradient accumulation), the same
stage settings (view mode, teacher forcing, lambdas, focal loss, clip), reading the same shards
with tarfile + numpy + PIL: each view decoded with PIL's DCT-domain draft to the smallest size >=
the target (what the C++ loader's libjpeg-turbo scaling does), bilinear resize to S x S, x/127.5-1;
state / nav / traj normalized with stats.json (2 (z - p1) / (p99 - p1) - 1). `--workers` threads
decode (each its own shards, like the C++ loader's workers) and fill a queue of ready micro-batches
(the prefetch); torch runs with `--threads` threads. No augmentation (the C++ run of the benchmark
sets data.augment=false too).

Prints one JSON object: samples/s per window of --window steps after --warmup steps, their median.
  scripts/bench/train.py --run RUN_DIR --shards DIR --steps 60 [--warmup 10] [--threads 2]
  scripts/bench/train.py ... --loader-only     # the data path alone (decode + collate), samples/s
"""
import argparse
import io
import json
import math
import os
import queue
import random
import statistics
import sys
import tarfile
import threading
import time

import numpy as np
import torch
from PIL import Image

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../tests/model/py"))
import drivemoe_ref  # noqa: E402

VIEWS = ("rgb_front.jpg", "rgb_front_prev.jpg", "rgb_front_left.jpg", "rgb_front_right.jpg",
         "rgb_back.jpg", "rgb_back_left.jpg", "rgb_back_right.jpg")  # the loader's view order


def samples(path):
    """{member extension: bytes} per sample (WebDataset grouping; shards/README.md)."""
    cur, key = {}, None
    with tarfile.open(path) as tf:
        for m in tf:
            if not m.isreg():
                continue
            head, _, last = m.name.rpartition("/")
            stem, _, ext = last.partition(".")
            k = head + "/" + stem
            if k != key and cur:
                yield cur
                cur = {}
            key = k
            cur[ext] = tf.extractfile(m).read()
    if cur:
        yield cur


class Norm:
    def __init__(self, stats_path):
        fam = json.load(open(stats_path))["b2d_statistics"]
        self.p = {k: (float(v[0]), float(v[1])) for k, v in fam.items()}

    def f(self, name, z):
        p1, p99 = self.p[name]
        return 2.0 * (z - p1) / (p99 - p1) - 1.0

    def state(self, s):
        s = s.copy()
        s[:, 0] = self.f("speed", s[:, 0])
        s[:, 1:4] = self.f("acceleration", s[:, 1:4])
        s[:, 4:7] = self.f("angular_velocity", s[:, 4:7])
        s[:, 7] = self.f("theta", s[:, 7])
        s[:, 8] = self.f("command_far_x", s[:, 8])
        s[:, 9] = self.f("command_far_y", s[:, 9])
        return s

    def nav(self, n):
        return np.array([self.f("command_far_x", n[0]), self.f("command_far_y", n[1])], np.float32)

    def traj(self, t):
        t = t.copy()
        t[:, 0] = self.f("fur_x", t[:, 0])
        t[:, 1] = self.f("fur_y", t[:, 1])
        return t


def decode(jpeg, size):
    im = Image.open(io.BytesIO(jpeg))
    im.draft("RGB", (size, size))  # DCT scaling to the smallest size >= the target
    im = im.convert("RGB")
    if im.size != (size, size):
        im = im.resize((size, size), Image.BILINEAR)
    a = np.asarray(im, dtype=np.float32) * (1.0 / 127.5) - 1.0
    return a.transpose(2, 0, 1)


def parse(s, size, norm, scheme):
    meta = json.loads(s["meta.json"])
    npy = lambda k: np.load(io.BytesIO(s[k]), allow_pickle=False)  # noqa: E731
    return (np.stack([decode(s[v], size) for v in VIEWS]), norm.state(npy("state.npy")),
            norm.nav(npy("nav.npy")), norm.traj(npy("traj.npy")), meta["camera_id"],
            meta["skills"][scheme]["id"])


def collate(rows):
    return {"images": torch.from_numpy(np.stack([r[0] for r in rows])),
            "state": torch.from_numpy(np.stack([r[1] for r in rows]).astype(np.float32)),
            "nav": torch.from_numpy(np.stack([r[2] for r in rows]).astype(np.float32)),
            "traj": torch.from_numpy(np.stack([r[3] for r in rows]).astype(np.float32)),
            "camera_id": torch.tensor([r[4] for r in rows], dtype=torch.int64),
            "skill_id": torch.tensor([r[5] for r in rows], dtype=torch.int64)}


class Loader:
    """`workers` threads, each over its shards (shuffle buffer, endless epochs), filling one queue."""

    def __init__(self, shard_dir, split, scheme, size, micro, workers, buffer, seed):
        man = json.load(open(os.path.join(shard_dir, "manifest.json")))
        shards = [os.path.join(shard_dir, s["name"]) for s in man["shards"] if s["split"] == split]
        norm = Norm(os.path.join(shard_dir, "stats.json"))
        self.q = queue.Queue(maxsize=2 * workers)
        self.stop = False
        workers = max(1, min(workers, len(shards)))

        def run(w):
            rng = random.Random(seed * 1000 + w)
            mine, buf, rows = shards[w::workers], [], []
            while not self.stop:
                for path in mine:
                    for s in samples(path):
                        buf.append(s)
                        if len(buf) < buffer:
                            continue
                        j = rng.randrange(len(buf))
                        buf[j], buf[-1] = buf[-1], buf[j]
                        rows.append(parse(buf.pop(), size, norm, scheme))
                        if len(rows) == micro:
                            self.q.put(collate(rows))
                            rows = []
                        if self.stop:
                            return

        self.threads = [threading.Thread(target=run, args=(w,), daemon=True) for w in range(workers)]
        for t in self.threads:
            t.start()

    def next(self):
        return self.q.get()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", required=True, help="a dmoe train run folder (its config.json)")
    ap.add_argument("--shards", required=True)
    ap.add_argument("--stage", type=int, default=0, help="the recipe stage whose settings to use")
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--warmup", type=int, default=10, help="steps not timed")
    ap.add_argument("--window", type=int, default=10, help="steps per timed window")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--workers", type=int, default=None, help="decode threads (default: the recipe's)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--loader-only", action="store_true")
    a = ap.parse_args()

    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    cfg = json.load(open(os.path.join(a.run, "config.json")))
    mcfg, rec = cfg["model"], cfg["recipe"]
    data, st = rec["data"], rec["stages"][a.stage]
    micro, glob = data["micro_batch"], data["global_batch"]
    accum = glob // micro
    size = mcfg["image_size"]
    loader = Loader(a.shards, data.get("train_split", "train"), rec["skill_scheme"], size, micro,
                    a.workers or data["workers"], data["shuffle_buffer"], a.seed)
    out = {"threads": a.threads, "workers": len(loader.threads), "micro_batch": micro,
           "global_batch": glob, "image_size": size, "stage": st["name"], "torch": torch.__version__}

    def timed(step_fn):
        rates, t0, n = [], None, 0
        for step in range(a.steps):
            if step == a.warmup:
                t0, n = time.perf_counter(), 0
            n += step_fn()
            if t0 is not None and (step + 1 - a.warmup) % a.window == 0:
                t1 = time.perf_counter()
                rates.append(n / (t1 - t0))
                t0, n = t1, 0
        return rates

    if a.loader_only:
        rates = timed(lambda: sum(loader.next()["images"].shape[0] for _ in range(accum)))
    else:
        net = drivemoe_ref.DriveMoE(mcfg)
        net.train()
        params = [p for p in net.parameters() if p.requires_grad]
        opt = torch.optim.AdamW(params, lr=st["lr"]["vlm"], weight_decay=st.get("weight_decay", 0.0))
        counts = json.load(open(os.path.join(a.shards, "manifest.json")))["splits"]["train"]
        cam_alpha = drivemoe_ref.alpha_from_counts(counts["camera_ids"])
        skills = counts["skills"][rec["skill_scheme"]]
        skill_alpha = drivemoe_ref.alpha_from_counts([skills[c] for c in cfg["skill_classes"]])
        lopt = {"view_mode": st["view_mode"], "teacher_force_skill": st["teacher_force_skill"],
                "lambda_cam": st["lambda_cam"], "lambda_act": st["lambda_act"],
                "focal": st.get("loss", "focal") == "focal", "gamma": st.get("gamma", 2.0),
                "camera_alpha": cam_alpha, "skill_alpha": skill_alpha}
        fl = mcfg["flow"]
        sigma, alpha = fl["sigma"], fl["beta_alpha"]
        gen = torch.Generator().manual_seed(a.seed)
        H = mcfg["horizon"]

        def step():
            # the global batch's noise at once, each micro-batch its rows (as dmoe train)
            x0 = torch.randn(glob, H, 2, generator=gen)
            t = (1 - sigma) * (1 - torch.rand(glob, generator=gen) ** (1.0 / alpha))
            gum = None
            if st["view_mode"] == "gumbel":
                u = torch.rand(glob, 5, generator=gen).clamp(1e-10, 1 - 1e-7)
                gum = -torch.log(-torch.log(u))
            opt.zero_grad(set_to_none=True)
            n = 0
            for m in range(accum):
                b = loader.next()
                r = slice(m * micro, (m + 1) * micro)
                noise = {"x0": x0[r], "t": t[r], "gumbel": None if gum is None else gum[r]}
                o = net.loss(b, b["traj"], noise, lopt)
                (o["total"] / accum).backward()
                o["total"].item(), o["fm"].item()  # the per-step metrics dmoe train logs
                n += b["images"].shape[0]
            torch.nn.utils.clip_grad_norm_(params, st.get("clip", 1.0))
            opt.step()
            return n

        rates = timed(step)
        out["parameters"] = sum(p.numel() for p in net.parameters())
    loader.stop = True
    out["window_samples_per_s"] = rates
    out["samples_per_s"] = statistics.median(rates) if rates else math.nan
    print(json.dumps(out))
    os._exit(0)  # the decode threads may be blocked on a full queue


if __name__ == "__main__":
    main()
