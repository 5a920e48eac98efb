"""Following a route: the path geometry, the planned speed profile, and the driver (controller).

- `PathTrack`: a route as an arc-length parameterised polyline. A closed route is unrolled into as
  many laps as the drive needs, so arc length only grows and every query is on an open polyline.
- `plan_speed_profile`: the speed a calm driver plans along the path: a cruise speed below the legal
  limit, v <= sqrt(a_lat_max / |curvature|) in curves, reached with bounded acceleration and braking
  (a backward pass makes it brake *before* a corner), stopping at the end of an open route.
- `RouteFollower`: pure pursuit steering (speed-dependent look-ahead, rear-axle reference, steering
  rate limit) and a PI speed controller with acceleration feed-forward on drive torque and brakes.
  Its `speed_cap` hook lets a later traffic layer lower the target speed (a leader, a red light).
"""
from __future__ import annotations

import math

import numpy as np

from generator.vehicle import Command, VehicleState


class PathTrack:
    """Arc-length queries on a route centre line (unrolled over `laps` laps when closed)."""

    def __init__(self, points: np.ndarray, closed: bool, speed_limit: np.ndarray, laps: int = 1,
                 smoothing_m: float = 2.0, grid_m: float = 0.5):
        pts = np.asarray(points, dtype=np.float64)
        lim = np.asarray(speed_limit, dtype=np.float64)
        # drop repeated points (zero-length segments), and a closing duplicate of the first point
        keep = np.ones(len(pts), bool)
        keep[1:] = np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9
        pts, lim = pts[keep], lim[keep]
        if closed and len(pts) > 2 and np.linalg.norm(pts[-1] - pts[0]) < 1e-9:
            pts, lim = pts[:-1], lim[:-1]
        if len(pts) < 2:
            raise ValueError("route needs at least 2 distinct points")
        self.closed = bool(closed)
        base = np.vstack([pts, pts[:1]]) if closed else pts
        base_lim = np.concatenate([lim, lim[:1]]) if closed else lim
        seg = np.diff(base, axis=0)
        seg_len = np.linalg.norm(seg, axis=1)
        self.lap_length = float(seg_len.sum())
        laps = max(1, int(laps)) if closed else 1
        self.laps = laps
        if closed:
            n = len(pts)
            self.points = np.vstack([np.tile(pts, (laps, 1)), pts[:1]])
            self.limit_nodes = np.concatenate([np.tile(lim, laps), lim[:1]])
            s_base = np.concatenate([[0.0], np.cumsum(seg_len)])
            self.s_nodes = np.concatenate([s_base[:n] + i * self.lap_length for i in range(laps)]
                                          + [[laps * self.lap_length]])
        else:
            self.points = pts
            self.limit_nodes = lim
            self.s_nodes = np.concatenate([[0.0], np.cumsum(seg_len)])
        self.length = float(self.s_nodes[-1])
        d = np.diff(self.points, axis=0)
        self.seg_len = np.linalg.norm(d, axis=1)
        self.seg_dir = d / self.seg_len[:, None]
        self.seg_heading = np.arctan2(self.seg_dir[:, 1], self.seg_dir[:, 0])

        # curvature of one lap on a uniform grid, smoothed (periodic when closed), then unrolled
        g = max(float(grid_m), 0.05)
        m = max(int(math.ceil(self.lap_length / g)), 4)
        self.grid_m = self.lap_length / m
        s_grid = np.arange(m + 1) * self.grid_m
        s_base = np.concatenate([[0.0], np.cumsum(seg_len)])
        # heading of the base polyline, unwrapped along the lap
        head = np.unwrap(np.arctan2(seg[:, 1], seg[:, 0]))
        seg_mid = 0.5 * (s_base[:-1] + s_base[1:])
        if closed:
            # heading after the last segment continues into segment 0, one full turn further
            turn = head[-1] - head[0] + _wrap(head[0] - head[-1])
            mid_x = np.concatenate([seg_mid - self.lap_length, seg_mid, seg_mid + self.lap_length])
            head_x = np.concatenate([head - turn, head, head + turn])
            theta = np.interp(s_grid, mid_x, head_x)
        else:
            theta = np.interp(s_grid, seg_mid, head) if len(seg_mid) > 1 else np.full_like(s_grid, head[0])
        kappa = np.gradient(theta, self.grid_m)
        sigma = max(float(smoothing_m), 1e-6) / self.grid_m
        kappa = _gauss_smooth(kappa[:-1] if closed else kappa, sigma, periodic=closed)
        if closed:
            kappa = np.concatenate([kappa, kappa[:1]])
        self._kappa_lap = kappa
        self.limit_base = base_lim

    # ----- queries (s is unrolled arc length, 0..length) -----
    def curvature(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=np.float64)
        if self.closed:
            s = np.mod(s, self.lap_length)
        return np.interp(s, np.arange(len(self._kappa_lap)) * self.grid_m, self._kappa_lap)

    def speed_limit(self, s) -> np.ndarray:
        """Legal speed at s: the limit of the point at or before s (limits change at points)."""
        s = np.asarray(s, dtype=np.float64)
        i = np.clip(np.searchsorted(self.s_nodes, s, side="right") - 1, 0, len(self.limit_nodes) - 1)
        return self.limit_nodes[i]

    def point(self, s: float) -> np.ndarray:
        s = min(max(float(s), 0.0), self.length)
        i = min(int(np.searchsorted(self.s_nodes, s, side="right")) - 1, len(self.seg_len) - 1)
        i = max(i, 0)
        return self.points[i] + self.seg_dir[i] * (s - self.s_nodes[i])

    def project(self, xy: np.ndarray, s_hint: float, back: float = 3.0, ahead: float = 8.0):
        """(s, signed lateral offset (left of the path positive), segment index) of the point of
        the path nearest `xy` among the segments within [s_hint - back, s_hint + ahead] (a local
        search: the controller calls it every few centimetres of travel, and a route that passes
        near itself, a figure eight, never makes it jump to the other branch)."""
        lo = max(int(np.searchsorted(self.s_nodes, s_hint - back, side="right")) - 1, 0)
        hi = min(int(np.searchsorted(self.s_nodes, s_hint + ahead, side="right")), len(self.seg_len))
        hi = max(hi, lo + 1)
        p0 = self.points[lo:hi]
        dirs = self.seg_dir[lo:hi]
        lens = self.seg_len[lo:hi]
        rel = xy[None, :] - p0
        u = np.clip(np.einsum("ij,ij->i", rel, dirs), 0.0, lens)
        near = p0 + dirs * u[:, None]
        dist2 = np.einsum("ij,ij->i", xy[None, :] - near, xy[None, :] - near)
        k = int(np.argmin(dist2))
        i = lo + k
        r = rel[k]
        lat = dirs[k, 0] * r[1] - dirs[k, 1] * r[0]
        return float(self.s_nodes[i] + u[k]), float(lat), i


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _gauss_smooth(x: np.ndarray, sigma: float, periodic: bool) -> np.ndarray:
    if sigma < 0.5 or len(x) < 3:
        return x.copy()
    r = int(math.ceil(3 * sigma))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    if periodic:
        reps = int(math.ceil(r / len(x))) + 1
        xp = np.concatenate([x] * (2 * reps + 1))
        y = np.convolve(xp, k, mode="same")
        return y[reps * len(x):(reps + 1) * len(x)]
    xp = np.concatenate([np.full(r, x[0]), x, np.full(r, x[-1])])
    return np.convolve(xp, k, mode="valid")


