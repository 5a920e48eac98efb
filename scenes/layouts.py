"""Town layouts: the road network, its geometry and furniture, and the ego route.

Each layout function has the signature
    layout(p, rng, obj_rng, route_rng, mb, min_route_length_m) -> (RoadGraph, Route, info)
where `p` is a resolved preset, `rng` draws the layout (block sizes, curves), `obj_rng` the objects
(buildings, trees, cars) and `route_rng` the route. `info` carries what `surroundings` needs.
"""
from __future__ import annotations

import numpy as np

from scenes import objects as ob
from scenes.mesh import MeshBuilder, arc_length, cross2, polyline_normals, resample, strip
from scenes.world import CITYSCAPES_TRAIN_IDS as ID
from scenes.world import RoadEdge, RoadGraph, Route

ROUTE_STEP_M = 0.5


class _Ids:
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


def _make_route(line: np.ndarray, speed: float | np.ndarray, closed: bool) -> Route:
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


# --- grid (town) ------------------------------------------------------------------------------------
def grid(p, rng, obj_rng, route_rng, mb: MeshBuilder, min_len: float):
    b, r = p["blocks"], p["road"]
    ids = _Ids()
    lanes, lw = r["lanes_per_direction"], r["lane_width_m"]
    carriage = lanes * lw
    w = carriage + r["parking_lane_m"]          # centre line to curb
    sw = r["sidewalk_width_m"]
    ch = r["curb_height_m"]
    rc = r["corner_radius_m"]
    nx, ny = b["x"], b["y"]
    # the town keeps the preset's size: a loop is lapped, so it need not be min_len long (it is when
    # the town allows, see _grid_route)
    sx = np.round(rng.uniform(b["min_size_m"], b["max_size_m"], nx), 1)
    sy = np.round(rng.uniform(b["min_size_m"], b["max_size_m"], ny), 1)
    xs = np.concatenate([[0.0], np.cumsum(sx)])
    ys = np.concatenate([[0.0], np.cumsum(sy)])
    xs -= np.round(xs[-1] / 2, 1)
    ys -= np.round(ys[-1] / 2, 1)
    E = b["outer_m"]
    xe = np.concatenate([[xs[0] - E], xs, [xs[-1] + E]])
    ye = np.concatenate([[ys[0] - E], ys, [ys[-1] + E]])

    # road graph: inner intersections and the dead ends of the stubs
    nodes, index = [], {}
    for i, x in enumerate(xe):
        for j, y in enumerate(ye):
            inner_x, inner_y = 1 <= i <= nx + 1, 1 <= j <= ny + 1
            if (inner_x and inner_y) or (inner_x and j in (0, ny + 2)) or (inner_y and i in (0, nx + 2)):
                index[(i, j)] = len(nodes)
                nodes.append((x, y))
    edges = []
    for (i, j), k in index.items():
        for di, dj in ((1, 0), (0, 1)):
            k2 = index.get((i + di, j + dj))
            if k2 is None or (di == 1 and not 1 <= j <= ny + 1) or (dj == 1 and not 1 <= i <= nx + 1):
                continue
            line = np.array([nodes[k], nodes[k2]], np.float64)
            edges.append(RoadEdge(k, k2, resample(line, 2.0), lanes, lw, r["speed_limit_mps"]))
    roads = RoadGraph(nodes=np.array(nodes, np.float64), edges=edges)

    # asphalt: one strip per grid line, over the whole extent (crossings overlap, same material)
    asphalt_tint = (1.0, 1.0, 1.0)
    for x in xs:
        quad = [[x - w, ye[0], 0], [x + w, ye[0], 0], [x + w, ye[-1], 0], [x - w, ye[-1], 0]]
        mb.quad("asphalt", quad, np.array(quad)[:, :2], asphalt_tint, ID["road"])
    for y in ys:
        quad = [[xe[0], y - w, 0], [xe[-1], y - w, 0], [xe[-1], y + w, 0], [xe[0], y + w, 0]]
        mb.quad("asphalt", quad, np.array(quad)[:, :2], asphalt_tint, ID["road"])

    # markings between intersections
    mk = p["markings"]
    s0 = 4.2 if mk["crosswalks"] else 0.8
    stops, zebra = [], []
    for lines, cross, vertical in ((xs, ye, True), (ys, xe, False)):
        for c in lines:
            for k in range(len(cross) - 1):
                a, bb = cross[k], cross[k + 1]
                a_inner = 1 <= k <= len(cross) - 2
                b_inner = 1 <= k + 1 <= len(cross) - 2
                lo = a + (w + s0 + 1.0 if a_inner else 0.0)
                hi = bb - (w + s0 + 1.0 if b_inner else 0.0)
                if hi - lo > 2:
                    seg = np.array([[c, lo], [c, hi]]) if vertical else np.array([[lo, c], [hi, c]])
                    lane_markings(mb, p, resample(seg, 20.0))
                # stop lines and crosswalks at the inner ends
                for end, inner, sgn in ((bb, b_inner, 1), (a, a_inner, -1)):
                    if not inner:
                        continue
                    # approaching `end` travelling in direction sgn; right side is -sgn*(left)
                    along0 = end - sgn * (w + s0)
                    lat = (0.15, carriage) if sgn > 0 else (-carriage, -0.15)
                    if not vertical:
                        lat = (-lat[1], -lat[0])
                    if mk["stop_lines"]:
                        stops.append(_axis_quad(vertical, c, lat, (along0 - sgn * 0.5, along0)))
                    if mk["crosswalks"]:
                        z0, z1 = end - sgn * (w + 3.7), end - sgn * (w + 0.7)
                        for o in np.arange(-w + 0.4, w - 0.4, 1.0):
                            zebra.append(_axis_quad(vertical, c, (o, o + 0.5), (z0, z1)))
    paint_quads(mb, stops)
    paint_quads(mb, zebra)

    # blocks: sidewalk ring with a curb, a lot, buildings along the streets
    bs = p["buildings"]
    n_buildings = 0
    for i in range(len(xe) - 1):
        for j in range(len(ye) - 1):
            x0, x1, y0, y1 = xe[i] + w, xe[i + 1] - w, ye[j] + w, ye[j + 1] - w
            outer = rounded_rect(x0, y0, x1, y1, rc)
            inner = rounded_rect(x0 + sw, y0 + sw, x1 - sw, y1 - sw, rc - sw)
            # asphalt up to the sharp corner: fills the intersection's corners outside the rounded curb
            quad = [[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]]
            mb.quad("asphalt", quad, np.array(quad)[:, :2], asphalt_tint, ID["road"])
            if sw > 0:
                ring_between(mb, "concrete", outer, inner, ch, (1.0, 1.0, 1.0), ID["sidewalk"])
            if ch > 0:
                curb_wall(mb, outer, 0.0, ch, (0.92, 0.92, 0.9))
            lot_grass = obj_rng.random() < 0.5
            fan(mb, "grass" if lot_grass else "concrete", inner, ch, (0.9, 0.95, 0.9) if lot_grass else (0.8, 0.8, 0.8),
                ID["terrain"] if lot_grass else ID["sidewalk"])
            # which sides face a real street (south, east, north, west): inner grid lines only
            street = [1 <= j <= ny + 1, i + 1 <= nx + 1, j + 1 <= ny + 1, i >= 1]
            n_buildings += _block_buildings(mb, obj_rng, ids, (x0 + sw, y0 + sw, x1 - sw, y1 - sw), street, bs,
                                            ch)
            _block_furniture(mb, obj_rng, ids, p, (x0, y0, x1, y1), street, w)

    # parked cars in the parking strips, street lights and signs
    n_cars = _grid_parked_cars(mb, obj_rng, ids, p, xs, ys, xe, ye, w, carriage)
    _grid_signs(mb, obj_rng, ids, p, xs, ys, w)

    # route: a loop around a set of blocks (rectangle, maybe with a corner block cut out)
    route, loop = _grid_route(p, route_rng, xs, ys, w, rc, carriage, lw, min_len)
    info = {
        "extent": (xe[0], ye[0], xe[-1], ye[-1]),
        "route_length_m": route_length(route),
        "ids": ids,
        "params": {"grid_x_m": [float(v) for v in xs], "grid_y_m": [float(v) for v in ys],
                   "route_loop_nodes": loop, "buildings": n_buildings, "parked_cars": n_cars,
                   "blocks_used": [nx, ny]},
    }
    return roads, route, info


