"""Traffic around the ego: cars, vans, trucks and pedestrians on the road graph, and the ego's
reactions to them.

Design (measured trade-off, see the README section): the ego stays a full MuJoCo multibody car;
traffic actors are *kinematic* MuJoCo mocap bodies (a collision box each) moved by a lane-following
Intelligent Driver Model. Full dynamics for dozens of cars would cost ~13 physics bodies and
~16 degrees of freedom per car at 500 Hz; the kinematic agents cost a few microseconds each per
frame and never skid, so "no collision" is a property of the controller that a test can check.

- Lane network (`LaneNetwork`): every road edge gives one lane per direction and lane index
  (right-hand traffic), trimmed at the intersection zones; connectors (cubic curves) join an
  incoming lane to every outgoing lane of the node (straight, left, right; a U-turn only at dead
  ends). Sidewalk paths run along both sides of every edge, with corner connectors and
  crossings (over the crosswalks) at intersections.
- Intersection zones: a disk around every node of degree >= 3. A share (40 %) of the nodes of
  degree >= 4 have traffic lights (two phases by approach axis, then all-red); the other junctions
  are first come first served. Every movement through a zone (a connector, a pedestrian crossing, the ego's own path)
  is *reserved* before the actor enters and released when it has left; a reservation is granted
  only if no reserved movement of another actor conflicts with it geometrically. So two actors
  whose paths cross are never in a zone at the same time.
- Car following: every actor looks along its own path ahead; the nearest other actor whose body
  lies in its corridor is its leader (IDM for cars, stop-and-go for pedestrians), and an
  un-reserved zone entry is a stopped leader (stop line).
- The ego uses the same rules through `EgoCoupling`: its `speed_cap` (RouteFollower hook) is the
  speed from which it can still stop behind its leader or at a stop line.

Everything random draws from `stream(seed, "traffic")` only.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from generator.errors import UserError
from scenes.rng import stream

# Density: actors at --traffic 100 per preset (scaled linearly); clamped by what the graph holds.
PRESET_DEFAULT_TRAFFIC = {"town": 40.0, "suburb": 25.0, "highway": 30.0}
FULL_DENSITY = {"vehicles": 70, "pedestrians": 60}
VEHICLE_MIX = (("car", 0.76), ("van", 0.12), ("truck", 0.07), ("bicycle", 0.05))
BICYCLE_MAX_LIMIT_MPS = 20.0   # no cyclists on roads faster than this (highways)

IDM = {"a_max": 1.4, "b_comf": 2.0, "T": 1.3, "s0": 2.5, "delta": 4.0, "b_max": 8.0}
A_LAT = 2.2                  # m/s^2 in connectors
COMMIT_EXTRA_M = 6.0
ZONE_EXTRA_M = 4.7           # zone radius = centre-to-curb + this (stop line before the crosswalk)
CONFLICT_VEH_M = 3.0         # two vehicle movements conflict when their paths come closer than this
CONFLICT_PED_M = 2.2
SIGNAL = {"green_s": 18.0, "all_red_s": 2.5, "share": 0.4}   # share of 4-way junctions with lights
PED_SPEED = (1.1, 1.6)


class TrafficInputError(UserError, ValueError):
    """Traffic cannot be made for this world (one line; a UserError, so `vogen` exits with status 2)."""


# ---------------------------------------------------------------------------------------------
# Geometry helpers
# ---------------------------------------------------------------------------------------------
def _cum(p: np.ndarray) -> np.ndarray:
    d = np.diff(p, axis=0)
    return np.concatenate([[0.0], np.cumsum(np.hypot(d[:, 0], d[:, 1]))])


def _normals(p: np.ndarray) -> np.ndarray:
    """Left normals per point."""
    t = np.gradient(p, axis=0)
    t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
    return np.column_stack([-t[:, 1], t[:, 0]])


def _offset(p: np.ndarray, d: float) -> np.ndarray:
    """Polyline offset to the right by d."""
    return p - _normals(p) * d


def _resample(p: np.ndarray, step: float) -> np.ndarray:
    s = _cum(p)
    if s[-1] < 1e-9:
        return p[:1].copy()
    n = max(int(math.ceil(s[-1] / step)), 1)
    q = np.linspace(0, s[-1], n + 1)
    return np.column_stack([np.interp(q, s, p[:, 0]), np.interp(q, s, p[:, 1])])


def _trim(p: np.ndarray, centre_a, ra: float, centre_b, rb: float) -> np.ndarray | None:
    """The part of polyline p outside disk (centre_a, ra) at its start and (centre_b, rb) at its end."""
    q = _resample(p, 0.25)
    keep = np.ones(len(q), bool)
    if ra > 0:
        da = np.linalg.norm(q - centre_a, axis=1)
        i = 0
        while i < len(q) and da[i] < ra:
            i += 1
        keep[:i] = False
    if rb > 0:
        db = np.linalg.norm(q - centre_b, axis=1)
        j = len(q) - 1
        while j >= 0 and db[j] < rb:
            j -= 1
        keep[j + 1:] = False
    q = q[keep]
    return q if len(q) >= 3 and _cum(q)[-1] > 2.0 else None


def _bezier(p0, t0, p3, t3, step=0.5) -> np.ndarray:
    d = float(np.linalg.norm(p3 - p0))
    h = 0.4 * d if d > 0.1 else 0.1
    c1, c2 = p0 + t0 * h, p3 - t3 * h
    n = max(int(d / step) * 2, 4)
    u = np.linspace(0, 1, n + 1)[:, None]
    return ((1 - u) ** 3) * p0 + 3 * ((1 - u) ** 2) * u * c1 + 3 * (1 - u) * u * u * c2 + u ** 3 * p3


def _uturn(p0, t0, p3, step=0.5) -> np.ndarray:
    c = 0.5 * (p0 + p3)
    r = 0.5 * float(np.linalg.norm(p3 - p0))
    a0 = math.atan2(p0[1] - c[1], p0[0] - c[0])
    # sweep through the side the car is heading to
    side = t0[0] * (p3[1] - p0[1]) - t0[1] * (p3[0] - p0[0])
    sgn = 1.0 if side > 0 else -1.0
    n = max(int(math.pi * r / step), 6)
    a = a0 + sgn * np.linspace(0, math.pi, n + 1)
    return c + r * np.column_stack([np.cos(a), np.sin(a)])


def _min_dist(a: np.ndarray, b: np.ndarray) -> float:
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return float(d.min())


def box_corners(x, y, yaw, L, W) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    loc = np.array([[L / 2, W / 2], [-L / 2, W / 2], [-L / 2, -W / 2], [L / 2, -W / 2]])
    return loc @ np.array([[c, s], [-s, c]]) + [x, y]


def boxes_overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Separating-axis test of two convex quads (4, 2)."""
    for poly in (a, b):
        for i in range(4):
            e = poly[(i + 1) % 4] - poly[i]
            n = np.array([-e[1], e[0]])
            pa, pb = a @ n, b @ n
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