def plan_speed_profile(track: PathTrack, cruise_factor: float, lat_accel: float, accel: float,
                       decel: float, v0: float, s0: float, stop_at: float | None,
                       step_m: float = 0.5, v_floor: float = 0.0, curve_window_m: float = 4.0):
    """(s grid, planned speed) along the track from s0. `stop_at` = arc length where the car must be
    at rest (open routes), or None. A curve's speed holds while the car is within `curve_window_m`
    of it (the car is a few metres long and its yaw rate lags the path)."""
    end = track.length if stop_at is None else stop_at
    n = max(int(math.ceil((end - s0) / step_m)), 1)
    s = s0 + np.arange(n + 1) * ((end - s0) / n)
    kappa = np.abs(track.curvature(s))
    w = int(round(curve_window_m / max((end - s0) / n, 1e-9)))
    if w > 0:
        padded = np.concatenate([np.full(w, kappa[0]), kappa, np.full(w, kappa[-1])])
        kappa = np.lib.stride_tricks.sliding_window_view(padded, 2 * w + 1).max(axis=1)
    v_curve = np.sqrt(lat_accel / np.maximum(kappa, 1e-6))
    v = np.minimum(track.speed_limit(s) * cruise_factor, v_curve)
    v = np.maximum(v, v_floor)
    if stop_at is not None:
        v[-1] = 0.0
    ds = np.diff(s)
    # backward pass: brake early enough for every slower stretch ahead
    for i in range(n - 1, -1, -1):
        lim = math.sqrt(v[i + 1] * v[i + 1] + 2 * decel * ds[i])
        if v[i] > lim:
            v[i] = lim
    # forward pass: accelerate from the starting speed
    v[0] = min(max(v0, 0.0), v[0])
    for i in range(n):
        lim = math.sqrt(v[i] * v[i] + 2 * accel * ds[i])
        if v[i + 1] > lim:
            v[i + 1] = lim
    return s, v


