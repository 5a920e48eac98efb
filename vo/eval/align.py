"""Trajectory alignment: Umeyama SE(3)/Sim(3) on positions, scale only, origin, none.

Umeyama (IEEE PAMI 13(4), 1991), with x = estimate positions, y = reference positions (3 x n):

    mu_x = (1/n) sum x_i,   mu_y = (1/n) sum y_i                              (eq. 34, 35)
    sigma_x^2 = (1/n) sum ||x_i - mu_x||^2                                    (eq. 36)
    Sigma_xy  = (1/n) sum (y_i - mu_y)(x_i - mu_x)^T                          (eq. 38)
    Sigma_xy  = U D V^T (SVD);  S = I, S_33 = -1 if det(U) det(V) < 0        (eq. 39, 43)
    R = U S V^T                                                               (eq. 40)
    c = tr(D S) / sigma_x^2   (Sim(3) only, else c = 1)                       (eq. 42)
    t = mu_y - c R mu_x                                                       (eq. 41)

Only positions enter the fit (as in evo).  How the result is applied (evo's convention):

* ``se3``:   P_i <- [R | t] P_i
* ``sim3``:  t_i <- c t_i first (rotations untouched), then P_i <- [R | t] P_i
* ``scale``: t_i <- c t_i only, with c from the full Sim(3) solution (evo ``-s``)
* ``origin``: T = Q_0 P_0^-1, P_i <- T P_i (first poses coincide)
* ``none``

``n_align`` fits on the first n poses and applies the transform to all of them.

Degeneracy: evo only rejects a covariance whose rank (singular values > eps(float64)) is
below 2, which lets an almost straight line through with a meaningless rotation about it.  We
reject, with a clear message, a static trajectory (spread below 1e-12 m) or one whose second
singular value is below 1e-10 of the first (collinear to numerical precision).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vo.eval.errors import DegenerateError, EvalError
from vo.se3 import se3_inv

METHODS = ("se3", "sim3", "scale", "origin", "none")
COLLINEAR_RATIO = 1e-10


@dataclass
class Alignment:
    """The transform applied to the estimate: p -> scale * R p + translation (for se3/sim3)."""

    method: str
    scale: float = 1.0
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    n_aligned: int | None = None

    def as_dict(self) -> dict:
        return {"method": self.method, "scale": float(self.scale),
                "rotation": np.asarray(self.rotation).tolist(),
                "translation": np.asarray(self.translation).tolist(),
                "n_aligned": self.n_aligned}


def umeyama(x: np.ndarray, y: np.ndarray, with_scale: bool = False):
    """Least-squares (R, t, c) minimising sum ||y_i - (c R x_i + t)||^2; x, y are (n, 3).

    Raises DegenerateError for static or collinear point sets.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if x.shape != y.shape or x.ndim != 2 or x.shape[1] != 3:
        raise EvalError(f"alignment needs two (n, 3) point sets of equal shape, got {x.shape} and {y.shape}")
    n = len(x)
    if n < 3:
        raise DegenerateError(f"alignment needs at least 3 poses, got {n}")
    mu_x = x.mean(axis=0)
    mu_y = y.mean(axis=0)
    xc = x - mu_x
    yc = y - mu_y
    sigma_x2 = float(np.sum(xc * xc)) / n
    cov = (yc.T @ xc) / n
    U, d, Vt = np.linalg.svd(cov)
    for label, pts in (("estimate", xc), ("reference", yc)):
        spread = np.linalg.svd(pts / np.sqrt(n), compute_uv=False)
        if spread[0] < 1e-12:
            raise DegenerateError(f"cannot align: the {label} trajectory is static "
                                  f"(all {n} aligned positions coincide); use --align none or origin")
        if spread[1] < COLLINEAR_RATIO * spread[0]:
            raise DegenerateError(f"cannot align: the {label} trajectory is a straight line, so the "
                                  f"rotation about it is undetermined; use --align none or origin")
    if d[1] <= np.finfo(np.float64).eps or d[1] < COLLINEAR_RATIO * d[0]:
        raise DegenerateError("cannot align: degenerate covariance rank between estimate and reference")
    S = np.eye(3)
    if np.linalg.det(U) * np.linalg.det(Vt) < 0.0:
        S[2, 2] = -1.0
    R = U @ S @ Vt
    c = float(np.trace(np.diag(d) @ S) / sigma_x2) if with_scale else 1.0
    t = mu_y - c * (R @ mu_x)
    return R, t, c


def apply_sim3(poses: np.ndarray, R: np.ndarray, t: np.ndarray, c: float = 1.0) -> np.ndarray:
    """t_i <- c t_i, then P_i <- [R | t] P_i (rotations stay in SO(3))."""
    out = poses.copy()
    out[:, :3, 3] *= c
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T @ out


def align(est: np.ndarray, ref: np.ndarray, method: str = "se3", n_align: int | None = None):
    """Align estimate poses (N, 4, 4) to reference poses; returns (aligned poses, Alignment)."""
    if method not in METHODS:
        raise EvalError(f"unknown alignment {method!r}; choose one of {', '.join(METHODS)}")
    if len(est) != len(ref):
        raise EvalError(f"alignment needs as many estimate as reference poses ({len(est)} vs {len(ref)})")
    if method == "none":
        return est.copy(), Alignment("none")
    if method == "origin":
        T = ref[0] @ se3_inv(est[0])
        return T @ est, Alignment("origin", 1.0, T[:3, :3].copy(), T[:3, 3].copy(), 1)
    n = len(est) if n_align is None or n_align <= 0 else min(int(n_align), len(est))
    R, t, c = umeyama(est[:n, :3, 3], ref[:n, :3, 3], with_scale=method in ("sim3", "scale"))
    if method == "scale":
        out = est.copy()
        out[:, :3, 3] *= c
        return out, Alignment("scale", c, np.eye(3), np.zeros(3), n)
    if method == "se3":
        c = 1.0
    return apply_sim3(est, R, t, c), Alignment(method, c, R, t, n)
