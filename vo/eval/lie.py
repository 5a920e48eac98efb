"""Batched SE(3)/SO(3) helpers on stacked arrays: (N, 4, 4) poses, (N, 3, 3) rotations.

Every function works on whole stacks at once (no Python loop over poses).

Conventions (evo-compatible, see vo_eval notes section 1.10):

* The SE(3) inverse is the closed form ``[R | t]^-1 = [R^T | -R^T t]`` (what evo uses in
  ``relative_se3``); the KITTI devkit instead inverts the general 4x4 matrix, see
  :func:`affine_inv`.  On low-precision files (KITTI's 6-7 significant digits) the two differ
  by ~1e-7 relative, so each metric uses the inverse of the tool it reproduces.
* The rotation angle of R is the norm of its rotation vector, ``|| log(R) ||``, computed through
  scipy's quaternion extraction (``Rotation.from_matrix(R).magnitude()``), which implicitly
  projects R onto SO(3).  It is *not* ``arccos((tr R - 1) / 2)``.
"""
from __future__ import annotations

import numpy as np

# evo's SO(3) gate: numpy.allclose(det(R), 1, atol=1e-6) and allclose(R^T R, I, atol=1e-6), both
# with numpy's default rtol=1e-5, i.e. |a - b| <= atol + rtol * |b| element-wise.
SO3_ATOL = 1e-6
SO3_RTOL = 1e-5


def se3_inv(P: np.ndarray) -> np.ndarray:
    """Closed-form inverse of stacked rigid transforms: [R^T | -R^T t]."""
    out = np.zeros_like(P)
    # R^T as a transposed view of a contiguous copy and matmul (BLAS): the same rounding as
    # evo's per-pose ``-R.T.dot(t)``, so large coordinates cancel identically in both tools.
    Rt = np.swapaxes(np.ascontiguousarray(P[..., :3, :3]), -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -(Rt @ np.ascontiguousarray(P[..., :3, 3])[..., None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def affine_inv(P: np.ndarray) -> np.ndarray:
    """Exact inverse of stacked affine 4x4 matrices [A | t; 0 1]: [A^-1 | -A^-1 t].

    Equals the KITTI devkit's general (Gauss-Jordan) 4x4 inverse to rounding (~1e-16); unlike
    :func:`se3_inv` it does not assume A is orthonormal.
    """
    out = np.zeros_like(P)
    Ainv = np.linalg.inv(P[..., :3, :3])
    out[..., :3, :3] = Ainv
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Ainv, P[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def relative(Pa: np.ndarray, Pb: np.ndarray) -> np.ndarray:
    """Pa^-1 Pb = [Ra^T Rb | Ra^T (tb - ta)] (evo's relative_se3, closed-form inverse).

    The translations are subtracted before rotating, so kilometre-scale coordinates do not
    cancel after rounding (evo forms -Ra^T ta + Ra^T tb, which loses ~1e-16 of |t| in absolute
    terms; the two agree to that level).
    """
    Rat = np.swapaxes(Pa[..., :3, :3], -1, -2)
    out = np.zeros(np.broadcast_shapes(Pa.shape, Pb.shape))
    out[..., :3, :3] = Rat @ Pb[..., :3, :3]
    out[..., :3, 3] = (Rat @ (Pb[..., :3, 3] - Pa[..., :3, 3])[..., None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def rotation_angle(R: np.ndarray) -> np.ndarray:
    """Rotation angles (radians, in [0, pi]) of stacked 3x3 matrices: || log(R) ||.

    theta = 2 atan2(|q_v|, |q_w|) of the unit quaternion extracted from R (Markley's method,
    via scipy), the geodesic angle that evo reports (`so3_log_angle`).
    """
    from scipy.spatial.transform import Rotation

    R = np.asarray(R, dtype=np.float64).reshape(-1, 3, 3)
    if len(R) == 0:
        return np.zeros(0)
    return np.abs(Rotation.from_matrix(R).magnitude())


def so3_deviation(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per matrix: (max_ij |(R^T R - I)_ij|, det R - 1)."""
    RtR = np.swapaxes(R, -1, -2) @ R
    dev = np.abs(RtR - np.eye(3)).max(axis=(-1, -2))
    return dev, np.linalg.det(R) - 1.0


def is_so3(R: np.ndarray) -> np.ndarray:
    """Element-wise evo gate (allclose semantics with atol=1e-6, rtol=1e-5), one bool per matrix."""
    RtR = np.swapaxes(R, -1, -2) @ R
    eye = np.eye(3)
    orth = (np.abs(RtR - eye) <= SO3_ATOL + SO3_RTOL * eye).all(axis=(-1, -2))
    det_ok = np.abs(np.linalg.det(R) - 1.0) <= SO3_ATOL + SO3_RTOL
    return orth & det_ok


def project_so3(R: np.ndarray) -> np.ndarray:
    """Nearest rotation (Frobenius norm) to each matrix: U diag(1, 1, det(U V^T)) V^T."""
    U, _, Vt = np.linalg.svd(R)
    d = np.sign(np.linalg.det(U @ Vt))
    d[d == 0] = 1.0
    U = U.copy()
    U[..., :, 2] *= d[..., None]
    return U @ Vt