# ---------------------------------------------------------------------------------------------
# Network
# ---------------------------------------------------------------------------------------------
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
        self.s = _cum(self.pts)
        self.length = float(self.s[-1])


@dataclass
class Zone:
    node: int
    centre: np.ndarray
    radius: float
    signal: bool
    movements: list = field(default_factory=list)   # (polyline, origin lane, is_ped, group)
    conflict: np.ndarray | None = None
    held: dict = field(default_factory=dict)        # movement -> set of agent ids
    offset_s: float = 0.0
    approach_group: dict = field(default_factory=dict)  # incoming lane/edge key -> 0/1

    def add_movement(self, poly, origin, is_ped, group) -> int:
        self.movements.append((poly, origin, is_ped, group))
        self.conflict = None
        return len(self.movements) - 1

    def build_conflicts(self) -> None:
        n = len(self.movements)
        c = np.zeros((n, n), bool)
        for i in range(n):
            pi, oi, ped_i, _ = self.movements[i]
            for j in range(i + 1, n):
                pj, oj, ped_j, _ = self.movements[j]
                if ped_i and ped_j:
                    continue
                if oi >= 0 and oi == oj and not (ped_i or ped_j):
                    continue            # same incoming lane: car following keeps them apart
                thr = CONFLICT_PED_M if (ped_i or ped_j) else CONFLICT_VEH_M
                if _min_dist(pi[::2], pj[::2]) < thr:
                    c[i, j] = c[j, i] = True
        self.conflict = c

    def green(self, group: int, t: float) -> bool:
        if not self.signal or group < 0:
            return True
        cyc = 2 * (SIGNAL["green_s"] + SIGNAL["all_red_s"])
        ph = (t + self.offset_s) % cyc
        half = SIGNAL["green_s"] + SIGNAL["all_red_s"]
        g = 0 if ph < half else 1
        return g == group and (ph % half) < SIGNAL["green_s"]

    def can_reserve(self, m: int, agent: int) -> bool:
        if self.conflict is None:
            self.build_conflicts()
        for h, who in self.held.items():
            if who and (who - {agent}) and self.conflict[m, h]:
                return False
        return True

    def reserve(self, m: int, agent: int) -> None:
        self.held.setdefault(m, set()).add(agent)

    def release(self, m: int, agent: int) -> None:
        s = self.held.get(m)
        if s:
            s.discard(agent)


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
                    p = _trim(_offset(_resample(line, 1.0), off), nodes[a], trim_r(a), nodes[b], trim_r(b))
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
                        poly = _uturn(p0, t_in, p3)
                    else:
                        poly = _bezier(p0, t_in, p3, t_out)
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
                p = _trim(_offset(_resample(line, 1.0), off), nodes[a], ra, nodes[b], rb)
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
                            poly = _resample(np.array([pe, ps]), 0.5)
                            zi = self.zone_of[n]
                            z = self.zones[zi]
                            cs = Seg(len(self.segs), "cross", poly, 1.4, zone=zi, nexts=[so], weights=[1.0],
                                     edge=ei)
                            self.segs.append(cs)
                            cs.movement = z.add_movement(poly, -1, True, z.approach_group.get(("edge", ei), -1))
                            opts.append((cs.idx, 0.4))
                        elif self.deg[n] == 1:
                            poly = _uturn(pe, te, ps)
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
                            poly = _resample(np.array([pe, ps]), 0.5)
                        else:
                            continue
                    else:
                        lam = np.linalg.solve(A, ps - pe)
                        corner = pe + te * lam[0]
                        if lam[0] < -0.5 or lam[1] < -0.5 or np.linalg.norm(corner - pe) > 15:
                            continue
                        poly = _resample(np.array([pe, corner, ps]), 0.5)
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
            if _min_dist(poly, _resample(c, 1.0)) < self.w + 0.3:
                return True
        return False


# ---------------------------------------------------------------------------------------------
# Agents
# ---------------------------------------------------------------------------------------------
@dataclass
class Mover:
    aid: int
    kind: str                  # car, van, truck, person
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


def _path(net: LaneNetwork, segs) -> tuple[np.ndarray, np.ndarray, list]:
    """The concatenated polyline of a run of segments (cached on the network)."""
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
    cs = _cum(p)
    q = np.arange(0.0, cs[-1] + 1e-9, U_STEP)
    U = np.column_stack([np.interp(q, cs, p[:, 0]), np.interp(q, cs, p[:, 1])])
    out = (p, cs, starts, U)
    cache[key] = out
    return out


U_STEP = 0.25     # paths are also kept resampled at this spacing (fast look-ups)


def _u_at(U, s):
    f = min(max(s / U_STEP, 0.0), len(U) - 1.0)
    i = min(int(f), len(U) - 2) if len(U) > 1 else 0
    if len(U) == 1:
        return float(U[0, 0]), float(U[0, 1])
    t = f - i
    return float(U[i, 0] + (U[i + 1, 0] - U[i, 0]) * t), float(U[i, 1] + (U[i + 1, 1] - U[i, 1]) * t)


