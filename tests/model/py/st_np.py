"""Name -> array views of safetensors_np's strict reader and writer, for parity.py."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_np  # noqa: E402

_NAMES = {"<f4": "F32", "<f8": "F64", "<f2": "F16", "<i8": "I64", "<i4": "I32", "<i2": "I16", "|i1": "I8",
          "|u1": "U8", "|b1": "BOOL"}


def read(path):
    """{name: np.ndarray} (BF16 widened exactly to float32) and the metadata dict."""
    meta, entries = safetensors_np.read(path)
    return {name: arr.copy() for name, _, _, arr, _ in entries}, (meta or {})


def write(path, tensors, metadata=None):
    """tensors: {name: np.ndarray}, written with {"format": "pt"} metadata."""
    rows = []
    for name in sorted(tensors):
        a = np.array(tensors[name], order="C", copy=True)
        a = a.astype(a.dtype.newbyteorder("<")) if a.dtype.kind in "fiu" and a.dtype.itemsize > 1 else a
        rows.append((name, _NAMES[a.dtype.str], a.shape, a))
    safetensors_np.write(path, rows, {"format": "pt", **(metadata or {})})
