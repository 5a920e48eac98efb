"""The MuJoCo ego car: route tracking, speed profile, body motion, timing, determinism, bad input.

Routes are built here (straight, a rounded-rectangle city block, an S-curve), independent of scenes/.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from generator.simulation import (CarSpec, GroundSpec, Simulation, SimulationInputError, build_model_xml,
                                  resolve_params, simulate_ego)
from scenes.world import Route

LIMIT = 13.9  # 50 km/h


# ----------------------------------------------------------------------------- routes
def _line(p0, p1, step):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    n = max(int(math.ceil(np.linalg.norm(p1 - p0) / step)), 1)
    return p0 + (np.arange(n) / n)[:, None] * (p1 - p0)


def _arc(c, r, a0, a1, step):
    n = max(int(math.ceil(abs(a1 - a0) * r / step)), 1)
    a = a0 + (a1 - a0) * np.arange(n) / n
    return np.stack([c[0] + r * np.cos(a), c[1] + r * np.sin(a)], 1)


def straight_route(length=400.0, limit=LIMIT, step=0.5):
    pts = np.vstack([_line((0, 0), (length, 0), step), [[length, 0]]])
    return Route(pts, np.full(len(pts), limit), False)


def block_route(w=100.0, h=80.0, r=8.0, limit=LIMIT, step=0.5):
    """A city block: rounded rectangle, counter-clockwise, from the middle of the south side."""
    x0, x1, y0, y1 = -w / 2, w / 2, -h / 2, h / 2
    pts = np.vstack([
        _line((0, y0), (x1 - r, y0), step), _arc((x1 - r, y0 + r), r, -np.pi / 2, 0, step),
        _line((x1, y0 + r), (x1, y1 - r), step), _arc((x1 - r, y1 - r), r, 0, np.pi / 2, step),
        _line((x1 - r, y1), (x0 + r, y1), step), _arc((x0 + r, y1 - r), r, np.pi / 2, np.pi, step),
        _line((x0, y1 - r), (x0, y0 + r), step), _arc((x0 + r, y0 + r), r, np.pi, 1.5 * np.pi, step),
        _line((x0 + r, y0), (0, y0), step)])
    return Route(pts, np.full(len(pts), limit), True)


def block_corner_entries(w=100.0, h=80.0, r=8.0):
    """(x, y) where each of the block's arcs begins."""
    x0, x1, y0, y1 = -w / 2, w / 2, -h / 2, h / 2
    return np.array([(x1 - r, y0), (x1, y1 - r), (x0 + r, y1), (x0, y0 + r)])


def s_curve_route(r=30.0, lead=60.0, tail=300.0, limit=LIMIT, step=0.5):
    """Straight, 90 deg left, 90 deg right, straight (an open route)."""
    pts = np.vstack([
        _line((0, 0), (lead, 0), step),
        _arc((lead, r), r, -np.pi / 2, 0, step),
        _arc((lead + 2 * r, r), r, np.pi, np.pi / 2, step),
        _line((lead + 2 * r, 2 * r), (lead + 2 * r + tail, 2 * r), step), [[lead + 2 * r + tail, 2 * r]]])
    return Route(pts, np.full(len(pts), limit), False)


# ----------------------------------------------------------------------------- helpers
def lateral_errors(route: Route, xy: np.ndarray) -> np.ndarray:
    P = np.vstack([route.points, route.points[:1]]) if route.closed else route.points
    a, d = P[:-1], np.diff(P, axis=0)
    L2 = (d ** 2).sum(1)
    out = np.empty(len(xy))
    for i, p in enumerate(xy):
        t = np.clip(((p - a) * d).sum(1) / L2, 0, 1)
        out[i] = np.sqrt(((p - (a + t[:, None] * d)) ** 2).sum(1)).min()
    return out


def pitch_roll_deg(T):
    R = T[:, :3, :3]
    return np.degrees(np.arcsin(-R[:, 2, 0])), np.degrees(np.arctan2(R[:, 2, 1], R[:, 2, 2]))


@pytest.fixture(scope="module")
def block():
    route = block_route()
    return route, simulate_ego(route, 700, fps=10.0, seed=0)   # a bit over a lap


