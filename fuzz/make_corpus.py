#!/usr/bin/python3
"""Writes the seed corpora fuzz/corpus/<target>/ (fuzz/README.md).

Seeds come from ../shared/fixtures (cut down to at most 64 KB), the repository's
own configs, and small files generated here with Python's standard library and
numpy (npy, npz, pickles, tar, safetensors). Deterministic: a rerun writes the
same bytes. Debian python3 + python3-numpy (scripts/setup.sh). Usage: fuzz/make_corpus.py [--fixtures DIR]
"""
import argparse, io, json, math, os, pickle, shutil, struct, sys, tarfile, zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
MAX_SEED = 64 * 1024


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fixtures", default=str(ROOT.parent / "shared" / "fixtures"))
    ap.add_argument("--out", default=str(ROOT / "fuzz" / "corpus"))
    a = ap.parse_args()
    fx = Path(a.fixtures)
    out = Path(a.out)
    b2d = fx / "bench2drive"
    labels_fx = fx / "drivemoe-camera-labels"

    def put(target, name, data):
        if isinstance(data, str):
            data = data.encode()
        if len(data) > MAX_SEED:
            sys.exit(f"make_corpus: {target}/{name} is {len(data)} bytes (> {MAX_SEED})")
        d = out / target
        d.mkdir(parents=True, exist_ok=True)
        (d / name).write_bytes(data)

    def copy(target, path, name=None):
        put(target, name or Path(path).name, Path(path).read_bytes())

    # Generated seeds are rewritten; kept crash inputs (crash-*, regress-*) stay.
    if out.exists():
        for d in out.iterdir():
            for f in d.iterdir():
                if not f.name.startswith("regress-"):
                    f.unlink()

    # ---- json: fixtures and the lenient extras (NaN, Infinity, escapes, depth)
    copy("json", b2d / "Thinklab-SJTU_Bench2Drive/docs/bench2drive_mini_10.json")
    copy("json", b2d / "Thinklab-SJTU_Bench2DriveZoo/data/splits/bench2drive_base_train_val_split.json")
    copy("json", b2d / "carla_garage_pdm_lite_b2d_traj/Bench2Drive/pdm_lite_b2d_traj/merged_ability.json")
    copy("json", labels_fx / "Accident_Town03_Route101_Weather23.json")
    put("json", "python.json", '{"brake": NaN, "x": Infinity, "y": -Infinity, "n": null, "t": true, '
        '"f": false, "i": -9223372036854775808, "big": 1e308, "e": -0.5E-3, "s": "a\\"b\\\\\\u00e9\\ud83d\\ude00\\n"}')
    put("json", "nested.json", "[" * 40 + "{}" + "]" * 40)
    put("json", "empty.json", "{}")

    # ---- yaml / recipe: the repository's configs
    for p in [ROOT / "rules/config/rules_v1.yaml", ROOT / "audit/config/audit_v1.yaml",
              ROOT / "train/configs/model/tiny.yaml"]:
        copy("yaml", p)
    put("yaml", "set.yaml", "version: 1\nname: x\nstages:\n  - name: stage1\n    lr: {vlm: 1e-4, action: 2}\n"
        "  - name: stage2\n#set stages.stage2.lr.vlm=1e-6\n#set stages.0.name=first\n#set a.b=[x, y]\n"
        "#set c={k: v}\nlist: [a, b, 'c']\nflag: TRUE\nnull_value: ~\nanchor: &x 3\nalias: *x\n")
    for p in [ROOT / "train/configs/drivemoe.yaml", ROOT / "train/configs/drivepi0.yaml"]:
        copy("recipe", p)
    for p in sorted((ROOT / "train/configs/ablations").glob("*.yaml"))[:4]:
        copy("recipe", p, "ablation_" + p.name)
    drivemoe = (ROOT / "train/configs/drivemoe.yaml").read_text()
    put("recipe", "sets.yaml", drivemoe + "\n#set preset=small\n#set stages.stage2.lr.vlm=1e-6\n"
        "#set model.num_layers=2\n#set data.micro_batch=4\n")
    put("recipe", "base.yaml", "version: 1\nbase: base.yaml\nname: loop\nset: [seed=1]\n")

    # ---- route_xml: the dev10 routes, a few of the 220, the weather presets
    copy("route_xml", b2d / "Thinklab-SJTU_Bench2Drive/leaderboard/data/drivetransformer_bench2drive_dev10.xml")
    copy("route_xml", b2d / "Thinklab-SJTU_Bench2Drive/leaderboard/data/weather.xml")
    for f in ["bench2drive220.xml", "bench2drive_0.0.4_val.xml"]:
        text = (b2d / "Thinklab-SJTU_Bench2Drive/leaderboard/data" / f).read_text()
        head, _, rest = text.partition("<route ")
        routes = rest.split("<route ")[:3]
        cut = head + "".join("<route " + r for r in routes)
        cut = cut[: cut.rfind("</route>") + len("</route>")] + "\n</routes>\n"
        put("route_xml", "first3_" + f, cut)

    # ---- result_file: per-route files and cut-down checkpoints / merged.json
    for p in sorted((b2d / "lloitesa013_bench2drive-failure-taxonomy/results").rglob("*.json")):
        copy("result_file", p, p.parent.name + "_" + p.name)
    pdm = b2d / "carla_garage_pdm_lite_b2d_traj/Bench2Drive/pdm_lite_b2d_traj"
    for f in ["eval_bench2drive220_0.json", "merged.json"]:
        d = json.loads((pdm / f).read_text())
        d["_checkpoint"]["records"] = d["_checkpoint"]["records"][:4]
        put("result_file", "first4_" + f, json.dumps(d, indent=4))
    copy("result_file", pdm / "merged_ability.json")

    # ---- anno_frame: the real frame with its box list cut down
    frame = json.loads((b2d / "KimMinwoo1214_Bench2Drive_dataset_manage/Scenario/"
                        "Accident_Town03_Route24816_Weather25/00093.json").read_text())
    boxes = frame.get("bounding_boxes", [])
    kinds = {}
    for b in boxes:  # the first box of each class
        kinds.setdefault(b.get("class"), b)
    frame["bounding_boxes"] = list(kinds.values())
    put("anno_frame", "00093.json", json.dumps(frame, indent=4))

    # ---- labels: camera-label fixtures and generated label/list files
    for p in sorted(labels_fx.glob("*.json"))[:6]:
        copy("labels", p)
    put("labels", "multi.json", json.dumps({"0": ["Merging", "Traffic_Signs"], "1": [], "2": ["Lane_Change"]}, indent=4))
    put("labels", "single.json", json.dumps({str(i): "CAM_FRONT_LEFT" if i % 3 else "CAM_BACK" for i in range(5)}, indent=4))

    # ---- npy: the dtypes and versions numpy writes
    def npy(arr, version=None):
        b = io.BytesIO()
        if version:
            np.lib.format.write_array(b, arr, version=version, allow_pickle=True)
        else:
            np.save(b, arr, allow_pickle=True)
        return b.getvalue()
    put("npy", "f4.npy", npy(np.arange(12, dtype="<f4").reshape(3, 4)))
    put("npy", "f8_fortran.npy", npy(np.asfortranarray(np.arange(6, dtype="<f8").reshape(2, 3))))
    put("npy", "i8.npy", npy(np.array([-1, 0, 2**62], dtype="<i8")))
    put("npy", "u1.npy", npy(np.arange(8, dtype="|u1")))
    put("npy", "b1.npy", npy(np.array([True, False])))
    put("npy", "be_f4.npy", npy(np.array([1.5, -2], dtype=">f4")))
    put("npy", "scalar.npy", npy(np.float32(3.0)))
    put("npy", "empty.npy", npy(np.zeros((0, 3), dtype="<f4")))
    put("npy", "v2.npy", npy(np.arange(4, dtype="<i4"), version=(2, 0)))
    put("npy", "v3.npy", npy(np.arange(4, dtype="<u2"), version=(3, 0)))
    put("npy", "object.npy", npy(np.array([(1, {"a": 1.5})], dtype=object)))

    # ---- pickle / hd_map / zip: a small town in the real map structure
    town = small_town()
    arr = np.array(list(town.items()), dtype=object)
    for proto in (2, 3, 4, 5):
        put("pickle", f"town_p{proto}.pkl", pickle.dumps(arr, protocol=proto))
    put("pickle", "scalars.pkl", pickle.dumps((None, True, 1, -(2**40), 2**63 - 1, 1.5, "s", b"b", [1], {2: 3}), 2))
    put("pickle", "numeric_array.pkl", pickle.dumps(np.arange(6, dtype="<f8").reshape(2, 3), 3))
    put("pickle", "memo.pkl", pickle.dumps([town[1][-1][0]["Points"]] * 3, 4))
    npz = io.BytesIO()
    np.savez_compressed(npz, arr=arr)
    put("hd_map", "Town01_HD_map.npz", npz.getvalue())
    put("zip", "Town01_HD_map.npz", npz.getvalue())
    stored = io.BytesIO()
    np.savez(stored, arr=arr, f=np.arange(3, dtype="<f4"))
    put("hd_map", "stored.npz", stored.getvalue())
    put("zip", "stored.npz", stored.getvalue())
    z = io.BytesIO()
    with zipfile.ZipFile(z, "w", zipfile.ZIP_DEFLATED) as zf:
        info = zipfile.ZipInfo("a.txt", date_time=(2024, 1, 1, 0, 0, 0))
        zf.writestr(info, "hello " * 50)
        info = zipfile.ZipInfo("dir/b.bin", date_time=(2024, 1, 1, 0, 0, 0))
        zf.writestr(info, bytes(range(256)), compress_type=zipfile.ZIP_STORED)
    put("zip", "plain.zip", z.getvalue())

    # ---- tar: a WebDataset shard with small members
    t = io.BytesIO()
    with tarfile.open(fileobj=t, mode="w", format=tarfile.USTAR_FORMAT) as tf:
        for key in ("clip_00000", "clip_00001"):
            for ext, data in ((".meta.json", b'{"frame": 0}'), (".traj.npy", npy(np.zeros((2, 2), "<f4"))),
                              (".cam.jpg", b"\xff\xd8\xff\xd9")):
                ti = tarfile.TarInfo(key + ext)
                ti.size, ti.mtime, ti.mode = len(data), 0, 0o644
                tf.addfile(ti, io.BytesIO(data))
        ti = tarfile.TarInfo("d" * 90 + "/" + "n" * 60)  # ustar prefix
        ti.size, ti.mtime = 1, 0
        tf.addfile(ti, io.BytesIO(b"x"))
    put("tar", "shard.tar", t.getvalue())
    g = io.BytesIO()
    with tarfile.open(fileobj=g, mode="w", format=tarfile.GNU_FORMAT) as tf:
        ti = tarfile.TarInfo("dir")
        ti.type, ti.mtime = tarfile.DIRTYPE, 0
        tf.addfile(ti)
        ti = tarfile.TarInfo("dir/a.txt")
        ti.size, ti.mtime = 3, 0
        tf.addfile(ti, io.BytesIO(b"abc"))
    put("tar", "gnu_dir.tar", g.getvalue())

    # ---- safetensors: the reference writer's layout, and an index
    put("safetensors", "model.safetensors", safetensors({
        "a.weight": ("F32", [2, 3], struct.pack("<6f", *range(6))),
        "b.bias": ("BF16", [4], b"\x80\x3f" * 4),
        "c": ("I64", [1], struct.pack("<q", -5)),
        "d": ("BOOL", [0], b""),
    }, {"format": "pt"}))
    put("safetensors", "empty.safetensors", safetensors({}, None))
    put("safetensors", "model.safetensors.index.json", json.dumps(
        {"metadata": {"total_size": 24}, "weight_map": {"a.weight": "model-00001-of-00002.safetensors",
                                                       "c": "model-00002-of-00002.safetensors"}}))


