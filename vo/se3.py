"""SO(3) and SE(3) for the whole project: numpy float64, on stacked arrays.

Shapes: rotation vectors (..., 3), rotations (..., 3, 3), poses (..., 4, 4) ``[R | t; 0 0 0 1]``
(camera-to-world in the KITTI convention). The batched functions work on whole stacks at once (no
Python loop over poses). This is the bottom floor of the architecture: numpy and scipy only, no torch,
nothing from generator/; the generator (weather), the evaluator and DeepVO all use it.

References:

* [Sola18] J. Sola, J. Deray, D. Atchuthan, "A micro Lie theory for state estimation in robotics",
  arXiv:1812.01537 (2018): Example 4 (SO(3): hat, Exp by the Rodrigues formula, Log), Appendix D
  (SE(3): composition, closed-form inverse).
* [Barfoot17] T. D. Barfoot, "State Estimation for Robotics", Cambridge University Press (2017),
  section 7.1 (rotations and poses, the exponential map and its inverse).
* [Markley08] F. L. Markley, "Unit quaternion from rotation matrix", J. Guidance, Control, and
  Dynamics 31(2), 440-442 (2008): the quaternion extraction behind scipy's ``Rotation.from_matrix``.
* [Umeyama91] S. Umeyama, "Least-squares estimation of transformation parameters between two point
  patterns", IEEE TPAMI 13(4) (1991): the nearest rotation through the SVD, with the det correction.
* evo (``evo/core/lie_algebra.py``): ``se3_inverse``, ``relative_se3``, ``so3_log_angle``, ``is_so3``,
  the conventions the evaluator reproduces.

Conventions (evo-compatible, see vo_eval notes section 1.10):

* The SE(3) inverse is the closed form ``[R | t]^-1 = [R^T | -R^T t]`` (what evo uses in
  ``relative_se3``); the KITTI devkit instead inverts the general 4x4 matrix, see
  :func:`affine_inv`.  On low-precision files (KITTI's 6-7 significant digits) the two differ
  by ~1e-7 relative, so each metric uses the inverse of the tool it reproduces.
* The rotation angle of R is the norm of its rotation vector, ``|| log(R) ||``, computed through
  scipy's quaternion extraction (``Rotation.from_matrix(R).magnitude()``), which implicitly
  projects R onto SO(3).  It is *not* ``arccos((tr R - 1) / 2)``.

Exact bits: three maps are here twice, in two floating-point evaluation orders that agree to ~1e-16
relative but not in the last bit: :func:`so3_exp` / :func:`so3_exp_single`, :func:`so3_log` /
:func:`so3_log_single`, :func:`relative` / :func:`relative_poses`. Files the project writes depend on
each one's exact bits (the weathered images of the frozen cases and the robustness grid: the single
variants; DeepVO targets and predictions, the baselines' and classical VO's pose files: so3_exp, so3_log,
relative_poses; the evaluator's bit-level agreement with evo: relative), so each keeps its own order.
scipy's ``Rotation.from_rotvec`` / ``as_rotvec`` would be a third order, which is why only
:func:`rotation_angle` (where evo itself uses scipy) goes through scipy. New code: use the batched
functions (so3_exp, so3_log, relative).
"""
from __future__ import annotations

import numpy as np

# evo's SO(3) gate: numpy.allclose(det(R), 1, atol=1e-6) and allclose(R^T R, I, atol=1e-6), both
# with numpy's default rtol=1e-5, i.e. |a - b| <= atol + rtol * |b| element-wise.
SO3_ATOL = 1e-6
SO3_RTOL = 1e-5


# -- SO(3) ----------------------------------------------------------------------------------------

def hat(w: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) -> skew-symmetric matrices (..., 3, 3), ``hat(w) @ v = w x v``
    ([Sola18] Example 3; [Barfoot17] the ``^`` operator)."""
    w = np.asarray(w, dtype=np.float64)
    z = np.zeros(w.shape[:-1])
    return np.stack([np.stack([z, -w[..., 2], w[..., 1]], -1),
                     np.stack([w[..., 2], z, -w[..., 0]], -1),
                     np.stack([-w[..., 1], w[..., 0], z], -1)], -2)


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) -> rotation matrices (..., 3, 3).

    Rodrigues ([Sola18] Example 4; [Barfoot17] section 7.1) with K = hat(w), theta = |w|:
    ``R = I + (sin theta / theta) K + ((1 - cos theta) / theta^2) K^2``; below theta = 1e-8 the two
    coefficients are their Taylor series (1 - theta^2/6, 1/2 - theta^2/24).
    """
    w = np.asarray(w, dtype=np.float64)
    th = np.linalg.norm(w, axis=-1)[..., None, None]
    K = hat(w)
    small = th < 1e-8
    ths = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th ** 2 / 6.0, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th ** 2 / 24.0, (1.0 - np.cos(ths)) / ths ** 2)
    return np.eye(3) + a * K + b * (K @ K)