@pytest.fixture(scope="module")
def scurve():
    route = s_curve_route()
    return route, simulate_ego(route, 250, fps=10.0, seed=3)


# ----------------------------------------------------------------------------- tracking
def test_block_lateral_tracking(block):
    route, tr = block
    e = lateral_errors(route, tr.T_world_body[:, :2, 3])
    assert np.sqrt(np.mean(e ** 2)) < 0.3, np.sqrt(np.mean(e ** 2))
    assert e.max() < 1.0, e.max()
    # it really went round: a full lap of ~346 m
    dist = np.linalg.norm(np.diff(tr.T_world_body[:, :2, 3], axis=0), axis=1).sum()
    assert dist > 360


def test_scurve_and_straight_tracking(scurve):
    route, tr = scurve
    e = lateral_errors(route, tr.T_world_body[:, :2, 3])
    assert np.sqrt(np.mean(e ** 2)) < 0.3 and e.max() < 1.0, (np.sqrt(np.mean(e ** 2)), e.max())
    straight = straight_route(300)
    tr2 = simulate_ego(straight, 150)
    assert np.abs(tr2.T_world_body[:, 1, 3]).max() < 0.05
    assert np.abs(tr2.yaw_rate).max() < 0.01


# ----------------------------------------------------------------------------- speed profile
def test_speed_profile_is_realistic(block):
    route, tr = block
    v = tr.speed_mps
    drv = tr.params["driver"]
    assert v[0] == pytest.approx(0.0, abs=1e-3)              # starts from rest
    assert v.max() <= LIMIT * drv["cruise_factor"] + 0.3     # below the limit, at the driver's cruise
    assert v.max() > 9.0 and v.min() > -0.05
    assert 4.0 < np.median(v) < 13.0
    acc = np.diff(v) * 10.0
    assert acc.max() < 2.5 and acc.min() > -3.5, (acc.min(), acc.max())
    # accelerates at ~1-2 m/s^2 from rest
    assert 0.8 < (v[30] - v[0]) / 3.0 < 2.2


def test_slows_before_corners(block):
    route, tr = block
    drv = tr.params["driver"]
    v_corner = math.sqrt(drv["lat_accel_max_mps2"] * 8.0)
    xy, v = tr.T_world_body[:, :2, 3], tr.speed_mps
    for c in block_corner_entries():
        d = np.linalg.norm(xy - c, axis=1)
        k = int(np.argmin(d))
        assert d[k] < 1.0
        # at the corner entry it is already down to the corner speed (braked before it)
        assert v[k] < v_corner + 0.5, (c, v[k], v_corner)
        # and was faster 25 m before
        before = np.nonzero((np.arange(len(v)) < k) & (np.abs(d - 25.0) < 1.5))[0]
        if len(before):
            assert v[before[-1]] > v[k] + 1.5
    # lateral acceleration stays near the driver's comfort limit
    a_lat = np.abs(v * tr.yaw_rate)
    assert a_lat.max() < drv["lat_accel_max_mps2"] + 1.0


def test_slows_before_a_lower_limit():
    route = straight_route(450)
    route.speed_limit_mps[route.points[:, 0] >= 250] = 8.0
    tr = simulate_ego(route, 320, params={"driver": {"cruise_factor": 0.9}})
    x, v = tr.T_world_body[:, 0, 3], tr.speed_mps
    at = int(np.argmin(np.abs(x - 250)))
    assert x[-1] > 270
    assert v[at] <= 8.0 * 0.9 + 0.3                 # already slow when the limit starts
    assert np.all(v[x > 250] <= 8.0 * 0.9 + 0.3)
    assert v[np.argmin(np.abs(x - 200))] > 11.0      # was cruising before


def test_open_route_stops_before_its_end():
    route = straight_route(180)
    params = {"driver": {"cruise_factor": 0.8, "accel_mps2": 1.5, "decel_mps2": 2.0}}
    tr = simulate_ego(route, 190, params=params)
    assert tr.T_world_body[-1, 0, 3] < 180.0
    assert tr.speed_mps[-1] < tr.speed_mps.max() - 2.0   # braking for the end
    assert np.all(np.diff(tr.T_world_body[:, 0, 3]) > -1e-6)


