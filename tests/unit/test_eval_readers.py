"""Trajectory readers: format detection by content (TUM vs EuRoC vs KITTI), the .csv suffix,
KITTI '#' comment lines; through `vogen eval` where the answer is a number."""
from __future__ import annotations

import json
import re

import numpy as np
import pytest
from click.testing import CliRunner
from scipy.spatial.transform import Rotation

from eval_gen import make_gt, noisy, write_kitti, write_tum
from generator.cli import main
from vo.eval.readers import TrajectoryFormatError, detect_format, read_trajectory

STAMP0 = 1305031102.175304          # TUM fr1 style: seconds since 1970


def run(args):
    r = CliRunner().invoke(main, ["eval", *[str(a) for a in args]])   # through the one error boundary
    return r.exit_code, r.stdout, r.stderr


def one_line_error(code, err, pattern):
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("vogen: error: ") and re.search(pattern, err), err


def write_sep(path, stamp_strs, poses, w_first=False, sep=",", extra=0, header=None):
    q = Rotation.from_matrix(poses[:, :3, :3]).as_quat()
    q = q[:, [3, 0, 1, 2]] if w_first else q
    with open(path, "w") as f:
        if header:
            f.write(header + "\n")
        for t, p, qq in zip(stamp_strs, poses[:, :3, 3], q):
            f.write(sep.join([t] + [repr(float(v)) for v in (*p, *qq)] + ["0"] * extra) + "\n")


@pytest.fixture(scope="module")
def traj(tmp_path_factory):
    d = tmp_path_factory.mktemp("readers")
    gt = make_gt(300, seed=5)
    est = noisy(gt, seed=6)
    stamps = STAMP0 + np.arange(len(gt)) * 0.1
    write_tum(d / "gt.tum", stamps, gt)
    write_tum(d / "est.tum", stamps, est)
    code, out, err = run([d / "gt.tum", d / "est.tum", "--json"])
    assert code == 0, err
    return d, gt, est, stamps, json.loads(out)


def ate(out):
    return json.loads(out)["ate"]["trans_m"]["rmse"]


@pytest.mark.parametrize("name", ["est_comma.txt", "est_comma.csv"])
def test_comma_separated_tum_is_tum(traj, name):
    """It was read as EuRoC (stamps / 1e9, w-first quaternion): a wrong answer with exit 0."""
    d, _, est, stamps, ref = traj
    write_sep(d / name, [repr(float(t)) for t in stamps], est)
    assert detect_format(d / name) == "tum"
    code, out, err = run([d / "gt.tum", d / name, "--json"])
    assert code == 0, err
    assert ate(out) == ref["ate"]["trans_m"]["rmse"] and json.loads(out)["poses"] == 300


def test_comma_separated_integer_stamps_are_ambiguous(traj, tmp_path):
    d, _, est, _, _ = traj
    ints = [str(k) for k in range(len(est))]
    write_sep(tmp_path / "est.csv", ints, est)
    code, out, err = run([d / "gt.tum", tmp_path / "est.csv"])
    one_line_error(code, err, r"est\.csv:1: cannot tell TUM from EuRoC: .*integer timestamp 0.*"
                              r"pass --format tum or --format euroc")
    assert out == ""
    # a TUM header names the columns, and decides
    write_sep(tmp_path / "est_h.csv", ints, est, header="# timestamp tx ty tz qx qy qz qw")
    assert detect_format(tmp_path / "est_h.csv") == "tum"
    # --format settles it
    t = read_trajectory(tmp_path / "est.csv", "tum")
    np.testing.assert_allclose(t.poses, est, atol=1e-12)
    assert t.stamps[5] == 5.0


def test_euroc_detected_by_nanosecond_stamps_or_header(traj, tmp_path):
    d, gt, _, stamps, ref = traj
    ns = [str(int(round(t * 1e9))) for t in stamps]
    assert float(ns[0]) >= 1e15
    write_sep(tmp_path / "gt_ns.csv", ns, gt, w_first=True, extra=9)             # no header
    write_sep(tmp_path / "gt_ns.txt", ns, gt, w_first=True, sep=" ")             # not even commas
    for p in ("gt_ns.csv", "gt_ns.txt"):
        assert detect_format(tmp_path / p) == "euroc", p
        code, out, err = run([tmp_path / p, d / "est.tum", "--json"])
        assert code == 0, err
        assert ate(out) == pytest.approx(ref["ate"]["trans_m"]["rmse"], rel=1e-9)
    # small integer nanosecond stamps (since boot) with EuRoC's own header
    boot = [str(int(round((t - STAMP0 + 5) * 1e9))) for t in stamps]
    write_sep(tmp_path / "boot.csv", boot, gt, w_first=True, extra=3,
              header="#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],"
                     "q_RS_z [],v_x,v_y,v_z")
    assert detect_format(tmp_path / "boot.csv") == "euroc"
    assert read_trajectory(tmp_path / "boot.csv").stamps[0] == pytest.approx(5.0)


