"""KITTI drift (t_rel, r_rel) against straightforward re-implementations written here.

The reference implementations follow the devkit's loops literally (one segment at a time, plain
Python, a general 4x4 inverse), in float64 and in emulated single precision.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from eval_gen import drifting, make_gt, transformed
from vo.eval import Trajectory, evaluate, kitti_drift

LENGTHS = [100, 200, 300, 400, 500, 600, 700, 800]


def reference_drift(gt, est):
    """Literal float64 devkit loop: returns list of (first, r_err/len, t_err/len, len, speed)."""
    dist = [0.0]
    for i in range(1, len(gt)):
        d = gt[i, :3, 3] - gt[i - 1, :3, 3]
        dist.append(dist[-1] + math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))
    errs = []
    for first in range(0, len(gt), 10):
        for L in LENGTHS:
            last = -1
            for i in range(first, len(dist)):
                if dist[i] > dist[first] + L:
                    last = i
                    break
            if last == -1:
                continue
            dG = np.linalg.inv(gt[first]) @ gt[last]
            dP = np.linalg.inv(est[first]) @ est[last]
            E = np.linalg.inv(dP) @ dG
            c = 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)
            r = math.acos(max(min(c, 1.0), -1.0))
            t = math.sqrt(E[0, 3] ** 2 + E[1, 3] ** 2 + E[2, 3] ** 2)
            errs.append((first, r / L, t / L, L, L / (0.1 * (last - first + 1))))
    return errs


def reference_drift_f32(gt, est):
    """The same loop with the devkit's float/double types emulated with numpy float32 scalars."""
    f = np.float32
    dist = [f(0.0)]
    for i in range(1, len(gt)):
        dx, dy, dz = (f(gt[i - 1, k, 3] - gt[i, k, 3]) for k in range(3))
        dist.append(f(dist[-1] + np.sqrt(f(f(dx * dx) + f(dy * dy)) + f(dz * dz))))
    errs = []
    for first in range(0, len(gt), 10):
        for L in LENGTHS:
            Lf = f(L)
            last = -1
            for i in range(first, len(dist)):
                if dist[i] > f(dist[first] + Lf):
                    last = i
                    break
            if last == -1:
                continue
            E = np.linalg.inv(np.linalg.inv(est[first]) @ est[last]) @ (np.linalg.inv(gt[first]) @ gt[last])
            a, b, c = f(E[0, 0]), f(E[1, 1]), f(E[2, 2])
            d = f(0.5 * (float(f(f(a + b) + c)) - 1.0))
            r = np.arccos(min(max(d, f(-1.0)), f(1.0)))
            tx, ty, tz = f(E[0, 3]), f(E[1, 3]), f(E[2, 3])
            t = np.sqrt(f(f(tx * tx) + f(ty * ty)) + f(tz * tz))
            errs.append((first, f(r / Lf), f(t / Lf)))
    t_sum = f(0.0)
    r_sum = f(0.0)
    for _, r, t in errs:
        t_sum = f(t_sum + t)
        r_sum = f(r_sum + r)
    n = len(errs)
    return errs, float(f(t_sum / f(n))), float(f(r_sum / f(n)))


@pytest.fixture(scope="module")
def pair():
    gt = make_gt(2500, seed=51)
    est = transformed(drifting(gt, seed=52, sigma_t=0.02, sigma_deg=0.05), seed=53)
    # store at KITTI precision (6 significant digits), like real result files
    return np.float64(np.vectorize(lambda v: float(f"{v:.6e}"))(gt)), \
        np.float64(np.vectorize(lambda v: float(f"{v:.6e}"))(est))


def test_drift_matches_straightforward_loop(pair):
    gt, est = pair
    ref = reference_drift(gt, est)
    ours = kitti_drift(gt, est)
    assert ours.segments == len(ref) > 500
    np.testing.assert_array_equal(ours.first, [e[0] for e in ref])
    np.testing.assert_array_equal(ours.length, [e[3] for e in ref])
    np.testing.assert_allclose(ours.r_err, [e[1] for e in ref], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(ours.t_err, [e[2] for e in ref], rtol=1e-10)
    np.testing.assert_allclose(ours.speed, [e[4] for e in ref], rtol=1e-12)
    t_rel = 100 * np.mean([e[2] for e in ref])
    r_rel = 100 * 180 / np.pi * np.mean([e[1] for e in ref])
    assert ours.t_rel_pct == pytest.approx(t_rel, rel=1e-10)
    assert ours.r_rel_deg_per_100m == pytest.approx(r_rel, rel=1e-9)
    for row in ours.per_length:
        sel = [e for e in ref if e[3] == row["length_m"]]
        assert row["n"] == len(sel)
        assert row["t_rel_pct"] == pytest.approx(100 * np.mean([e[2] for e in sel]), rel=1e-10)
    for row in ours.per_speed:
        sel = [e for e in ref if abs(e[4] - row["speed_mps"]) < 2.0]
        assert row["n"] == len(sel) >= 3
        assert row["r_rel_deg_per_100m"] == pytest.approx(100 * 180 / np.pi * np.mean([e[1] for e in sel]),
                                                          rel=1e-9)


def test_devkit_precision_matches_float32_loop(pair):
    gt, est = pair
    errs, t_mean, r_mean = reference_drift_f32(gt, est)
    ours = kitti_drift(gt, est, precision="devkit")
    assert ours.segments == len(errs)
    np.testing.assert_allclose(ours.t_err, [e[2] for e in errs], rtol=2e-7)
    np.testing.assert_allclose(ours.r_err, [e[1] for e in errs], rtol=1e-6, atol=1e-9)
    assert ours.stats_txt == f"{t_mean:f} {r_mean:f}"
    assert ours.t_rel_pct == pytest.approx(100 * t_mean, rel=1e-6)
    assert ours.r_rel_deg_per_100m == pytest.approx(100 * 180 / np.pi * r_mean, rel=1e-5)
    f64 = kitti_drift(gt, est)
    assert ours.t_rel_pct == pytest.approx(f64.t_rel_pct, rel=1e-4)   # single precision is close
    assert ours.t_rel_pct != f64.t_rel_pct                            # ... but not the same maths


def test_drift_invariant_to_rigid_world_change_and_sensitive_to_scale():
    gt = make_gt(2000, seed=61)
    est = drifting(gt, seed=62)
    base = kitti_drift(gt, est)
    moved = kitti_drift(gt, transformed(est, seed=63))
    assert moved.t_rel_pct == pytest.approx(base.t_rel_pct, rel=1e-9)
    assert moved.r_rel_deg_per_100m == pytest.approx(base.r_rel_deg_per_100m, rel=1e-6)
    perfect = kitti_drift(gt, gt.copy())
    assert perfect.t_rel_pct < 1e-10
    half = est.copy()
    half[:, :3, 3] *= 0.5
    assert kitti_drift(gt, half).t_rel_pct > 40.0          # a 2x scale error is ~50 % drift
    # Sim(3) alignment restores the scale before the drift is measured
    ev = evaluate(Trajectory(gt), Trajectory(half), align="sim3")
    assert ev.kitti.t_rel_pct == pytest.approx(base.t_rel_pct, rel=0.05)


def test_short_trajectory_has_no_segments():
    gt = make_gt(60, seed=71)                               # ~60 m: no 100 m segment
    ev = evaluate(Trajectory(gt), Trajectory(drifting(gt)))
    assert ev.kitti.segments == 0 and ev.kitti.t_rel_pct is None
    assert ev.as_dict()["kitti"]["segments"] == 0
