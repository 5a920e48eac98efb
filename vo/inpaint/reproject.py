"""DynaSLAM-style temporal fill: the static pixels of the previous N frames, warped into the current
frame with their depth and the relative poses, with a z-test against occlusion.

Two steps per frame:
  1. the background depth behind the hole is unknown (the current depth map sees the actor), so the
     static points of the history are forward-projected into the current frame and z-buffered (each
     point splatted onto the 2x2 pixels around it, nearest surface wins, tiny gaps closed from their
     neighbours);
  2. with that depth, `vo.warp.inverse_warp`'s maths (on the hole's pixels only) samples each history frame (nearest frame first,
     bilinear), keeping only samples whose source pixel sees the same surface (relative depth test).
Masked pixels no history frame saw stay unknown (0 in the image, True in `unknown`).
Pixels without depth (sky, beyond the depth encoding) are treated as a far plane (`far_depth`), so
sky behind an actor is filled with a rotation-only warp.
"""
from __future__ import annotations

from collections import deque

import cv2
import numpy as np

from vo.inpaint.base import Frame, Inpainter
from vo.inpaint.classical import TeleaInpainter
from vo.warp import backproject


def _splat_depth(hist, T_w_cur: np.ndarray, K: np.ndarray, need: np.ndarray) -> np.ndarray:
    """Z-buffered depth of the history's static points in the current view, at `need` pixels."""
    h, w = need.shape
    ys, xs = np.nonzero(need)
    y0, y1, x0, x1 = ys.min() - 1, ys.max() + 2, xs.min() - 1, xs.max() + 2     # the hole's box
    zbuf = np.zeros(h * w)
    idx_all, z_all = [], []
    T_cur_w = np.linalg.inv(T_w_cur)
    for _, d, T_w_k, pts in hist:
        T = T_cur_w @ T_w_k
        pc = pts @ T[:3, :3].T.astype(np.float32) + T[:3, 3].astype(np.float32)
        z = pc[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = K[0, 0] * pc[:, 0] / z + K[0, 2]
            v = K[1, 1] * pc[:, 1] / z + K[1, 2]
        keep = (z > 1e-3) & (u > x0) & (u < x1) & (v > y0) & (v < y1)
        u, v, z = u[keep], v[keep], z[keep]
        u0, v0 = np.floor(u).astype(np.int64), np.floor(v).astype(np.int64)
        for du in (0, 1):
            for dv in (0, 1):
                uu, vv = u0 + du, v0 + dv
                inb = (uu >= 0) & (uu < w) & (vv >= 0) & (vv < h)
                lin = vv[inb] * w + uu[inb]
                sel = need.ravel()[lin]
                idx_all.append(lin[sel])
                z_all.append(z[inb][sel])
    if idx_all:
        idx, z = np.concatenate(idx_all), np.concatenate(z_all)
        if len(idx):
            order = np.lexsort((z, idx))                 # by pixel, nearest first
            idx, z = idx[order], z[order]
            first = np.r_[True, idx[1:] != idx[:-1]]
            zbuf[idx[first]] = z[first]
    zbuf = zbuf.reshape(h, w)
    # close pinholes (magnification when driving forward) from their valid neighbours
    for _ in range(2):
        gap = need & (zbuf <= 0)
        if not gap.any():
            break
        valid = (zbuf > 0).astype(np.float32)
        s = cv2.blur(zbuf.astype(np.float32), (3, 3), borderType=cv2.BORDER_CONSTANT)
        c = cv2.blur(valid, (3, 3), borderType=cv2.BORDER_CONSTANT)
        fill = gap & (c > 0.3)
        zbuf[fill] = s[fill] / c[fill]
    zbuf[~need] = 0.0
    return zbuf.astype(np.float32)


def warp_pixels(src, src_depth, ys, xs, z, K, T_src_dst, depth_tol=0.05):
    """`vo.warp.inverse_warp` restricted to the dst pixels (ys, xs) with depths z: the same maths
    (pinhole, integer pixel = centre, bilinear colour, nearest-depth relative z-test), on a subset.
    Returns (colours (n, 3), valid (n,))."""
    h, w = src_depth.shape
    x = (xs - K[0, 2]) / K[0, 0] * z
    y = (ys - K[1, 2]) / K[1, 1] * z
    pts = np.stack([x, y, z], axis=-1) @ T_src_dst[:3, :3].T + T_src_dst[:3, 3]
    zs = pts[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K[0, 0] * pts[:, 0] / zs + K[0, 2]
        v = K[1, 1] * pts[:, 1] / zs + K[1, 2]
    inside = (z > 0) & (zs > 0) & (u >= 0) & (u <= w - 1) & (v >= 0) & (v <= h - 1)
    map_u = np.where(inside, u, -1).astype(np.float32)[None]
    map_v = np.where(inside, v, -1).astype(np.float32)[None]
    col = cv2.remap(src, map_u, map_v, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)[0]
    seen = cv2.remap(src_depth.astype(np.float32), map_u, map_v, cv2.INTER_NEAREST,
                     borderMode=cv2.BORDER_CONSTANT)[0]
    valid = inside & (seen > 0) & (np.abs(seen - zs) <= depth_tol * np.maximum(zs, 1e-6))
    return col, valid


class ReprojectInpainter(Inpainter):
    name = "reproject"
    needs_geometry = True

    def __init__(self, n_frames: int = 10, depth_tol: float = 0.05, far_depth: float = 1000.0, **_):
        self.n_frames = int(n_frames)
        self.depth_tol = float(depth_tol)
        self.far_depth = float(far_depth)
        self.history: deque = deque(maxlen=max(self.n_frames, 1))

    def reset(self) -> None:
        self.history.clear()

    def _observe(self, frame: Frame, mask: np.ndarray) -> None:
        if self.n_frames <= 0:
            return
        d = frame.depth.astype(np.float32).copy()
        if self.far_depth > 0:
            d[d <= 0] = self.far_depth
        # the hole and a 1-pixel ring: bilinear samples must not mix in actor colours
        ring = cv2.dilate(mask.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
        d[ring] = 0.0
        pts = backproject(d, np.asarray(frame.K, np.float64))[d > 0].astype(np.float32)
        self.history.appendleft((frame.image.copy(), d, np.asarray(frame.pose, np.float64), pts))

    def _fill(self, holed: np.ndarray, mask: np.ndarray, frame: Frame):
        out = holed.copy()
        todo = mask.copy()
        if not self.history:
            return out, todo
        K = np.asarray(frame.K, np.float64)
        T_w_cur = np.asarray(frame.pose, np.float64)
        zest = _splat_depth(self.history, T_w_cur, K, mask)
        ys, xs = np.nonzero(todo & (zest > 0))
        z = zest[ys, xs].astype(np.float64)
        left = np.ones(len(ys), bool)
        for img_k, d_k, T_w_k, _ in self.history:          # nearest frame first
            if not left.any():
                break
            sel = np.nonzero(left)[0]
            col, valid = warp_pixels(img_k, d_k, ys[sel].astype(np.float64), xs[sel].astype(np.float64), z[sel],
                                     K, np.linalg.inv(T_w_k) @ T_w_cur, self.depth_tol)
            took = sel[valid]
            out[ys[took], xs[took]] = col[valid]
            todo[ys[took], xs[took]] = False
            left[took] = False
        return out, todo


class ReprojectThen(Inpainter):
    """Reprojection first, then `fallback` for the masked pixels it left unknown."""

    needs_geometry = True

    def __init__(self, fallback: Inpainter, **kwargs):
        self.reproject = ReprojectInpainter(**kwargs)
        self.fallback = fallback

    def reset(self) -> None:
        self.reproject.reset()
        self.fallback.reset()

    def __call__(self, frame: Frame):
        r = self.reproject(frame)
        if not r.unknown.any():
            return r
        f2 = Frame(r.image, r.unknown, frame.depth, frame.pose, frame.K, frame.index)
        r2 = self.fallback(f2)
        r2.info["reprojected_share"] = float(1 - r.unknown.sum() / max(frame.mask.sum(), 1))
        return r2


class ReprojectTeleaInpainter(ReprojectThen):
    name = "reproject+telea"

    def __init__(self, radius: float = 3.0, **kwargs):
        super().__init__(TeleaInpainter(radius=radius), **kwargs)
