"""Helpers of the free-form roads (suburb, highway): clearance from the roads, footprints of placed
objects, interrupted sidewalks, and houses, trees, lights and parked cars along a road."""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from scenes import objects as ob
from scenes.layouts.common import curb_wall
from scenes.mesh import MeshBuilder, arc_length, polyline_normals, resample, strip
from scenes.world import CITYSCAPES_TRAIN_IDS as ID


class Clearance:
    """Nearest-centre-line queries over every road: is a point clear of the roads' footprint?"""

    def __init__(self, lines: list[np.ndarray], half_widths: list[float]):
        pts = [resample(ln, 1.0) for ln in lines]
        self.hw = np.concatenate([np.full(len(q), h) for q, h in zip(pts, half_widths)])
        self.line_id = np.concatenate([np.full(len(q), i) for i, q in enumerate(pts)])
        self.pts = np.concatenate(pts)
        self.tree = cKDTree(self.pts)

    def margin(self, xy: np.ndarray, exclude: int | None = None) -> np.ndarray:
        """Distance from each point to the nearest road edge (negative inside a road)."""
        xy = np.atleast_2d(xy)
        k = min(16, len(self.pts))
        d, i = self.tree.query(xy, k=k)
        m = d - self.hw[i]
        if exclude is not None:
            m = np.where(self.line_id[i] == exclude, np.inf, m)
        return m.min(axis=1)


class Footprints:
    """Placed objects as circles, to avoid overlaps."""

    def __init__(self):
        self.c: list[tuple[float, float, float]] = []

    def free(self, x, y, r) -> bool:
        if not self.c:
            return True
        a = np.array(self.c)
        return bool(np.all(np.hypot(a[:, 0] - x, a[:, 1] - y) >= a[:, 2] + r))

    def add(self, x, y, r):
        self.c.append((float(x), float(y), float(r)))


def sidewalks(mb: MeshBuilder, line, w, sw, ch, clear: Clearance, own: int, closed=False, extra_cut=0.5):
    """Sidewalks (with curbs) on both sides of a road, interrupted where other roads join."""
    if sw <= 0:
        return
    line = resample(line, 1.5, closed=closed)
    if closed:
        line = np.concatenate([line, line[:1]])
    n = polyline_normals(line, closed)
    for side in (1, -1):
        mid = line + n * side * (w + sw / 2)
        ok = clear.margin(mid, exclude=own) > extra_cut + sw / 2
        # runs of consecutive ok points
        idx = np.flatnonzero(ok)
        if len(idx) < 2:
            continue
        breaks = np.flatnonzero(np.diff(idx) > 1)
        starts = np.concatenate([[0], breaks + 1])
        ends = np.concatenate([breaks, [len(idx) - 1]])
        for a, b in zip(starts, ends):
            seg = line[idx[a]: idx[b] + 1]
            if len(seg) < 2:
                continue
            if side > 0:
                strip(mb, "concrete", seg, w, w + sw, ch, ch, (1.0, 1.0, 1.0), ID["sidewalk"])
                edge = seg + polyline_normals(seg) * w
                curb_wall(mb, edge, 0.0, ch, (0.92, 0.92, 0.9), closed=False, outward_left=False)
            else:
                strip(mb, "concrete", seg, -w - sw, -w, ch, ch, (1.0, 1.0, 1.0), ID["sidewalk"])
                edge = seg - polyline_normals(seg) * w
                curb_wall(mb, edge, 0.0, ch, (0.92, 0.92, 0.9), closed=False, outward_left=True)


def _frontage(line, closed, step_fn, rng):
    """Positions (s, point, tangent) along a polyline at random steps."""
    line = resample(line, 1.0, closed=closed)
    if closed:
        line = np.concatenate([line, line[:1]])
    s = arc_length(line)
    t = np.gradient(line, axis=0)
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-9)
    pos = step_fn() * rng.uniform(0, 1)
    out = []
    while pos < s[-1]:
        k = min(int(np.searchsorted(s, pos)), len(line) - 1)
        out.append((pos, line[k], t[k]))
        pos += step_fn()
    return out


