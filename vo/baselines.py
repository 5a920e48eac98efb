"""Trivial VO baselines for the benchmark tables: zero motion and constant (mean) motion.

zero_motion(n):                 every pose = I (the "did not move" estimate).
constant_motion(n, rel):        T_k = T_{k-1} @ exp(rel), one fixed relative pose per frame; with
                                rel = mean_relative_motion(train poses) it is the training set's mean
                                motion (a constant-velocity model that knows no test data).
Relative poses use vo.deepvo.geometry's convention (rotation vector, translation in the previous frame).
"""
from __future__ import annotations

import numpy as np

from vo.deepvo.geometry import integrate, pose_targets


def zero_motion(n: int) -> np.ndarray:
    return np.tile(np.eye(4), (n, 1, 1))


def mean_relative_motion(pose_lists) -> np.ndarray:
    """Mean [rotvec, t] over all consecutive pairs of the given (N_i, 4, 4) pose arrays."""
    return np.concatenate([pose_targets(p) for p in pose_lists]).mean(axis=0)


def constant_motion(n: int, rel) -> np.ndarray:
    return integrate(np.tile(np.asarray(rel, dtype=np.float64).reshape(1, 6), (n - 1, 1)))
