"""vo.se3, the project's one SO(3)/SE(3) module: against scipy's Rotation, against the closed forms, and
the twin evaluation orders (kept for exact bits) against each other."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from vo import se3


def rotvecs(n, seed=0):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    angles = rng.choice([0.0, 1e-12, 1e-9, 1e-7, 1e-4, 0.05, 0.5, 1.5, 3.0, np.pi - 1e-5], size=(n, 1))
    return d * angles


def poses(n, seed=1, scale=100.0):
    rng = np.random.default_rng(seed)
    P = np.tile(np.eye(4), (n, 1, 1))
    P[:, :3, :3] = Rotation.from_rotvec(rng.normal(size=(n, 3))).as_matrix()
    P[:, :3, 3] = rng.normal(size=(n, 3)) * scale
    return P


def test_is_the_bottom_floor():
    """numpy and scipy only: no torch, nothing from generator/ (and scipy only when an angle is asked)."""
    code = ("import sys, vo.se3; bad = [m for m in sys.modules if m.split('.')[0] in "
            "('torch', 'generator', 'scenes', 'cv2', 'pyrender', 'scipy')]; print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_hat_is_the_cross_product():
    rng = np.random.default_rng(2)
    w, v = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", se3.hat(w), v), np.cross(w, v), atol=1e-15)


def test_exp_and_log_match_scipy_at_every_angle():
    w = rotvecs(400)
    R = se3.so3_exp(w)
    np.testing.assert_allclose(R, Rotation.from_rotvec(w).as_matrix(), atol=1e-14)
    far = np.linalg.norm(w, axis=1) < np.pi - 1e-4
    np.testing.assert_allclose(se3.so3_log(R[far]), w[far], atol=1e-8)
    np.testing.assert_allclose(se3.so3_log(R[far]), Rotation.from_matrix(R[far]).as_rotvec(), atol=1e-8)
    # within 1e-4 of pi the axis comes from (R + I) / 2 alone: accurate to about pi - theta
    np.testing.assert_allclose(se3.so3_log(R[~far]), w[~far], atol=1e-4)
    assert se3.so3_exp(w[0]).shape == (3, 3) and se3.so3_log(R[0]).shape == (3,)
    assert se3.so3_exp(w.reshape(20, 20, 3)).shape == (20, 20, 3, 3)


def test_log_at_exactly_pi_picks_a_valid_axis():
    for axis in np.eye(3):
        R = Rotation.from_rotvec(axis * np.pi).as_matrix()
        w = se3.so3_log(R)
        assert np.linalg.norm(w) == pytest.approx(np.pi)
        np.testing.assert_allclose(se3.so3_exp(w), R, atol=1e-12)


def test_single_variants_are_the_same_maps():
    w = rotvecs(300, seed=3)
    w = w[np.linalg.norm(w, axis=1) < 3.0]               # so3_log_single has no near-pi branch
    R = se3.so3_exp(w)
    single = np.stack([se3.so3_exp_single(x) for x in w])
    np.testing.assert_allclose(single, R, atol=1e-12)     # the identity below |w| = 1e-12
    np.testing.assert_allclose(np.stack([se3.so3_log_single(r) for r in R]), se3.so3_log(R), atol=1e-9)


def test_rotation_angle_is_the_geodesic_angle():
    w = rotvecs(200, seed=4)
    np.testing.assert_allclose(se3.rotation_angle(se3.so3_exp(w)), np.linalg.norm(w, axis=1), atol=1e-8)
    assert se3.rotation_angle(np.zeros((0, 3, 3))).shape == (0,)


def test_inverses_and_relative_poses():
    P = poses(50)
    eye = np.broadcast_to(np.eye(4), P.shape)
    np.testing.assert_allclose(se3.se3_inv(P) @ P, eye, atol=1e-12)
    np.testing.assert_allclose(se3.affine_inv(P), np.linalg.inv(P), rtol=1e-12, atol=1e-12)
    rel = se3.relative(P[:-1], P[1:])
    np.testing.assert_allclose(rel, np.linalg.inv(P[:-1]) @ P[1:], atol=1e-12)
    np.testing.assert_allclose(se3.relative_poses(P), rel, rtol=1e-15, atol=1e-12)
    assert se3.relative(P[0], P).shape == P.shape                  # broadcasts one against a stack


def test_rotvec_t_coordinates_round_trip_and_chain_integrates():
    P = poses(30, seed=5, scale=10.0)
    rel = se3.relative_poses(P)
    x = se3.to_rotvec_t(rel)
    assert x.shape == (29, 6)
    np.testing.assert_allclose(se3.from_rotvec_t(x), rel, atol=1e-12)
    np.testing.assert_allclose(se3.chain(rel, P[0]), P, atol=1e-9)
    np.testing.assert_array_equal(se3.chain(rel[:0])[0], np.eye(4))


def test_so3_gate_and_projection():
    R = se3.so3_exp(rotvecs(20, seed=6))
    assert se3.is_so3(R).all()
    dev, ddet = se3.so3_deviation(R)
    assert dev.max() < 1e-14 and np.abs(ddet).max() < 1e-14
    noisy = R + np.random.default_rng(7).normal(size=R.shape) * 1e-3
    assert not se3.is_so3(noisy).any()
    Q = se3.project_so3(noisy)
    assert se3.is_so3(Q).all()
    np.testing.assert_allclose(Q, R, atol=1e-2)
    reflected = R * np.array([1.0, 1.0, -1.0])            # det -1: projected to a rotation, not a reflection
    assert (np.linalg.det(se3.project_so3(reflected)) > 0).all()
