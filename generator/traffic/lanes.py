"""The lane network of a road graph: one lane per direction and lane index on every edge (right-hand
traffic), trimmed at the junction zones; connectors (cubic curves) from every incoming lane to the
outgoing lanes of its node (straight, left, right; a U-turn only at dead ends); sidewalk paths along both
sides of every edge, with corner links and crossings (over the crosswalks) at the junctions."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from generator.traffic.geometry import bezier, cum_length, min_dist, offset_right, resample, trim_to_disks, uturn_arc
from generator.traffic.params import A_LAT, SIGNAL, ZONE_EXTRA_M
from generator.traffic.zones import Zone


@dataclass
class Seg:
    idx: int
    kind: str                  # "lane", "conn", "walk", "cross"
    pts: np.ndarray
    speed: float
    zone: int = -1             # conn/cross: zone index
    origin: int = -1           # conn: the lane it starts from
    end_zone: int = -1         # lane/walk: zone at its end (-1 = none)
    edge: int = -1
    nexts: list = field(default_factory=list)
    weights: list = field(default_factory=list)
    movement: int = -1         # index of its movement in the zone

    def __post_init__(self):
        self.s = cum_length(self.pts)
        self.length = float(self.s[-1])


class LaneNetwork:
    def __init__(self, roads, road_params: dict, rng: np.random.Generator):
        self.path_cache: dict = {}
        self.segs: list[Seg] = []
        self.zones: list[Zone] = []
        nodes = np.asarray(roads.nodes, np.float64)
        edges = roads.edges
        deg = np.zeros(len(nodes), int)
        for e in edges:
            deg[e.start] += 1
            deg[e.end] += 1
        self.deg = deg
        lanes_pd = int(road_params.get("lanes_per_direction", 1))
        lw = float(road_params.get("lane_width_m", 3.5))
        med = float(road_params.get("median_m", 0.0)) / 2
        carriage = lanes_pd * lw
        w = carriage + float(road_params.get("parking_lane_m", 0.0))
        sw = float(road_params.get("sidewalk_width_m", 0.0))
        self.w, self.sw = w, sw
        R = w + ZONE_EXTRA_M
        zone_of = {}
        for n in range(len(nodes)):
            if deg[n] >= 3:
                zone_of[n] = len(self.zones)
                lights = bool(rng.random() < SIGNAL["share"])
                self.zones.append(Zone(n, nodes[n], R, signal=deg[n] >= 4 and lights,
                                       offset_s=float(rng.uniform(0, 2 * (SIGNAL["green_s"] + SIGNAL["all_red_s"])))))
        self.zone_of = zone_of

        def trim_r(n):
            if deg[n] >= 3:
                return R
            if deg[n] == 1:
                return 3.0
            return 0.0

        # lanes: (edge, direction, lane) -> seg
        incoming = {n: [] for n in range(len(nodes))}   # node -> [(seg idx, tangent at end, lane i)]
        outgoing = {n: [] for n in range(len(nodes))}
        for ei, e in enumerate(edges):
            c = np.asarray(e.centerline, np.float64)
            for direction in (0, 1):
                line = c if direction == 0 else c[::-1]
                a, b = (e.start, e.end) if direction == 0 else (e.end, e.start)
                for i in range(int(e.lanes_per_direction)):
                    off = med + (i + 0.5) * float(e.lane_width_m)
                    p = trim_to_disks(offset_right(resample(line, 1.0), off), nodes[a], trim_r(a), nodes[b], trim_r(b))
                    if p is None:
                        continue
                    s = Seg(len(self.segs), "lane", p, float(e.speed_limit_mps), edge=ei,
                            end_zone=zone_of.get(b, -1))
                    self.segs.append(s)
                    t_end = p[-1] - p[-2]
                    t_start = p[1] - p[0]
                    incoming[b].append((s.idx, t_end / np.linalg.norm(t_end), i, ei))
                    outgoing[a].append((s.idx, t_start / np.linalg.norm(t_start), i, ei))
        # approach groups for signals: by axis of the incoming direction
        for n, z in zip(zone_of, self.zones):
            axes = []
            for (si, t, i, ei) in incoming[n]:
                ang = math.atan2(t[1], t[0]) % math.pi
                axes.append(ang)
            ref = axes[0] if axes else 0.0
            for (si, t, i, ei), ang in zip(incoming[n], axes):
                d = abs((ang - ref + math.pi / 2) % math.pi - math.pi / 2)
                z.approach_group[("lane", si)] = 0 if d < math.radians(35) else 1
                z.approach_group[("edge", ei)] = z.approach_group[("lane", si)]
        # connectors
        for n in range(len(nodes)):
            for (si, t_in, i_in, e_in) in incoming[n]:
                opts = []
                for (so, t_out, i_out, e_out) in outgoing[n]:
                    turn = math.atan2(t_in[0] * t_out[1] - t_in[1] * t_out[0], float(t_in @ t_out))
                    uturn = e_out == e_in
                    if uturn and deg[n] != 1:
                        continue
                    nl = int(edges[e_in].lanes_per_direction)
                    if not uturn:
                        if abs(turn) < math.radians(35):
                            if i_out != min(i_in, int(edges[e_out].lanes_per_direction) - 1):
                                continue
                            kind, wgt = "straight", 0.55
                        elif turn > 0:
                            if i_in != 0 or i_out != 0:
                                continue
                            kind, wgt = "left", 0.22
                        else:
                            if i_in != nl - 1 or i_out != int(edges[e_out].lanes_per_direction) - 1:
                                continue
                            kind, wgt = "right", 0.23
                    else:
                        if i_out != i_in:
                            continue
                        kind, wgt = "uturn", 1.0
                    p0, p3 = self.segs[si].pts[-1], self.segs[so].pts[0]
                    if kind == "uturn":
                        poly = uturn_arc(p0, t_in, p3)
                    else:
                        poly = bezier(p0, t_in, p3, t_out)
                    kappa = self._max_curv(poly)
                    v = min(float(edges[e_out].speed_limit_mps), math.sqrt(A_LAT / max(kappa, 1e-4)))
                    cs = Seg(len(self.segs), "conn", poly, max(v, 2.0), zone=zone_of.get(n, -1), origin=si,
                             nexts=[so], weights=[1.0])
                    self.segs.append(cs)
                    if cs.zone >= 0:
                        z = self.zones[cs.zone]
                        cs.movement = z.add_movement(poly, si, False, z.approach_group.get(("lane", si), -1))
                    opts.append((cs.idx, wgt))
                self.segs[si].nexts = [o for o, _ in opts]
                self.segs[si].weights = [wg for _, wg in opts]
        self.walk_segs: list[int] = []
        if sw > 0.5:
            self._sidewalks(nodes, edges, incoming)

    @staticmethod
    def _max_curv(poly) -> float:
        if len(poly) < 3:
            return 0.0
        d = np.diff(poly, axis=0)
        h = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
        ds = np.linalg.norm(d, axis=1)
        k = np.abs(np.diff(h)) / np.maximum(0.5 * (ds[1:] + ds[:-1]), 1e-6)
        return float(k.max()) if len(k) else 0.0

    def _sidewalks(self, nodes, edges, incoming) -> None:
        """Walk paths along both sides of each edge, corner links and crossings at zones."""
        w, sw = self.w, self.sw
        off = w + sw / 2
        along_end = w + 2.2                      # crosswalk centre, from the node
        ends = {}                                # (node) -> [(seg, end point, tangent, edge, side)]
        starts = {}
        for ei, e in enumerate(edges):
            c = np.asarray(e.centerline, np.float64)
            for direction in (0, 1):
                line = c if direction == 0 else c[::-1]
                a, b = (e.start, e.end) if direction == 0 else (e.end, e.start)
                ra = math.hypot(along_end, off) if self.deg[a] >= 3 else (3.0 if self.deg[a] == 1 else 0.0)
                rb = math.hypot(along_end, off) if self.deg[b] >= 3 else (3.0 if self.deg[b] == 1 else 0.0)
                # right-hand sidewalk of this direction (people walk on both; each direction owns one)
                p = trim_to_disks(offset_right(resample(line, 1.0), off), nodes[a], ra, nodes[b], rb)
                if p is None:
                    continue
                s = Seg(len(self.segs), "walk", p, 1.4, edge=ei, end_zone=self.zone_of.get(b, -1))
                self.segs.append(s)
                self.walk_segs.append(s.idx)
                te = p[-1] - p[-2]
                ts = p[1] - p[0]
                ends.setdefault(b, []).append((s.idx, p[-1], te / np.linalg.norm(te), ei, direction))
                starts.setdefault(a, []).append((s.idx, p[0], ts / np.linalg.norm(ts), ei, direction))
        for n in set(ends) | set(starts):
            for (si, pe, te, ei, dr) in ends.get(n, []):
                opts = []
                for (so, ps, ts, eo, do) in starts.get(n, []):
                    if eo == ei and dr != do:
                        # the same edge's other side: a crossing (at zones) or a turn-around (dead end)
                        if n in self.zone_of:
                            poly = resample(np.array([pe, ps]), 0.5)
                            zi = self.zone_of[n]
                            z = self.zones[zi]
                            cs = Seg(len(self.segs), "cross", poly, 1.4, zone=zi, nexts=[so], weights=[1.0],
                                     edge=ei)
                            self.segs.append(cs)
                            cs.movement = z.add_movement(poly, -1, True, z.approach_group.get(("edge", ei), -1))
                            opts.append((cs.idx, 0.4))
                        elif self.deg[n] == 1:
                            poly = uturn_arc(pe, te, ps)
                            cs = Seg(len(self.segs), "conn_walk", poly, 1.4, nexts=[so], weights=[1.0])
                            self.segs.append(cs)
                            opts.append((cs.idx, 1.0))
                        continue
                    if eo == ei:
                        continue
                    # corner: through the intersection of the two offset lines, off the asphalt
                    A = np.column_stack([te, -ts])
                    if abs(np.linalg.det(A)) < 0.2:
                        if self.deg[n] == 2:       # a chain node: straight on
                            poly = resample(np.array([pe, ps]), 0.5)
                        else:
                            continue
                    else:
                        lam = np.linalg.solve(A, ps - pe)
                        corner = pe + te * lam[0]
                        if lam[0] < -0.5 or lam[1] < -0.5 or np.linalg.norm(corner - pe) > 15:
                            continue
                        poly = resample(np.array([pe, corner, ps]), 0.5)
                    if self._on_road(poly, nodes, edges):
                        continue
                    cs = Seg(len(self.segs), "conn_walk", poly, 1.4, nexts=[so], weights=[1.0])
                    self.segs.append(cs)
                    opts.append((cs.idx, 0.6))
                self.segs[si].nexts = [o for o, _ in opts]
                self.segs[si].weights = [wg for _, wg in opts]

    def _on_road(self, poly, nodes, edges) -> bool:
        for e in edges:
            c = np.asarray(e.centerline, np.float64)
            lo, hi = c.min(axis=0) - self.w - 20, c.max(axis=0) + self.w + 20
            if (poly < lo).any(axis=1).all() or (poly > hi).any(axis=1).all():
                continue
            if min_dist(poly, resample(c, 1.0)) < self.w + 0.3:
                return True
        return False
