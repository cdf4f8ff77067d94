"""safetensors with numpy + json + struct only (no safetensors package), for
the C++ tests in tests/model (training-reference.md §1 layout, §7 recipe).

  safetensors_np.py values OUT
      a file of known values (F32, F16, BF16 via u16 bits, I64, I32, U8, BOOL,
      rank 0, empty), its tensors in name order and its header NOT padded, so
      that the C++ reader sees another writer's layout.
  safetensors_np.py dump FILE
      reads FILE strictly, checks the reference writer's layout and prints
      {"__metadata__": {...}, "tensors": [{"name", "dtype", "shape", "values"}]}
      in file order (BF16 and F16 widened to float, exactly).
  safetensors_np.py paligemma OUT LAYOUT DTYPE SHARDS
      a tiny checkpoint with the real tensor names of LAYOUT (hf-v4, hf-v452,
      hf-v56, openpi, lerobot): see tiny_names(). SHARDS > 1 writes
      OUT-0000i-of-0000N.safetensors files and OUT (an index.json).
      Tensor values: pattern(name, numel), exact in BF16.
"""
import json
import struct
import sys

import numpy as np

NP_DTYPES = {
    "F64": "<f8", "F32": "<f4", "F16": "<f2", "I64": "<i8", "I32": "<i4", "I16": "<i2",
    "I8": "i1", "U8": "u1", "BOOL": "?", "BF16": "<u2",
}
# Writer order: the reference's dtype enum, in increasing alignment.
ALIGN_ORDER = ["BOOL", "U8", "I8", "I16", "U16", "F16", "BF16", "I32", "U32", "F32", "C64", "F64", "I64", "U64"]


def bf16_bits(values):
    """float32 values (exact in bf16) -> their upper 16 bits."""
    bits = np.asarray(values, dtype="<f4").view("<u4")
    assert np.all(bits & 0xFFFF == 0), "value not exact in bf16"
    return (bits >> 16).astype("<u2")


