"""`vogen eval` end to end: JSON shape, tables, several estimates, plots, and every bad input
(exit status 2, one line naming the file and line, no traceback)."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

from eval_gen import drifting, make_gt, noisy, transformed, write_kitti, write_tum
from generator.cli import main

STATS = {"rmse", "mean", "median", "std", "min", "max", "sse"}


def run(args):
    r = CliRunner().invoke(main, ["eval", *[str(a) for a in args]])   # through the one error boundary
    return r.exit_code, r.stdout, r.stderr


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("traj")
    gt = make_gt(1500, seed=81)
    est = transformed(drifting(gt, seed=82))
    mono = transformed(drifting(gt, seed=83), seed=84, scale=0.3)
    write_kitti(d / "gt.txt", gt)
    write_kitti(d / "est.txt", est)
    write_kitti(d / "mono.txt", mono)
    stamps = np.arange(len(gt)) * 0.1 + 5.0
    write_tum(d / "gt.tum", stamps, gt)
    sub = np.arange(0, len(gt), 2)
    write_tum(d / "est.tum", stamps[sub] + 0.003, noisy(gt[sub]))
    with open(d / "gt.csv", "w") as f:
        f.write("#timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x,v_y,v_z\n")
        from scipy.spatial.transform import Rotation
        q = Rotation.from_matrix(gt[:, :3, :3]).as_quat()
        for t, p, qq in zip(stamps, gt[:, :3, 3], q):
            f.write(",".join([str(int(round(t * 1e9)))] + [repr(float(v)) for v in (*p, qq[3], *qq[:3])]
                             + ["0", "0", "0"]) + "\n")
    return d, gt, est


def test_json_shape(files):
    d, gt, est = files
    code, out, err = run([d / "gt.txt", d / "est.txt", "--json"])
    assert code == 0, err
    obj = json.loads(out)
    assert obj["poses"] == 1500
    assert set(obj["alignment"]) >= {"method", "scale", "rotation", "translation"}
    assert obj["alignment"]["method"] == "se3" and obj["alignment"]["scale"] == 1.0
    assert np.array(obj["alignment"]["rotation"]).shape == (3, 3)
    assert set(obj["ate"]) == {"trans_m", "rot_deg"}
    for s in (obj["ate"]["trans_m"], obj["ate"]["rot_deg"], obj["rpe"]["trans_m"], obj["rpe"]["rot_deg"]):
        assert set(s) == STATS and all(isinstance(v, float) for v in s.values())
    assert obj["rpe"]["delta"] == 1 and obj["rpe"]["unit"] == "frames"
    assert obj["kitti"]["segments"] > 100 and obj["kitti"]["t_rel_pct"] > 0
    assert obj["kitti"]["r_rel_deg_per_100m"] > 0
    # the numbers are the library's
    from vo.eval import Trajectory, evaluate
    ev = evaluate(Trajectory(gt), Trajectory(est))
    assert obj["ate"]["trans_m"]["rmse"] == ev.ate_trans.rmse


def test_table_and_options(files):
    d, _, _ = files
    code, out, err = run([d / "gt.txt", d / "mono.txt", "--align", "sim3", "--rpe-delta", "10",
                          "--rpe-unit", "m", "--devkit-precision"])
    assert code == 0, err
    assert "ATE trans (m)" in out and "scale 3.33" in out and "devkit stats.txt" in out
    assert "delta 10 m" in out


def test_several_estimates_one_table(files):
    d, _, _ = files
    code, out, err = run([d / "gt.txt", d / "est.txt", d / "mono.txt", "--align", "sim3"])
    assert code == 0, err
    rows = [ln for ln in out.splitlines() if ln.startswith(("est.txt", "mono.txt"))]
    assert len(rows) == 2
    code, out, _ = run([d / "gt.txt", d / "est.txt", d / "mono.txt", "--json"])
    objs = json.loads(out)
    assert isinstance(objs, list) and len(objs) == 2 and objs[1]["estimate"].endswith("mono.txt")


def test_tum_and_euroc_association(files):
    d, _, _ = files
    code, out, err = run([d / "gt.tum", d / "est.tum", "--json"])
    assert code == 0, err
    obj = json.loads(out)
    assert obj["poses"] == 750 and obj["association"]["matched"] == 750
    assert obj["ate"]["trans_m"]["rmse"] == pytest.approx(0.05 * np.sqrt(3), rel=0.1)
    code, out2, err = run([d / "gt.csv", d / "est.tum", "--est-format", "tum", "--json"])
    assert code == 0, err
    assert json.loads(out2)["ate"]["trans_m"]["rmse"] == pytest.approx(obj["ate"]["trans_m"]["rmse"], rel=1e-6)


def test_plots(files, tmp_path):
    d, _, _ = files
    code, _, err = run([d / "gt.txt", d / "est.txt", "--plot", tmp_path / "plots"])
    assert code == 0, err
    names = sorted(p.name for p in (tmp_path / "plots").iterdir())
    assert names == ["est_ate.png", "est_kitti_length.png", "est_kitti_speed.png", "est_path_xz.png"]
    assert all((tmp_path / "plots" / n).read_bytes()[:4] == b"\x89PNG" for n in names)
    # est.tum and est.csv would both be "est": each keeps its own plots
    (tmp_path / "est.csv").write_bytes((d / "gt.csv").read_bytes())
    code, _, err = run([d / "gt.tum", d / "est.tum", tmp_path / "est.csv", "--plot", tmp_path / "two"])
    assert code == 0, err
    names = sorted(p.name for p in (tmp_path / "two").iterdir())
    assert names == sorted(f"est.{s}_{k}.png" for s in ("csv", "tum")
                           for k in ("ate", "kitti_length", "kitti_speed", "path_xz")), names


def _kitti_lines(gt):
    return [" ".join(repr(float(v)) for v in p[:3, :4].reshape(-1)) for p in gt]


BAD = {
    "columns": (lambda L: L[:4] + [" ".join(L[4].split()[:11])] + L[5:], "kitti", r"bad\.txt:5: expected 12 numbers, found 11"),
    "text": (lambda L: L[:6] + [L[6].replace(L[6].split()[3], "abc", 1)] + L[7:], "kitti", r"bad\.txt:7: not a number: 'abc'"),
    "nan": (lambda L: L[:2] + [L[2].replace(L[2].split()[3], "nan", 1)] + L[3:], "kitti", r"bad\.txt:3: non-finite"),
    "inf": (lambda L: L[:8] + [L[8].replace(L[8].split()[7], "-inf", 1)] + L[9:], "kitti", r"bad\.txt:9: non-finite"),
    "empty": (lambda L: [], "kitti", r"bad\.txt: empty"),
    "blank": (lambda L: ["", "   "], "kitti", r"bad\.txt: empty"),
    "shorter": (lambda L: L[:100], "kitti", r"bad\.txt: 100 poses but .*gt\.txt has 150, and without timestamps"),
    "rotation": (lambda L: L[:10] + [" ".join(str(float(v) * (1.01 if k in (0, 5, 10) else 1))
                                              for k, v in enumerate(L[10].split()))] + L[11:],
                 "kitti", r"bad\.txt:11: rotation is not orthonormal"),
    "reflection": (lambda L: L[:3] + [" ".join(str(-float(v)) if k in (0, 1, 2) else v
                                               for k, v in enumerate(L[3].split()))] + L[4:],
                   "kitti", r"bad\.txt:4: rotation has determinant"),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_bad_kitti_input(files, tmp_path, kind):
    make, _, pattern = BAD[kind]
    gt = make_gt(150, seed=91)
    lines = _kitti_lines(gt)
    (tmp_path / "gt.txt").write_text("\n".join(lines) + "\n")
    (tmp_path / "bad.txt").write_text("\n".join(make(list(lines))) + ("\n" if make(list(lines)) else ""))
    code, out, err = run([tmp_path / "gt.txt", tmp_path / "bad.txt", "--format", "kitti"])
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    import re
    assert re.search(pattern, err), err


def _tum_lines(n=100, dt=0.1):
    gt = make_gt(n, seed=92)
    from scipy.spatial.transform import Rotation
    q = Rotation.from_matrix(gt[:, :3, :3]).as_quat()
    return [" ".join(repr(float(v)) for v in (k * dt, *gt[k, :3, 3], *q[k])) for k in range(n)]


TUM_BAD = {
    "columns": (lambda L: L[:3] + [L[3] + " 1.0"] + L[4:], r"bad\.tum:4: expected 8 numbers .*found 9"),
    "unsorted": (lambda L: L[:20] + [L[21], L[20]] + L[22:], r"bad\.tum:22: timestamps not sorted"),
    "duplicate": (lambda L: L[:30] + [L[29]] + L[31:], r"bad\.tum:31: duplicate timestamp"),
    "zero-quat": (lambda L: L[:5] + [" ".join(L[5].split()[:4] + ["0", "0", "0", "0"])] + L[6:],
                  r"bad\.tum:6: zero quaternion"),
    "text": (lambda L: ["# header is fine"] + L[:40] + [L[40].replace(L[40].split()[2], "x1", 1)] + L[41:],
             r"bad\.tum:42: not a number: 'x1'"),
    "no-match": (lambda L: [" ".join([str(float(s.split()[0]) + 1e4)] + s.split()[1:]) for s in L],
                 r"no matching timestamps"),
}


@pytest.mark.parametrize("kind", sorted(TUM_BAD))
def test_bad_tum_input(tmp_path, kind):
    make, pattern = TUM_BAD[kind]
    lines = _tum_lines()
    (tmp_path / "gt.tum").write_text("\n".join(lines) + "\n")
    (tmp_path / "bad.tum").write_text("\n".join(make(list(lines))) + "\n")
    code, out, err = run([tmp_path / "gt.tum", tmp_path / "bad.tum"])
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    import re
    assert re.search(pattern, err), err


def test_bad_usage_is_one_line(files, tmp_path):
    d, _, _ = files
    for args, pattern in (
        ([d / "gt.txt", d / "est.txt", "--format", "xyz"], "Invalid value for '--format'"),
        ([d / "gt.txt", d / "est.txt", "--align", "affine"], "Invalid value for '--align'"),
        ([d / "gt.txt", tmp_path / "missing.txt"], r"missing\.txt: cannot read"),
        ([d / "gt.txt", d / "est.txt", "--rpe-delta", "1.5"], "whole number of frames"),
        ([d / "gt.txt", d / "est.txt", "--rpe-delta", "1e6", "--rpe-unit", "m"], "gives no pose pairs"),
    ):
        code, _, err = run(args)
        import re
        assert code == 2 and len(err.strip().splitlines()) == 1 and re.search(pattern, err), (args, err)
    (tmp_path / "odd.txt").write_text("1 2 3 4 5\n")
    code, _, err = run([d / "gt.txt", tmp_path / "odd.txt"])
    assert code == 2 and "odd.txt:1: unknown format: 5 columns" in err


def test_through_vogen_group_subprocess(files):
    d, _, _ = files
    p = subprocess.run([sys.executable, "-m", "generator.cli", "eval", str(d / "gt.txt"), str(d / "est.txt"),
                        "--json"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["poses"] == 1500
    (d / "bad.txt").write_text("1 2 3\n")
    p = subprocess.run([sys.executable, "-m", "generator.cli", "eval", str(d / "gt.txt"), str(d / "bad.txt"),
                        "--format", "kitti"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.strip().count("\n") == 0 and "bad.txt:1:" in p.stderr
    p = subprocess.run([sys.executable, "-X", "importtime", "-m", "generator.cli", "eval", "--help"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and "--rpe-delta" in p.stdout
    assert "matplotlib" not in p.stderr and "numpy" not in p.stderr.replace("numpydoc", "")


@pytest.mark.parametrize("args,pattern", [
    (["--rpe-delta", "nan"], r"--rpe-delta must be a finite number, got nan"),
    (["--rpe-delta", "inf", "--rpe-unit", "m"], r"--rpe-delta must be a finite number, got inf"),
    (["--rpe-delta", "-inf"], r"--rpe-delta must be a finite number, got -inf"),
    (["--rpe-delta", "0", "--rpe-unit", "m"], r"--rpe-delta must be > 0, got 0"),
    (["--align-first", "-3"], r"--align-first must be >= 0 \(0: fit on all poses\), got -3"),
    (["--align-first", "5", "--align", "origin"], r"--align-first applies to --align se3, sim3 and scale"),
    (["--max-diff", "nan"], r"--max-diff must be a finite number, got nan"),
    (["--max-diff", "-0.5"], r"--max-diff must be >= 0 s, got -0.5"),
    (["--offset", "inf"], r"--offset must be a finite number, got inf"),
    (["--overwrite"], r"--overwrite applies to --plot only"),
], ids=lambda a: " ".join(a) if isinstance(a, list) else "")
def test_bad_numeric_options(files, args, pattern):
    d, _, _ = files
    code, out, err = run([d / "gt.txt", d / "est.txt", *args])
    assert code == 2 and out == "", (args, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    import re
    assert re.search(pattern, err), err


def test_plot_onto_an_existing_file_is_refused_before_computing(files, tmp_path):
    d, _, _ = files
    target = tmp_path / "notes.txt"
    target.write_text("mine\n")
    code, out, err = run([d / "gt.txt", d / "est.txt", "--plot", target])
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    assert "--plot" in err and "exists and is not a directory" in err
    assert target.read_text() == "mine\n"
    (tmp_path / "file").write_text("x")
    code, out, err = run([d / "gt.txt", d / "est.txt", "--plot", tmp_path / "file" / "plots"])
    assert code == 2 and out == "" and "is not a directory" in err, err


def test_plot_keeps_what_it_did_not_write(files, tmp_path):
    from vo.tools.plots import is_our_plot

    d, _, _ = files
    plots = tmp_path / "plots"
    plots.mkdir()
    (plots / "est_ate.png").write_bytes(b"\x89PNG\r\n\x1a\n someone else's figure")
    (plots / "other.png").write_bytes(b"keep")
    code, out, err = run([d / "gt.txt", d / "est.txt", "--plot", plots])
    assert code == 2 and out == "", err
    assert "est_ate.png exists and was not written by vogen eval; pass --overwrite" in err
    assert sorted(p.name for p in plots.iterdir()) == ["est_ate.png", "other.png"]     # nothing written
    assert (plots / "est_ate.png").read_bytes().endswith(b"someone else's figure")
    code, out, err = run([d / "gt.txt", d / "est.txt", "--plot", plots, "--overwrite"])
    assert code == 0 and "ATE trans (m)" in out, err
    assert is_our_plot(plots / "est_ate.png") and (plots / "other.png").read_bytes() == b"keep"
    # our own plots are replaced without asking; a plot this run does not make is removed
    short = tmp_path / "short"
    short.mkdir()
    gt = make_gt(60, seed=7)                       # ~60 m: no KITTI segment, no kitti_*.png
    write_kitti(short / "gt.txt", gt)
    write_kitti(short / "est.txt", noisy(gt))
    code, out, err = run([short / "gt.txt", short / "est.txt", "--plot", plots])
    assert code == 0, err
    assert sorted(p.name for p in plots.iterdir()) == ["est_ate.png", "est_path_xz.png", "other.png"]


def test_plot_write_failure_comes_after_the_results(files, tmp_path, monkeypatch):
    import errno

    import matplotlib.figure

    d, _, _ = files

    def full_disk(self, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", full_disk)
    code, out, err = run([d / "gt.txt", d / "est.txt", "--plot", tmp_path / "plots"])
    assert code == 2, err
    assert "ATE trans (m)" in out and "KITTI drift" in out           # the results were printed first
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "cannot write plot" in err and "est_path_xz.png: No space left on device" in err
    assert list((tmp_path / "plots").iterdir()) == []                  # no half-written file


def _tum(path, rows):
    path.write_text("\n".join(" ".join(repr(float(v)) for v in r) for r in rows) + "\n")


def test_duplicate_stamps_refused_or_deduped(tmp_path):
    import re

    gt = make_gt(100, seed=93)
    from scipy.spatial.transform import Rotation
    q = Rotation.from_matrix(gt[:, :3, :3]).as_quat()
    rows = [[k * 0.1 + 3.0, *gt[k, :3, 3], *q[k]] for k in range(100)]
    est = [list(r) for r in rows]
    for r in est:
        r[1] += 0.05 * np.sin(r[0] * 7)
    dup = est[:30] + [[est[29][0], est[29][1] + 0.7, *est[29][2:]]] + est[30:]   # line 31: t of line 30
    _tum(tmp_path / "gt.tum", rows)
    _tum(tmp_path / "dup.tum", dup)
    _tum(tmp_path / "first.tum", dup[:30] + dup[31:])
    _tum(tmp_path / "last.tum", dup[:29] + dup[30:])
    code, out, err = run([tmp_path / "gt.tum", tmp_path / "dup.tum"])
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    assert re.search(r"dup\.tum:31: duplicate timestamp 5\.9 \(as line 30\); pass --dedupe first or "
                     r"--dedupe last", err), err
    assert "np." not in err
    for keep in ("first", "last"):
        code, out, err = run([tmp_path / "gt.tum", tmp_path / "dup.tum", "--dedupe", keep, "--json"])
        assert code == 0, err
        obj = json.loads(out)
        assert obj["deduplicated"] == {"keep": keep, "reference": 0, "estimate": 1} and obj["poses"] == 100
        code, out2, err = run([tmp_path / "gt.tum", tmp_path / f"{keep}.tum", "--json"])
        assert code == 0, err
        assert obj["ate"] == json.loads(out2)["ate"] and obj["rpe"] == json.loads(out2)["rpe"]
    code, out, _ = run([tmp_path / "gt.tum", tmp_path / "dup.tum", "--dedupe", "first"])
    assert "duplicates 0 reference and 1 estimate poses dropped (equal timestamps; kept the first of each)" in out
    # unsorted stays an error with --dedupe, with a plain number in the message
    _tum(tmp_path / "unsorted.tum", est[:50] + [est[51], est[50]] + est[52:])
    code, out, err = run([tmp_path / "gt.tum", tmp_path / "unsorted.tum", "--dedupe", "last"])
    assert code == 2 and re.search(r"unsorted\.tum:52: timestamps not sorted .* 8\.0$", err.strip()), err
    assert "np." not in err


def test_rpe_delta_longer_than_the_path(tmp_path):
    """The demo sequence (100 frames, ~58 m) is shorter than README's old `--rpe-delta 100 m`."""
    gt = make_gt(100, seed=94, speed=6.0)
    length = float(np.sum(np.linalg.norm(np.diff(gt[:, :3, 3], axis=0), axis=1)))
    assert 40 < length < 80
    write_kitti(tmp_path / "gt.txt", gt)
    write_kitti(tmp_path / "est.txt", noisy(gt, sigma_t=0.01))
    code, out, err = run([tmp_path / "gt.txt", tmp_path / "est.txt", "--rpe-delta", "100", "--rpe-unit", "m"])
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
    import re
    m = re.search(r"RPE delta 100 m is longer than the estimate path \((\d+\.\d+) m, 100 poses\)", err)
    assert m and abs(float(m.group(1)) - length) < 0.5, err
    code, out, err = run([tmp_path / "gt.txt", tmp_path / "est.txt", "--rpe-delta", "100"])
    assert code == 2 and "RPE delta 100 frames gives no pose pairs: the estimate has 100 poses" in err, err
    code, out, err = run([tmp_path / "gt.txt", tmp_path / "est.txt", "--rpe-delta", "10", "--rpe-unit", "m",
                          "--plot", tmp_path / "plots"])
    assert code == 0 and "(RPE: delta 10 m," in out, err
    assert "no 100-800 m segment" in out
