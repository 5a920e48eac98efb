"""Differential tests: vo.eval APE/RPE/alignment/association against evo's Python API.

Trajectories are generated here (noisy, drifting, scaled for Sim(3), rotated, long); each case
runs both tools on the same poses and requires every statistic to agree to 1e-9 relative.
"""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("evo")

from evo.core import metrics, sync  # noqa: E402
from evo.core.trajectory import PosePath3D, PoseTrajectory3D  # noqa: E402

from eval_gen import drifting, make_gt, noisy, transformed  # noqa: E402
from vo.eval import Trajectory, associate, evaluate  # noqa: E402
from vo.eval.errors import DegenerateError, EvalError  # noqa: E402
from vo.eval.align import umeyama  # noqa: E402

REL = 1e-9
STATS = ("rmse", "mean", "median", "std", "min", "max", "sse")


def assert_stats_equal(ours, theirs: dict, what: str):
    for k in STATS:
        a, b = getattr(ours, k), float(theirs[k])
        assert abs(a - b) <= REL * abs(b) + 1e-13, f"{what}.{k}: ours {a!r} evo {b!r}"


def evo_run(ref_poses, est_poses, align="se3", n_align=-1, delta=1, unit="frames", all_pairs=False,
            pairs_from_reference=False):
    ref = PosePath3D(poses_se3=list(ref_poses))
    est = PosePath3D(poses_se3=list(est_poses))
    scale = 1.0
    if align == "se3":
        est.align(ref, n=n_align)
    elif align == "sim3":
        scale = est.align(ref, correct_scale=True, n=n_align)[2]
    elif align == "scale":
        scale = est.align(ref, correct_only_scale=True, n=n_align)[2]
    elif align == "origin":
        est.align_origin(ref)
    out = {"scale": scale}
    for key, rel in (("ape_t", metrics.PoseRelation.translation_part),
                     ("ape_r", metrics.PoseRelation.rotation_angle_deg),
                     ("ape_full", metrics.PoseRelation.full_transformation)):
        m = metrics.APE(rel)
        m.process_data((ref, est))
        out[key] = m.get_all_statistics()
    evo_unit = metrics.Unit.frames if unit == "frames" else metrics.Unit.meters
    for key, rel in (("rpe_t", metrics.PoseRelation.translation_part),
                     ("rpe_r", metrics.PoseRelation.rotation_angle_deg)):
        m = metrics.RPE(rel, delta, evo_unit, all_pairs=all_pairs, pairs_from_reference=pairs_from_reference)
        m.process_data((ref, est))
        out[key] = m.get_all_statistics()
        out["rpe_n"] = len(m.error)
    return out


def compare(ref_poses, est_poses, **kw):
    theirs = evo_run(ref_poses, est_poses, **kw)
    ours = evaluate(Trajectory(ref_poses), Trajectory(est_poses), align=kw.get("align", "se3"),
                    n_align=None if kw.get("n_align", -1) == -1 else kw["n_align"],
                    rpe_delta=kw.get("delta", 1), rpe_unit=kw.get("unit", "frames"),
                    all_pairs=kw.get("all_pairs", False),
                    pairs_from_reference=kw.get("pairs_from_reference", False), kitti=False)
    assert abs(ours.alignment.scale - theirs["scale"]) <= REL * theirs["scale"]
    assert_stats_equal(ours.ate_trans, theirs["ape_t"], "ape trans")
    assert_stats_equal(ours.ate_rot, theirs["ape_r"], "ape angle_deg")
    from vo.eval.stats import compute_stats
    assert_stats_equal(compute_stats(ours.ape.full), theirs["ape_full"], "ape full")
    assert len(ours.rpe.pairs) == theirs["rpe_n"]
    assert_stats_equal(ours.rpe_trans, theirs["rpe_t"], "rpe trans")
    assert_stats_equal(ours.rpe_rot, theirs["rpe_r"], "rpe angle_deg")
    return ours


GT = make_gt(1500, seed=11)


