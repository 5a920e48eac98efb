"""The suburb: a wobbly loop with side streets ending in turning circles, houses along both, and a
route along the loop's right-hand lane."""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from scenes import objects as ob
from scenes.layouts.common import InstanceIds, curb_wall, fan, lane_markings, make_route, route_length
from scenes.layouts.freeform import Clearance, Footprints, houses_along, parked_along, sidewalks, street_trees_lights
from scenes.mesh import MeshBuilder, arc_length, cross2, polyline_normals, resample, strip
from scenes.world import CITYSCAPES_TRAIN_IDS as ID
from scenes.world import RoadEdge, RoadGraph


def _curvature_radius(line: np.ndarray, closed: bool) -> np.ndarray:
    p = np.concatenate([line[-1:], line, line[:1]]) if closed else line
    a, b, c = p[:-2], p[1:-1], p[2:]
    ab = np.linalg.norm(b - a, axis=1)
    bc = np.linalg.norm(c - b, axis=1)
    ca = np.linalg.norm(a - c, axis=1)
    area2 = np.abs(cross2(b - a, c - a))
    return ab * bc * ca / np.maximum(2 * area2, 1e-12)


def curved(p, rng, obj_rng, route_rng, mb: MeshBuilder, min_len: float):
    cp, r = p["curved"], p["road"]
    ids = InstanceIds()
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
    clear = Clearance([np.concatenate([loop, loop[:1]])] + spurs, [w] * (1 + len(spurs)))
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
    clear_sw = Clearance([np.concatenate([loop, loop[:1]])] + spurs, [w] * (1 + len(spurs)))
    sidewalks(mb, loop, w, sw, ch, clear_sw, 0, closed=True)
    for k, sp in enumerate(spurs):
        sidewalks(mb, sp, w, sw, ch, clear_sw, k + 1)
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

    fps = Footprints()
    n_b = houses_along(mb, obj_rng, ids, p, loop, True, clear, fps, w, 0)
    for k, sp in enumerate(spurs):
        n_b += houses_along(mb, obj_rng, ids, p, sp, False, clear, fps, w, k + 1)
        ext = sp[-1] + (sp[-1] - sp[-2]) / np.linalg.norm(sp[-1] - sp[-2]) * np.arange(1, 3)[:, None] * 14
        n_b += houses_along(mb, obj_rng, ids, p, np.vstack([sp[-1:], ext]), False, clear, fps, w, k + 1)
    for k, ln in enumerate([loop] + spurs):
        street_trees_lights(mb, obj_rng, ids, p, ln, k == 0, clear, fps, w, k)
    cars = ob.ParkedCars()
    n_cars = parked_along(mb, obj_rng, ids, cars, p, loop, True, clear, 0, carriage)
    for k, sp in enumerate(spurs):
        n_cars += parked_along(mb, obj_rng, ids, cars, p, sp[:-int(cul_r / 2.0) - 2], False, clear, k + 1,
                               carriage)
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
    route = make_route(lane, sp_lim, closed=True)
    info = {"extent": (*(loop.min(axis=0) - 60), *(loop.max(axis=0) + 60)), "route_length_m": route_length(route),
            "ids": ids, "parked_cars": cars.records,
            "params": {"loop_mean_radius_m": float(R0), "side_streets_built": len(spurs), "buildings": n_b,
                       "parked_cars": n_cars}}
    return roads, route, info
