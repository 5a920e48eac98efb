"""SE(3) helpers for relative-pose targets (numpy, float64).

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


def _hat(w: np.ndarray) -> np.ndarray:
    w = np.asarray(w, dtype=np.float64)
    z = np.zeros(w.shape[:-1])
    return np.stack([np.stack([z, -w[..., 2], w[..., 1]], -1),
                     np.stack([w[..., 2], z, -w[..., 0]], -1),
                     np.stack([-w[..., 1], w[..., 0], z], -1)], -2)


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) -> rotation matrices (..., 3, 3) (Rodrigues)."""
    w = np.asarray(w, dtype=np.float64)
    th = np.linalg.norm(w, axis=-1)[..., None, None]
    K = _hat(w)
    small = th < 1e-8
    ths = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th ** 2 / 6.0, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th ** 2 / 24.0, (1.0 - np.cos(ths)) / ths ** 2)
    return np.eye(3) + a * K + b * (K @ K)


def so3_log(R: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) -> rotation vectors (..., 3), angle in [0, pi]."""
    R = np.asarray(R, dtype=np.float64)
    shape = R.shape[:-2]
    R = R.reshape(-1, 3, 3)
    cos = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    th = np.arccos(cos)
    v = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], -1)
    out = np.empty((len(R), 3))
    small = th < 1e-6
    near_pi = th > np.pi - 1e-4
    reg = ~small & ~near_pi
    out[small] = 0.5 * v[small] * (1.0 + th[small, None] ** 2 / 6.0)
    out[reg] = v[reg] * (th[reg] / (2.0 * np.sin(th[reg])))[:, None]
    for i in np.nonzero(near_pi)[0]:           # axis from the symmetric part (R + I) / 2 = a a^T
        B = (R[i] + np.eye(3)) / 2.0
        j = int(np.argmax(np.diag(B)))
        axis = B[:, j] / np.sqrt(max(B[j, j], 1e-300))
        if np.dot(axis, v[i]) < 0:
            axis = -axis
        out[i] = axis / np.linalg.norm(axis) * th[i]
    return out.reshape(shape + (3,))


def relative_poses(poses: np.ndarray) -> np.ndarray:
    """(N, 4, 4) camera-to-world poses -> (N-1, 4, 4) inv(T_{k-1}) @ T_k."""
    P = np.asarray(poses, dtype=np.float64)
    Ra, ta = P[:-1, :3, :3], P[:-1, :3, 3]
    Rb, tb = P[1:, :3, :3], P[1:, :3, 3]
    out = np.tile(np.eye(4), (len(P) - 1, 1, 1))
    RaT = np.swapaxes(Ra, -1, -2)
    out[:, :3, :3] = RaT @ Rb
    out[:, :3, 3] = np.einsum("nij,nj->ni", RaT, tb - ta)
    return out


def pose_targets(poses: np.ndarray) -> np.ndarray:
    """(N, 4, 4) poses -> (N-1, 6) targets [rotvec, t] of consecutive pairs (see module doc)."""
    rel = relative_poses(poses)
    return np.concatenate([so3_log(rel[:, :3, :3]), rel[:, :3, 3]], axis=1)


def target_to_matrix(x: np.ndarray) -> np.ndarray:
    """(..., 6) [rotvec, t] -> (..., 4, 4)."""
    x = np.asarray(x, dtype=np.float64)
    T = np.zeros(x.shape[:-1] + (4, 4))
    T[..., :3, :3] = so3_exp(x[..., :3])
    T[..., :3, 3] = x[..., 3:]
    T[..., 3, 3] = 1.0
    return T


def integrate(targets: np.ndarray, start: np.ndarray | None = None) -> np.ndarray:
    """(M, 6) relative poses -> (M+1, 4, 4) absolute poses, the first = start (identity)."""
    rel = target_to_matrix(np.asarray(targets, dtype=np.float64).reshape(-1, 6))
    out = np.empty((len(rel) + 1, 4, 4))
    out[0] = np.eye(4) if start is None else start
    for k, T in enumerate(rel):
        out[k + 1] = out[k] @ T
    return out


def hflip_targets(t: np.ndarray) -> np.ndarray:
    """Targets of the horizontally mirrored sequence (x -> -x in every camera frame).

    R' = M R M and t' = M t with M = diag(-1, 1, 1); the rotation vector becomes (r_x, -r_y, -r_z).
    """
    t = np.array(t, dtype=np.float64, copy=True)
    t[..., 1] *= -1
    t[..., 2] *= -1
    t[..., 3] *= -1
    return t