def write(path, tensors, metadata=None, pad=True):
    """tensors: list of (name, dtype, shape, numpy array of the stored type)."""
    header = {}
    if metadata is not None:
        header["__metadata__"] = metadata
    blobs, offset = [], 0
    for name, dtype, shape, arr in tensors:
        raw = np.ascontiguousarray(arr).astype(NP_DTYPES[dtype]).tobytes()
        header[name] = {"dtype": dtype, "shape": list(shape), "data_offsets": [offset, offset + len(raw)]}
        blobs.append(raw)
        offset += len(raw)
    text = json.dumps(header, separators=(",", ":")).encode()
    if pad:
        text += b" " * ((8 - len(text) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for b in blobs:
            f.write(b)


def read(path, check_writer_layout=False):
    with open(path, "rb") as f:
        buf = bytearray(f.read())
    (n,) = struct.unpack_from("<Q", buf, 0)
    assert n <= 100_000_000 and 8 + n <= len(buf), "bad header length"
    text = bytes(buf[8:8 + n]).decode("utf-8")
    assert text.startswith("{"), "header must start with {"
    header = json.loads(text, object_pairs_hook=_no_duplicates)
    meta = header.pop("__metadata__", None)
    entries = sorted(header.items(), key=lambda kv: kv[1]["data_offsets"])
    at = 0
    out = []
    for name, e in entries:
        assert set(e) == {"dtype", "shape", "data_offsets"}, name
        begin, end = e["data_offsets"]
        assert begin == at and end >= begin, "offsets of " + name
        dt = np.dtype(NP_DTYPES[e["dtype"]])
        numel = int(np.prod(e["shape"], dtype=np.int64))
        assert end - begin == numel * dt.itemsize, "size of " + name
        arr = np.frombuffer(buf, dtype=dt, count=numel, offset=8 + n + begin).reshape(e["shape"])
        if e["dtype"] == "BF16":
            arr = (arr.astype("<u4") << 16).view("<f4")
        out.append((name, e["dtype"], e["shape"], arr, begin))
        at = end
    assert 8 + n + at == len(buf), "file size"
    if check_writer_layout:
        assert n % 8 == 0, "header not padded to 8"
        assert text.startswith('{"__metadata__":{"format":"pt"'), "metadata not first"
        names = [name for name, *_ in out]
        want = sorted(names, key=lambda k: (-ALIGN_ORDER.index(header[k]["dtype"]), k))
        assert names == want, "not in the reference writer's order"
        for name, dtype, shape, arr, begin in out:
            assert begin % np.dtype(NP_DTYPES[dtype]).itemsize == 0, "misaligned " + name
    return meta, out


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    assert len(keys) == len(set(keys)), "duplicate key"
    return dict(pairs)


def values(out):
    f32 = np.array([[-1.5, 0.0, 0.25], [3.5, 1e-3, 65504.0]], dtype="<f4")
    f16 = np.array([1.0, -2.5, 0.1, 65504.0, 2.0 ** -24], dtype="<f2")
    bf16 = bf16_bits([[1.0, -3.140625], [0.0078125, 256.0]])
    i64 = np.array([-(2 ** 40), 0, 2 ** 62 + 1], dtype="<i8")
    i32 = np.array([-7, 2 ** 31 - 1], dtype="<i4")
    u8 = np.array([0, 7, 255], dtype="u1")
    bools = np.array([True, False, False, True])
    tensors = [
        ("bf16", "BF16", [2, 2], bf16),
        ("bool", "BOOL", [4], bools),
        ("empty", "F32", [0, 3], np.zeros((0, 3), dtype="<f4")),
        ("f16", "F16", [5], f16),
        ("f32", "F32", [2, 3], f32),
        ("i32", "I32", [2], i32),
        ("i64", "I64", [3], i64),
        ("scalar", "F32", [], np.array(42.0, dtype="<f4")),
        ("u8", "U8", [3], u8),
    ]
    write(out, tensors, metadata={"format": "pt", "note": "written by numpy"}, pad=False)


def dump(path):
    meta, out = read(path, check_writer_layout=True)
    res = {"__metadata__": meta, "tensors": []}
    for name, dtype, shape, arr, _ in out:
        flat = arr.reshape(-1)
        vals = [bool(v) for v in flat] if dtype == "BOOL" else [v.item() for v in flat]
        res["tensors"].append({"name": name, "dtype": dtype, "shape": shape, "values": vals})
    print(json.dumps(res))


# ---- tiny PaliGemma / pi0 checkpoints ---------------------------------------
# Shapes: SigLIP width 8, patch 2, 4 positions, mlp 16, 1 layer; Gemma width 16,
# 2 layers, heads 2 x head_dim 8, kv 1, mlp 32, vocab 10; pi0 expert width 8,
# mlp 12, 2 layers.
V, P, NPOS, VMLP, VD = 8, 2, 4, 16, 1
W, D, Q, KV, MLP, VOCAB = 16, 2, 16, 8, 32, 10
A, AMLP = 8, 12


def siglip(prefix):
    t = [(prefix + "embeddings.patch_embedding.weight", [V, 3, P, P]),
         (prefix + "embeddings.patch_embedding.bias", [V]),
         (prefix + "embeddings.position_embedding.weight", [NPOS, V])]
    for i in range(VD):
        L = f"{prefix}encoder.layers.{i}."
        for p in ("q", "k", "v", "out"):
            t += [(L + f"self_attn.{p}_proj.weight", [V, V]), (L + f"self_attn.{p}_proj.bias", [V])]
        for ln in ("layer_norm1", "layer_norm2"):
            t += [(L + ln + ".weight", [V]), (L + ln + ".bias", [V])]
        t += [(L + "mlp.fc1.weight", [VMLP, V]), (L + "mlp.fc1.bias", [VMLP]),
              (L + "mlp.fc2.weight", [V, VMLP]), (L + "mlp.fc2.bias", [V])]
    t += [(prefix + "post_layernorm.weight", [V]), (prefix + "post_layernorm.bias", [V])]
    return t


def gemma(prefix, width, mlp, with_embed):
    t = [(prefix + "embed_tokens.weight", [VOCAB, width])] if with_embed else []
    for i in range(D):
        L = f"{prefix}layers.{i}."
        t += [(L + "self_attn.q_proj.weight", [Q, width]), (L + "self_attn.k_proj.weight", [KV, width]),
              (L + "self_attn.v_proj.weight", [KV, width]), (L + "self_attn.o_proj.weight", [width, Q]),
              (L + "mlp.gate_proj.weight", [mlp, width]), (L + "mlp.up_proj.weight", [mlp, width]),
              (L + "mlp.down_proj.weight", [width, mlp]),
              (L + "input_layernorm.weight", [width]), (L + "post_attention_layernorm.weight", [width])]
    return t + [(prefix + "norm.weight", [width])]


def tiny_names(layout):
    if layout == "hf-v4":
        return (siglip("vision_tower.vision_model.") + [("multi_modal_projector.linear.weight", [W, V]),
                ("multi_modal_projector.linear.bias", [W])] + gemma("language_model.model.", W, MLP, True)
                + [("language_model.lm_head.weight", [VOCAB, W])])
    if layout in ("hf-v452", "hf-v56"):
        vt = "model.vision_tower.vision_model." if layout == "hf-v452" else "model.vision_tower."
        return (siglip(vt) + [("model.multi_modal_projector.linear.weight", [W, V]),
                ("model.multi_modal_projector.linear.bias", [W])] + gemma("model.language_model.", W, MLP, True)
                + [("lm_head.weight", [VOCAB, W])])
    if layout in ("openpi", "lerobot"):
        top = "model." if layout == "lerobot" else ""
        pg = top + "paligemma_with_expert.paligemma.model."
        ex = top + "paligemma_with_expert.gemma_expert.model."
        return (siglip(pg + "vision_tower.vision_model.") + [(pg + "multi_modal_projector.linear.weight", [W, V]),
                (pg + "multi_modal_projector.linear.bias", [W])] + gemma(pg + "language_model.", W, MLP, True)
                + [(top + "paligemma_with_expert.paligemma.lm_head.weight", [VOCAB, W])]
                + gemma(ex, A, AMLP, False)
                + [(top + "state_proj.weight", [A, 32]), (top + "state_proj.bias", [A]),
                   (top + "action_in_proj.weight", [A, 32]), (top + "action_in_proj.bias", [A]),
                   (top + "action_time_mlp_in.weight", [A, 2 * A]), (top + "action_time_mlp_in.bias", [A]),
                   (top + "action_time_mlp_out.weight", [A, A]), (top + "action_time_mlp_out.bias", [A]),
                   (top + "action_out_proj.weight", [32, A]), (top + "action_out_proj.bias", [32])])
    raise SystemExit("unknown layout " + layout)


def pattern(name, numel):
    """Multiples of 1/8 in [-3.75, 3.75]: exact in BF16, F16 and F32."""
    k = sum(name.encode()) % 13
    i = np.arange(numel, dtype=np.int64)
    return (((i * 7 + k * 3) % 61) - 30).astype("<f4") / 8


def paligemma(out, layout, dtype, shards):
    items = []
    for name, shape in tiny_names(layout):
        vals = pattern(name, int(np.prod(shape, dtype=np.int64))).reshape(shape)
        items.append((name, dtype, shape, bf16_bits(vals) if dtype == "BF16" else vals))
    if shards == 1:
        write(out, items, metadata={"format": "pt"})
        return
    weight_map = {}
    base = out
    for suffix in (".index.json", ".safetensors"):
        base = base[:-len(suffix)] if base.endswith(suffix) else base
    for s in range(shards):
        fname = f"{base.rsplit('/', 1)[-1]}-{s + 1:05d}-of-{shards:05d}.safetensors"
        part = items[s::shards]
        write(base.rsplit("/", 1)[0] + "/" + fname if "/" in base else fname, part, metadata={"format": "pt"})
        for name, *_ in part:
            weight_map[name] = fname
    with open(out, "w") as f:
        json.dump({"metadata": {"total_size": 0}, "weight_map": weight_map}, f, indent=2)


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "values":
        values(sys.argv[2])
    elif cmd == "dump":
        dump(sys.argv[2])
    elif cmd == "paligemma":
        paligemma(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]))
    else:
        raise SystemExit("unknown command " + cmd)
