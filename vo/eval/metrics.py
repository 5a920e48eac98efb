"""APE (absolute pose error, "ATE") and RPE (relative pose error), evo's definitions.

APE (vo_eval notes section 1.4), for associated, aligned poses P_i (estimate), Q_i (reference):

    E_i = P_i^-1 Q_i                                   (closed-form SE(3) inverse)
    trans_i = || p_i - q_i ||                          [m]   (= || trans(E_i) ||)
    rot_i   = || log(rot(E_i)) ||  in degrees          [deg] (rotation-vector norm, not arccos)
    full_i  = || E_i - I_4 ||_F                        [-]

RPE (section 1.5), for index pairs (i, j):

    E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)
    trans_ij = || trans(E_ij) ||,  rot_ij = || log(rot(E_ij)) || in degrees

Pairs (evo ``id_pairs_from_delta``), chosen on the estimate unless ``pairs_from_reference``:

* ``frames``, consecutive: ids = 0, d, 2d, ...; pairs (ids_k, ids_k+1).  All pairs: (i, i + d).
* ``m``, consecutive: walk the path accumulating step lengths from 0; when the sum reaches
  delta (>=) emit the index and restart the sum; pairs are consecutive emitted indices starting at
  index 0 (evo >= 1.37).  All pairs: for each i, j = argmin_{j > i} |(d_j - d_i) - delta| with
  d the cumulative path length, kept if that difference is <= tol * delta (tol 0.1).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vo.eval.errors import EvalError
from vo.se3 import is_so3, relative, rotation_angle

RPE_UNITS = ("frames", "m")


@dataclass
class APEResult:
    trans_m: np.ndarray
    rot_deg: np.ndarray
    full: np.ndarray


@dataclass
class RPEResult:
    delta: float
    unit: str
    pairs: np.ndarray          # (K, 2) index pairs into the associated trajectories
    trans_m: np.ndarray
    rot_deg: np.ndarray


def _angles_deg(R: np.ndarray, what: str) -> np.ndarray:
    ok = is_so3(R)
    if not ok.all():
        k = int(np.argmin(ok))
        raise EvalError(f"{what} {k}: error rotation is not a valid SO(3) matrix "
                        "(|R^T R - I| or |det R - 1| above 1e-6); try --orthonormalize")
    return np.rad2deg(rotation_angle(R))


def ape(ref: np.ndarray, est: np.ndarray) -> APEResult:
    """APE of aligned, associated poses (both (N, 4, 4))."""
    if len(ref) != len(est):
        raise EvalError(f"APE needs equal pose counts ({len(ref)} vs {len(est)})")
    trans = np.linalg.norm(est[:, :3, 3] - ref[:, :3, 3], axis=1)
    E = relative(est, ref)
    rot = _angles_deg(E[:, :3, :3], "APE pose")
    full = np.linalg.norm((E - np.eye(4)).reshape(len(E), 16), axis=1)
    return APEResult(trans, rot, full)


def pairs_by_frames(n: int, delta: int, all_pairs: bool = False) -> np.ndarray:
    if delta < 1:
        raise EvalError(f"RPE frame delta must be a positive integer, got {delta}")
    if all_pairs:
        i = np.arange(0, max(n - delta, 0))
        return np.stack([i, i + delta], axis=1)
    ids = np.arange(0, n, delta)
    return np.stack([ids[:-1], ids[1:]], axis=1)


def pairs_by_path(positions: np.ndarray, delta: float, all_pairs: bool = False, tol: float = 0.1) -> np.ndarray:
    if not delta > 0:
        raise EvalError(f"RPE distance delta must be > 0 m, got {delta}")
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    if all_pairs:
        d = np.concatenate(([0.0], np.cumsum(steps)))
        n = len(d)
        i = np.arange(n - 1)
        # d is non-decreasing, so |(d_j - d_i) - delta| over j > i is minimised next to the
        # insertion point of d_i + delta; the first minimiser wins, as with argmin.
        k = np.searchsorted(d, d[i] + delta, side="left")
        cand = np.clip(k[:, None] + np.array([-1, 0, 1]), (i + 1)[:, None], n - 1)
        errs = np.abs((d[cand] - d[i][:, None]) - delta)
        pick = np.argmin(errs, axis=1)          # candidates ascend, so ties go to the earlier j
        j = cand[np.arange(len(i)), pick]
        err = errs[np.arange(len(i)), pick]
        # a run of equal distances (standing still) has equal errors: argmin takes its first j
        j = np.maximum(np.searchsorted(d, d[j], side="left"), i + 1)
        keep = err <= delta * tol
        return np.stack([i[keep], j[keep]], axis=1)
    ids = [0]
    acc = 0.0
    for idx, s in enumerate(steps.tolist(), start=1):
        acc += s
        if acc >= delta:
            ids.append(idx)
            acc = 0.0
    ids = np.asarray(ids)
    return np.stack([ids[:-1], ids[1:]], axis=1)


def rpe(ref: np.ndarray, est: np.ndarray, delta: float = 1, unit: str = "frames",
        all_pairs: bool = False, pairs_from_reference: bool = False, tol: float = 0.1) -> RPEResult:
    """RPE of associated (and aligned) poses."""
    if len(ref) != len(est):
        raise EvalError(f"RPE needs equal pose counts ({len(ref)} vs {len(est)})")
    base = ref if pairs_from_reference else est
    if not np.isfinite(float(delta)):
        raise EvalError(f"RPE delta must be a finite number, got {float(delta)}")
    if unit == "frames":
        if float(delta) != int(delta):
            raise EvalError(f"RPE frame delta must be an integer, got {delta}")
        pairs = pairs_by_frames(len(base), int(delta), all_pairs)
    elif unit == "m":
        pairs = pairs_by_path(base[:, :3, 3], float(delta), all_pairs, tol)
    else:
        raise EvalError(f"unknown RPE unit {unit!r}; choose frames or m")
    if len(pairs) == 0:
        whose = "reference" if pairs_from_reference else "estimate"
        if unit == "m":
            length = float(np.sum(np.linalg.norm(np.diff(base[:, :3, 3], axis=0), axis=1)))
            if length < delta:
                raise EvalError(f"RPE delta {float(delta):g} m is longer than the {whose} path ({length:.3f} m, "
                                f"{len(base)} poses), so it gives no pose pairs; use a smaller --rpe-delta")
            raise EvalError(f"RPE delta {float(delta):g} m gives no pose pairs on the {whose} path ({length:.3f} m, "
                            f"{len(base)} poses; a pair's path distance must be within {tol * 100:g} % of the delta); "
                            "use another --rpe-delta")
        raise EvalError(f"RPE delta {int(delta)} frames gives no pose pairs: the {whose} has "
                        f"{len(base)} poses; use a smaller --rpe-delta")
    i, j = pairs[:, 0], pairs[:, 1]
    Q_rel = relative(ref[i], ref[j])
    P_rel = relative(est[i], est[j])
    E = relative(Q_rel, P_rel)
    trans = np.linalg.norm(E[:, :3, 3], axis=1)
    rot = _angles_deg(E[:, :3, :3], "RPE pair")
    return RPEResult(int(delta) if unit == "frames" else float(delta), unit, pairs, trans, rot)