class TrafficSim:
    """Kinematic traffic on a `LaneNetwork`, stepped once per frame."""

    def __init__(self, world, level: float, seed: int, fps: float, first_id: int,
                 ego_route=None, ego_start_xy=None, ego_dims=(4.5, 1.8), actor_factory=None):
        """`actor_factory(kind, actor_id, rng) -> (length, width)` makes an actor's mesh (and says
        its size) for every actor spawned; without it the sizes are the defaults of each kind."""
        self.actor_factory = actor_factory
        self.rng = stream(seed, "traffic")
        road = dict(world.params.get("road", {})) if world.params else {}
        if not road and world.roads.edges:
            e = world.roads.edges[0]
            road = {"lanes_per_direction": e.lanes_per_direction, "lane_width_m": e.lane_width_m}
        self.net = LaneNetwork(world.roads, road, np.random.default_rng(self.rng.integers(2 ** 63)))
        self.fps = float(fps)
        self.dt = 1.0 / self.fps
        self.t = 0.0
        self.movers: list[Mover] = []
        self.ego = None
        self.ped_passes = 0      # times a stuck pedestrian passed through another one
        self.level = float(level)
        want_v = int(round(level / 100.0 * FULL_DENSITY["vehicles"]))
        want_p = int(round(level / 100.0 * FULL_DENSITY["pedestrians"])) if self.net.walk_segs else 0
        lanes = [s for s in self.net.segs if s.kind == "lane"]
        cap_v = int(sum(s.length for s in lanes) / 18.0)
        cap_p = int(sum(self.net.segs[i].length for i in self.net.walk_segs) / 6.0)
        self.requested = {"vehicles": want_v, "pedestrians": want_p}
        self.note = []
        if want_v > cap_v:
            self.note.append(f"the road graph holds at most {cap_v} vehicles; clamped from {want_v}")
        if want_p > cap_p:
            self.note.append(f"the sidewalks hold at most {cap_p} pedestrians; clamped from {want_p}")
        spawn_rng = np.random.default_rng(self.rng.integers(2 ** 63))
        self.path_rng = np.random.default_rng(self.rng.integers(2 ** 63))
        shape_rng = np.random.default_rng(self.rng.integers(2 ** 63))
        self.shape_rng = shape_rng
        self._blocked = []
        if ego_start_xy is not None:
            ex, ey, eyaw = ego_start_xy
            # keep the ego's start clear, with room ahead and behind
            self._blocked.append(box_corners(ex, ey, eyaw, ego_dims[0] + 24.0, ego_dims[1] + 1.5))
        next_id = first_id
        fast = bool(lanes) and max(s.speed for s in lanes) > BICYCLE_MAX_LIMIT_MPS
        mix = [(k, p) for k, p in VEHICLE_MIX if not (fast and k == "bicycle")]
        kinds_v = [k for k, _ in mix]
        probs = np.array([p for _, p in mix])
        probs = probs / probs.sum()
        weights = self._lane_weights(lanes, ego_route)
        for _ in range(min(want_v, cap_v)):
            kind = str(spawn_rng.choice(kinds_v, p=probs))
            m = self._spawn(kind, next_id, lanes, weights, spawn_rng)
            if m is not None:
                self.movers.append(m)
                next_id += 1
        walks = [self.net.segs[i] for i in self.net.walk_segs]
        ww = self._lane_weights(walks, ego_route)
        for _ in range(min(want_p, cap_p)):
            m = self._spawn("person", next_id, walks, ww, spawn_rng)
            if m is not None:
                self.movers.append(m)
                next_id += 1
        self.counts = {"vehicles": sum(not m.ped for m in self.movers),
                       "pedestrians": sum(m.ped for m in self.movers)}
        for m in self.movers:
            self._extend(m)
            self._pose(m)

    # ----- set-up -----
    def _lane_weights(self, segs, route) -> np.ndarray:
        if not segs:
            return np.zeros(0)
        if route is None:
            return np.full(len(segs), 1.0 / len(segs))
        rp = np.asarray(route.points)[::10]
        w = np.empty(len(segs))
        for i, s in enumerate(segs):
            mid = s.pts[len(s.pts) // 2]
            d = float(np.min(np.linalg.norm(rp - mid, axis=1)))
            w[i] = s.length * (1.0 if d < 120 else 0.25)
        return w / w.sum()

    def _spawn(self, kind, aid, segs, weights, rng) -> Mover | None:
        if self.actor_factory is not None:
            L, W = self.actor_factory(kind, aid, self.shape_rng)
        elif kind == "person":
            L, W = 0.35, 0.6
        else:
            L, W = {"car": (4.5, 1.8), "van": (5.3, 2.0), "truck": (8.0, 2.45), "bicycle": (1.8, 0.6)}[kind]
        v_des = float(rng.uniform(*PED_SPEED)) if kind == "person" else 0.0
        for _ in range(30):
            sg = segs[int(rng.choice(len(segs), p=weights))]
            lo, hi = L / 2 + 1.5, sg.length - L / 2 - 1.0
            if hi <= lo:
                continue
            s = float(rng.uniform(lo, hi))
            lat = float(rng.uniform(0.45, 0.85)) if kind == "person" else 0.0
            m = Mover(aid, kind, L, W, v_des, deque([sg.idx]), s, lateral=lat)
            if kind == "bicycle":
                m.v_des = float(rng.uniform(0.4, 0.55))   # share of the limit (~5.5-7.5 m/s in town)
            elif kind != "person":
                m.v_des = float(rng.uniform(0.85, 1.0))   # share of the limit
            self._extend(m)
            self._pose(m)
            mine = box_corners(m.x, m.y, m.yaw, L + (6.0 if kind != "person" else 1.0), W + 0.6)
            if any(boxes_overlap(mine, b) for b in self._blocked):
                continue
            if any(boxes_overlap(mine, box_corners(o.x, o.y, o.yaw, o.L + 1.0, o.W + 0.4)) for o in self.movers):
                continue
            m.segs = deque([sg.idx])
            return m
        return None

    # ----- paths -----
    def _extend(self, m: Mover, need: float = 90.0) -> None:
        net = self.net
        total = sum(net.segs[i].length for i in m.segs) - m.s
        while total < need:
            last = net.segs[m.segs[-1]]
            if not last.nexts:
                break
            w = np.asarray(last.weights, np.float64)
            nxt = last.nexts[int(self.path_rng.choice(len(w), p=w / w.sum()))]
            m.segs.append(nxt)
            total += net.segs[nxt].length

    def _pose(self, m: Mover) -> None:
        U = _path(self.net, m.segs)[3]
        h = 0.3 if m.ped else 0.4 * m.L
        ax, ay = _u_at(U, m.s - h)
        bx, by = _u_at(U, m.s + h)
        yaw = math.atan2(by - ay, bx - ax)
        if m.ped:
            px, py = _u_at(U, m.s)
            cx, cy = px + math.sin(yaw) * m.lateral, py - math.cos(yaw) * m.lateral
        else:
            cx, cy = 0.5 * (ax + bx), 0.5 * (ay + by)
        m.x, m.y, m.yaw = float(cx), float(cy), yaw

    # ----- perception -----
    def bodies(self):
        """(aid, x, y, yaw, v, L, W, is_ped) of every actor incl. the ego."""
        out = [(m.aid, m.x, m.y, m.yaw, m.v, m.L, m.W, m.ped) for m in self.movers]
        if self.ego is not None:
            e = self.ego
            out.append((0, e.x, e.y, e.yaw, e.v, e.L, e.W, False))
        return out

    def body_points(self, bodies):
        """Sample points of every body (corners, centre, bumper middles; a pedestrian's centre)."""
        if not bodies:
            z = np.zeros(0)
            return np.zeros((0, 2)), z.astype(int), z.astype(bool), z, z
        B = np.array([b[:7] for b in bodies], np.float64)
        ped = np.array([b[7] for b in bodies], bool)
        aid, x, y, yw, v, L, W = B.T
        c, s_ = np.cos(yw), np.sin(yw)
        loc = np.array([[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5], [0, 0], [0.5, 0], [-0.5, 0]])
        lx = loc[None, :, 0] * L[:, None]
        ly = loc[None, :, 1] * W[:, None]
        px = x[:, None] + c[:, None] * lx - s_[:, None] * ly
        py = y[:, None] + s_[:, None] * lx + c[:, None] * ly
        keep = np.ones((len(B), 7), bool)
        keep[ped, :] = False
        keep[ped, 4] = True
        P = np.stack([px[keep], py[keep]], axis=1)
        rows = np.nonzero(keep)[0]
        return P, aid[rows].astype(int), ped[rows], yw[rows], v[rows]

    def leader(self, me_id, path_pts, path_d, half_w, ped: bool, bp, centre, ignore_peds: bool = False):
        """(distance along the path from the reference point to the nearest body point in the
        corridor, that body's speed along the path) or (inf, 0)."""
        P, owner, pedpt, yaw, vel = bp
        if len(path_pts) < 2 or len(P) == 0:
            return math.inf, 0.0
        m = half_w + 0.8
        lo, hi = path_pts.min(axis=0) - m, path_pts.max(axis=0) + m
        sel = ((P[:, 0] > lo[0]) & (P[:, 0] < hi[0]) & (P[:, 1] > lo[1]) & (P[:, 1] < hi[1])
               & (owner != me_id))
        if ignore_peds:
            sel &= ~pedpt
        if not sel.any():
            return math.inf, 0.0
        idx = np.flatnonzero(sel)
        Q = P[idx]
        d2 = ((Q[:, None, :] - path_pts[None, :, :]) ** 2).sum(axis=2)
        k = d2.argmin(axis=1)
        dmin = np.sqrt(d2[np.arange(len(Q)), k])
        thr = half_w + np.where(pedpt[idx], 0.3 if ped else 0.7, 0.25 if ped else 0.4)
        inside = dmin < thr
        if not inside.any():
            return math.inf, 0.0
        cand = np.flatnonzero(inside)
        j = cand[np.argmin(path_d[k[cand]])]
        kk = int(k[j])
        a, b = path_pts[max(kk - 1, 0)], path_pts[min(kk + 1, len(path_pts) - 1)]
        t = b - a
        nt = float(np.hypot(t[0], t[1]))
        i = idx[j]
        proj = vel[i] * (math.cos(yaw[i]) * t[0] + math.sin(yaw[i]) * t[1]) / nt if nt > 0 else 0.0
        return float(path_d[kk]), max(float(proj), 0.0)

    # ----- step -----
    def step(self) -> None:
        """Advance every actor by one frame period (the ego's state is set by its coupling)."""
        net = self.net
        bodies = self.bodies()
        bp = self.body_points(bodies)
        cxy = np.array([[b[1], b[2]] for b in bodies]) if bodies else np.zeros((0, 2))
        new_state = []
        for i_m, m in enumerate(self.movers):
            p, cs, starts, U = _path(net, m.segs)
            look = max(25.0, m.v * 4.0 + 20.0) if not m.ped else 6.0
            stride = 1 if m.ped else 2
            i0 = min(int(math.ceil(m.s / U_STEP)), len(U) - 1)
            i1 = min(i0 + int(look / U_STEP) + 1, len(U))
            pts = U[i0:i1:stride]
            d_ahead = np.arange(i0, i1, stride)[:len(pts)] * U_STEP - m.s
            if m.ped:
                pts = pts + np.array([math.sin(m.yaw), -math.cos(m.yaw)]) * m.lateral
            # only bodies within reach of the path can be leaders (a cheap pre-test on centres)
            dc = np.abs(cxy - (m.x, m.y)).max(axis=1) if len(cxy) else cxy
            near = int(np.count_nonzero(dc < look + 12.0)) > 1
            ghost = m.ped and self.t < m.pass_peds_until
            gap, v_l = (self.leader(m.aid, pts, d_ahead, m.W / 2, m.ped, bp, (m.x, m.y), ignore_peds=ghost)
                        if near else (math.inf, 0.0))
            gap -= m.L / 2
            # zones ahead: reserve or stop before them
            stop = math.inf
            for k, si in enumerate(m.segs):
                sg = net.segs[si]
                if sg.zone < 0 or sg.kind not in ("conn", "cross"):
                    continue
                dist = starts[k] - m.s - m.L / 2          # front to the zone entry
                if dist < -0.5 or any(h[2] == si for h in m.held):
                    continue                              # reserved already (or inside)
                commit = (m.v * m.v / (2 * IDM["b_comf"]) + COMMIT_EXTRA_M) if not m.ped else 1.0
                if dist > commit:
                    stop = min(stop, dist)
                    break
                z = net.zones[sg.zone]
                poly, origin, is_ped, group = z.movements[sg.movement]
                ok = z.green(group, self.t) if not m.ped else (not z.signal or not z.green(group, self.t))
                if ok and not m.ped:
                    # do not enter a zone we could not leave (queue beyond it)
                    clear_need = (starts[k] + sg.length - m.s) + m.L + 2.0
                    if gap < clear_need and v_l < 1.0:
                        ok = False
                if ok and z.can_reserve(sg.movement, m.aid):
                    z.reserve(sg.movement, m.aid)
                    m.held.append((sg.zone, sg.movement, si))
                    continue
                stop = min(stop, dist - 0.5)
                break
            if stop < gap:
                gap, v_l = stop, 0.0
            if m.ped:
                v_new = m.v_des if gap > 0.6 else 0.0
                if gap < math.inf:
                    v_new = min(v_new, max(gap - 0.4, 0.0) / self.dt)
            else:
                v_lim = self._v0(m, p, cs, starts)
                a = self._idm(m.v, v_lim, gap, m.v - v_l)
                v_new = max(m.v + a * self.dt, 0.0)
                # never drive further than the free gap this step (a hard safety floor)
                if gap < math.inf:
                    v_new = min(v_new, max(gap - 1.0, 0.0) / self.dt)
            new_state.append(v_new)
        for m, v_new in zip(self.movers, new_state):
            if m.ped:
                # two pedestrians that block each other (face to face at a corner) would stand forever
                # and hold their crossings: after 3 s the stuck one sidesteps through the other
                m.stopped_s = m.stopped_s + self.dt if v_new < 0.05 else 0.0
                if m.stopped_s > 3.0 and self.t >= m.pass_peds_until:
                    m.pass_peds_until = self.t + 2.5
                    self.ped_passes += 1
            m.s += 0.5 * (m.v + v_new) * self.dt
            m.v = v_new
            self._advance_segments(m)
            self._extend(m)
            self._pose(m)
        self.t += self.dt

    def _v0(self, m, p, cs, starts) -> float:
        net = self.net
        v = m.v_des * net.segs[m.segs[0]].speed
        for k, si in enumerate(m.segs):
            sg = net.segs[si]
            vk = m.v_des * sg.speed if (sg.kind == "lane" or m.kind == "bicycle") else sg.speed
            d = max(starts[k] - m.s - 2.0, 0.0) if k else 0.0
            v = min(v, math.sqrt(vk * vk + 2 * IDM["b_comf"] * 0.8 * d))
        return max(v, 1.0)

    @staticmethod
    def _idm(v, v0, gap, dv) -> float:
        a, b = IDM["a_max"], IDM["b_comf"]
        free = 1.0 - (max(v, 0.0) / max(v0, 0.1)) ** IDM["delta"]
        if not math.isfinite(gap):
            return max(a * free, -IDM["b_max"])
        s_star = IDM["s0"] + max(0.0, v * IDM["T"] + v * dv / (2 * math.sqrt(a * b)))
        acc = a * (free - (s_star / max(gap, 0.1)) ** 2)
        return max(acc, -IDM["b_max"])

    def _advance_segments(self, m: Mover) -> None:
        net = self.net
        # release reservations once the rear has left the zone's movement
        p_starts = 0.0
        for si in list(m.segs):
            sg = net.segs[si]
            end = p_starts + sg.length
            for h in list(m.held):
                if h[2] == si and m.s - m.L / 2 - 0.5 > end:
                    net.zones[h[0]].release(h[1], m.aid)
                    m.held.remove(h)
            p_starts = end
        while len(m.segs) > 1 and m.s - m.L - 1.0 > net.segs[m.segs[0]].length:
            first = m.segs.popleft()
            m.s -= net.segs[first].length
            for h in list(m.held):
                if h[2] == first:
                    net.zones[h[0]].release(h[1], m.aid)
                    m.held.remove(h)

    # ----- outputs -----
    def poses(self) -> dict[int, tuple[float, float, float]]:
        return {m.aid: (m.x, m.y, m.yaw) for m in self.movers}

    def summary(self) -> dict:
        return {"level": self.level, "requested": dict(self.requested), "actual": dict(self.counts),
                "kinds": {k: sum(m.kind == k for m in self.movers)
                          for k in ("car", "van", "truck", "bicycle", "person")},
                "intersections": len(self.net.zones),
                "signalised": int(sum(bool(z.signal) for z in self.net.zones)), "notes": list(self.note),
                "pedestrian_passes": int(self.ped_passes),
                "model": "kinematic MuJoCo mocap bodies, IDM car following, zone reservations, "
                         "2-phase traffic lights at a share of 4-way junctions"}


# ---------------------------------------------------------------------------------------------
# The ego in traffic
# ---------------------------------------------------------------------------------------------
@dataclass
class EgoBody:
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    v: float = 0.0
    L: float = 4.5
    W: float = 1.8


class EgoCoupling:
    """Connects the MuJoCo ego (a RouteFollower on a PathTrack) with a TrafficSim: the ego's
    movements through zones are registered, it reserves them like any actor, and its speed cap
    keeps it behind its leader and before un-reserved zone entries."""

    B_CAP = 2.2     # the cap lets the ego stop from it at this deceleration
    S0 = 3.0        # standstill gap (m)
    T_GAP = 0.9     # time gap (s)

    def __init__(self, sim: TrafficSim, track, L: float, W: float):
        self.sim, self.track = sim, track
        sim.ego = EgoBody(L=L, W=W)
        self.body = sim.ego
        self.passes = []          # (s_in, s_out, zone, movement)
        self.held = set()
        self.follower = None
        self._frame = (math.inf, 0.0, math.inf, 0.0)   # leader_s, v_l, stop_s, t
        self._register(track)
        self.min_gap = math.inf
        self.stop_reasons: dict = {}    # frames the ego stood still (after its start), by reason
        self._started = False

    def _register(self, track) -> None:
        net = self.sim.net
        if not net.zones:
            return
        step = 0.5
        s = np.arange(0.0, track.length, step)
        pts = np.column_stack([np.interp(s, track.s_nodes, track.points[:, 0]),
                               np.interp(s, track.s_nodes, track.points[:, 1])])
        lap = track.lap_length if track.closed else math.inf
        cache = {}
        for zi, z in enumerate(net.zones):
            inside = np.linalg.norm(pts - z.centre, axis=1) < z.radius
            if not inside.any():
                continue
            idx = np.flatnonzero(inside)
            runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
            for r in runs:
                if len(r) < 2:
                    continue
                s_in, s_out = float(s[r[0]]), float(s[r[-1]])
                key = (zi, round(s_in % lap, 1) if math.isfinite(lap) else round(s_in, 1))
                if key not in cache:
                    poly = pts[r[0]:r[-1] + 1]
                    # which incoming lane does the ego come from (for the signal and same-lane rule)
                    origin, group = -1, -1
                    best = 3.0
                    for sg in net.segs:
                        if sg.kind == "lane" and sg.end_zone == zi:
                            dd = float(np.linalg.norm(sg.pts[-1] - poly[0]))
                            if dd < best:
                                best, origin = dd, sg.idx
                    if origin >= 0:
                        group = z.approach_group.get(("lane", origin), -1)
                    cache[key] = z.add_movement(poly, origin, False, group)
                self.passes.append((s_in, s_out, zi, cache[key]))
        self.passes.sort()

    def update(self, x, y, yaw, v, s_centre) -> None:
        """At a frame instant: the ego's pose, then its leader, reservations and stop point."""
        e = self.body
        e.x, e.y, e.yaw, e.v = x, y, yaw, v
        sim, tr = self.sim, self.track
        L = e.L
        # release passes we have left
        for ps in list(self.held):
            s_in, s_out, zi, mv = ps
            if s_centre - L / 2 - 0.5 > s_out:
                sim.net.zones[zi].release(mv, 0)
                self.held.discard(ps)
        look = max(30.0, v * 4.0 + 25.0)
        d = np.arange(0.0, look, 0.5)
        sq = np.clip(s_centre + d, 0, tr.length)
        pts = np.column_stack([np.interp(sq, tr.s_nodes, tr.points[:, 0]),
                               np.interp(sq, tr.s_nodes, tr.points[:, 1])])
        gap, v_l = sim.leader(0, pts, d, e.W / 2, False, sim.body_points(sim.bodies()), (x, y))
        self.min_gap = min(self.min_gap, gap - L / 2)
        stop = math.inf
        for ps in self.passes:
            s_in, s_out, zi, mv = ps
            if s_out < s_centre - L:
                continue
            if ps in self.held:
                continue
            dist = s_in - s_centre - L / 2
            if dist < -0.5:
                # already inside without a reservation (started there): take it as soon as possible
                z = sim.net.zones[zi]
                if z.can_reserve(mv, 0):
                    z.reserve(mv, 0)
                    self.held.add(ps)
                    continue
                stop = min(stop, 0.0)
                break
            commit = v * v / (2 * 2.0) + COMMIT_EXTRA_M
            if dist > commit:
                break
            z = sim.net.zones[zi]
            group = z.movements[mv][3]
            ok = z.green(group, sim.t)
            why = "red light" if not ok else ""
            if ok and gap < (s_out - s_centre) + L + 2.0 and v_l < 1.0:
                ok, why = False, "queue beyond the junction"
            if ok and z.can_reserve(mv, 0):
                z.reserve(mv, 0)
                self.held.add(ps)
                continue
            if ok:
                why = "junction busy"
                peds = {m.aid for m in sim.movers if m.ped}
                for h, who in z.held.items():
                    if who & peds and z.conflict[mv, h]:
                        why = "crossing pedestrian"
            stop = dist - 0.5
            break
        self._frame = (s_centre + gap, v_l, (s_centre + L / 2 + stop) if math.isfinite(stop) else math.inf,
                       sim.t)
        if v < 0.3 and self._started:
            # why is the ego standing: the nearer of its leader and its stop point
            if math.isfinite(stop) and stop <= gap - L / 2 + 1.0:
                reason = why or "stop line"
            elif math.isfinite(gap):
                reason = "leader"
            else:
                reason = "other"
            self.stop_reasons[reason] = self.stop_reasons.get(reason, 0) + 1
        self._started = self._started or v > 1.0

    def speed_cap(self, st) -> float:
        f = self.follower
        s = f.s_centre if f is not None else 0.0
        lead_s, v_l, stop_s, t0 = self._frame
        dt = max(st.t - t0, 0.0)
        cap = math.inf
        if math.isfinite(lead_s):
            gap = lead_s + v_l * dt - s - self.body.L / 2 - self.S0 - self.T_GAP * max(st.speed, 0.0)
            cap = min(cap, math.sqrt(max(v_l * v_l + 2 * self.B_CAP * max(gap, 0.0), 0.0)) if gap > 0 else 0.0)
        if math.isfinite(stop_s):
            gap = stop_s - s - self.body.L / 2 - 1.0
            cap = min(cap, math.sqrt(2 * self.B_CAP * gap) if gap > 0 else 0.0)
        return cap


# ---------------------------------------------------------------------------------------------
# Annotations (KITTI tracking style)
# ---------------------------------------------------------------------------------------------
KITTI_CLASS = {"car": "Car", "van": "Van", "truck": "Truck", "person": "Pedestrian", "bicycle": "Cyclist"}


def object_lines(frame: int, objects, T_world_cam: np.ndarray, K: np.ndarray, instance: np.ndarray) -> list[str]:
    """One line per object with visible pixels. `objects`: (track id, kind, moving, x, y, z, yaw,
    L, W, H) in the world frame (x, y, z = bottom centre)."""
    H_img, W_img = instance.shape
    counts = np.bincount(instance.ravel(), minlength=65536)
    T_cam_world = np.linalg.inv(T_world_cam)
    out = []
    for (tid, kind, moving, x, y, z, yaw, L, W, Hh) in objects:
        n_vis = int(counts[int(tid)])
        if n_vis == 0:
            continue
        c, s = math.cos(yaw), math.sin(yaw)
        loc = np.array([[sx * L / 2, sy * W / 2, sz * Hh] for sx in (-1, 1) for sy in (-1, 1) for sz in (0, 1)])
        R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        pw = loc @ R.T + [x, y, z]
        pc = (T_cam_world[:3, :3] @ pw.T).T + T_cam_world[:3, 3]
        bottom = T_cam_world[:3, :3] @ np.array([x, y, z]) + T_cam_world[:3, 3]
        # rotation_y: around the camera's y axis (down), 0 = facing camera x (right)
        fwd_c = T_cam_world[:3, :3] @ np.array([c, s, 0.0])
        rot_y = -math.atan2(fwd_c[2], fwd_c[0])
        alpha = rot_y - math.atan2(bottom[0], bottom[2])
        alpha = (alpha + math.pi) % (2 * math.pi) - math.pi
        front = pc[:, 2] > 0.1
        if front.all():
            uv = (K @ pc.T).T
            uv = uv[:, :2] / uv[:, 2:3]
            x1, y1 = uv.min(axis=0)
            x2, y2 = uv.max(axis=0)
            area = max((x2 - x1) * (y2 - y1), 1e-9)
            cx1, cy1 = max(x1, 0), max(y1, 0)
            cx2, cy2 = min(x2, W_img - 1), min(y2, H_img - 1)
            inside = max(cx2 - cx1, 0) * max(cy2 - cy1, 0)
            trunc = float(np.clip(1 - inside / area, 0, 1))
            box_px = max(inside, 1.0)
        else:
            vs, us = np.nonzero(instance == tid)
            cx1, cy1, cx2, cy2 = us.min(), vs.min(), us.max(), vs.max()
            trunc = 1.0
            box_px = max((cx2 - cx1 + 1) * (cy2 - cy1 + 1), 1)
        # occlusion: visible pixels against the (clipped) box area, a silhouette fills ~70 % of it
        ratio = n_vis / (0.7 * box_px)
        occl = 0 if ratio > 0.75 else (1 if ratio > 0.35 else 2)
        out.append(f"{frame} {int(tid)} {KITTI_CLASS.get(kind, 'Misc')} {trunc:.2f} {occl} {alpha:.2f} "
                   f"{cx1:.2f} {cy1:.2f} {cx2:.2f} {cy2:.2f} {Hh:.2f} {W:.2f} {L:.2f} "
                   f"{bottom[0]:.2f} {bottom[1]:.2f} {bottom[2]:.2f} {rot_y:.2f} {int(bool(moving))}")
    return out


def parked_cars(world) -> list[tuple]:
    """(instance id, x, y, yaw, L, W, H) of the parked cars baked into the static meshes (semantic car)."""
    import cv2

    from scenes.world import CITYSCAPES_TRAIN_IDS as ID

    pts: dict[int, list] = {}
    for g in world.meshes:
        sel = g.semantic == ID["car"]
        if not sel.any():
            continue
        for i in np.unique(g.instance[sel]):
            if i == 0:
                continue
            pts.setdefault(int(i), []).append(g.vertices[sel & (g.instance == i)])
    out = []
    for i, vs in sorted(pts.items()):
        v = np.concatenate(vs).astype(np.float32)
        (cx, cy), (a, b), ang = cv2.minAreaRect(np.ascontiguousarray(v[:, :2]))
        yaw = math.radians(ang)
        if a < b:
            a, b = b, a
            yaw += math.pi / 2
        out.append((i, float(cx), float(cy), float(yaw), float(a), float(b), float(v[:, 2].max() - v[:, 2].min()),
                    float(v[:, 2].min())))
    return out


# ---------------------------------------------------------------------------------------------
# The hooks simulate_ego calls (MuJoCo side)
# ---------------------------------------------------------------------------------------------
class TrafficRun:
    """Traffic inside `simulate_ego`: `prepare` builds the actors (mocap bodies in the MuJoCo model),
    `start` couples the ego's controller, `before_frame` steps the traffic, `after_frame` records."""

    def __init__(self, world, level: float, seed: int, fps: float, first_id: int, actor_factory=None):
        self.world, self.level, self.seed, self.fps, self.first_id = world, level, seed, fps, first_id
        self.actor_factory = actor_factory
        self.sim: TrafficSim | None = None
        self.coupling: EgoCoupling | None = None
        self.frames: list[dict] = []     # per frame {aid: (x, y, yaw, v)}
        self.ego_contacts = 0            # MuJoCo contacts between the ego's body and any actor
        self._mocap = {}

    def prepare(self, track, start_x: float, start_y: float, start_yaw: float, ego_params: dict) -> str:
        self.sim = TrafficSim(self.world, self.level, self.seed, self.fps, self.first_id,
                              ego_route=self.world.route, ego_start_xy=(start_x, start_y, start_yaw),
                              ego_dims=(float(ego_params["length_m"]), float(ego_params["width_m"])),
                              actor_factory=self.actor_factory)
        self.coupling = EgoCoupling(self.sim, track, float(ego_params["length_m"]), float(ego_params["width_m"]))
        parts = []
        for m in self.sim.movers:
            h = 1.7 if m.ped or m.kind == "bicycle" else (1.5 if m.kind == "car" else 2.3)
            q = (math.cos(m.yaw / 2), 0.0, 0.0, math.sin(m.yaw / 2))
            parts.append(f'<body name="actor{m.aid}" mocap="true" pos="{m.x!r} {m.y!r} {0.2 + h / 2!r}" '
                         f'quat="{q[0]!r} 0 0 {q[3]!r}">'
                         f'<geom name="actor{m.aid}/box" type="box" size="{m.L / 2!r} {m.W / 2!r} {h / 2!r}" '
                         f'contype="2" conaffinity="2" rgba="0.3 0.3 0.8 1"/></body>')
        return "\n".join(parts)

    def start(self, sim, handle, follower) -> None:
        import mujoco

        self.coupling.follower = follower
        follower.speed_cap = self.coupling.speed_cap
        self._mj = mujoco
        self._ego_geom = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_GEOM, "ego/body")
        for m in self.sim.movers:
            b = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, f"actor{m.aid}")
            self._mocap[m.aid] = int(sim.model.body_mocapid[b])
        self._handle = handle

    def before_frame(self, sim) -> None:
        self.sim.step()
        d = sim.data
        for m in self.sim.movers:
            i = self._mocap[m.aid]
            h = float(d.mocap_pos[i, 2])
            d.mocap_pos[i] = (m.x, m.y, h)
            d.mocap_quat[i] = (math.cos(m.yaw / 2), 0.0, 0.0, math.sin(m.yaw / 2))

    def after_frame(self, k: int, sim, follower) -> None:
        d = sim.data
        st = self._handle.state(d, float(d.time))
        self.coupling.update(st.x, st.y, st.yaw, st.speed, follower.s_centre)
        for c in d.contact[:d.ncon]:
            if self._ego_geom in (c.geom1, c.geom2):
                self.ego_contacts += 1
        self.frames.append({m.aid: (m.x, m.y, m.yaw, m.v) for m in self.sim.movers})
        self.frames[-1][0] = (st.x, st.y, st.yaw, st.speed)

    def summary(self) -> dict:
        out = self.sim.summary()
        out["ego_contacts"] = int(self.ego_contacts)
        out["ego_stopped_frames"] = {k: int(v) for k, v in sorted(self.coupling.stop_reasons.items())}
        return out


