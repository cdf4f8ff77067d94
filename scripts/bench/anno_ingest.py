#!/usr/bin/python3
"""Times what Bench2Drive users do per anno frame: json.load(gzip.open(path)).

Usage: anno_ingest.py FRAME.json.gz [--seconds S] [--json]
Stdlib only (Debian's /usr/bin/python3). Prints the per-frame time in
microseconds: median and min over repeated runs (each run loads the frame
`inner` times), or one JSON object with --json.
"""
import argparse
import gzip
import json
import statistics
import sys
import time


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("path")
    ap.add_argument("--seconds", type=float, default=3.0, help="total time budget (default 3)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()

    def load():
        with gzip.open(args.path, "rb") as f:
            return json.load(f)

    frame = load()  # warm up (imports, page cache) and sanity check
    if not isinstance(frame, dict) or "bounding_boxes" not in frame:
        print(f"{args.path}: not an anno frame", file=sys.stderr)
        return 65

    # Calibrate `inner` so that one run takes ~50 ms.
    inner = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(inner):
            load()
        dt = time.perf_counter() - t0
        if dt > 0.05 or inner >= 1 << 16:
            break
        inner *= 2

    runs = []
    deadline = time.perf_counter() + args.seconds
    while time.perf_counter() < deadline or len(runs) < 5:
        t0 = time.perf_counter()
        for _ in range(inner):
            load()
        runs.append((time.perf_counter() - t0) / inner * 1e6)

    result = {
        "python": sys.version.split()[0],
        "path": args.path,
        "frames_per_run": inner,
        "runs": len(runs),
        "median_us": statistics.median(runs),
        "min_us": min(runs),
    }
    if args.json:
        print(json.dumps(result))
    else:
        print(f"python json.load(gzip.open(p)): median {result['median_us']:.1f} us/frame, "
              f"min {result['min_us']:.1f} us ({len(runs)} runs x {inner} frames, Python {result['python']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
