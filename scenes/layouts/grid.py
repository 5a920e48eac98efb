"""The town: a grid of blocks (sidewalk rings, lots, buildings, furniture), parked cars in the parking
strips, signs at the crossings, and a route that laps a set of blocks."""
from __future__ import annotations

import numpy as np

from scenes import objects as ob
from scenes.layouts.common import (InstanceIds, curb_wall, fan, fillet_path, lane_markings, make_route,
                                   offset_corners, paint_quads, ring_between, rounded_rect, route_length)
from scenes.mesh import MeshBuilder, cross2, resample
from scenes.world import CITYSCAPES_TRAIN_IDS as ID
from scenes.world import RoadEdge, RoadGraph


def grid(p, rng, obj_rng, route_rng, mb: MeshBuilder, min_len: float):
    b, r = p["blocks"], p["road"]
    ids = InstanceIds()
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
    cars = ob.ParkedCars()
    n_cars = _grid_parked_cars(mb, obj_rng, ids, cars, p, xs, ys, xe, ye, w, carriage)
    _grid_signs(mb, obj_rng, ids, p, xs, ys, w)

    # route: a loop around a set of blocks (rectangle, maybe with a corner block cut out)
    route, loop = _grid_route(p, route_rng, xs, ys, w, rc, carriage, lw, min_len)
    info = {
        "extent": (xe[0], ye[0], xe[-1], ye[-1]),
        "route_length_m": route_length(route),
        "ids": ids,
        "parked_cars": cars.records,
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


def _grid_parked_cars(mb, rng, ids, cars: ob.ParkedCars, p, xs, ys, xe, ye, w, carriage):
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
                            L = cars.add(mb, rng, cx, cy, yaw, ids())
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
    route = make_route(line, p["road"]["speed_limit_mps"], closed=True)
    return route, [[int(i), int(j)] for i, j in corners]