# ---------------------------------------------------------------------------------------------
# What the pipeline uses
# ---------------------------------------------------------------------------------------------
def default_level(preset) -> float:
    """The preset's `traffic.default` (a resolved preset dict), or the built-in table by name."""
    if isinstance(preset, dict):
        if "default" in preset.get("traffic", {}):
            return float(preset["traffic"]["default"])
        preset = preset.get("name", "town")
    return float(PRESET_DEFAULT_TRAFFIC.get(preset, PRESET_DEFAULT_TRAFFIC["town"]))


class TrafficScene:
    """Traffic of a world at a level: the MuJoCo hooks (`run`), the actors' meshes, per-frame poses
    and annotations."""

    def __init__(self, world, level: float, seed: int, fps: float):
        from scenes.actors import actor_lighting, make_actor

        top = max((int(g.instance.max()) for g in world.meshes if len(g.instance)), default=0)
        self.first_id = top + 1
        if self.first_id + FULL_DENSITY["vehicles"] + FULL_DENSITY["pedestrians"] > 65535:
            raise TrafficInputError("no instance ids left for traffic actors (the scene uses them all)")
        light = actor_lighting(world)
        textures = {g.name: g.texture for g in world.meshes if g.texture is not None}
        self.actors: dict = {}

        def factory(kind, aid, rng):
            a = make_actor(kind, aid, rng, light, textures)
            self.actors[aid] = a
            return a.length_m, a.width_m

        self.run = TrafficRun(world, level, seed, fps, self.first_id, actor_factory=factory)
        self.world = world
        self._parked = None

    def finalize(self) -> None:
        """After the simulation: drop meshes of actors that were made but not spawned."""
        live = {m.aid for m in self.run.sim.movers}
        self.actors = {k: v for k, v in self.actors.items() if k in live}

    def actor_list(self):
        return [self.actors[k] for k in sorted(self.actors)]

    def poses(self, k: int) -> dict:
        """actor id -> 4x4 T_world_actor at frame k."""
        out = {}
        for aid, (x, y, yaw, _v) in self.run.frames[k].items():
            if aid == 0:
                continue
            c, s = math.cos(yaw), math.sin(yaw)
            T = np.eye(4)
            T[:2, :2] = [[c, -s], [s, c]]
            T[0, 3], T[1, 3] = x, y
            out[aid] = T
        return out

    def objects(self, k: int, include_parked: bool = True) -> list[tuple]:
        out = []
        for aid, (x, y, yaw, v) in sorted(self.run.frames[k].items()):
            if aid == 0:
                continue
            a = self.actors[aid]
            out.append((aid, a.kind, v > 0.1, x, y, 0.0, yaw, a.length_m, a.width_m, a.height_m))
        if include_parked:
            if self._parked is None:
                self._parked = parked_cars(self.world)
            for (i, x, y, yaw, L, W, H, z0) in self._parked:
                out.append((i, "car", False, x, y, z0, yaw, L, W, H))
        return out

    def parked_ids(self) -> set:
        if self._parked is None:
            self._parked = parked_cars(self.world)
        return {p[0] for p in self._parked}

    def summary(self) -> dict:
        out = self.run.summary()
        out["first_actor_id"] = int(self.first_id)
        return out


OBJECTS_HEADER = ("# frame track_id type truncated occluded alpha bbox_left bbox_top bbox_right bbox_bottom "
                  "height width length x y z rotation_y moving  (KITTI tracking style; camera = image_2)")


from generator.roughness import road_ground  # noqa: E402,F401  (the pipeline's one import point)