def test_contradicting_header_and_stamps_are_refused(traj, tmp_path):
    _, gt, _, stamps, _ = traj
    ns = [str(int(round(t * 1e9))) for t in stamps]
    write_sep(tmp_path / "a.csv", ns, gt, header="# timestamp tx ty tz qx qy qz qw")
    with pytest.raises(TrajectoryFormatError, match=r"a\.csv:2: the header names TUM columns .*nanoseconds"
                                                    r".*pass --format"):
        detect_format(tmp_path / "a.csv")
    write_sep(tmp_path / "b.csv", [repr(float(t)) for t in stamps], gt, w_first=True,
              header="#timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z")
    with pytest.raises(TrajectoryFormatError, match=r"b\.csv:2: the header names EuRoC columns .*not integer"
                                                    r".*pass --format"):
        detect_format(tmp_path / "b.csv")


def test_twelve_column_euroc_csv_is_not_kitti(traj, tmp_path):
    """A 12-column EuRoC file (t, p, q, 4 more) was read as KITTI: the .csv suffix wins."""
    d, gt, _, stamps, ref = traj
    ns = [str(int(round(t * 1e9))) for t in stamps]
    write_sep(tmp_path / "gt12.csv", ns, gt, w_first=True, extra=4)
    assert detect_format(tmp_path / "gt12.csv") == "euroc"
    code, out, err = run([tmp_path / "gt12.csv", d / "est.tum", "--json"])
    assert code == 0, err
    assert ate(out) == pytest.approx(ref["ate"]["trans_m"]["rmse"], rel=1e-9)
    # KITTI poses in a .csv, no sign of EuRoC: not guessed either way
    write_kitti(tmp_path / "poses.txt", gt)
    (tmp_path / "poses.csv").write_text((tmp_path / "poses.txt").read_text())
    code, out, err = run([tmp_path / "poses.txt", tmp_path / "poses.csv"])
    one_line_error(code, err, r"poses\.csv:1: a \.csv with 12 columns .*pass --format kitti")
    code, out, err = run([tmp_path / "poses.txt", tmp_path / "poses.csv", "--format", "kitti", "--json"])
    assert code == 0, err
    assert json.loads(out)["ate"]["trans_m"]["max"] < 1e-12


def test_kitti_comment_lines_are_skipped(traj, tmp_path):
    _, gt, est, _, _ = traj
    write_kitti(tmp_path / "gt.txt", gt)
    write_kitti(tmp_path / "est.txt", est)
    lines = (tmp_path / "est.txt").read_text().splitlines()
    (tmp_path / "est_c.txt").write_text("# poses written by another tool\n#\n" + "\n".join(lines[:100])
                                        + "\n  # halfway\n" + "\n".join(lines[100:]) + "\n")
    assert detect_format(tmp_path / "est_c.txt") == "kitti"
    t = read_trajectory(tmp_path / "est_c.txt")
    np.testing.assert_array_equal(t.poses, read_trajectory(tmp_path / "est.txt").poses)
    assert t.lines[0] == 3 and t.lines[100] == 104            # errors still name the file's lines
    code, out, err = run([tmp_path / "gt.txt", tmp_path / "est_c.txt", "--json"])
    assert code == 0, err
    code, out2, err = run([tmp_path / "gt.txt", tmp_path / "est.txt", "--json"])
    assert ate(out) == ate(out2)
    bad = lines[:100] + [" ".join(lines[100].split()[:11])] + lines[101:]
    (tmp_path / "bad.txt").write_text("# header\n" + "\n".join(bad) + "\n")
    code, _, err = run([tmp_path / "gt.txt", tmp_path / "bad.txt"])
    one_line_error(code, err, r"bad\.txt:102: expected 12 numbers .*found 11")


@pytest.mark.parametrize("text,want", [
    ("1 0 0 0 0 1 0 0 0 0 1 0\n", "kitti"),
    ("0.1 1 2 3 0 0 0 1\n", "tum"),
    ("0 1 2 3 0 0 0 1\n", "tum"),                               # whitespace: TUM as before
    ("0.1,1,2,3,0,0,0,1\n", "tum"),
    ("1403636579758555392,1,2,3,1,0,0,0\n", "euroc"),
    ("1403636579758555392,1,2,3,1,0,0,0,0,0,0,0,0,0,0,0,0\n", "euroc"),
    ("0,1,2,3,1,0,0,0\n", "pass --format"),
    # EuRoC state_groundtruth_estimate0/data.csv header, stamps since boot (below 1e15)
    ("#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
     "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1]\n5000000000,1,2,3,1,0,0,0,0,0,0\n", "euroc"),
    ("# timestamp tx ty tz qx qy qz qw\n0,1,2,3,0,0,0,1\n", "tum"),
    ("0.5,1,2,3,1,0,0,0,0,0,0\n", "pass --format"),             # 11 columns, stamps in seconds
    ("1 2 3 4 5\n", "unknown format: 5 columns"),
])
def test_detect_format_table(tmp_path, text, want):
    p = tmp_path / "f.dat"
    p.write_text(text)
    if want in ("kitti", "tum", "euroc"):
        assert detect_format(p) == want
    else:
        with pytest.raises(TrajectoryFormatError, match=want):
            detect_format(p)
