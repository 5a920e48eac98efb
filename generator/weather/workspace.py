"""Reusable scratch buffers: a frame's intermediates (5 MB each at 1241x376) are allocated once per
sequence instead of once per frame (fresh allocations cost page faults that rival the arithmetic).
Only intermediates live here; every function's result that leaves the weather code is a new array."""
from __future__ import annotations

import numpy as np


class Workspace:
    def __init__(self):
        self._bufs: dict = {}

    def __call__(self, name: str, shape, dtype=np.float32) -> np.ndarray:
        key = (name, tuple(shape), np.dtype(dtype).str)
        buf = self._bufs.get(key)
        if buf is None:
            buf = self._bufs[key] = np.empty(shape, dtype)
        return buf


def scratch(ws, name, shape, dtype=np.float32):
    """A workspace buffer, or None (let OpenCV allocate) without a workspace."""
    return None if ws is None else ws(name, shape, dtype)
