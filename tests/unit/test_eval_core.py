"""Unit checks of the evaluation maths and readers: statistics conventions, rotation angle,
SO(3) gate and re-orthonormalisation, readers' tolerance and strictness, alignment modes."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from eval_gen import drifting, make_gt, transformed, write_kitti
from vo.eval import Trajectory, compute_stats, evaluate, pairs_by_frames, pairs_by_path
from vo.eval.errors import EvalError
from vo.se3 import project_so3, rotation_angle
from vo.eval.readers import TrajectoryFormatError, read_euroc, read_trajectory, read_tum


def test_statistics_conventions():
    e = np.array([1.0, 2.0, 4.0, 7.0])
    s = compute_stats(e)
    assert s.median == 3.0                                 # mean of the two middle values
    assert s.std == pytest.approx(math.sqrt(np.mean((e - e.mean()) ** 2)))   # population, ddof 0
    assert s.std != pytest.approx(np.std(e, ddof=1))
    assert s.rmse == pytest.approx(math.sqrt(70 / 4)) and s.sse == 70.0
    assert (s.min, s.max, s.mean) == (1.0, 7.0, 3.5)
    with pytest.raises(ValueError):
        compute_stats([])


def test_rotation_angle_is_geodesic_not_arccos():
    angles = np.array([1e-9, 1e-4, 0.3, 2.0, np.pi - 1e-6])
    R = Rotation.from_rotvec(np.random.default_rng(0).normal(size=(5, 3))
                             / np.linalg.norm(np.random.default_rng(0).normal(size=(5, 3)), axis=1)[:, None]
                             * angles[:, None]).as_matrix()
    np.testing.assert_allclose(rotation_angle(R), angles, rtol=1e-9, atol=1e-15)
    # arccos of the trace loses everything below ~1e-8 rad; the geodesic angle does not
    tiny = Rotation.from_rotvec([[1e-9, 0, 0]]).as_matrix()
    assert rotation_angle(tiny)[0] == pytest.approx(1e-9, rel=1e-6)
    assert np.arccos(np.clip((np.trace(tiny[0]) - 1) / 2, -1, 1)) == 0.0


def test_orthonormalize_opt_in(tmp_path):
    gt = make_gt(300, seed=1)
    est = drifting(gt)
    bad = est.copy()
    bad[:, :3, :3] *= 1.0 + 1e-4                               # fails evo's 1e-6 gate
    with pytest.raises(EvalError, match=r"trajectory:1: rotation is not orthonormal"):
        evaluate(Trajectory(gt), Trajectory(bad))
    ev = evaluate(Trajectory(gt), Trajectory(bad), orthonormalize=True)
    assert ev.orthonormalized_max_deviation == pytest.approx(2e-4, rel=0.01)
    ok = evaluate(Trajectory(gt), Trajectory(est))
    assert ev.ate_rot.rmse == pytest.approx(ok.ate_rot.rmse, rel=1e-9)
    P = project_so3(bad[:, :3, :3])
    np.testing.assert_allclose(P, est[:, :3, :3], atol=1e-12)


def test_tum_reader_tolerates_separators_and_comments(tmp_path):
    p = tmp_path / "a.tum"
    p.write_text("\ufeff# t x y z qx qy qz qw\n\n1.0 1 2 3 0 0 0 1\n2.0,\t4,5,6, 0,0,0.7071067811865476,0.7071067811865476\n")
    t = read_tum(p)
    assert t.stamps.tolist() == [1.0, 2.0] and t.lines.tolist() == [3, 4]
    np.testing.assert_allclose(t.poses[1, :3, :3], Rotation.from_euler("z", 90, degrees=True).as_matrix(),
                               atol=1e-15)
    np.testing.assert_allclose(t.poses[1, :3, 3], [4, 5, 6])
    q2 = tmp_path / "b.tum"
    q2.write_text("1.0 1 2 3 0 0 0 2\n")                  # non-unit quaternion: normalised
    np.testing.assert_allclose(read_tum(q2).poses[0, :3, :3], np.eye(3))


def test_euroc_reader(tmp_path):
    p = tmp_path / "data.csv"
    p.write_text("#timestamp,p_x,p_y,p_z,q_w,q_x,q_y,q_z\n1403715273262142976,1,2,3,1,0,0,0,9,9\n"
                 "1403715273267142912,1,2,4,0,1,0,0,9,9\n")
    t = read_euroc(p)
    assert t.stamps[0] == 1403715273262142976 / 1e9
    np.testing.assert_allclose(t.poses[1, :3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-15)
    assert read_trajectory(p).name == str(p)                # auto-detected
    q = tmp_path / "short.csv"
    q.write_text("1,2,3\n")
    with pytest.raises(TrajectoryFormatError, match=r"short\.csv:1: expected at least 8 numbers"):
        read_euroc(q)


def test_kitti_times(tmp_path):
    gt = make_gt(200, seed=3)
    write_kitti(tmp_path / "gt.txt", gt)
    write_kitti(tmp_path / "est.txt", drifting(gt)[:150])
    (tmp_path / "times.txt").write_text("".join(f"{k * 0.1:.6e}\n" for k in range(200)))
    (tmp_path / "t150.txt").write_text("".join(f"{k * 0.1:.6e}\n" for k in range(150)))
    ref = read_trajectory(tmp_path / "gt.txt", "kitti", tmp_path / "times.txt")
    est = read_trajectory(tmp_path / "est.txt", "kitti", tmp_path / "t150.txt")
    ev = evaluate(ref, est)
    assert ev.poses == 150 and ev.association.matched == 150
    with pytest.raises(TrajectoryFormatError, match="200 timestamps for the 150 poses"):
        read_trajectory(tmp_path / "est.txt", "kitti", tmp_path / "times.txt")


def test_pairs():
    assert pairs_by_frames(7, 3).tolist() == [[0, 3], [3, 6]]
    assert pairs_by_frames(5, 2, all_pairs=True).tolist() == [[0, 2], [1, 3], [2, 4]]
    pos = np.stack([[0, 0.6, 1.2, 1.8, 2.4, 3.0, 3.0, 3.6], np.zeros(8), np.zeros(8)], axis=1)
    assert pairs_by_path(pos, 1.0).tolist() == [[0, 2], [2, 4], [4, 7]]
    # all pairs: nearest path distance to delta within 10 %; a standing-still run gives its first index
    ap = pairs_by_path(pos, 1.2, all_pairs=True).tolist()
    assert [0, 2] in ap and [4, 7] in ap and [3, 5] in ap


def test_alignment_modes_and_first_n():
    gt = make_gt(1000, seed=5)
    est = transformed(drifting(gt, seed=6), seed=7, scale=2.0)
    full = evaluate(Trajectory(gt), Trajectory(est), align="sim3", kitti=False)
    first = evaluate(Trajectory(gt), Trajectory(est), align="sim3", n_align=50, kitti=False)
    assert full.alignment.scale == pytest.approx(0.5, rel=0.05)
    assert first.alignment.n_aligned == 50 and first.alignment.scale != full.alignment.scale
    assert first.ate_trans.rmse > full.ate_trans.rmse     # the full fit minimises the ATE
    org = evaluate(Trajectory(gt), Trajectory(transformed(gt, seed=8)), align="origin", kitti=False)
    assert org.ate_trans.max < 1e-9 and org.ate_rot.max < 1e-6
    d = full.as_dict()["alignment"]
    assert d["method"] == "sim3" and np.allclose(np.array(d["rotation"]) @ np.array(d["rotation"]).T, np.eye(3))
    with pytest.raises(EvalError, match="unknown alignment"):
        evaluate(Trajectory(gt), Trajectory(est), align="affine")


def test_mixed_timestamps_is_an_error():
    gt = make_gt(100, seed=9)
    with pytest.raises(EvalError, match="has timestamps but .* has none"):
        evaluate(Trajectory(gt, np.arange(100) * 0.1, "a.tum"), Trajectory(gt.copy(), None, "b.txt"))