def _axis_quad(vertical, c, lat, along, z=0.013):
    """A quad at lateral offsets `lat` from grid line `c` and spanning `along` along it."""
    l0, l1 = lat
    a0, a1 = min(along), max(along)
    if vertical:
        return [[c + l0, a0, z], [c + l1, a0, z], [c + l1, a1, z], [c + l0, a1, z]]
    return [[a0, c + l0, z], [a1, c + l0, z], [a1, c + l1, z], [a0, c + l1, z]]


def _block_buildings(mb, rng, ids, lot, street, bs, z0):
    x0, y0, x1, y1 = lot
    W, H = x1 - x0, y1 - y0
    if W < 6 or H < 6:
        return 0
    style = bs["style"]
    # the setback and the depth must fit in half the lot (rows on opposite sides never meet)
    sb = min(bs["setback_m"], max(0.0, min(W, H) / 2 - 0.5 - 4.0))

    def dmax(span):
        return max(3.0, span / 2 - 0.5 - sb)

    depth = [min(rng.uniform(bs["min_depth_m"], bs["max_depth_m"]), dmax(H)),
             min(rng.uniform(bs["min_depth_m"], bs["max_depth_m"]), dmax(W)),
             min(rng.uniform(bs["min_depth_m"], bs["max_depth_m"]), dmax(H)),
             min(rng.uniform(bs["min_depth_m"], bs["max_depth_m"]), dmax(W))]
    base_h = rng.uniform(bs["min_height_m"], bs["max_height_m"])
    # sides counter-clockwise: south (west->east), east (south->north), north (east->west), west
    ds, dn = depth[0] + sb, depth[2] + sb
    sides = [((x0, y0 + sb), (x1, y0 + sb)),
             ((x1 - sb, y0 + ds), (x1 - sb, y1 - dn)),
             ((x1, y1 - sb), (x0, y1 - sb)),
             ((x0 + sb, y1 - dn), (x0 + sb, y0 + ds))]
    count = 0
    for k, (a, b) in enumerate(sides):
        if not street[k]:
            continue
        a, b = np.array(a), np.array(b)
        L = float(np.linalg.norm(b - a))
        if L < bs["min_width_m"] * 0.6:
            continue
        t = (b - a) / L
        s = 0.0
        while s < L - 3.0:
            bw = rng.uniform(bs["min_width_m"], bs["max_width_m"])
            if L - (s + bw) < bs["min_width_m"] * 0.7:
                bw = L - s
            if rng.random() > bs["frontage_fill"]:
                s += bw * 0.6
                continue
            h = base_h * rng.uniform(0.7, 1.3)
            h = float(np.clip(h, bs["min_height_m"], bs["max_height_m"]))
            if style == "city":
                h = max(ob.FLOOR_M * 2, round(h / ob.FLOOR_M) * ob.FLOOR_M)
            gap = 0.0 if style == "city" else rng.uniform(3.0, 8.0)
            end = min(L, s + bw - gap)
            pa, pb = a + t * s, a + t * end
            if end - s > 3.0:                   # (a gap wider than the lot leaves it empty)
                ob.building(mb, rng, pa, pb, depth[k], h, style, ids(), z0=z0,
                            storefront=style == "city" and rng.random() < bs["storefront_share"])
                count += 1
            s += bw
    return count


def _block_furniture(mb, rng, ids, p, curb, street, w):
    """Street lights and trees along the sidewalk of a block's street sides."""
    x0, y0, x1, y1 = curb
    rc = p["road"]["corner_radius_m"]
    sw = p["road"]["sidewalk_width_m"]
    if sw < 1.0:
        return
    tr, sl = p["trees"], p["street_lights"]["spacing_m"]
    inset = 0.7
    sides = [((x0, y0 + inset), (x1, y0 + inset), -np.pi / 2),
             ((x1 - inset, y0), (x1 - inset, y1), 0.0),
             ((x1, y1 - inset), (x0, y1 - inset), np.pi / 2),
             ((x0 + inset, y1), (x0 + inset, y0), np.pi)]
    for k, (a, b, to_road) in enumerate(sides):
        if not street[k]:
            continue
        a, b = np.array(a), np.array(b)
        L = float(np.linalg.norm(b - a))
        t = (b - a) / L
        lo, hi = rc + 3.0, L - rc - 3.0
        if hi <= lo:
            continue
        if sl > 0:
            for s in np.arange(lo + rng.uniform(0, sl / 2), hi, sl):
                x, y = a + t * s
                ob.street_light(mb, x, y, to_road, ids())
        if tr["spacing_m"] > 0:
            for s in np.arange(lo + tr["spacing_m"] / 2, hi, tr["spacing_m"]):
                if rng.random() < tr["probability"]:
                    x, y = a + t * s + (np.array([np.cos(to_road), np.sin(to_road)]) * -0.3)
                    h = rng.uniform(tr["min_height_m"], tr["max_height_m"])
                    ob.tree(mb, rng, x, y, p["road"]["curb_height_m"], h, ids(), max_crown=max(1.5, sw - 0.6))