@pytest.mark.parametrize("case", [
    dict(name="noisy", est=lambda: noisy(GT), align="se3"),
    dict(name="noisy-unaligned", est=lambda: noisy(GT, seed=5), align="none", delta=3),
    dict(name="drifting", est=lambda: drifting(GT), align="se3", delta=10),
    dict(name="drifting-rotated", est=lambda: transformed(drifting(GT, seed=4)), align="se3",
         delta=20.0, unit="m"),
    dict(name="mono-sim3", est=lambda: transformed(drifting(GT, seed=6), seed=7, scale=0.37), align="sim3",
         delta=50.0, unit="m"),
    dict(name="mono-scale-only", est=lambda: drifting(GT, seed=8) * np.array([1, 1, 1, 1]), align="scale"),
    dict(name="origin", est=lambda: transformed(drifting(GT, seed=9)), align="origin", delta=5),
    dict(name="first-n", est=lambda: transformed(drifting(GT, seed=10)), align="se3", n_align=150),
    dict(name="sim3-first-n", est=lambda: transformed(drifting(GT, seed=12), scale=2.5), align="sim3",
         n_align=300, delta=100.0, unit="m"),
    dict(name="all-pairs-frames", est=lambda: drifting(GT, seed=13), align="se3", delta=7, all_pairs=True),
    dict(name="all-pairs-metres", est=lambda: drifting(GT, seed=14), align="se3", delta=100.0, unit="m",
         all_pairs=True),
    dict(name="all-pairs-metres-ref", est=lambda: transformed(drifting(GT, seed=15), scale=0.8), align="sim3",
         delta=30.0, unit="m", all_pairs=True, pairs_from_reference=True),
], ids=lambda c: c["name"])
def test_matches_evo(case):
    case = dict(case)
    case.pop("name")
    est = case.pop("est")()
    compare(GT, est, **case)


def test_matches_evo_long():
    gt = make_gt(20000, seed=21)
    est = transformed(drifting(gt, seed=22, sigma_t=0.005, sigma_deg=0.01), seed=23)
    ours = compare(gt, est, align="se3", delta=10.0, unit="m")
    assert ours.poses == 20000


def test_sim3_recovers_known_similarity():
    gt = make_gt(800, seed=31)
    est = transformed(gt, seed=32, scale=0.25)          # exact similarity, no noise
    ev = evaluate(Trajectory(gt), Trajectory(est), align="sim3", kitti=False)
    assert ev.alignment.scale == pytest.approx(4.0, rel=1e-12)
    assert ev.ate_trans.max < 1e-9
    ev = evaluate(Trajectory(gt), Trajectory(est), align="se3", kitti=False)
    assert ev.ate_trans.rmse > 1.0                      # SE(3) cannot absorb the scale


def _stamped(n, rng, rate=0.1, jitter=0.003):
    return np.cumsum(np.full(n, rate) + rng.uniform(-jitter, jitter, n)) + 1000.0


@pytest.mark.parametrize("n_ref,n_est,offset,max_diff", [(1200, 900, 0.0, 0.01), (700, 1300, 0.02, 0.01),
                                                        (1000, 1000, -0.004, 0.02), (500, 2000, 0.0, 0.05)])
def test_association_matches_evo(n_ref, n_est, offset, max_diff):
    rng = np.random.default_rng(n_ref + n_est)
    gt = make_gt(max(n_ref, n_est), seed=41)
    ref_stamps = _stamped(n_ref, rng)
    est_stamps = _stamped(n_est, rng, rate=0.1 * n_ref / n_est)
    ref_p = gt[:n_ref]
    est_p = noisy(gt[np.linspace(0, n_ref - 1, n_est).astype(int)], seed=42)
    ours = associate(Trajectory(ref_p, ref_stamps), Trajectory(est_p, est_stamps), max_diff, offset)
    r, e = sync.associate_trajectories(PoseTrajectory3D(poses_se3=list(ref_p), timestamps=ref_stamps),
                                       PoseTrajectory3D(poses_se3=list(est_p), timestamps=est_stamps),
                                       max_diff=max_diff, offset_2=offset)
    assert ours.matched == len(r.timestamps) > 10
    np.testing.assert_array_equal(ref_stamps[ours.ref_idx], r.timestamps)
    np.testing.assert_array_equal(est_stamps[ours.est_idx], e.timestamps)
    # and the metrics on the associated poses still agree
    ev = evaluate(Trajectory(ref_p, ref_stamps), Trajectory(est_p, est_stamps), max_diff=max_diff, offset=offset,
                  kitti=False)
    theirs = evo_run(r.poses_se3, e.poses_se3)
    assert_stats_equal(ev.ate_trans, theirs["ape_t"], "associated ape")
    assert_stats_equal(ev.rpe_rot, theirs["rpe_r"], "associated rpe angle")