# ----------------------------------------------------------------------------- body motion
def test_pitch_and_roll_come_from_the_suspension(block, scurve):
    for route, tr in (block, scurve):
        pitch, roll = pitch_roll_deg(tr.T_world_body)
        assert np.abs(pitch).max() < 3.0 and np.abs(roll).max() < 3.0
        assert np.abs(pitch).max() > 0.2                  # squat / dive
        assert np.abs(roll).max() > 0.3                   # roll in turns
        assert np.abs(tr.T_world_body[:, 2, 3]).max() < 0.02   # heave: millimetres, on a flat road
    route, tr = block
    pitch, roll = pitch_roll_deg(tr.T_world_body)
    v = tr.speed_mps
    acc = np.gradient(v, 0.1)
    # dive when braking (nose down = positive pitch about y), squat when accelerating
    assert np.mean(pitch[acc < -1.0]) > 0.1 and np.mean(pitch[acc > 0.8]) < -0.1
    # counter-clockwise loop: left turns roll the body to the right (positive roll about x)
    turning = tr.yaw_rate > 0.3
    assert np.mean(roll[turning]) > 0.3
    # at rest at t = 0 the body frame is level on the ground
    assert abs(pitch[0]) < 1e-3 and abs(roll[0]) < 1e-3 and abs(tr.T_world_body[0, 2, 3]) < 1e-4