def _grid_parked_cars(mb, rng, ids, p, xs, ys, xe, ye, w, carriage):
    pl = p["road"]["parking_lane_m"]
    dens = p["parked_cars"]["density"]
    if pl < 1.8 or dens <= 0:
        return 0
    rc = p["road"]["corner_radius_m"]
    off = carriage + pl / 2
    n = 0
    for lines, cross, vertical in ((xs, ye, True), (ys, xe, False)):
        for c in lines:
            for k in range(len(cross) - 1):
                a, b = cross[k], cross[k + 1]
                lo = a + (w + rc + 3.0 if 1 <= k else 2.0)
                hi = b - (w + rc + 3.0 if k + 1 <= len(cross) - 2 else 2.0)
                for side in (1, -1):           # +1: right of the +axis direction
                    s = lo + rng.uniform(0, 6)
                    while s < hi - 5.0:
                        if rng.random() < dens:
                            lat = side * off
                            yaw = (np.pi / 2 if side > 0 else -np.pi / 2) if vertical else (0.0 if side > 0 else np.pi)
                            if vertical:
                                cx, cy = c + lat, s + 2.4
                            else:
                                cx, cy = s + 2.4, c - lat
                            L, _, _ = ob.car(mb, rng, cx, cy, yaw, ids())
                            n += 1
                            s += L + rng.uniform(0.8, 2.5)
                        else:
                            s += rng.uniform(4.0, 9.0)
    return n


def _grid_signs(mb, rng, ids, p, xs, ys, w):
    prob = p["signs"]["probability"]
    rc = p["road"]["corner_radius_m"]
    for x in xs:
        for y in ys:
            # four approaches: from south (+y travel), north (-y), west (+x), east (-x)
            for travel in (np.pi / 2, -np.pi / 2, 0.0, np.pi):
                if rng.random() >= prob:
                    continue
                t = np.array([np.cos(travel), np.sin(travel)])
                right = np.array([t[1], -t[0]])
                pos = np.array([x, y]) - t * (w + rc + 1.5) + right * (w + 0.5)
                if rng.random() < 0.35:
                    ob.traffic_light(mb, pos[0], pos[1], travel + np.pi, ids())
                else:
                    ob.sign(mb, pos[0], pos[1], travel + np.pi, int(rng.integers(4)), ids())


