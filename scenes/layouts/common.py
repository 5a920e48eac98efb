"""What every layout uses: instance ids, the ego's route from a lane centre line, flat surfaces and
curbs, and road markings."""
from __future__ import annotations

import numpy as np

from scenes.mesh import MeshBuilder, arc_length, cross2, polyline_normals, resample
from scenes.world import CITYSCAPES_TRAIN_IDS as ID
from scenes.world import Route

ROUTE_STEP_M = 0.5


class InstanceIds:
    """Instance ids for things (1, 2, ...)."""

    def __init__(self):
        self.next = 1

    def __call__(self) -> int:
        i = self.next
        self.next += 1
        if i > 65535:
            raise RuntimeError("more than 65535 object instances")
        return i


# --- route helpers --------------------------------------------------------------------------------
def fillet_path(corners: np.ndarray, radii, closed: bool, step: float = 0.25) -> np.ndarray:
    """A polyline through `corners` whose corners are replaced by circular arcs of `radii`."""
    corners = np.asarray(corners, np.float64)
    k = len(corners)
    pts = []
    idx = range(k) if closed else range(1, k - 1)
    if not closed:
        pts.append(corners[0])
    for i in idx:
        p = corners[i]
        a = corners[i - 1]
        b = corners[(i + 1) % k]
        t1 = (p - a) / np.linalg.norm(p - a)
        t2 = (b - p) / np.linalg.norm(b - p)
        cos = np.clip(np.dot(t1, t2), -1, 1)
        theta = np.arccos(cos)
        if theta < 1e-6:
            pts.append(p)
            continue
        R = radii[i]
        dt = R * np.tan(theta / 2)
        s = p - t1 * dt
        turn = np.sign(cross2(t1, t2))     # +1 left
        nrm = np.array([-t1[1], t1[0]]) * turn
        c = s + nrm * R
        a0 = np.arctan2(s[1] - c[1], s[0] - c[0])
        n = max(2, int(np.ceil(R * theta / step)))
        ang = a0 + turn * np.linspace(0, theta, n + 1)
        pts.extend(np.column_stack([c[0] + R * np.cos(ang), c[1] + R * np.sin(ang)]))
    if not closed:
        pts.append(corners[-1])
    return np.array(pts)


def offset_corners(poly: np.ndarray, d: float, closed: bool = True) -> np.ndarray:
    """Offset a polygon with right-angle (or any) corners by d to the right of travel."""
    poly = np.asarray(poly, np.float64)
    k = len(poly)
    out = []
    for i in range(k):
        if not closed and i == 0:
            t = poly[1] - poly[0]
            t /= np.linalg.norm(t)
            out.append(poly[0] + d * np.array([t[1], -t[0]]))
            continue
        if not closed and i == k - 1:
            t = poly[-1] - poly[-2]
            t /= np.linalg.norm(t)
            out.append(poly[-1] + d * np.array([t[1], -t[0]]))
            continue
        t1 = poly[i] - poly[i - 1]
        t2 = poly[(i + 1) % k] - poly[i]
        t1, t2 = t1 / np.linalg.norm(t1), t2 / np.linalg.norm(t2)
        r1 = np.array([t1[1], -t1[0]])
        r2 = np.array([t2[1], -t2[0]])
        m = r1 + r2
        m /= np.linalg.norm(m)
        out.append(poly[i] + m * d / max(np.dot(m, r1), 1e-6))
    return np.array(out)


def make_route(line: np.ndarray, speed: float | np.ndarray, closed: bool) -> Route:
    pts = resample(line, ROUTE_STEP_M, closed=closed)
    sp = np.broadcast_to(np.asarray(speed, np.float64), (len(pts),)).copy()
    return Route(points=pts, speed_limit_mps=sp, closed=closed)


def route_length(route: Route) -> float:
    p = route.points
    if route.closed:
        p = np.concatenate([p, p[:1]])
    return float(arc_length(p)[-1])


# --- shared geometry --------------------------------------------------------------------------------
def rounded_rect(x0, y0, x1, y1, r, n=6):
    """Counter-clockwise contour with rounded corners; the same point count for any r."""
    r = max(min(r, (x1 - x0) / 2 - 1e-3, (y1 - y0) / 2 - 1e-3), 0.05)
    centres = [(x1 - r, y0 + r, -np.pi / 2), (x1 - r, y1 - r, 0.0), (x0 + r, y1 - r, np.pi / 2),
               (x0 + r, y0 + r, np.pi)]
    pts = []
    for cx, cy, a0 in centres:
        a = a0 + np.linspace(0, np.pi / 2, n + 1)
        pts.extend(np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)]))
    return np.array(pts)


def ring_between(mb: MeshBuilder, material, outer, inner, z, tint, semantic, inst=0):
    """A flat ring between two counter-clockwise closed contours with matching points."""
    m = len(outer)
    v = np.concatenate([np.column_stack([outer, np.full(m, z)]), np.column_stack([inner, np.full(m, z)])])
    i = np.arange(m)
    j = (i + 1) % m
    faces = np.concatenate([np.column_stack([i, j, m + j]), np.column_stack([i, m + j, m + i])])
    mb.add(material, v, faces, v[:, :2], tint, semantic, inst)