def test_association_is_not_quadratic():
    import time

    n = 200_000
    rng = np.random.default_rng(0)
    s1 = _stamped(n, rng)
    s2 = s1 + rng.uniform(-0.004, 0.004, n)
    s2 = np.sort(s2)
    eye = np.tile(np.eye(4), (n, 1, 1))
    t = time.perf_counter()
    a = associate(Trajectory(eye, s1), Trajectory(eye, s2), 0.01)
    assert time.perf_counter() - t < 2.0
    assert a.matched == n


def test_association_rejects_duplicates_and_unsorted():
    eye = np.tile(np.eye(4), (4, 1, 1))
    good = Trajectory(eye, np.array([0.0, 0.1, 0.2, 0.3]), "ref.txt")
    with pytest.raises(EvalError, match=r"est.txt:3: duplicate timestamp"):
        associate(good, Trajectory(eye, np.array([0.0, 0.1, 0.1, 0.3]), "est.txt"))
    with pytest.raises(EvalError, match=r"est.txt:4: timestamps not sorted"):
        associate(good, Trajectory(eye, np.array([0.0, 0.1, 0.3, 0.2]), "est.txt"))
    with pytest.raises(EvalError, match="no matching timestamps"):
        associate(good, Trajectory(eye, np.array([5.0, 5.1, 5.2, 5.3]), "est.txt"))


def test_degenerate_alignment_is_an_error():
    n = 50
    static = np.zeros((n, 3))
    line = np.stack([np.linspace(0, 100, n), np.zeros(n), np.zeros(n)], axis=1)
    plane = np.random.default_rng(0).normal(size=(n, 3)) * [1, 0, 1]
    with pytest.raises(DegenerateError, match="static"):
        umeyama(static, plane)
    with pytest.raises(DegenerateError, match="straight line"):
        umeyama(line, line + 1.0)
    R, t, c = umeyama(plane, plane + [1, 2, 3])           # planar is fine (rank 2)
    np.testing.assert_allclose(R, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(t, [1, 2, 3], atol=1e-12)
    gt = make_gt(40)
    gt[:, :3, 3] = line[:40]
    with pytest.raises(DegenerateError):
        evaluate(Trajectory(gt), Trajectory(gt.copy()), align="sim3", kitti=False)
    ev = evaluate(Trajectory(gt), Trajectory(gt.copy()), align="origin", kitti=False)
    assert ev.ate_trans.max < 1e-12


@pytest.mark.parametrize("keep", ["first", "last"])
def test_dedupe_matches_evo_on_the_reduced_trajectory(keep):
    """--dedupe first|last equals evo on the trajectory an evo user reduces to unique stamps."""
    rng = np.random.default_rng(51)
    gt = make_gt(600, seed=52)
    ref_stamps = np.arange(600) * 0.1 + 100.0
    idx = np.sort(np.concatenate([np.arange(600), rng.choice(600, 40, replace=False)]))   # 40 repeats
    est_p = noisy(gt[idx], seed=53)                   # the repeated rows differ in their poses
    est_stamps = ref_stamps[idx] + 0.002
    assert np.unique(est_stamps).size == 600 < len(est_stamps)
    with pytest.raises(EvalError, match="duplicate timestamp"):
        evaluate(Trajectory(gt, ref_stamps), Trajectory(est_p, est_stamps), kitti=False)
    ours = evaluate(Trajectory(gt, ref_stamps), Trajectory(est_p, est_stamps), kitti=False, dedupe=keep)
    assert ours.deduplicated == {"keep": keep, "reference": 0, "estimate": 40}

    est = PoseTrajectory3D(poses_se3=list(est_p), timestamps=est_stamps.copy())
    if keep == "first":
        ids = np.unique(est.timestamps, return_index=True)[1]
    else:
        ids = np.sort(len(est_stamps) - 1 - np.unique(est.timestamps[::-1], return_index=True)[1])
    est.reduce_to_ids(ids)
    assert est.check()[0]
    r, e = sync.associate_trajectories(PoseTrajectory3D(poses_se3=list(gt), timestamps=ref_stamps), est,
                                       max_diff=0.01)
    theirs = evo_run(r.poses_se3, e.poses_se3)
    assert ours.poses == len(r.timestamps) == 600
    assert_stats_equal(ours.ate_trans, theirs["ape_t"], "deduped ape")
    assert_stats_equal(ours.ate_rot, theirs["ape_r"], "deduped ape angle")
    assert_stats_equal(ours.rpe_trans, theirs["rpe_t"], "deduped rpe")
