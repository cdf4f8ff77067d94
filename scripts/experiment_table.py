#!/usr/bin/python3
"""The table of scripts/experiment.sh: reads OUT/runs/<variant>-seed<N>.json (dmoe train summaries),
prints a markdown table shaped like the paper's plus a JSON object, and writes OUT/table.md and
OUT/results.json.

Per variant and metric: the mean over seeds and the spread (half the range: with two seeds,
|a - b| / 2). A difference between two variants "exceeds run-to-run noise" when
|mean_A - mean_B| > |a_A - b_A| + |a_B - b_B| (the sum of both seed ranges, i.e. twice the sum of
the spreads): a crude two-seed criterion, stated in the output.
"""
import argparse
import json
import os
import statistics
import sys

VARIANTS = [
    ("drivepi0", "Drive-π0"),
    ("traj_tf", "DriveMoE, trajectory-level, GT-skill TF"),
    ("traj_notf", "DriveMoE, trajectory-level, no TF"),
    ("token_tf", "DriveMoE, token-level, GT-skill TF"),
    ("token_notf", "DriveMoE, token-level, no TF"),
]
METRICS = [  # key, column, lower is better
    ("ade", "ADE", True),
    ("fde", "FDE", True),
    ("l2_1s", "L2@1s", True),
    ("l2_2s", "L2@2s", True),
    ("l2_1s_avg", "L2avg@1s", True),
    ("l2_2s_avg", "L2avg@2s", True),
    ("cam_acc", "cam acc", False),
    ("skill_acc", "skill acc", False),
    ("samples_per_s", "samples/s", False),
]
COMPARE = [("traj_tf", "drivepi0"), ("token_tf", "drivepi0"), ("traj_tf", "token_tf"),
           ("traj_tf", "traj_notf"), ("token_tf", "token_notf"), ("traj_notf", "token_notf")]


def run_metrics(path):
    s = json.load(open(path))
    last = s["stages"][-1]
    val = last.get("validation") or {}
    out = {k: val.get(k) for k, _, _ in METRICS if k != "samples_per_s"}
    # training throughput over all stages: samples / seconds
    samples = secs = 0.0
    rec = s.get("stages", [])
    cfg = json.load(open(os.path.join(s["run"], "config.json")))
    gb = cfg["recipe"]["data"]["global_batch"]
    for st in rec:
        n = st["steps"] * gb
        samples += n
        secs += n / st["samples_per_s"]
    out["samples_per_s"] = samples / secs
    out["val_fm"] = val.get("fm")
    out["ade_units"] = val.get("ade_units")
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--seeds", nargs="+", default=["1", "2"])
    ap.add_argument("--preset", default="")
    ap.add_argument("--steps", default="")
    ap.add_argument("--threads", default="0")
    ap.add_argument("--world", default="")
    a = ap.parse_args()
    res = {}
    for key, _ in VARIANTS:
        runs = {}
        for seed in a.seeds:
            p = os.path.join(a.out, "runs", "%s-seed%s.json" % (key, seed))
            if os.path.isfile(p):
                runs[seed] = run_metrics(p)
        if not runs:
            continue
        agg = {}
        for m, _, _ in METRICS + [("val_fm", "", True)]:
            vals = [r[m] for r in runs.values() if r.get(m) is not None]
            agg[m] = None if not vals else {"mean": statistics.mean(vals),
                                            "spread": (max(vals) - min(vals)) / 2, "values": vals}
        res[key] = {"seeds": runs, "aggregate": agg}

    def cell(key, m):
        v = res.get(key, {}).get("aggregate", {}).get(m)
        if v is None:
            return "—"
        if m.endswith("acc"):
            return "%.1f ± %.1f" % (100 * v["mean"], 100 * v["spread"])
        if m == "samples_per_s":
            return "%.1f ± %.1f" % (v["mean"], v["spread"])
        return "%.3f ± %.3f" % (v["mean"], v["spread"])

    units = next((r["ade_units"] for v in res.values() for r in v["seeds"].values() if r.get("ade_units")), "?")
    lines = ["| Method | " + " | ".join(c for _, c, _ in METRICS) + " |",
             "|---|" + "---|" * len(METRICS)]
    for key, label in VARIANTS:
        if key in res:
            lines.append("| %s | " % label + " | ".join(cell(key, m) for m, _, _ in METRICS) + " |")
    notes = ["",
             "Open loop on the val split (all of it), %s; mean ± half the range over seeds %s; preset %s, "
             "steps %s (Drive-π0: the same total in one stage), torch threads %s (0 = all cores). "
             "L2@t: distance at t (UniAD); L2avg@t: mean over the waypoints 0.1 s..t (VAD); cam / skill acc: "
             "router argmax vs the labels on val (%%), the skill router at the last Euler step; samples/s: training samples over the stages' wall time (the end-of-stage validation and checkpoint included)."
             % (units, "/".join(a.seeds), a.preset, a.steps, a.threads)]
    flags = []
    for x, y in COMPARE:
        if x not in res or y not in res:
            continue
        for m, col, lower in METRICS:
            ax, ay = res[x]["aggregate"].get(m), res[y]["aggregate"].get(m)
            if ax is None or ay is None or len(ax["values"]) < 2 or len(ay["values"]) < 2:
                continue
            d = ax["mean"] - ay["mean"]
            noise = 2 * (ax["spread"] + ay["spread"])
            if abs(d) > noise:
                better = (d < 0) == lower
                flags.append({"a": x, "b": y, "metric": m, "diff": d, "noise": noise,
                              "a_better": better})
    notes.append("")
    notes.append("Differences beyond run-to-run noise (|Δmean| > the sum of both seed ranges):")
    label = dict(VARIANTS)
    if flags:
        for f in flags:
            notes.append("- %s vs %s: %s %+.4g (noise %.3g), %s better" % (
                label[f["a"]], label[f["b"]], f["metric"], f["diff"], f["noise"],
                label[f["a"]] if f["a_better"] else label[f["b"]]))
    else:
        notes.append("- none: every difference is within the two seeds' spread.")
    md = "\n".join(lines + notes) + "\n"
    out = {"preset": a.preset, "steps": a.steps, "threads": a.threads, "seeds": a.seeds, "world": a.world,
           "units": units, "variants": res, "beyond_noise": flags,
           "noise_rule": "|mean_A - mean_B| > (max-min)_A + (max-min)_B over seeds"}
    open(os.path.join(a.out, "table.md"), "w").write(md)
    json.dump(out, open(os.path.join(a.out, "results.json"), "w"), indent=1)
    sys.stdout.write(md + "\n")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