def safetensors(tensors, metadata):
    header, data = {}, b""
    if metadata is not None:
        header["__metadata__"] = metadata
    for name, (dtype, shape, raw) in tensors.items():
        header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [len(data), len(data) + len(raw)]}
        data += raw
    h = json.dumps(header, separators=(",", ":")).encode()
    h += b" " * (-len(h) % 8)
    return struct.pack("<Q", len(h)) + h + data


def small_town():
    """Two roads in the HD-map structure of bench2drive-format.md §4, points every 5 m."""
    def line(x0, y0, x1, y1, flag=True, junction=False):
        n = max(1, int(round(math.hypot(x1 - x0, y1 - y0) / 5.0)))
        yaw = math.degrees(math.atan2(y1 - y0, x1 - x0))
        pts = []
        for i in range(n + 1):
            t = i / n
            p = ((x0 + t * (x1 - x0), y0 + t * (y1 - y0), 0.0), (0.0, 0.0, yaw))
            pts.append(p + (junction,) if flag else p)
        return pts

    def center(points, topology, ttype, left=(None, None), right=(None, None)):
        return {"Points": points, "Type": "Center", "Color": "White", "Topology": list(topology),
                "TopologyType": ttype, "Left": left, "Right": right}

    def marking(points, type_, color):
        return {"Points": points, "Type": type_, "Color": color, "Topology": []}

    return {
        1: {
            -1: [center(line(0, 1.75, 30, 1.75), [(2, -1)], "EnterJunction", left=(1, 1)),
                 marking(line(0, 0, 30, 0, flag=False), "Broken", "White"),
                 marking(line(0, 3.5, 30, 3.5, flag=False), "Solid", "Yellow")],
            1: [center(line(30, -1.75, 0, -1.75), [], "Normal", left=(1, -1))],
            "Trigger_Volumes": [{"Points": [[25.0, 0.0, 0.0], [25.0, 3.5, 0.0], [29.0, 3.5, 0.0]],
                                 "Type": "StopSign", "ParentActor_Location": [27.0, 5.0, 0.0]}],
        },
        2: {
            -1: [center(line(30, 1.75, 40, 1.75, junction=True), [], "Junction")],
            "TriggerVolumes": [{"Points": [[30, 0, 0], [30, 3.5, 0]], "Type": "TrafficLight",
                                "ParentActor_Location": [31.0, -2.0, 5.0]}],
        },
    }


if __name__ == "__main__":
    main()
