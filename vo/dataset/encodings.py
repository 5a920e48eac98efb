"""Per-pixel encodings of the PNG passes (see layout.ENCODINGS for the documented text).

Depth: uint16 z-depth in metres x DEPTH_SCALE (1/256 m steps, as KITTI's depth benchmark), 0 where
there is no depth (sky) or it does not fit (>= 256 m). Optical flow and disparity: the KITTI 2015 flow
and disparity PNGs (below).
"""
from __future__ import annotations

import numpy as np

DEPTH_SCALE = 256.0
DEPTH_MAX_M = 65535.5 / DEPTH_SCALE   # encode_depth writes 0 (no depth) at and beyond this (255.998 m)


def encode_depth(depth: np.ndarray) -> np.ndarray:
    """Metres -> uint16 (x 256, rounded); 0 where there is no depth or it does not fit (>= 256 m)."""
    d = np.rint(depth.astype(np.float64) * DEPTH_SCALE)
    d[(depth <= 0) | (d > 65535)] = 0
    return d.astype(np.uint16)


def decode_depth(png: np.ndarray) -> np.ndarray:
    """uint16 PNG values -> metres (float32); 0 stays 0 (no depth)."""
    return png.astype(np.float32) / DEPTH_SCALE


# KITTI 2015 optical flow PNG (devkit_scene_flow io_flow.h / flow_write.m): 16-bit, 3 channels, in file
# order R = u*64 + 2^15, G = v*64 + 2^15, B = valid (1/0; readers take any B > 0 as valid). OpenCV
# reads and writes B, G, R, so the array OpenCV sees is (valid, v, u).
FLOW_SCALE = 64.0
FLOW_OFFSET = 2 ** 15
FLOW_MIN_PX = -FLOW_OFFSET / FLOW_SCALE                 # -512 px
FLOW_MAX_PX = (65535 - FLOW_OFFSET) / FLOW_SCALE       # 511.984375 px
# KITTI disparity PNG (io_disp.h / disp_write.m): uint16 d*256, 0 = invalid.
DISPARITY_SCALE = 256.0
DISPARITY_MAX_PX = 65535 / DISPARITY_SCALE             # 255.996 px


def encode_flow(u: np.ndarray, v: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Flow in px and its validity -> the (H, W, 3) uint16 array for cv2.imwrite/imencode (B, G, R =
    valid, v, u: the KITTI file order R = u, G = v, B = valid); u, v rounded to 1/64 px, clamped."""
    valid = np.asarray(valid)
    out = np.empty(valid.shape + (3,), np.uint16)
    out[..., 0] = valid > 0
    out[..., 1] = _flow_code(v)
    out[..., 2] = _flow_code(u)
    return out


def _flow_code(f: np.ndarray) -> np.ndarray:
    f = np.asarray(f)
    f = f if f.dtype == np.float32 else f.astype(np.float64)   # float32: f*64 and the rounding are exact
    code = np.rint(f * f.dtype.type(FLOW_SCALE))
    code += FLOW_OFFSET
    return np.clip(code, 0, 65535, out=code)


def decode_flow(png: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The (H, W, 3) uint16 array of cv2.imread(path, cv2.IMREAD_UNCHANGED) -> u, v (float32 px), valid
    (bool). (PIL reads these files as 8-bit RGB: use OpenCV.)"""
    if png.ndim != 3 or png.shape[2] != 3 or png.dtype != np.uint16:
        raise ValueError(f"a KITTI flow PNG is uint16 with 3 channels, got {png.dtype} {png.shape}")
    u = (png[..., 2].astype(np.float32) - FLOW_OFFSET) / FLOW_SCALE
    v = (png[..., 1].astype(np.float32) - FLOW_OFFSET) / FLOW_SCALE
    return u, v, png[..., 0] > 0


def encode_disparity(d: np.ndarray) -> np.ndarray:
    """Disparity in px -> uint16 d*256 (rounded); 0 where d <= 0 (none) or it does not fit
    (> DISPARITY_MAX_PX); a valid d that rounds to 0 is stored as 1 (as the KITTI devkit does)."""
    q = np.rint(d.astype(np.float64) * DISPARITY_SCALE)
    out = np.maximum(q, 1)
    out[(d <= 0) | ~np.isfinite(d) | (q > 65535)] = 0
    return out.astype(np.uint16)


def decode_disparity(png: np.ndarray) -> np.ndarray:
    """uint16 PNG values -> disparity in px (float32); 0 stays 0 (invalid)."""
    return png.astype(np.float32) / DISPARITY_SCALE
