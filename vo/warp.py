"""Depth-based view warping (pinhole, KITTI/OpenCV pixel convention: integer (u, v) = pixel centre)."""
from __future__ import annotations

import cv2
import numpy as np


def backproject(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """(H, W) z-depth -> (H, W, 3) points in the camera frame (x right, y down, z forward)."""
    h, w = depth.shape
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    z = depth.astype(np.float64)
    x = (u - K[0, 2]) / K[0, 0] * z
    y = (v - K[1, 2]) / K[1, 1] * z
    return np.stack([x, y, z], axis=-1)


def project(points: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(..., 3) camera-frame points -> pixel coordinates u, v and depth z."""
    z = points[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K[0, 0] * points[..., 0] / z + K[0, 2]
        v = K[1, 1] * points[..., 1] / z + K[1, 2]
    return u, v, z


def inverse_warp(src: np.ndarray, src_depth: np.ndarray, dst_depth: np.ndarray, K: np.ndarray,
                 T_src_dst: np.ndarray, depth_tol: float = 0.05):
    """Resample `src` into the view of `dst` using dst's depth and the pose of dst in src's frame.

    Returns (warped, valid): valid where the dst pixel has depth, lands inside src, and src sees the
    same surface there (relative z-test with tolerance `depth_tol`, rejecting occlusions).
    """
    pts = backproject(dst_depth, K)
    pts_src = pts @ T_src_dst[:3, :3].T + T_src_dst[:3, 3]
    u, v, z = project(pts_src, K)
    h, w = dst_depth.shape
    inside = (dst_depth > 0) & (z > 0) & (u >= 0) & (u <= w - 1) & (v >= 0) & (v <= h - 1)
    map_u = np.where(inside, u, -1).astype(np.float32)
    map_v = np.where(inside, v, -1).astype(np.float32)
    warped = cv2.remap(src, map_u, map_v, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
    seen = cv2.remap(src_depth.astype(np.float32), map_u, map_v, cv2.INTER_NEAREST,
                     borderMode=cv2.BORDER_CONSTANT)
    valid = inside & (seen > 0) & (np.abs(seen - z) <= depth_tol * np.maximum(z, 1e-6))
    return warped, valid
