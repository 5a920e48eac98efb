"""DeepVO's relative-pose targets (numpy, float64); the SE(3) math is vo.se3's.

Target convention (one 6-vector per consecutive pair k-1 -> k, DeepVO order: rotation first):

    T_rel = inv(T_{k-1}) @ T_k                     (camera-to-world poses, KITTI convention)
    target = [r_x, r_y, r_z, t_x, t_y, t_z]
      r = log(R_rel) as a rotation vector (axis * angle, radians, so(3) log), |r| < pi
      t = t_rel = R_{k-1}^T (t_k - t_{k-1})     (metres, in the previous camera's frame:
                                                  x right, y down, z forward)

Integration is the exact inverse: T_k = T_{k-1} @ exp(target_k). Not Euler-angle differences.
"""
from __future__ import annotations

import numpy as np

from vo.se3 import chain, from_rotvec_t, relative_poses, to_rotvec_t

__all__ = ["pose_targets", "target_to_matrix", "integrate", "hflip_targets"]


def pose_targets(poses: np.ndarray) -> np.ndarray:
    """(N, 4, 4) poses -> (N-1, 6) targets [rotvec, t] of consecutive pairs (see module doc)."""
    return to_rotvec_t(relative_poses(poses))


def target_to_matrix(x: np.ndarray) -> np.ndarray:
    """(..., 6) [rotvec, t] -> (..., 4, 4)."""
    return from_rotvec_t(x)


def integrate(targets: np.ndarray, start: np.ndarray | None = None) -> np.ndarray:
    """(M, 6) relative poses -> (M+1, 4, 4) absolute poses, the first = start (identity)."""
    return chain(from_rotvec_t(np.asarray(targets, dtype=np.float64).reshape(-1, 6)), start)


def hflip_targets(t: np.ndarray) -> np.ndarray:
    """Targets of the horizontally mirrored sequence (x -> -x in every camera frame).

    R' = M R M and t' = M t with M = diag(-1, 1, 1); the rotation vector becomes (r_x, -r_y, -r_z).
    """
    t = np.array(t, dtype=np.float64, copy=True)
    t[..., 1] *= -1
    t[..., 2] *= -1
    t[..., 3] *= -1
    return t
