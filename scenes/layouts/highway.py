"""The highway: a long road of straights and arcs with a median barrier, guard rails, overpasses,
noise barriers, industrial buildings, tree belts and forest edges; the route is its right-hand lane."""
from __future__ import annotations

import numpy as np

from scenes import objects as ob
from scenes.layouts.common import InstanceIds, lane_markings, make_route, route_length
from scenes.layouts.freeform import Clearance, Footprints
from scenes.mesh import MeshBuilder, arc_length, cross2, polyline_normals, resample, strip
from scenes.world import CITYSCAPES_TRAIN_IDS as ID
from scenes.world import RoadEdge, RoadGraph


def highway(p, rng, obj_rng, route_rng, mb: MeshBuilder, min_len: float):
    hp, r = p["highway"], p["road"]
    ids = InstanceIds()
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

    clear = Clearance([line], [e + 1.0])
    fps = Footprints()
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
        _wall_faces(mb, wall, wall, 0.0, height, -side, "concrete", (0.78, 0.8, 0.76), ID["wall"], double=True)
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
    route = make_route(lane[a:b + 1], r["speed_limit_mps"], closed=False)
    info = {"extent": (*line.min(axis=0), *line.max(axis=0)), "route_length_m": route_length(route), "ids": ids,
            "parked_cars": [], "hill_band": (350.0, 700.0),
            "params": {"highway_length_m": float(sl[-1]), "noise_barriers": n_walls, "buildings": n_b,
                       "overpasses": n_bridges,
                       "roadside_trees": n_trees, "parked_cars": 0}}
    return roads, route, info


def _overpass(mb: MeshBuilder, rng, inst, c, n, e, med, fps: Footprints):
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


def _wall_faces(mb, base_a, base_b, z0, z1, face_side, material, tint, semantic, double=False):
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


def _forest_edge(mb, rng, line, side, offset, tr, fps: Footprints | None = None):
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