def profile_duration(s: np.ndarray, v: np.ndarray) -> float:
    """Seconds to drive the profile (trapezoidal in time: dt = 2 ds / (v_i + v_i+1))."""
    vv = v[:-1] + v[1:]
    ds = np.diff(s)
    with np.errstate(divide="ignore"):
        dt = np.where(vv > 1e-9, 2 * ds / np.maximum(vv, 1e-12), np.inf)
    return float(dt.sum())


class RouteFollower:
    """Pure pursuit + PI speed control of one car along a `PathTrack` with a planned profile."""

    def __init__(self, track: PathTrack, profile_s: np.ndarray, profile_v: np.ndarray,
                 vehicle, gains: dict, s_start: float):
        self.track = track
        self.ps, self.pv = profile_s, profile_v
        self.pa = np.gradient(0.5 * profile_v ** 2, profile_s) if len(profile_s) > 1 else np.zeros(1)
        self.veh = vehicle                      # a VehicleHandle
        self.g = gains
        self.s_rear = s_start - vehicle.b
        self.s_centre = s_start
        self.integ = 0.0
        self.steer = 0.0
        self.last_t = None
        p = vehicle.p
        self.m_eff = float(p["mass_total_kg"]) + 4 * float(p["wheel_spin_inertia_kgm2"]) / vehicle.radius ** 2
        self.max_brake_force = float(p["max_brake_torque_nm"]) / vehicle.radius
        self.speed_cap = None                    # optional callable(state) -> m/s (traffic, lights)
        self.v_ref = 0.0
        self.lateral_error = 0.0

    def command(self, st: VehicleState) -> Command:
        g, veh, tr = self.g, self.veh, self.track
        dt = 0.0 if self.last_t is None else st.t - self.last_t
        self.last_t = st.t
        v = st.speed
        # --- where are we on the path
        self.s_rear, _, _ = tr.project(st.rear_axle_xy, self.s_rear)
        self.s_centre, self.lateral_error, _ = tr.project(np.array([st.x, st.y]), self.s_centre)
        # --- steering: pure pursuit on the rear axle
        ld = min(max(g["lookahead_min_m"] + g["lookahead_time_s"] * max(v, 0.0), g["lookahead_min_m"]),
                 g["lookahead_max_m"])
        goal = tr.point(self.s_rear + ld)
        dx, dy = goal[0] - st.rear_axle_xy[0], goal[1] - st.rear_axle_xy[1]
        c, s = math.cos(st.yaw), math.sin(st.yaw)
        gx, gy = c * dx + s * dy, -s * dx + c * dy
        dist = math.hypot(gx, gy)
        if dist > 1e-3:
            kappa = 2.0 * gy / (dist * dist)
            # curvature feed-forward of the path under the car (reduces corner cutting)
            target = math.atan(veh.L * kappa)
        else:
            target = self.steer
        max_d = g["steer_rate_max_rad_s"] * dt
        self.steer += min(max(target - self.steer, -max_d), max_d)
        self.steer = min(max(self.steer, -veh.max_steer), veh.max_steer)
        # --- speed: profile (previewed a little), PI with acceleration feed-forward
        s_ref = self.s_centre + g["speed_preview_s"] * max(v, 0.0)
        v_ref = float(np.interp(s_ref, self.ps, self.pv))
        a_ff = float(np.interp(s_ref, self.ps, self.pa))
        if self.speed_cap is not None:
            cap = float(self.speed_cap(st))
            if cap < v_ref:
                v_ref, a_ff = cap, min(a_ff, 0.0)
        self.v_ref = v_ref
        err = v_ref - v
        if v_ref < 0.05 and v < 0.5 and np.interp(s_ref + 1.0, self.ps, self.pv) < 0.05:  # hold still
            self.integ = 0.0
            return Command(self.steer, 0.0, 1.0)
        self.integ = min(max(self.integ + err * dt, -g["speed_integral_max_mps"]), g["speed_integral_max_mps"])
        a_cmd = a_ff + g["speed_kp_per_s"] * err + g["speed_ki_per_s2"] * self.integ
        force = self.m_eff * a_cmd + veh.resistance(v)
        if force >= 0:
            return Command(self.steer, force * veh.radius, 0.0)
        return Command(self.steer, 0.0, min(-force / self.max_brake_force, 1.0))