def test_trajectory_is_smooth(block):
    route, tr = block
    T = tr.T_world_body
    step = np.linalg.norm(np.diff(T[:, :3, 3], axis=0), axis=1)
    assert step.max() < 15.0 / 10.0
    v_mid = 0.5 * (tr.speed_mps[1:] + tr.speed_mps[:-1])
    assert np.abs(step - np.abs(v_mid) / 10.0).max() < 0.05   # positions agree with the speeds
    Rrel = np.einsum("kji,kjl->kil", T[:-1, :3, :3], T[1:, :3, :3])
    ang = np.arccos(np.clip((np.trace(Rrel, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert ang.max() < 0.08                                      # < 4.6 deg per frame
    assert np.abs(np.diff(tr.yaw_rate)).max() < 0.15
    assert np.allclose(np.einsum("kij,kil->kjl", T[:, :3, :3], T[:, :3, :3]), np.eye(3), atol=1e-9)
    assert np.all(T[:, 3] == np.array([0, 0, 0, 1.0]))


# ----------------------------------------------------------------------------- time, determinism
def test_frames_at_exact_times():
    route = block_route()
    for fps, dt_expected, sub in ((10.0, 0.002, 50), (30.0, 1 / 510, 17)):
        tr = simulate_ego(route, 12, fps=fps)
        assert tr.times.shape == (12,) and tr.T_world_body.shape == (12, 4, 4)
        assert np.array_equal(tr.times, np.arange(12) / fps)
        ph = tr.params["physics"]
        assert ph["substeps_per_frame"] == sub
        assert ph["timestep_s"] == pytest.approx(dt_expected, rel=1e-12)
        assert ph["substeps_per_frame"] * ph["timestep_s"] * fps == pytest.approx(1.0, rel=1e-12)


def test_deterministic_and_seeded(scurve):
    route, tr = scurve
    again = simulate_ego(route, 250, fps=10.0, seed=3)
    for a, b in ((tr.T_world_body, again.T_world_body), (tr.speed_mps, again.speed_mps),
                 (tr.yaw_rate, again.yaw_rate), (tr.times, again.times)):
        assert a.tobytes() == b.tobytes()
    other = simulate_ego(route, 250, fps=10.0, seed=4)
    assert other.params["driver"]["cruise_factor"] != tr.params["driver"]["cruise_factor"]
    assert not np.array_equal(other.T_world_body, tr.T_world_body)
    # fixing one driver trait keeps the others drawn from the seed
    fixed = resolve_params(3, 10.0, {"driver": {"cruise_factor": 0.9}})["driver"]
    assert fixed["cruise_factor"] == 0.9 and fixed["accel_mps2"] == tr.params["driver"]["accel_mps2"]


def test_params_and_progress():
    import yaml

    calls = []
    tr = simulate_ego(block_route(), 20, progress=calls.append)
    assert calls == list(range(1, 21))
    p = tr.params
    for section, keys in {"physics": ("timestep_s", "substeps_per_frame", "control_rate_hz", "integrator"),
                          "vehicle": ("mass_total_kg", "wheelbase_m", "spring_rate_front_n_per_m",
                                      "damper_rate_rear_ns_per_m", "max_brake_torque_nm", "tyre_friction"),
                          "controller": ("lookahead_min_m", "speed_kp_per_s", "speed_ki_per_s2"),
                          "driver": ("cruise_factor", "accel_mps2", "decel_mps2", "lat_accel_max_mps2")}.items():
        for k in keys:
            assert k in p[section], (section, k)
    assert p["vehicle"]["mass_total_kg"] == 1500.0
    text = yaml.safe_dump(p)                                   # plain types only
    assert yaml.safe_load(text) == p


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("frames", [0, -5, 2.5, None, True])
def test_bad_frames(frames):
    with pytest.raises(ValueError, match="frames"):
        simulate_ego(block_route(), frames)


@pytest.mark.parametrize("fps", [0, -10.0, float("nan"), float("inf"), "fast"])
def test_bad_fps(fps):
    with pytest.raises(ValueError, match="fps"):
        simulate_ego(block_route(), 10, fps=fps)


def test_too_short_open_route():
    with pytest.raises(ValueError, match="route too short.*at least ~\\d+ m"):
        simulate_ego(straight_route(100), 300)
    with pytest.raises(ValueError, match="route too short"):
        simulate_ego(straight_route(2.5), 5)


def test_bad_route_and_params():
    with pytest.raises(ValueError, match="points"):
        simulate_ego(Route(np.zeros((1, 2)), np.zeros(1), False), 5)
    with pytest.raises(ValueError, match="speed_limit"):
        simulate_ego(Route(np.zeros((5, 2)) + np.arange(5)[:, None], np.zeros(3), False), 5)
    with pytest.raises(ValueError, match="unknown simulation parameter"):
        simulate_ego(block_route(), 5, params={"driver": {"speed": 3}})
    with pytest.raises(ValueError, match="unknown vehicle parameter"):
        simulate_ego(block_route(), 5, params={"vehicle": {"wings": 2}})
    with pytest.raises(SimulationInputError):
        simulate_ego(block_route(), 5, params={"physics": {"timestep_s": 0.5}})


# ----------------------------------------------------------------------------- several cars
def test_several_cars_in_one_model():
    """Traffic plugs in as more cars (own prefix, own controller) in the same model."""
    from generator.controller import PathTrack, RouteFollower, plan_speed_profile
    from generator.simulation import Agent
    from generator.vehicle import VehicleHandle, resolve_vehicle

    P = resolve_params(0, 10.0, None)
    van = resolve_vehicle({"mass_total_kg": 2500.0, "length_m": 5.2, "height_m": 2.2})
    cars = [CarSpec("ego", P["vehicle"], 0.0, 0.0, 0.0),
            CarSpec("car1", van, 0.0, 3.5, 0.0, rgba="0.2 0.3 0.8 1", chassis_collides=True)]
    sim = Simulation(build_model_xml(cars, GroundSpec(), P["physics"]["timestep_s"], "implicitfast"),
                     10.0, P["physics"]["timestep_s"], P["physics"]["control_every_steps"])
    handles = [VehicleHandle(sim.model, c.prefix, c.params) for c in cars]
    sim.settle(1.0, handles)
    for h, lane_y, cruise in zip(handles, (0.0, 3.5), (0.7, 0.5)):
        pts = np.stack([np.arange(0, 300, 0.5), np.full(600, lane_y)], 1)
        track = PathTrack(pts, False, np.full(600, LIMIT))
        s, v = plan_speed_profile(track, cruise, 2.5, 1.5, 2.0, 0.0, 0.0, 290.0)
        sim.agents.append(Agent(h, RouteFollower(track, s, v, h, P["controller"], 0.0)))
    for _ in range(80):
        sim.advance_frame()
    x = [h.pose(sim.data)[0][0] for h in handles]
    assert x[0] > x[1] + 5.0 > 5.0          # both drive, each at its own speed
    assert abs(handles[1].pose(sim.data)[0][1] - 3.5) < 0.1