def _grid_route(p, rng, xs, ys, w, rc, carriage, lw, min_len):
    nx, ny = len(xs) - 1, len(ys) - 1
    cands = []
    for i0 in range(nx):
        for i1 in range(i0 + 1, nx + 1):
            for j0 in range(ny):
                for j1 in range(j0 + 1, ny + 1):
                    per = 2 * ((xs[i1] - xs[i0]) + (ys[j1] - ys[j0]))
                    cands.append((per >= min_len, per, i0, i1, j0, j1))
    ok = [c for c in cands if c[0]]
    if ok:
        # prefer loops not much longer than needed
        ok.sort(key=lambda c: c[1])
        ok = ok[: max(1, (len(ok) + 1) // 2)]
        _, per, i0, i1, j0, j1 = ok[int(rng.integers(len(ok)))]
    else:
        _, per, i0, i1, j0, j1 = max(cands, key=lambda c: c[1])
    # grid-node loop, counter-clockwise
    corners = [(i0, j0), (i1, j0), (i1, j1), (i0, j1)]
    if i1 - i0 >= 2 and j1 - j0 >= 2 and rng.random() < 0.5:
        c = int(rng.integers(4))
        ci, cj = corners[c]
        di = -1 if ci == i1 else 1
        dj = -1 if cj == j1 else 1
        prev = corners[c - 1]
        # order the notch to follow the travel direction prev -> corner -> next
        if prev[0] == ci:       # coming along x = const
            seq = [(ci, cj + dj), (ci + di, cj + dj), (ci + di, cj)]
        else:
            seq = [(ci + di, cj), (ci + di, cj + dj), (ci, cj + dj)]
        corners = corners[:c] + seq + corners[c + 1:]
    start = int(rng.integers(len(corners)))
    corners = corners[start:] + corners[:start]
    if rng.random() < 0.5:
        corners = corners[::-1]
    poly = np.array([(xs[i], ys[j]) for i, j in corners], np.float64)
    d = carriage - lw / 2                   # centre of the rightmost lane
    lane = offset_corners(poly, d)
    radii = []
    k = len(poly)
    for i in range(k):
        t1 = poly[i] - poly[i - 1]
        t2 = poly[(i + 1) % k] - poly[i]
        left = cross2(t1, t2) > 0
        radii.append(w + rc + d if left else w + rc - d)
    line = fillet_path(lane, radii, closed=True)
    route = _make_route(line, p["road"]["speed_limit_mps"], closed=True)
    return route, [[int(i), int(j)] for i, j in corners]


# --- surroundings (terrain, far ring, hills) --------------------------------------------------------
def surroundings(p, rng, mb: MeshBuilder, roads: RoadGraph, info: dict):
    """Terrain, the far ring of buildings (town) and hills. Depends on the road network only (never on
    the route, which has its own random stream)."""
    g = p["ground"]
    ids = info["ids"]
    pts = np.concatenate([e.centerline for e in roads.edges])
    x0, y0, x1, y1 = info["extent"]
    x0, y0 = min(x0, pts[:, 0].min()), min(y0, pts[:, 1].min())
    x1, y1 = max(x1, pts[:, 0].max()), max(y1, pts[:, 1].max())
    m = g["margin_m"]
    X0, Y0, X1, Y1 = x0 - m, y0 - m, x1 + m, y1 + m
    quad = [[X0, Y0, -0.03], [X1, Y0, -0.03], [X1, Y1, -0.03], [X0, Y1, -0.03]]
    mb.quad("grass", quad, np.array(quad)[:, :2], (0.92, 0.95, 0.9), ID["terrain"])
    if g["far_ring"] and p["layout"] == "grid":
        # distant buildings on a rounded ring around the town
        for d_out in (70.0, 150.0):
            rr = rounded_rect(x0 - d_out, y0 - d_out, x1 + d_out, y1 + d_out, 60.0, n=4)
            rr = resample(rr, 1.0, closed=True)
            s = arc_length(np.concatenate([rr, rr[:1]]))
            pos = rng.uniform(0, 30.0)
            while pos < s[-1] - 30:
                k = int(np.searchsorted(s, pos))
                k = min(k, len(rr) - 1)
                a = rr[k]
                bw = rng.uniform(18, 40)
                k2 = min(int(np.searchsorted(s, pos + bw)), len(rr) - 1)
                b = rr[k2]
                if np.linalg.norm(b - a) > 8:
                    h = rng.uniform(14, 45) * (1.3 if d_out > 100 else 1.0)
                    ob.building(mb, rng, a, b, rng.uniform(15, 30), h, "industrial" if rng.random() < 0.3 else "city",
                                ids(), z0=0.0)
                pos += bw + rng.uniform(2, 25)
    # hills beyond everything: 300-650 m from the route, outside the built-up extent
    from scipy.spatial import cKDTree

    tree = cKDTree(np.concatenate([resample(e.centerline, 10.0) for e in roads.edges]))
    lo_d, hi_d = info.get("hill_band", (320.0, 650.0))
    ex0, ey0, ex1, ey1 = info.get("extent", (x0, y0, x1, y1))
    placed = 0
    for _ in range(g["hills"] * 30):
        if placed >= g["hills"]:
            break
        q = rng.uniform([x0 - hi_d, y0 - hi_d], [x1 + hi_d, y1 + hi_d])
        d = tree.query(q)[0]
        inside = ex0 - 150 < q[0] < ex1 + 150 and ey0 - 150 < q[1] < ey1 + 150
        if lo_d <= d <= hi_d and not inside:
            rad = rng.uniform(90, 200)
            _hill(mb, rng, q[0], q[1], min(rad, d - 150), rng.uniform(25, 70) * min(1.0, (d - 150) / 200))
            placed += 1


def _hill(mb, rng, x, y, radius, height, rings=4, sectors=14):
    r = np.linspace(0, 1, rings + 1)[1:]
    a = np.linspace(0, 2 * np.pi, sectors, endpoint=False)
    R, A = np.meshgrid(r, a, indexing="ij")
    wob = 1 + 0.15 * np.sin(3 * A + rng.uniform(0, 6)) + 0.08 * np.sin(5 * A + rng.uniform(0, 6))
    px = x + radius * R * wob * np.cos(A)
    py = y + radius * R * wob * np.sin(A)
    pz = height * np.exp(-3.0 * R ** 2) - height * np.exp(-3.0)
    v = np.concatenate([[[x, y, height * (1 - np.exp(-3.0))]], np.column_stack([px.ravel(), py.ravel(), pz.ravel()])])
    faces = []
    for j in range(sectors):
        faces.append([0, 1 + j, 1 + (j + 1) % sectors])
    for i in range(rings - 1):
        for j in range(sectors):
            a0 = 1 + i * sectors + j
            a1 = 1 + i * sectors + (j + 1) % sectors
            b0, b1 = a0 + sectors, a1 + sectors
            faces += [[a0, b0, b1], [a0, b1, a1]]
    faces = np.array(faces)
    # smooth normals
    from scenes.mesh import vertex_normals
    n = vertex_normals(v, faces)
    tint = np.array([0.8, 0.9, 0.85]) * rng.uniform(0.8, 1.1)
    mb.add("foliage", v, faces, v[:, :2] * 0.5, tint, ID["vegetation"], 0, normals=n)


# --- shared helpers for free-form roads (suburb, highway) --------------------------------------------
class _Clearance:
    """Nearest-centre-line queries over every road: is a point clear of the roads' footprint?"""

    def __init__(self, lines: list[np.ndarray], half_widths: list[float]):
        from scipy.spatial import cKDTree

        pts = [resample(ln, 1.0) for ln in lines]
        self.hw = np.concatenate([np.full(len(q), h) for q, h in zip(pts, half_widths)])
        self.line_id = np.concatenate([np.full(len(q), i) for i, q in enumerate(pts)])
        self.pts = np.concatenate(pts)
        self.tree = cKDTree(self.pts)
        self.max_hw = max(half_widths)

    def margin(self, xy: np.ndarray, exclude: int | None = None) -> np.ndarray:
        """Distance from each point to the nearest road edge (negative inside a road)."""
        xy = np.atleast_2d(xy)
        k = min(16, len(self.pts))
        d, i = self.tree.query(xy, k=k)
        m = d - self.hw[i]
        if exclude is not None:
            m = np.where(self.line_id[i] == exclude, np.inf, m)
        return m.min(axis=1)


class _Footprints:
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


def _sidewalks(mb: MeshBuilder, line, w, sw, ch, clear: _Clearance, own: int, closed=False, extra_cut=0.5):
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


def _houses_along(mb, rng, ids, p, line, closed, clear: _Clearance, fps: _Footprints, w, own, z0=0.0):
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


def _street_trees_lights(mb, rng, ids, p, line, closed, clear, fps, w, own):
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


def _parked_along(mb, rng, ids, p, line, closed, clear, own, carriage):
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
                    L, _, _ = ob.car(mb, rng, c[0], c[1], yaw, ids())
                    n += 1
                    pos += L + rng.uniform(1.0, 4.0)
                    continue
            pos += rng.uniform(6.0, 20.0)
    return n


def _curvature_radius(line: np.ndarray, closed: bool) -> np.ndarray:
    p = np.concatenate([line[-1:], line, line[:1]]) if closed else line
    a, b, c = p[:-2], p[1:-1], p[2:]
    ab = np.linalg.norm(b - a, axis=1)
    bc = np.linalg.norm(c - b, axis=1)
    ca = np.linalg.norm(a - c, axis=1)
    area2 = np.abs(cross2(b - a, c - a))
    return ab * bc * ca / np.maximum(2 * area2, 1e-12)


# --- curved (suburb) ----------------------------------------------------------------------------------
def curved(p, rng, obj_rng, route_rng, mb: MeshBuilder, min_len: float):
    cp, r = p["curved"], p["road"]
    ids = _Ids()
    lanes, lw = r["lanes_per_direction"], r["lane_width_m"]
    carriage = lanes * lw
    w = carriage + r["parking_lane_m"]
    sw, ch = r["sidewalk_width_m"], r["curb_height_m"]
    R0 = cp["radius_m"]                # a loop is lapped: its size is the preset's, whatever min_len
    amp = np.array([rng.uniform(0.4, 1.0) / k for k in (2, 3, 4)]) * cp["wobble"]
    phase = rng.uniform(0, 2 * np.pi, 3)
    th = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    for _ in range(30):
        rad = R0 * (1 + sum(a * np.cos(k * th + ph) for a, k, ph in zip(amp, (2, 3, 4), phase)))
        loop = np.column_stack([rad * np.cos(th), rad * np.sin(th)])
        loop = resample(loop, 1.0, closed=True)
        if _curvature_radius(loop, True).min() >= 45.0:
            break
        amp *= 0.8
    L_loop = arc_length(np.concatenate([loop, loop[:1]]))[-1]

    # side streets: spurs leaving the loop outwards or inwards, ending in a turning circle
    spurs, junctions = [], []
    n_side = cp["side_streets"]
    if n_side:
        base = rng.uniform(0, L_loop)
        gap = L_loop / n_side
        s_loop = arc_length(np.concatenate([loop, loop[:1]]))[:-1]
        nrm_loop = polyline_normals(np.concatenate([loop, loop[:1]]), True)[:-1]   # left = inwards (CCW)
        for k in range(n_side):
            s = (base + k * gap + rng.uniform(-0.2, 0.2) * gap) % L_loop
            j = int(np.searchsorted(s_loop, s)) % len(loop)
            inward = rng.random() < 0.4
            direction = nrm_loop[j] * (1 if inward else -1)
            length = rng.uniform(70, 150)
            if inward:
                length = min(length, 0.42 * np.linalg.norm(loop[j]))
            heading = np.arctan2(direction[1], direction[0])
            pts = [loop[j].copy()]
            turn = rng.uniform(-1, 1) / 90.0          # curvature 1/R, R >= 90 m
            step = 2.0
            for _ in range(int(length / step)):
                heading += turn * step
                pts.append(pts[-1] + step * np.array([np.cos(heading), np.sin(heading)]))
            spurs.append(np.array(pts))
            junctions.append(j)
    # keep spurs that stay clear of the loop and of each other (beyond their mouths)
    kept, kept_j = [], []
    from scipy.spatial import cKDTree
    loop_tree = cKDTree(loop)
    for sp, j in zip(spurs, junctions):
        far = sp[int(35.0 / 2.0):]                  # beyond the junction's mouth (2 m steps)
        if len(far) < 5:
            continue
        if loop_tree.query(far)[0].min() < 2 * (w + sw) + 12:
            continue
        if any(cKDTree(o).query(sp)[0].min() < 2 * (w + sw) + 30 for o in kept):
            continue
        kept.append(sp)
        kept_j.append(j)
    spurs, junctions = kept, kept_j

    # graph: loop split at the junctions; each spur an edge to its dead end
    order = np.argsort(junctions)
    js = [junctions[i] for i in order]
    spurs = [spurs[i] for i in order]
    nodes = [tuple(loop[j]) for j in js] + [tuple(sp[-1]) for sp in spurs]
    edges = []
    sp_lim = r["speed_limit_mps"]
    if js:
        for k in range(len(js)):
            a, b = js[k], js[(k + 1) % len(js)]
            seg = loop[a:b + 1] if b > a else np.concatenate([loop[a:], loop[:b + 1]])
            edges.append(RoadEdge(k, (k + 1) % len(js), seg.copy(), lanes, lw, sp_lim))
        for k, sp in enumerate(spurs):
            edges.append(RoadEdge(k, len(js) + k, sp.copy(), lanes, lw, sp_lim))
    else:
        nodes = [tuple(loop[0])]
        edges.append(RoadEdge(0, 0, np.concatenate([loop, loop[:1]]), lanes, lw, sp_lim))
    roads = RoadGraph(nodes=np.array(nodes, np.float64), edges=edges)

    # geometry
    cul_r = w + 3.0
    clear = _Clearance([np.concatenate([loop, loop[:1]])] + spurs, [w] * (1 + len(spurs)))
    strip(mb, "asphalt", loop, -w, w, 0.0, 0.0, (1, 1, 1), ID["road"], closed=True)
    lane_markings(mb, p, np.concatenate([loop, loop[:1]]))
    for sp in spurs:
        strip(mb, "asphalt", sp, -w, w, 0.0, 0.0, (1, 1, 1), ID["road"])
        a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
        disc = sp[-1] + cul_r * np.column_stack([np.cos(a), np.sin(a)])
        fan(mb, "asphalt", disc, 0.0, (1, 1, 1), ID["road"])
        start = int((w + 12) / 2.0)
        if len(sp) > start + 4:
            lane_markings(mb, p, sp[start:])
    # sidewalks, interrupted at the junctions
    clear_sw = _Clearance([np.concatenate([loop, loop[:1]])] + spurs, [w] * (1 + len(spurs)))
    _sidewalks(mb, loop, w, sw, ch, clear_sw, 0, closed=True)
    for k, sp in enumerate(spurs):
        _sidewalks(mb, sp, w, sw, ch, clear_sw, k + 1)
        a = np.linspace(0, 2 * np.pi, 40)
        ring = sp[-1] + cul_r * np.column_stack([np.cos(a), np.sin(a)])
        d_sp = cKDTree(sp[:-int(cul_r / 2.0) - 1]).query(ring)[0]
        ok = d_sp > w + 0.5
        idx = np.flatnonzero(ok)
        if len(idx) > 2 and sw > 0:
            # the gap is one contiguous range on a closed ring: rotate so the run is contiguous
            shift = int(np.argmin(ok)) if not ok.all() else 0
            ring_r = np.roll(ring[:-1], -shift, axis=0)
            ok_r = np.roll(ok[:-1], -shift)
            run = ring_r[ok_r]
            if len(run) > 2:
                strip(mb, "concrete", run, 0.0, -sw, ch, ch, (1, 1, 1), ID["sidewalk"])
                curb_wall(mb, run, 0.0, ch, (0.92, 0.92, 0.9), closed=False, outward_left=True)

    fps = _Footprints()
    n_b = _houses_along(mb, obj_rng, ids, p, loop, True, clear, fps, w, 0)
    for k, sp in enumerate(spurs):
        n_b += _houses_along(mb, obj_rng, ids, p, sp, False, clear, fps, w, k + 1)
        ext = sp[-1] + (sp[-1] - sp[-2]) / np.linalg.norm(sp[-1] - sp[-2]) * np.arange(1, 3)[:, None] * 14
        n_b += _houses_along(mb, obj_rng, ids, p, np.vstack([sp[-1:], ext]), False, clear, fps, w, k + 1)
    for k, ln in enumerate([loop] + spurs):
        _street_trees_lights(mb, obj_rng, ids, p, ln, k == 0, clear, fps, w, k)
    n_cars = _parked_along(mb, obj_rng, ids, p, loop, True, clear, 0, carriage)
    for k, sp in enumerate(spurs):
        n_cars += _parked_along(mb, obj_rng, ids, p, sp[:-int(cul_r / 2.0) - 2], False, clear, k + 1, carriage)
    # back-yard trees between the rows of houses (fill the horizon)
    bb0, bb1 = loop.min(axis=0) - 120, loop.max(axis=0) + 120
    tr = p["trees"]
    n_trees = int(tr["probability"] * (bb1 - bb0).prod() / 900.0) if tr["spacing_m"] > 0 else 0
    for _ in range(n_trees):
        q = obj_rng.uniform(bb0, bb1)
        m = clear.margin(q[None], None)[0]
        if m > sw + 12 and fps.free(q[0], q[1], 2.0):
            fps.add(q[0], q[1], 2.0)
            ob.tree(mb, obj_rng, q[0], q[1], 0.0, obj_rng.uniform(tr["min_height_m"], tr["max_height_m"] * 1.2), ids(),
                    detail=0)
    # signs at the junctions (on the loop, before each side street)
    for k, (j, sp) in enumerate(zip(js, spurs)):
        if obj_rng.random() < p["signs"]["probability"]:
            d = sp[min(len(sp) - 1, int((w + sw + 4) / 2.0))]
            t = sp[min(len(sp) - 1, int((w + sw + 4) / 2.0)) + 1] - d if len(sp) > 2 else np.array([1.0, 0])
            t /= np.linalg.norm(t)
            q = d + np.array([t[1], -t[0]]) * (w + 0.6)
            if fps.free(q[0], q[1], 0.4):
                ob.sign(mb, q[0], q[1], float(np.arctan2(t[1], t[0])) + np.pi, 0, ids())

    # route: the loop's right-hand lane, in a random direction
    ccw = route_rng.random() < 0.5
    centre = loop if ccw else loop[::-1]
    centre = np.concatenate([centre, centre[:1]])
    nrm = polyline_normals(centre, True)
    lane = (centre - nrm * (carriage - lw / 2))[:-1]
    start = int(route_rng.integers(len(lane)))
    lane = np.roll(lane, -start, axis=0)
    route = _make_route(lane, sp_lim, closed=True)
    info = {"extent": (*(loop.min(axis=0) - 60), *(loop.max(axis=0) + 60)), "route_length_m": route_length(route),
            "ids": ids, "clear": clear,
            "params": {"loop_mean_radius_m": float(R0), "side_streets_built": len(spurs), "buildings": n_b,
                       "parked_cars": n_cars}}
    return roads, route, info


# --- highway --------------------------------------------------------------------------------------------
def highway(p, rng, obj_rng, route_rng, mb: MeshBuilder, min_len: float):
    hp, r = p["highway"], p["road"]
    ids = _Ids()
    lanes, lw = r["lanes_per_direction"], r["lane_width_m"]
    med = r["median_m"] / 2
    e = med + lanes * lw + r["shoulder_m"]           # centre line to asphalt edge
    lead = 420.0                                      # road beyond both ends of the route
    total = max(hp["length_m"], min_len + 2 * lead + 20)
    Rmin = hp["min_curve_radius_m"]
    # centre line: straights and arcs
    heading = rng.uniform(0, 2 * np.pi)
    pts = [np.zeros(2)]
    s = 0.0
    step = 2.0
    while s < total:
        straight = rng.uniform(150, 500)
        for _ in range(int(straight / step)):
            pts.append(pts[-1] + step * np.array([np.cos(heading), np.sin(heading)]))
        s += straight
        R = rng.uniform(Rmin, 2.2 * Rmin)
        ang = np.radians(rng.uniform(8, 30)) * rng.choice([-1, 1])
        n = int(abs(ang) * R / step)
        for _ in range(n):
            heading += np.sign(ang) * step / R
            pts.append(pts[-1] + step * np.array([np.cos(heading), np.sin(heading)]))
        s += n * step
    line = np.array(pts)
    line -= line.mean(axis=0).round(1)
    sl = arc_length(line)
    line = line[sl <= total + 1]
    sl = sl[sl <= total + 1]

    # graph: interchanges every ~1 km (nodes), one edge per stretch
    cuts = np.unique(np.concatenate([np.arange(0, sl[-1], 1000.0), [sl[-1]]]))
    kidx = [int(np.searchsorted(sl, c)) for c in cuts]
    kidx[-1] = len(line) - 1
    nodes = line[kidx]
    edges = [RoadEdge(i, i + 1, line[kidx[i]:kidx[i + 1] + 1].copy(), lanes, lw, r["speed_limit_mps"])
             for i in range(len(kidx) - 1)]
    roads = RoadGraph(nodes=np.array(nodes, np.float64), edges=edges)

    # carriageway, median barrier, guard rails
    strip(mb, "asphalt", line, -e, e, 0.0, 0.0, (1, 1, 1), ID["road"])
    lane_markings(mb, p, line)
    nrm = polyline_normals(line)
    if med > 0:
        bar = resample(line, 4.0)
        strip(mb, "concrete", bar, -0.3, 0.3, 0.85, 0.85, (0.85, 0.85, 0.83), ID["wall"])
        nb = polyline_normals(bar)
        for side in (1, -1):
            edge = bar + nb * 0.3 * side
            edge_lo = bar + nb * 0.45 * side
            # sloped lower face and vertical upper face, both facing outwards
            _wall_faces(mb, edge_lo, edge, 0.0, 0.85, side, "concrete", (0.8, 0.8, 0.78), ID["wall"])
    shoulder_edge = e + 0.8
    rail = resample(line, 4.0)
    nr = polyline_normals(rail)
    for side in (1, -1):
        edge = rail + nr * shoulder_edge * side
        _wall_faces(mb, edge, edge, 0.45, 0.8, -side, "metal", (0.75, 0.77, 0.8), ID["fence"], double=True)
        posts = resample(line, 4.0)
        pn = polyline_normals(posts)
        for q in (posts + pn * (shoulder_edge + 0.1) * side)[::1]:
            mb.box("metal", (q[0], q[1], 0.0), (0.12, 0.12, 0.75), 0.0, (0.55, 0.56, 0.58), ID["fence"], 0)

    clear = _Clearance([line], [e + 1.0])
    fps = _Footprints()
    tr, bs = p["trees"], p["buildings"]
    # overpasses: a road bridge across the highway, on piers, with embankments
    n_bridges = 0
    for pos in np.arange(lead + rng.uniform(150, 400), sl[-1] - lead, rng.uniform(700, 1100)):
        k = min(int(np.searchsorted(sl, pos)), len(line) - 1)
        _overpass(mb, rng, ids(), line[k], nrm[k], e, med, fps)
        n_bridges += 1
    # noise barriers on some stretches
    n_walls = 0
    pos = rng.uniform(100, 400)
    while pos < sl[-1] - 200:
        length = rng.uniform(150, 450)
        side = rng.choice([-1, 1])
        a, b = int(np.searchsorted(sl, pos)), int(np.searchsorted(sl, pos + length))
        seg = resample(line[a:b + 1], 4.0)
        wall = seg + polyline_normals(seg) * (e + 4.0) * side
        height = rng.uniform(3.0, 4.5)
        _wall_faces(mb, wall, wall, 0.0, height, -side, "concrete", (0.78, 0.8, 0.76), ID["wall"], double=True,
                    uv_panel=True)
        n_walls += 1
        pos += length + rng.uniform(300, 900)
    # a few industrial buildings beyond the trees
    n_b = 0
    pos = obj_rng.uniform(50, 300)
    while pos < sl[-1] - 50:
        if obj_rng.random() < max(0.05, bs["frontage_fill"] * 4):
            k = min(int(np.searchsorted(sl, pos)), len(line) - 1)
            side = obj_rng.choice([-1, 1])
            t = np.array([nrm[k][1], -nrm[k][0]])          # tangent
            bw = obj_rng.uniform(bs["min_width_m"], bs["max_width_m"])
            depth = obj_rng.uniform(bs["min_depth_m"], bs["max_depth_m"])
            fc = line[k] + nrm[k] * side * (e + bs["setback_m"])
            # the building extends to the left of a->b, i.e. away from the road
            a, b = (fc - t * bw / 2, fc + t * bw / 2) if side > 0 else (fc + t * bw / 2, fc - t * bw / 2)
            corners = np.array([a, b, b + nrm[k] * side * depth, a + nrm[k] * side * depth])
            if clear.margin(corners)[0] < bs["setback_m"] * 0.8 or not fps.free(*(a + b) / 2, bw / 2):
                pos += obj_rng.uniform(200, 600)
                continue
            fps.add(*((a + b) / 2 + nrm[k] * side * depth / 2), 0.5 * np.hypot(bw, depth) + 4.0)
            ob.building(mb, obj_rng, a, b, depth, obj_rng.uniform(bs["min_height_m"], bs["max_height_m"]),
                        "industrial", ids(), z0=0.0)
            n_b += 1
        pos += obj_rng.uniform(200, 600)
    # tree belts and forest edges
    n_trees = 0
    if tr["spacing_m"] > 0:
        for side in (1, -1):
            pos = 0.0
            while pos < sl[-1]:
                k = min(int(np.searchsorted(sl, pos)), len(line) - 1)
                for row, (lo, hi) in enumerate(((e + 9, e + 18), (e + 20, e + 34))):
                    if obj_rng.random() < tr["probability"] * (1.0 if row == 0 else 0.8):
                        q = line[k] + nrm[k] * side * obj_rng.uniform(lo, hi)
                        if fps.free(q[0], q[1], 1.5) and clear.margin(q[None])[0] > 6:
                            fps.add(q[0], q[1], 1.5)
                            ob.tree(mb, obj_rng, q[0], q[1], -0.03,
                                    obj_rng.uniform(tr["min_height_m"], tr["max_height_m"]), ids(), detail=1 - row)
                            n_trees += 1
                pos += tr["spacing_m"] * obj_rng.uniform(0.7, 1.4)
        if tr["roadside_belt"]:
            for side in (1, -1):
                _forest_edge(mb, obj_rng, line, side, e + 40.0, tr, fps)
    # lights in the median, signs on the right
    if p["street_lights"]["spacing_m"] > 0 and med > 0:
        for pos in np.arange(30.0, sl[-1], p["street_lights"]["spacing_m"]):
            k = min(int(np.searchsorted(sl, pos)), len(line) - 1)
            q = line[k]
            if not fps.free(q[0], q[1], 1.0):          # not through a bridge deck
                continue
            lid = ids()
            ang = float(np.arctan2(nrm[k][1], nrm[k][0]))
            ob.street_light(mb, q[0], q[1], ang, lid, height=10.0, arm=2.5)
            back = ang + np.pi
            mb.box("metal", (q[0] + np.cos(back) * 1.25, q[1] + np.sin(back) * 1.25, 10.05), (2.5, 0.1, 0.1), back,
                   (0.5, 0.52, 0.55), ID["pole"], lid)
            mb.box("metal", (q[0] + np.cos(back) * 2.5, q[1] + np.sin(back) * 2.5, 9.9), (0.7, 0.3, 0.18), back,
                   (0.35, 0.36, 0.38), ID["pole"], lid)
    for pos in np.arange(200.0, sl[-1], 350.0):
        if obj_rng.random() > p["signs"]["probability"]:
            continue
        k = min(int(np.searchsorted(sl, pos)), len(line) - 1)
        for side, fwd in ((-1, 1), (1, -1)):
            q = line[k] + nrm[k] * side * (e + 2.0)
            t = (line[min(k + 1, len(line) - 1)] - line[max(k - 1, 0)]) * fwd
            ob.sign(mb, q[0], q[1], float(np.arctan2(-t[1], -t[0])), int(obj_rng.choice([2, 3])), ids(),
                    height=3.2, size=1.4)

    # route: the right-hand lane of the forward direction, from `lead` to total - lead
    forward = route_rng.random() < 0.5
    cl = line if forward else line[::-1]
    cn = polyline_normals(cl)
    lane = cl - cn * (med + lanes * lw - lw / 2)
    ls = arc_length(lane)
    a, b = int(np.searchsorted(ls, lead)), int(np.searchsorted(ls, ls[-1] - lead))
    route = _make_route(lane[a:b + 1], r["speed_limit_mps"], closed=False)
    info = {"extent": (*line.min(axis=0), *line.max(axis=0)), "route_length_m": route_length(route), "ids": ids,
            "clear": clear, "hill_band": (350.0, 700.0),
            "params": {"highway_length_m": float(sl[-1]), "noise_barriers": n_walls, "buildings": n_b,
                       "overpasses": n_bridges,
                       "roadside_trees": n_trees, "parked_cars": 0}}
    return roads, route, info


def _overpass(mb: MeshBuilder, rng, inst, c, n, e, med, fps: _Footprints):
    """A two-lane road bridge crossing at right angles: deck 7 m up, piers, parapets, ramps."""
    t = np.array([n[1], -n[0]])                # along the highway
    half = e + 22.0                             # deck from -half to +half across
    width = rng.uniform(9.0, 12.0)
    z0, z1 = 6.2, 7.0
    ramp = 55.0
    tint = (0.86, 0.86, 0.84)
    sem = ID["building"]                        # Cityscapes has no bridge trainId; it is construction

    def P(a, b, z):                             # a: across (along n), b: along t
        q = c + n * a + t * b
        return [q[0], q[1], z]

    w2 = width / 2
    # deck: top (asphalt), bottom and sides (concrete)
    mb.quad("asphalt", [P(-half, -w2, z1), P(half, -w2, z1), P(half, w2, z1), P(-half, w2, z1)][::-1]
            if cross2(n, t) < 0 else [P(-half, -w2, z1), P(half, -w2, z1), P(half, w2, z1), P(-half, w2, z1)],
            None or np.array([P(-half, -w2, 0), P(half, -w2, 0), P(half, w2, 0), P(-half, w2, 0)])[:, :2],
            (1, 1, 1), ID["road"], 0)
    box_c = c
    L = 2 * half
    yaw = float(np.arctan2(n[1], n[0]))
    mb.box("concrete", (box_c[0], box_c[1], z0), (L, width, z1 - z0 - 0.02), yaw, tint, sem, inst, bottom=True)
    # parapets
    for side in (-1, 1):
        q = c + t * side * (w2 - 0.15)
        mb.box("concrete", (q[0], q[1], z1), (L, 0.3, 0.9), yaw, tint, sem, inst)
    # piers: at the median and beyond both shoulders
    piers = [0.0] if med > 0 else []
    piers += [-(e + 3.0), e + 3.0]
    for a in piers:
        for b in (-w2 + 1.2, w2 - 1.2):
            q = c + n * a + t * b
            mb.box("concrete", (q[0], q[1], 0.0), (0.9, 0.9, z0), yaw, (0.8, 0.8, 0.78), sem, inst)
    # ramps down to the ground at both ends (an earth-and-concrete wedge, asphalt on top)
    for sgn in (-1, 1):
        a0, a1 = sgn * half, sgn * (half + ramp)
        top = [P(a0, -w2, z1), P(a1, -w2, 0.02), P(a1, w2, 0.02), P(a0, w2, z1)]
        if sgn < 0:
            top = [top[1], top[0], top[3], top[2]]
        if np.cross(np.subtract(top[1], top[0]), np.subtract(top[2], top[0]))[2] < 0:
            top = top[::-1]
        mb.quad("asphalt", top, np.array(top)[:, :2], (1, 1, 1), ID["road"], 0)
        for b in (-w2, w2):
            tri = np.array([P(a0, b, -0.03), P(a1, b, -0.03), P(a0, b, z1)])
            out = t * np.sign(b)
            nn = np.cross(tri[1] - tri[0], tri[2] - tri[0])
            if np.dot(nn[:2], out) < 0:
                tri = tri[[0, 2, 1]]
            mb.add("concrete", tri, [[0, 1, 2]], tri[:, :2] + tri[:, 2:] * 0, tint, sem, inst)
        # end wall under the deck end (abutment)
        q = c + n * sgn * (half - 0.4)
        mb.box("concrete", (q[0], q[1], 0.0), (0.8, width, z0), yaw, tint, sem, inst)
    for a in np.arange(-half - ramp, half + ramp, 6.0):
        q = c + n * a
        fps.add(q[0], q[1], w2 + 2.0)


def _wall_faces(mb, base_a, base_b, z0, z1, face_side, material, tint, semantic, double=False, uv_panel=False):
    """A vertical (or sloped) ribbon from polyline base_a at z0 to base_b at z1. It faces the left of the
    line's direction if face_side > 0; `double` adds the back face."""
    m = len(base_a)
    v = np.concatenate([np.column_stack([base_a, np.full(m, z0)]), np.column_stack([base_b, np.full(m, z1)])])
    s = arc_length(base_a)
    uv = np.concatenate([np.column_stack([s, np.full(m, z0)]), np.column_stack([s, np.full(m, z1)])])
    i = np.arange(m - 1)
    f = np.concatenate([np.column_stack([i, m + i + 1, i + 1]), np.column_stack([i, m + i, m + i + 1])])
    # f faces the left of travel (normal = up x t ... check): flip for the right
    if face_side < 0:
        f = f[:, ::-1]
    mb.add(material, v, f, uv, tint, semantic, 0)
    if double:
        mb.add(material, v, f[:, ::-1], uv, np.asarray(tint) * 0.85, semantic, 0)


def _forest_edge(mb, rng, line, side, offset, tr, fps: _Footprints | None = None):
    """A continuous wall of forest (foliage-textured, ragged top) far off the road: cheap horizon."""
    base = resample(line, 6.0)
    n = polyline_normals(base)
    off = offset + np.cumsum(rng.normal(0, 1.5, len(base)))
    off = np.clip(off, offset - 8, offset + 25)
    foot = base + n * side * off[:, None]
    h = rng.uniform(tr["min_height_m"], tr["max_height_m"] * 1.3, len(base))
    h = np.convolve(h, np.ones(3) / 3, mode="same")
    top = foot + n * side * 3.0
    m = len(foot)
    v = np.concatenate([np.column_stack([foot, np.full(m, -0.03)]), np.column_stack([top, h])])
    s = arc_length(foot)
    uv = np.concatenate([np.column_stack([s, np.zeros(m)]), np.column_stack([s, h])])
    i = np.arange(m - 1)
    if fps is not None and fps.c:
        # leave gaps where something big (a building) stands
        big = np.array([c for c in fps.c if c[2] > 6.0]).reshape(-1, 3)
        if len(big):
            d = np.hypot(foot[:-1, None, 0] - big[None, :, 0], foot[:-1, None, 1] - big[None, :, 1])
            i = i[np.all(d > big[None, :, 2] + 12.0, axis=1)]
    f = np.concatenate([np.column_stack([i, m + i + 1, i + 1]), np.column_stack([i, m + i, m + i + 1])])
    if side > 0:
        f = f[:, ::-1]
    # shade: darker at the bottom (self-shadowing under the canopy)
    tint = np.concatenate([np.full((m, 3), 0.55), np.full((m, 3), 1.0)]) * np.array([0.95, 1.0, 0.95])
    normals = np.concatenate([np.column_stack([-n * side, np.zeros(m)]), np.column_stack([-n * side, np.ones(m)])])
    mb.add("foliage", v, f, uv, tint, ID["vegetation"], 0, normals=normals)
