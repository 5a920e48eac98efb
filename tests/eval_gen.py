"""Trajectory generators shared by the tests/test_eval_* files (no tests in here).

Everything is generated from a seed; nothing reads /work/shared.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def make_gt(n: int, seed: int = 0, dt: float = 0.1, speed: float = 10.0) -> np.ndarray:
    """A smooth car-like path in KITTI camera axes (x right, y down, z forward): (n, 4, 4)."""
    rng = np.random.default_rng(seed)
    yaw_rate = np.convolve(rng.normal(0, 0.08, n + 50), np.ones(50) / 50, mode="same")[:n]
    yaw = np.cumsum(yaw_rate * dt * 3)
    pitch = 0.02 * np.sin(np.arange(n) * 0.01 + rng.uniform(0, 6))
    roll = 0.01 * np.sin(np.arange(n) * 0.013 + rng.uniform(0, 6))
    v = speed * (1 + 0.3 * np.sin(np.arange(n) * 0.005 + rng.uniform(0, 6)))
    R = Rotation.from_euler("YXZ", np.stack([yaw, pitch, roll], axis=1)).as_matrix()
    fwd = R[:, :, 2]
    pos = np.cumsum(fwd * (v * dt)[:, None], axis=0)
    pos -= pos[0]
    P = np.tile(np.eye(4), (n, 1, 1))
    P[:, :3, :3] = R
    P[:, :3, 3] = pos
    return P


def small_rot(rng, n, sigma_deg):
    return Rotation.from_rotvec(rng.normal(0, np.deg2rad(sigma_deg), (n, 3))).as_matrix()


def noisy(gt: np.ndarray, seed: int = 1, sigma_t=0.05, sigma_deg=0.3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    est = gt.copy()
    est[:, :3, 3] += rng.normal(0, sigma_t, (len(gt), 3))
    est[:, :3, :3] = est[:, :3, :3] @ small_rot(rng, len(gt), sigma_deg)
    return est


def drifting(gt: np.ndarray, seed: int = 2, sigma_t=0.01, sigma_deg=0.05) -> np.ndarray:
    """Odometry-like: each relative motion perturbed, then re-integrated (errors accumulate)."""
    rng = np.random.default_rng(seed)
    rel = np.linalg.inv(gt[:-1]) @ gt[1:]
    noise = np.tile(np.eye(4), (len(rel), 1, 1))
    noise[:, :3, :3] = small_rot(rng, len(rel), sigma_deg)
    noise[:, :3, 3] = rng.normal(0, sigma_t, (len(rel), 3))
    rel = rel @ noise
    est = np.empty_like(gt)
    est[0] = gt[0]
    for k in range(len(rel)):
        est[k + 1] = est[k] @ rel[k]
    return est


def transformed(est: np.ndarray, seed: int = 3, scale: float = 1.0) -> np.ndarray:
    """A rigid world change T (random rotation, translation) and a scale s: t <- s t, P <- T P."""
    rng = np.random.default_rng(seed)
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
    T[:3, 3] = rng.normal(0, 50, 3)
    out = est.copy()
    out[:, :3, 3] *= scale
    return T @ out


def rot_to_quat_xyzw(R: np.ndarray) -> np.ndarray:
    return Rotation.from_matrix(R).as_quat()


def write_tum(path, stamps, poses) -> None:
    q = rot_to_quat_xyzw(poses[:, :3, :3])
    with open(path, "w") as f:
        for t, p, qq in zip(stamps, poses[:, :3, 3], q):
            f.write(" ".join(repr(float(v)) for v in (t, *p, *qq)) + "\n")


def write_kitti(path, poses) -> None:
    with open(path, "w") as f:
        for p in poses:
            f.write(" ".join(repr(float(v)) for v in p[:3, :4].reshape(-1)) + "\n")
