"""safetensors read/write with numpy + json + struct only (training-reference.md §1, §7)."""
import json
import struct

import numpy as np

_DTYPES = {"F32": "<f4", "F64": "<f8", "F16": "<f2", "I64": "<i8", "I32": "<i4", "I16": "<i2",
           "I8": "i1", "U8": "u1", "BOOL": "?"}
_NAMES = {np.dtype(v).str if v != "?" else "|b1": k for k, v in _DTYPES.items()}


def read(path):
    """{name: np.ndarray} (BF16 widened exactly to float32) and the metadata dict."""
    with open(path, "rb") as f:
        buf = bytearray(f.read())
    (n,) = struct.unpack("<Q", buf[:8])
    header = json.loads(bytes(buf[8:8 + n]).decode("utf-8"))
    meta = header.pop("__metadata__", {})
    out = {}
    for name, e in header.items():
        b, end = e["data_offsets"]
        shape = e["shape"]
        count = int(np.prod(shape)) if shape else 1
        if e["dtype"] == "BF16":
            u = np.frombuffer(buf, dtype="<u2", count=count, offset=8 + n + b).astype(np.uint32)
            a = (u << 16).view(np.float32)
        else:
            a = np.frombuffer(buf, dtype=_DTYPES[e["dtype"]], count=count, offset=8 + n + b)
        out[name] = a.reshape(shape).copy()
    return out, meta


def write(path, tensors, metadata=None):
    """tensors: {name: np.ndarray}; little-endian, packed, header padded to 8."""
    header = {"__metadata__": {"format": "pt", **(metadata or {})}}
    blobs, off = [], 0
    for name in sorted(tensors):
        a = np.array(tensors[name], order="C", copy=True)
        if a.dtype == np.bool_:
            dt = "BOOL"
        else:
            a = a.astype(a.dtype.newbyteorder("<"))
            dt = _NAMES[a.dtype.str]
        raw = a.tobytes()
        header[name] = {"dtype": dt, "shape": list(a.shape), "data_offsets": [off, off + len(raw)]}
        blobs.append(raw)
        off += len(raw)
    h = json.dumps(header, separators=(",", ":")).encode("utf-8")
    h += b" " * (-len(h) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(h)))
        f.write(h)
        for raw in blobs:
            f.write(raw)
