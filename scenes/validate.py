"""Geometric checks of a built world's route: is it on the road, clear of obstacles, smooth?

Used by the tests; cheap enough (a raster of the route's surroundings) to run on every world.
"""
from __future__ import annotations

import cv2
import numpy as np
from scipy.spatial import cKDTree

from scenes.world import CITYSCAPES_TRAIN_IDS as ID
from scenes.world import World

OBSTACLES = (ID["building"], ID["wall"], ID["fence"], ID["pole"], ID["traffic_light"], ID["traffic_sign"],
             ID["vegetation"], ID["car"], ID["truck"], ID["bus"])


def route_points(world: World, closed_wrap: bool = False) -> np.ndarray:
    p = world.route.points
    if closed_wrap and world.route.closed:
        p = np.concatenate([p, p[:1]])
    return p


def turning_radius(points: np.ndarray, closed: bool, base_m: float = 3.0) -> np.ndarray:
    """Radius of the circle through points `base_m` before and after each point (metres)."""
    step = np.median(np.linalg.norm(np.diff(points, axis=0), axis=1))
    k = max(1, int(round(base_m / step)))
    if closed:
        a, b, c = np.roll(points, k, axis=0), points, np.roll(points, -k, axis=0)
    else:
        a, b, c = points[:-2 * k], points[k:-k], points[2 * k:]
    ab = np.linalg.norm(b - a, axis=1)
    bc = np.linalg.norm(c - b, axis=1)
    ca = np.linalg.norm(a - c, axis=1)
    u, v = b - a, c - a
    area2 = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    return ab * bc * ca / np.maximum(2 * area2, 1e-12)


def route_clearance(world: World, res_m: float = 0.25, margin_m: float = 25.0, max_z: float = 2.2) -> dict:
    """Rasterise (top view) the asphalt and every obstacle below `max_z` near the route.

    Returns min over route points of: `road_m` (distance to the edge of the drivable asphalt: curbs
    and sidewalks cut it), `obstacle_m` (distance to the nearest obstacle)."""
    pts = world.route.points
    lo = pts.min(axis=0) - margin_m
    hi = pts.max(axis=0) + margin_m
    shape = tuple(np.ceil((hi - lo) / res_m).astype(int)[::-1] + 1)
    road = np.zeros(shape, np.uint8)
    obst = np.zeros(shape, np.uint8)
    tree = cKDTree(pts[:: max(1, len(pts) // 4000)])

    def px(xy):
        return np.round((xy - lo) / res_m * 16).astype(np.int32)   # 4 fractional bits

    raised_tris = []
    for g in world.meshes:
        v = g.vertices.astype(np.float64)
        tri = v[g.faces]
        cen = tri.mean(axis=1)[:, :2]
        ext = np.linalg.norm(tri[:, :, :2] - cen[:, None, :], axis=2).max(axis=1)
        near = tree.query(cen, distance_upper_bound=margin_m + 1e4)[0] - ext < margin_m
        sem = g.semantic[g.faces[:, 0]]
        low = np.abs(tri[:, :, 2]).max(axis=1) < 0.05
        if g.name == "asphalt":
            for t in tri[near & low]:
                cv2.fillConvexPoly(road, px(t[:, :2]), 1, cv2.LINE_8, 4)
        # raised walkable surfaces (sidewalks, curbs, lots) are not road, even over asphalt
        raised = near & np.isin(sem, (ID["sidewalk"], ID["terrain"])) & (tri[:, :, 2].max(axis=1) > 0.05) & (
            tri[:, :, 2].min(axis=1) < max_z)
        raised_tris.append(tri[raised])
        is_obst = np.isin(sem, OBSTACLES) & (tri[:, :, 2].min(axis=1) < max_z) & near
        for t in tri[is_obst]:
            cv2.fillConvexPoly(obst, px(t[:, :2]), 1, cv2.LINE_8, 4)
    for t in np.concatenate(raised_tris) if raised_tris else []:
        cv2.fillConvexPoly(road, px(t[:, :2]), 0, cv2.LINE_8, 4)
    road[0, :] = road[-1, :] = 0
    road[:, 0] = road[:, -1] = 0
    d_road = cv2.distanceTransform(road, cv2.DIST_L2, 5) * res_m
    d_obst = cv2.distanceTransform((1 - obst).astype(np.uint8), cv2.DIST_L2, 5) * res_m
    ij = np.round((pts - lo) / res_m).astype(int)
    return {"road_m": float(d_road[ij[:, 1], ij[:, 0]].min()),
            "obstacle_m": float(d_obst[ij[:, 1], ij[:, 0]].min())}


def self_approach(points: np.ndarray, closed: bool, min_gap_m: float = 30.0) -> float:
    """Smallest distance between two route points more than `min_gap_m` apart along the route."""
    step = np.median(np.linalg.norm(np.diff(points, axis=0), axis=1))
    p = points[:: max(1, int(1.0 / step))]
    n = len(p)
    s = np.arange(n) * max(step, 1.0)
    tree = cKDTree(p)
    pairs = tree.query_pairs(r=min_gap_m / 2, output_type="ndarray")
    if len(pairs) == 0:
        return np.inf
    along = np.abs(s[pairs[:, 0]] - s[pairs[:, 1]])
    if closed:
        along = np.minimum(along, s[-1] + s[1] - along)
    far = along > min_gap_m
    if not far.any():
        return np.inf
    d = np.linalg.norm(p[pairs[far, 0]] - p[pairs[far, 1]], axis=1)
    return float(d.min())
