"""One call for the whole evaluation: associate, validate, align, APE, RPE, KITTI drift.

Order of operations follows evo's CLI (vo_eval notes section 1.9): associate by time (or pair by
frame index), align the estimate, then the metrics.  KITTI drift is computed on the frame-paired
poses without the rigid part of the alignment (it is segment-relative, the devkit aligns nothing),
but with the alignment's scale applied to the estimate translations for ``sim3``/``scale``.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from vo.eval.align import Alignment, align
from vo.eval.errors import EvalError
from vo.eval.kitti_drift import KittiDrift, kitti_drift
from vo.eval.metrics import APEResult, RPEResult, ape, rpe
from vo.eval.readers import read_trajectory
from vo.eval.stats import Stats, compute_stats
from vo.eval.sync import Association, associate, drop_duplicate_stamps
from vo.eval.trajectory import Trajectory
from vo.se3 import is_so3, project_so3, so3_deviation


@dataclass
class EvalOptions:
    align: str = "se3"
    n_align: int | None = None
    rpe_delta: float = 1
    rpe_unit: str = "frames"
    all_pairs: bool = False
    pairs_from_reference: bool = False
    max_diff: float = 0.01
    offset: float = 0.0
    kitti: bool = True
    precision: str = "float64"
    orthonormalize: bool = False
    dedupe: str | None = None      # None: duplicate stamps are an error; "first"/"last": keep that one


@dataclass
class Evaluation:
    reference: str
    estimate: str
    poses: int
    alignment: Alignment
    ape: APEResult
    rpe: RPEResult
    ate_trans: Stats
    ate_rot: Stats
    rpe_trans: Stats
    rpe_rot: Stats
    kitti: KittiDrift | None
    association: Association | None = None
    orthonormalized_max_deviation: float | None = None
    deduplicated: dict | None = None      # {"keep": rule, "reference": dropped, "estimate": dropped}
    aligned_estimate: np.ndarray | None = field(default=None, repr=False)
    reference_poses: np.ndarray | None = field(default=None, repr=False)

    def as_dict(self) -> dict:
        k = self.kitti
        d = {
            "reference": self.reference,
            "estimate": self.estimate,
            "alignment": self.alignment.as_dict(),
            "ate": {"trans_m": self.ate_trans.as_dict(), "rot_deg": self.ate_rot.as_dict()},
            "rpe": {"delta": self.rpe.delta, "unit": self.rpe.unit, "pairs": int(len(self.rpe.pairs)),
                    "trans_m": self.rpe_trans.as_dict(), "rot_deg": self.rpe_rot.as_dict()},
            "kitti": (k.as_dict() if k is not None else
                      {"t_rel_pct": None, "r_rel_deg_per_100m": None, "segments": 0}),
            "poses": self.poses,
        }
        if self.association is not None:
            d["association"] = {"matched": self.association.matched, "max_diff": self.association.max_diff,
                                "offset": self.association.offset}
        if self.orthonormalized_max_deviation is not None:
            d["orthonormalized_max_deviation"] = self.orthonormalized_max_deviation
        if self.deduplicated is not None:
            d["deduplicated"] = dict(self.deduplicated)
        return d


def validate_rotations(traj: Trajectory, orthonormalize: bool = False) -> float:
    """evo's SO(3) gate on every input rotation, or (opt-in) projection onto SO(3).

    Returns the largest deviation max |R^T R - I| found (also when it passes).  Without
    ``orthonormalize`` a rotation failing the gate is an EvalError naming the file and line; a
    reflection (det <= 0) is an error either way.
    """
    R = traj.poses[:, :3, :3]
    dev, ddet = so3_deviation(R)
    det = ddet + 1.0
    if (det <= 0).any():
        i = int(np.argmax(det <= 0))
        raise EvalError(f"{traj.where(i)}: rotation has determinant {det[i]:.6g} <= 0 (a reflection or "
                        "a singular matrix), not a rotation")
    if orthonormalize:
        traj.poses[:, :3, :3] = project_so3(R)
        return float(dev.max())
    ok = is_so3(R)
    if not ok.all():
        i = int(np.argmin(ok))
        raise EvalError(f"{traj.where(i)}: rotation is not orthonormal (max |R^T R - I| = {dev[i]:.3g}, "
                        f"det - 1 = {ddet[i]:.3g}; tolerance 1e-6); pass --orthonormalize to project "
                        "onto SO(3)")
    return float(dev.max())


def pair_up(ref: Trajectory, est: Trajectory, opts: EvalOptions):
    """Associated (ref, est, association or None)."""
    if ref.stamps is not None and est.stamps is not None:
        a = associate(ref, est, opts.max_diff, opts.offset)
        return ref.subset(a.ref_idx), est.subset(a.est_idx), a
    if (ref.stamps is None) != (est.stamps is None):
        has, lacks = (ref, est) if est.stamps is None else (est, ref)
        raise EvalError(f"{has.name} has timestamps but {lacks.name} has none; give the KITTI file a "
                        "times.txt (--times) so both can be associated by time")
    if len(ref) != len(est):
        raise EvalError(f"{est.name}: {len(est)} poses but {ref.name} has {len(ref)}, and without "
                        "timestamps poses are paired by index; give times files or equal-length files")
    return ref, est, None


def as_trajectory(x, fmt: str = "auto", times=None) -> Trajectory:
    """A Trajectory as it is, a file path (str or os.PathLike) read with vo.eval.readers.read_trajectory
    (KITTI, TUM or EuRoC; `times`: a KITTI times.txt), or an (N, 4, 4) / (N, 3, 4) pose array."""
    if isinstance(x, Trajectory):
        return x
    if isinstance(x, (str, os.PathLike)):
        return read_trajectory(x, fmt, times)
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 3 or a.shape[1:] not in ((4, 4), (3, 4)):
        raise EvalError(f"expected a Trajectory, a file path or (N, 4, 4) poses, got {type(x).__name__} "
                        f"of shape {getattr(a, 'shape', '?')}")
    poses = np.tile(np.eye(4), (len(a), 1, 1))
    poses[:, :3, :] = a[:, :3, :]
    return Trajectory(poses)


def evaluate(ref, est, opts: EvalOptions | None = None, *, fmt: str = "auto", ref_times=None, est_times=None,
             **kwargs) -> Evaluation:
    """Evaluate one estimate against a reference; keyword arguments override EvalOptions fields.

    `ref`, `est`: Trajectory objects, file paths (`fmt` "auto", "kitti", "tum" or "euroc"; a KITTI
    file's `ref_times`/`est_times` give it timestamps) or (N, 4, 4) pose arrays:

        evaluate("data/poses/00.txt", "est.txt", align="sim3").ate_trans.rmse
    """
    ref = as_trajectory(ref, fmt, ref_times)
    est = as_trajectory(est, fmt, est_times)
    opts = opts or EvalOptions()
    for key, value in kwargs.items():
        if not hasattr(opts, key):
            raise TypeError(f"unknown option {key!r}")
        setattr(opts, key, value)
    ref = Trajectory(ref.poses.copy(), ref.stamps, ref.name, ref.lines)
    est = Trajectory(est.poses.copy(), est.stamps, est.name, est.lines)
    dedup = None
    if opts.dedupe is not None:
        ref, n_ref = drop_duplicate_stamps(ref, opts.dedupe)
        est, n_est = drop_duplicate_stamps(est, opts.dedupe)
        dedup = {"keep": opts.dedupe, "reference": n_ref, "estimate": n_est}
    dev = max(validate_rotations(ref, opts.orthonormalize), validate_rotations(est, opts.orthonormalize))
    r, e, assoc = pair_up(ref, est, opts)
    if len(r) < 2:
        raise EvalError(f"only {len(r)} associated pose(s) between {ref.name} and {est.name}; need at least 2")
    aligned, alignment = align(e.poses, r.poses, opts.align, opts.n_align)
    a = ape(r.poses, aligned)
    rp = rpe(r.poses, aligned, opts.rpe_delta, opts.rpe_unit, opts.all_pairs, opts.pairs_from_reference)
    kd = None
    if opts.kitti:
        est_k = e.poses
        if alignment.scale != 1.0:
            est_k = est_k.copy()
            est_k[:, :3, 3] *= alignment.scale
        kd = kitti_drift(r.poses, est_k, precision=opts.precision)
    return Evaluation(
        reference=ref.name, estimate=est.name, poses=len(r), alignment=alignment, ape=a, rpe=rp,
        ate_trans=compute_stats(a.trans_m), ate_rot=compute_stats(a.rot_deg),
        rpe_trans=compute_stats(rp.trans_m), rpe_rot=compute_stats(rp.rot_deg), kitti=kd,
        association=assoc, orthonormalized_max_deviation=dev if opts.orthonormalize else None,
        deduplicated=dedup,
        aligned_estimate=aligned, reference_poses=r.poses,
    )
