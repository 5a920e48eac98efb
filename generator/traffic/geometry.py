"""Plane geometry of the traffic model: polylines (length, normals, offsets, resampling, trimming at
junction disks), connector curves, and oriented boxes (corners, overlap)."""
from __future__ import annotations

import math

import numpy as np


def cum_length(p: np.ndarray) -> np.ndarray:
    """Arc length at each point of a polyline (0 at the first)."""
    d = np.diff(p, axis=0)
    return np.concatenate([[0.0], np.cumsum(np.hypot(d[:, 0], d[:, 1]))])


def left_normals(p: np.ndarray) -> np.ndarray:
    """Left normals per point."""
    t = np.gradient(p, axis=0)
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
    return np.column_stack([-t[:, 1], t[:, 0]])


def offset_right(p: np.ndarray, d: float) -> np.ndarray:
    """Polyline offset to the right by d."""
    return p - left_normals(p) * d


def resample(p: np.ndarray, step: float) -> np.ndarray:
    """Points at equal spacing (at most `step`) along a polyline, both ends kept."""
    s = cum_length(p)
    if s[-1] < 1e-9:
        return p[:1].copy()
    n = max(int(math.ceil(s[-1] / step)), 1)
    q = np.linspace(0, s[-1], n + 1)
    return np.column_stack([np.interp(q, s, p[:, 0]), np.interp(q, s, p[:, 1])])


def trim_to_disks(p: np.ndarray, centre_a, ra: float, centre_b, rb: float) -> np.ndarray | None:
    """The part of polyline p outside disk (centre_a, ra) at its start and (centre_b, rb) at its end."""
    q = resample(p, 0.25)
    keep = np.ones(len(q), bool)
    if ra > 0:
        da = np.linalg.norm(q - centre_a, axis=1)
        i = 0
        while i < len(q) and da[i] < ra:
            i += 1
        keep[:i] = False
    if rb > 0:
        db = np.linalg.norm(q - centre_b, axis=1)
        j = len(q) - 1
        while j >= 0 and db[j] < rb:
            j -= 1
        keep[j + 1:] = False
    q = q[keep]
    return q if len(q) >= 3 and cum_length(q)[-1] > 2.0 else None


def bezier(p0, t0, p3, t3, step=0.5) -> np.ndarray:
    d = float(np.linalg.norm(p3 - p0))
    h = 0.4 * d if d > 0.1 else 0.1
    c1, c2 = p0 + t0 * h, p3 - t3 * h
    n = max(int(d / step) * 2, 4)
    u = np.linspace(0, 1, n + 1)[:, None]
    return ((1 - u) ** 3) * p0 + 3 * ((1 - u) ** 2) * u * c1 + 3 * (1 - u) * u * u * c2 + u ** 3 * p3


def uturn_arc(p0, t0, p3, step=0.5) -> np.ndarray:
    c = 0.5 * (p0 + p3)
    r = 0.5 * float(np.linalg.norm(p3 - p0))
    a0 = math.atan2(p0[1] - c[1], p0[0] - c[0])
    # sweep through the side the car is heading to
    side = t0[0] * (p3[1] - p0[1]) - t0[1] * (p3[0] - p0[0])
    sgn = 1.0 if side > 0 else -1.0
    n = max(int(math.pi * r / step), 6)
    a = a0 + sgn * np.linspace(0, math.pi, n + 1)
    return c + r * np.column_stack([np.cos(a), np.sin(a)])


def min_dist(a: np.ndarray, b: np.ndarray) -> float:
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return float(d.min())


def box_corners(x, y, yaw, L, W) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    loc = np.array([[L / 2, W / 2], [-L / 2, W / 2], [-L / 2, -W / 2], [L / 2, -W / 2]])
    return loc @ np.array([[c, s], [-s, c]]) + [x, y]


def boxes_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test of two convex quads (4, 2)."""
    for poly in (a, b):
        for i in range(4):
            e = poly[(i + 1) % 4] - poly[i]
            n = np.array([-e[1], e[0]])
            pa, pb = a @ n, b @ n
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True
