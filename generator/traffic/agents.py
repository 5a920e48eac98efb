"""A traffic actor (`Mover`: a vehicle or a pedestrian on a run of lane-network segments) and the
look-ups along its path."""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from generator.traffic.geometry import cum_length
from generator.traffic.lanes import LaneNetwork

U_STEP = 0.25     # paths are also kept resampled at this spacing (fast look-ups)


@dataclass
class Mover:
    aid: int
    kind: str                  # car, van, truck, bicycle, person
    L: float
    W: float
    v_des: float
    segs: deque
    s: float                   # along segs[0]
    v: float = 0.0
    lateral: float = 0.0       # pedestrians keep right of their path centre
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    held: list = field(default_factory=list)   # [(zone, movement, seg idx)]
    stopped_s: float = 0.0
    pass_peds_until: float = -1.0              # a pedestrian stuck behind another one passes it

    @property
    def ped(self) -> bool:
        return self.kind == "person"


def path_of(net: LaneNetwork, segs) -> tuple[np.ndarray, np.ndarray, list, np.ndarray]:
    """The concatenated polyline of a run of segments: (points, arc length at each, start of each
    segment along it, the polyline resampled at U_STEP), cached on the network."""
    cache = net.path_cache
    key = tuple(segs)
    hit = cache.get(key)
    if hit is not None:
        return hit
    if len(cache) > 20000:
        cache.clear()
    pts, starts = [], []
    base = 0.0
    for k, si in enumerate(segs):
        sg = net.segs[si]
        starts.append(base)
        pts.append(sg.pts if k == 0 else sg.pts[1:])
        base += sg.length
    p = np.concatenate(pts)
    cs = cum_length(p)
    q = np.arange(0.0, cs[-1] + 1e-9, U_STEP)
    U = np.column_stack([np.interp(q, cs, p[:, 0]), np.interp(q, cs, p[:, 1])])
    out = (p, cs, starts, U)
    cache[key] = out
    return out


def point_at(U, s) -> tuple[float, float]:
    """The point at arc length s along a path resampled at U_STEP (clamped to its ends)."""
    f = min(max(s / U_STEP, 0.0), len(U) - 1.0)
    i = min(int(f), len(U) - 2) if len(U) > 1 else 0
    if len(U) == 1:
        return float(U[0, 0]), float(U[0, 1])
    t = f - i
    return float(U[i, 0] + (U[i + 1, 0] - U[i, 0]) * t), float(U[i, 1] + (U[i + 1, 1] - U[i, 1]) * t)