def curb_wall(mb: MeshBuilder, contour, z0, z1, tint, closed=True, inst=0, outward_left=False):
    """Vertical faces along a contour (counter-clockwise: faces point outwards = to the right)."""
    c = np.asarray(contour, np.float64)
    if closed:
        c = np.concatenate([c, c[:1]])
    a, b = c[:-1], c[1:]
    if outward_left:
        a, b = b, a
    s0 = arc_length(c)[:-1]
    seg = np.linalg.norm(b - a, axis=1)
    q = np.stack([np.column_stack([a, np.full(len(a), z0)]), np.column_stack([b, np.full(len(a), z0)]),
                  np.column_stack([b, np.full(len(a), z1)]), np.column_stack([a, np.full(len(a), z1)])], axis=1)
    # right-pointing normal for a->b means the quad a,b,b_up,a_up faces right (outwards for CCW)
    uv = np.stack([np.column_stack([s0, np.zeros(len(a))]), np.column_stack([s0 + seg, np.zeros(len(a))]),
                   np.column_stack([s0 + seg, np.full(len(a), z1 - z0)]),
                   np.column_stack([s0, np.full(len(a), z1 - z0)])], axis=1)
    mb.quads("concrete", q, uv, tint, ID["sidewalk"], inst)


def fan(mb: MeshBuilder, material, contour, z, tint, semantic, inst=0):
    """A convex polygon (counter-clockwise) as a triangle fan."""
    c = np.asarray(contour, np.float64)
    m = len(c)
    v = np.column_stack([np.concatenate([c.mean(axis=0, keepdims=True), c]), np.full(m + 1, z)])
    i = np.arange(m)
    faces = np.column_stack([np.zeros(m, int), 1 + i, 1 + (i + 1) % m])
    mb.add(material, v, faces, v[:, :2], tint, semantic, inst)


def dashes(line: np.ndarray, offset: float, width: float, dash: float, gap: float, z=0.012, phase=0.0):
    """Quads (Q, 4, 3) of a dashed (or solid if gap == 0) line along a polyline at a lateral offset."""
    line = np.asarray(line, np.float64)
    s = arc_length(line)
    total = s[-1]
    if total < 0.5:
        return np.zeros((0, 4, 3))
    if gap <= 0:
        starts, ends = np.array([0.0]), np.array([total])
    else:
        starts = np.arange(phase, total, dash + gap)
        ends = np.minimum(starts + dash, total)
        keep = ends - starts > 0.3
        starts, ends = starts[keep], ends[keep]
    n = polyline_normals(line)
    quads = []
    for a, b in zip(starts, ends):
        ts = np.linspace(a, b, max(2, int(np.ceil((b - a) / 2.0)) + 1))
        px = np.interp(ts, s, line[:, 0])
        py = np.interp(ts, s, line[:, 1])
        nx = np.interp(ts, s, n[:, 0])
        ny = np.interp(ts, s, n[:, 1])
        nn = np.column_stack([nx, ny])
        nn /= np.linalg.norm(nn, axis=1, keepdims=True)
        c = np.column_stack([px, py]) + nn * offset
        lo = c - nn * width / 2
        hi = c + nn * width / 2
        for k in range(len(ts) - 1):
            quads.append([[*lo[k], z], [*lo[k + 1], z], [*hi[k + 1], z], [*hi[k], z]])
    return np.array(quads).reshape(-1, 4, 3)


def paint_quads(mb: MeshBuilder, quads, tint=(1.0, 1.0, 1.0)):
    quads = np.asarray(quads, np.float64).reshape(-1, 4, 3)
    if len(quads):
        mb.quads("paint", quads, quads[:, :, :2], tint, ID["road"], 0)


def lane_markings(mb: MeshBuilder, p, line: np.ndarray):
    """Centre / lane / edge lines along one road centre line (both directions)."""
    r, mk = p["road"], p["markings"]
    lanes, lw = r["lanes_per_direction"], r["lane_width_m"]
    med = r["median_m"] / 2 if p["layout"] == "highway" else 0.0     # medians: highways only
    q = []
    style = {"dashed": (3.0, 6.0), "solid": (1.0, 0.0)}
    if mk["centre_line"] != "none" and med == 0:
        d, g = style[mk["centre_line"]]
        if lanes > 1 and mk["centre_line"] == "solid":
            q.append(dashes(line, 0.12, 0.12, d, g))
            q.append(dashes(line, -0.12, 0.12, d, g))
        else:
            q.append(dashes(line, 0.0, 0.13, d, g))
    if mk["lane_lines"] != "none" and lanes > 1:
        d, g = (4.0, 8.0) if mk["lane_lines"] == "dashed" else (1.0, 0.0)
        if r["speed_limit_mps"] > 20:
            d, g = (6.0, 12.0) if mk["lane_lines"] == "dashed" else (1.0, 0.0)
        for k in range(1, lanes):
            off = med + k * lw
            q.append(dashes(line, off, 0.15, d, g))
            q.append(dashes(line, -off, 0.15, d, g))
    if mk["edge_lines"]:
        off = med + lanes * lw - 0.1
        q.append(dashes(line, off, 0.2, 1.0, 0.0))
        q.append(dashes(line, -off, 0.2, 1.0, 0.0))
        if med > 0:
            q.append(dashes(line, med + 0.15, 0.15, 1.0, 0.0))
            q.append(dashes(line, -med - 0.15, 0.15, 1.0, 0.0))
    if q:
        paint_quads(mb, np.concatenate(q))