def so3_log(R: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) -> rotation vectors (..., 3), angle in [0, pi].

    theta = arccos((tr R - 1) / 2) and ``w = theta / (2 sin theta) (R - R^T)^vee`` ([Sola18] Example 4);
    below theta = 1e-6 the factor is its Taylor series (1 + theta^2 / 6) / 2. Within 1e-4 of pi, where
    sin theta vanishes, the axis a comes from the symmetric part instead: Rodrigues in the form
    ``R = cos theta I + (1 - cos theta) a a^T + sin theta hat(a)`` ([Barfoot17] section 7.1) gives
    ``(R + I) / 2 = a a^T`` at theta = pi; its largest column, normalised, with the sign of
    ``(R - R^T)^vee`` (accurate to about pi - theta in that band).
    """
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


def so3_exp_single(w: np.ndarray) -> np.ndarray:
    """One rotation vector (3,) -> (3, 3): the map of :func:`so3_exp` in the unit-axis form
    ``R = I + sin theta hat(u) + (1 - cos theta) hat(u)^2``, u = w / theta ([Sola18] Example 4);
    the identity below theta = 1e-12.

    Kept apart from so3_exp for its exact bits (see the module notes): the motion blur of the weather
    effects (generator/weather/blur.py) is computed with it.
    """
    th = float(np.linalg.norm(w))
    if th < 1e-12:
        return np.eye(3)
    k = w / th
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * Kx + (1 - np.cos(th)) * Kx @ Kx


def so3_log_single(R: np.ndarray) -> np.ndarray:
    """One rotation matrix (3, 3) -> rotation vector (3,): ``theta (R - R^T)^vee / (2 sin theta)``
    ([Sola18] Example 4), ``(R - R^T)^vee / 2`` below theta = 1e-9. No special case near pi (it is
    meant for the small rotations between neighbouring frames; :func:`so3_log` handles every angle).

    Kept apart from so3_log for its exact bits (see the module notes): the ego angular velocity of the
    weather effects (generator/weather/geometry.ego_velocity) is computed with it.
    """
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    th = np.arccos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-9:
        return w / 2.0
    return w * th / (2.0 * np.sin(th))


def rotation_angle(R: np.ndarray) -> np.ndarray:
    """Rotation angles (radians, in [0, pi]) of stacked 3x3 matrices: || log(R) ||.

    theta = 2 atan2(|q_v|, |q_w|) of the unit quaternion extracted from R ([Markley08], via scipy),
    the geodesic angle that evo reports (`so3_log_angle`).
    """
    # scipy.spatial takes ~0.4 s to import (it pulls in scipy.sparse); only this function needs it,
    # and the weather effects and classical VO import this module for the exp/log alone.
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
    """Nearest rotation (Frobenius norm) to each matrix: U diag(1, 1, det(U V^T)) V^T ([Umeyama91])."""
    U, _, Vt = np.linalg.svd(R)
    d = np.sign(np.linalg.det(U @ Vt))
    d[d == 0] = 1.0
    U = U.copy()
    U[..., :, 2] *= d[..., None]
    return U @ Vt


# -- SE(3) ----------------------------------------------------------------------------------------

def se3_inv(P: np.ndarray) -> np.ndarray:
    """Closed-form inverse of stacked rigid transforms: [R^T | -R^T t] ([Sola18] Appendix D)."""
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


def relative_poses(poses: np.ndarray) -> np.ndarray:
    """(N, 4, 4) poses -> (N-1, 4, 4) of consecutive pairs, inv(T_{k-1}) @ T_k =
    [R_{k-1}^T R_k | R_{k-1}^T (t_k - t_{k-1})]: the map of :func:`relative`, the rotation of the
    translation by einsum (kept apart for its exact bits, see the module notes)."""
    P = np.asarray(poses, dtype=np.float64)
    Ra, ta = P[:-1, :3, :3], P[:-1, :3, 3]
    Rb, tb = P[1:, :3, :3], P[1:, :3, 3]
    out = np.tile(np.eye(4), (len(P) - 1, 1, 1))
    RaT = np.swapaxes(Ra, -1, -2)
    out[:, :3, :3] = RaT @ Rb
    out[:, :3, 3] = np.einsum("nij,nj->ni", RaT, tb - ta)
    return out


def to_rotvec_t(T: np.ndarray) -> np.ndarray:
    """Poses (N, 4, 4) -> (N, 6) ``[log(R), t]``: rotation vector first, then the translation
    (coordinates of SO(3) x R^3, not the se(3) twist: t is not multiplied by the inverse left Jacobian)."""
    return np.concatenate([so3_log(T[:, :3, :3]), T[:, :3, 3]], axis=1)


def from_rotvec_t(x: np.ndarray) -> np.ndarray:
    """(..., 6) ``[rotvec, t]`` -> poses (..., 4, 4) ``[exp(rotvec) | t]``; inverse of :func:`to_rotvec_t`."""
    x = np.asarray(x, dtype=np.float64)
    T = np.zeros(x.shape[:-1] + (4, 4))
    T[..., :3, :3] = so3_exp(x[..., :3])
    T[..., :3, 3] = x[..., 3:]
    T[..., 3, 3] = 1.0
    return T


def chain(rel: np.ndarray, start: np.ndarray | None = None) -> np.ndarray:
    """(M, 4, 4) relative poses -> (M+1, 4, 4) absolute poses T_0 = start (identity), T_k = T_{k-1} @ rel_k
    (composition, [Sola18] Appendix D), left to right in sequence."""
    out = np.empty((len(rel) + 1, 4, 4))
    out[0] = np.eye(4) if start is None else start
    for k, T in enumerate(rel):
        out[k + 1] = out[k] @ T
    return out
