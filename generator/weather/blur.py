"""Motion blur from the camera's own motion over the exposure, by depth-based reprojection.

For sub-exposure times tau in [-T/2, T/2] the camera moves by v tau and turns by w tau (from the poses);
a pixel q with depth sees, at tau, the point it sees at 0 displaced by the flow f_tau(q); the blurred image is
the mean over tau of J(q - f_tau(q)) (backward warping, linear light). Sky pixels (no depth) move with the
rotation only. Other cars' own motion is not blurred.
"""
from __future__ import annotations

import cv2
import numpy as np

from vo.se3 import so3_exp_single


def _flow(depth, K, v, w, tau):
    h, wd = depth.shape
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    x = (np.arange(wd, dtype=np.float32)[None, :] - np.float32(cx)) / np.float32(fx)
    y = (np.arange(h, dtype=np.float32)[:, None] - np.float32(cy)) / np.float32(fy)
    R = so3_exp_single(np.asarray(w) * tau).astype(np.float32)   # camera(tau) axes in camera(0)
    Rt = R.T
    c = (np.asarray(v) * tau).astype(np.float32)
    valid = depth > 0
    inv_z = np.where(valid, 1.0 / np.where(valid, depth, 1.0), 0.0).astype(np.float32)
    # X_tau = R^T (X - c) with X = (x, y, 1) z; divide by z: R^T ((x, y, 1) - c / z)
    px = x - c[0] * inv_z
    py = y - c[1] * inv_z
    pz = 1.0 - c[2] * inv_z
    X = Rt[0, 0] * px + Rt[0, 1] * py + Rt[0, 2] * pz
    Y = Rt[1, 0] * px + Rt[1, 1] * py + Rt[1, 2] * pz
    Z = Rt[2, 0] * px + Rt[2, 1] * py + Rt[2, 2] * pz
    Z = np.maximum(Z, 1e-3)
    u = fx * X / Z + cx
    vv = fy * Y / Z + cy
    return (u - np.arange(wd)[None, :]).astype(np.float32), (vv - np.arange(h)[:, None]).astype(np.float32)


def motion_blur(lin: np.ndarray, depth: np.ndarray, K: np.ndarray, v: np.ndarray, w: np.ndarray,
                exposure_s: float, max_samples: int = 24) -> tuple[np.ndarray, float]:
    """Blurred float32 linear image and the largest blur length (px) over the frame."""
    if exposure_s <= 0:
        return lin, 0.0
    fu1, fv1 = _flow(depth, K, v, w, exposure_s / 2)
    fu0, fv0 = _flow(depth, K, v, w, -exposure_s / 2)
    length = float(np.sqrt((fu1 - fu0) ** 2 + (fv1 - fv0) ** 2).max())
    n = int(np.clip(np.ceil(length), 1, max_samples))
    if n <= 1:
        return lin, length
    h, wd = depth.shape
    gu = np.arange(wd, dtype=np.float32)[None, :]
    gv = np.arange(h, dtype=np.float32)[:, None]
    acc = np.zeros_like(lin)
    for i in range(n):
        tau = exposure_s * ((i + 0.5) / n - 0.5)
        fu, fv = _flow(depth, K, v, w, tau)
        acc += cv2.remap(lin, gu - fu, gv - fv, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    acc /= np.float32(n)
    return acc, length
