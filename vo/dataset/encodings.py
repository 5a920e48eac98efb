"""Per-pixel encodings of the PNG passes (see layout.ENCODINGS for the documented text).

Depth: uint16 z-depth in metres x DEPTH_SCALE (1/256 m steps, as KITTI's depth benchmark), 0 where
there is no depth (sky) or it does not fit (>= 256 m).
"""
from __future__ import annotations

import numpy as np

DEPTH_SCALE = 256.0


def encode_depth(depth: np.ndarray) -> np.ndarray:
    """Metres -> uint16 (x 256, rounded); 0 where there is no depth or it does not fit (>= 256 m)."""
    d = np.rint(depth.astype(np.float64) * DEPTH_SCALE)
    d[(depth <= 0) | (d > 65535)] = 0
    return d.astype(np.uint16)


def decode_depth(png: np.ndarray) -> np.ndarray:
    """uint16 PNG values -> metres (float32); 0 stays 0 (no depth)."""
    return png.astype(np.float32) / DEPTH_SCALE
