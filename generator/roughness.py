"""Rough roads: a height map of the road surface for MuJoCo (a heightfield the tyres roll over).

`--road-roughness 0..100` scales three layers, all drawn from `stream(seed, "road")` (so roughness
never moves the town, the route, the traffic or the weather):
- long undulation (wavelength ~8-15 m), up to +-2.5 cm at 100;
- short texture / patched asphalt (wavelength ~0.6-1.5 m), up to +-0.8 cm;
- potholes (round, up to 7 cm deep, 0.3-0.8 m radius) and transverse bumps (5 cm, 0.5 m long).
The suspension turns this into chassis, and so camera, pitch/roll/heave ("vibration").
Only the physics sees the surface: the rendered road mesh stays flat (the camera moves with the
car body exactly as the physics says; the surface under it is not displaced in the images).
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from generator.simulation import GroundSpec
from scenes.rng import stream

CELL_M = 0.2
MARGIN_M = 40.0
MAX_CELLS = 4_000_000


def _noise(rng, shape, cell_m, wavelength_m):
    ny = max(int(round(shape[0] * cell_m / wavelength_m)) + 2, 3)
    nx = max(int(round(shape[1] * cell_m / wavelength_m)) + 2, 3)
    coarse = rng.standard_normal((ny, nx)).astype(np.float32)
    fine = cv2.resize(coarse, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)
    return fine / max(float(np.std(fine)), 1e-6)


def road_ground(world, roughness: float, seed: int):
    """The MuJoCo ground for a world: a plane at 0 roughness, else a heightfield over the route."""
    if roughness <= 0:
        return None
    r = float(roughness) / 100.0
    rng = stream(seed, "road")
    pts = np.asarray(world.route.points, np.float64)
    lo, hi = pts.min(axis=0) - MARGIN_M, pts.max(axis=0) + MARGIN_M
    cell = CELL_M
    while ((hi - lo) / cell).prod() > MAX_CELLS:
        cell *= 1.25
    ncol = int(math.ceil((hi[0] - lo[0]) / cell)) + 1
    nrow = int(math.ceil((hi[1] - lo[1]) / cell)) + 1
    shape = (nrow, ncol)
    h = 0.025 * r * _noise(rng, shape, cell, 11.0) / 2.0
    h += 0.008 * r * _noise(rng, shape, cell, 1.0) / 2.0
    yy, xx = np.mgrid[0:nrow, 0:ncol]
    xw = lo[0] + xx * cell
    yw = lo[1] + yy * cell
    # potholes and bumps near the route (where the tyres go): per 100 m of route at 100 %
    length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
    n_holes = int(round(r * length / 100.0 * 6))
    n_bumps = int(round(r * length / 100.0 * 0.6))
    idx = rng.integers(0, len(pts), n_holes + n_bumps)
    lat = rng.uniform(-1.6, 1.6, n_holes + n_bumps)
    for k, i in enumerate(idx):
        j = min(i + 1, len(pts) - 1)
        t = pts[j] - pts[max(j - 1, 0)]
        t = t / max(np.linalg.norm(t), 1e-9)
        nrm = np.array([-t[1], t[0]])
        c = pts[i] + nrm * lat[k]
        if k < n_holes:
            rad = rng.uniform(0.3, 0.8)
            depth = rng.uniform(0.02, 0.07) * min(1.0, 0.3 + r)
            box = _window(c, rad + cell, lo, cell, shape)
            if box is None:
                continue
            (r0, r1, c0, c1) = box
            d = np.hypot(xw[r0:r1, c0:c1] - c[0], yw[r0:r1, c0:c1] - c[1])
            h[r0:r1, c0:c1] -= depth * np.clip(1.0 - (d / rad) ** 4, 0, None)
        else:
            rng.uniform()  # keep the draw count per bump fixed
            box = _window(c, 4.0, lo, cell, shape)
            if box is None:
                continue
            (r0, r1, c0, c1) = box
            rel_x, rel_y = xw[r0:r1, c0:c1] - pts[i][0], yw[r0:r1, c0:c1] - pts[i][1]
            along = rel_x * t[0] + rel_y * t[1]
            across = np.abs(-rel_x * t[1] + rel_y * t[0])
            bump = 0.05 * r * np.clip(np.cos(np.pi * along / 0.5), 0, None) * (np.abs(along) < 0.25) * (across < 3.5)
            h[r0:r1, c0:c1] += bump
    info = {"roughness": float(roughness), "cell_m": float(cell), "grid": [int(nrow), int(ncol)],
            "extent_m": [float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])], "potholes": n_holes,
            "bumps": n_bumps, "height_std_m": float(np.std(h)), "rendered": "physics only (road mesh flat)"}
    half = ((ncol - 1) * cell / 2.0, (nrow - 1) * cell / 2.0)
    centre = (lo[0] + half[0], lo[1] + half[1])
    return GroundSpec(kind="hfield", friction=1.0, heights=h.astype(np.float64), centre_xy=centre,
                      half_size_xy=half, info=info)


def _window(c, rad, lo, cell, shape):
    c0 = int((c[0] - rad - lo[0]) / cell)
    c1 = int((c[0] + rad - lo[0]) / cell) + 2
    r0 = int((c[1] - rad - lo[1]) / cell)
    r1 = int((c[1] + rad - lo[1]) / cell) + 2
    r0, c0 = max(r0, 0), max(c0, 0)
    r1, c1 = min(r1, shape[0]), min(c1, shape[1])
    if r1 <= r0 or c1 <= c0:
        return None
    return r0, r1, c0, c1