def houses_along(mb, rng, ids, p, line, closed, clear: Clearance, fps: Footprints, w, own, z0=0.0):
    """Houses facing the road on both sides, with front-yard trees."""
    bs, r, tr = p["buildings"], p["road"], p["trees"]
    sw = r["sidewalk_width_m"]
    n = 0
    for side in (1, -1):
        for _, c, t in _frontage(line, closed, lambda: rng.uniform(17.0, 26.0), rng):
            if rng.random() > bs["frontage_fill"]:
                continue
            nrm = np.array([-t[1], t[0]]) * side
            bw = rng.uniform(bs["min_width_m"], bs["max_width_m"])
            depth = rng.uniform(bs["min_depth_m"], bs["max_depth_m"])
            off = w + sw + bs["setback_m"] * rng.uniform(0.8, 1.25)
            front_c = c + nrm * off
            centre = front_c + nrm * depth / 2
            rad = 0.5 * np.hypot(bw, depth) + 1.0
            corners = np.array([front_c - t * bw / 2, front_c + t * bw / 2,
                                front_c + t * bw / 2 + nrm * depth, front_c - t * bw / 2 + nrm * depth])
            if clear.margin(np.vstack([corners, centre]), None).min() < sw + 1.5:
                continue
            if not fps.free(centre[0], centre[1], rad):
                continue
            fps.add(centre[0], centre[1], rad)
            # the building extends to the left of a->b: walk so that left = away from the road
            a, b = (front_c - t * bw / 2, front_c + t * bw / 2) if side > 0 else (front_c + t * bw / 2,
                                                                                  front_c - t * bw / 2)
            h = rng.uniform(bs["min_height_m"], bs["max_height_m"])
            ob.building(mb, rng, a, b, depth, h, bs["style"], ids(), z0=z0)
            n += 1
            # trees in the yard, beside and behind the house
            for _ in range(int(rng.integers(1, 4))):
                if tr["spacing_m"] <= 0 or rng.random() > tr["probability"]:
                    continue
                along = rng.choice([-1, 1]) * (bw / 2 + rng.uniform(2.5, 5.0))
                back = rng.uniform(-2.0, depth + 8.0)
                q = front_c + t * along + nrm * back
                if clear.margin(q[None], None)[0] > sw + 2.5 and fps.free(q[0], q[1], 1.2):
                    fps.add(q[0], q[1], 1.2)
                    ob.tree(mb, rng, q[0], q[1], 0.0, rng.uniform(tr["min_height_m"], tr["max_height_m"]), ids())
    return n


def street_trees_lights(mb, rng, ids, p, line, closed, clear, fps, w, own):
    r, tr = p["road"], p["trees"]
    sw = r["sidewalk_width_m"]
    spacing = p["street_lights"]["spacing_m"]
    if spacing > 0:
        for k, (_, c, t) in enumerate(_frontage(line, closed, lambda: spacing, rng)):
            side = 1 if k % 2 == 0 else -1
            nrm = np.array([-t[1], t[0]]) * side
            q = c + nrm * (w + max(0.5, min(0.7, sw / 2)))
            if clear.margin(q[None], own)[0] > 2.0 and fps.free(q[0], q[1], 0.5):
                fps.add(q[0], q[1], 0.5)
                ob.street_light(mb, q[0], q[1], float(np.arctan2(-nrm[1], -nrm[0])), ids())
    if tr["spacing_m"] > 0:
        for _, c, t in _frontage(line, closed, lambda: tr["spacing_m"] * rng.uniform(0.8, 1.3), rng):
            for side in (1, -1):
                if rng.random() > tr["probability"] * 0.6:
                    continue
                nrm = np.array([-t[1], t[0]]) * side
                q = c + nrm * (w + sw + rng.uniform(0.8, 2.0))
                if clear.margin(q[None], None)[0] > sw + 0.6 and fps.free(q[0], q[1], 1.5):
                    fps.add(q[0], q[1], 1.5)
                    ob.tree(mb, rng, q[0], q[1], 0.0 if sw <= 0 else -0.03,
                            rng.uniform(tr["min_height_m"], tr["max_height_m"]), ids())


def parked_along(mb, rng, ids, cars: ob.ParkedCars, p, line, closed, clear, own, carriage):
    pl = p["road"]["parking_lane_m"]
    dens = p["parked_cars"]["density"]
    if pl < 1.8 or dens <= 0:
        return 0
    line = resample(line, 0.5, closed=closed)
    if closed:
        line = np.concatenate([line, line[:1]])
    s = arc_length(line)
    n = 0
    nrm = polyline_normals(line)
    for side in (1, -1):                   # +1: left of the line's direction
        pos = rng.uniform(0, 8)
        end = s[-1] - (14.0 if closed else 6.0)     # a loop's last car must not reach its first
        while pos < end:
            if rng.random() < dens:
                k = min(int(np.searchsorted(s, pos + 2.4)), len(line) - 1)
                c = line[k] + nrm[k] * side * (carriage + pl / 2)
                tng = np.array([nrm[k][1], -nrm[k][0]])
                yaw = float(np.arctan2(tng[1], tng[0])) + (np.pi if side > 0 else 0.0)
                if clear.margin(c[None], own)[0] > 8.0:
                    L = cars.add(mb, rng, c[0], c[1], yaw, ids())
                    n += 1
                    pos += L + rng.uniform(1.0, 4.0)
                    continue
            pos += rng.uniform(6.0, 20.0)
    return n
