"""Checkpoints that cannot run code, writes that never lose data, and bad options refused, for the VO
commands (train, predict, vo-classic, inpaint, train-inpaint).

A planted `.pt` whose unpickling would run a shell command is given to every entry point that loads
a checkpoint; each must refuse it (exit 2, one line) without running it.  All data here is synthetic
and tiny (no rendering), so the whole module runs in seconds."""
from __future__ import annotations

import errno
import os

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from generator.cli import main


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def vogen(args):
    r = CliRunner().invoke(main, [str(a) for a in args])
    return r.exit_code, r.stdout, r.stderr


def one_line_exit_2(args, needle=""):
    code, out, err = vogen(args)
    assert code == 2, (code, out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "error:" in lines[0] and needle in lines[0] and "Traceback" not in err, err
    return lines[0]


class _Payload:
    """Unpickling this runs `touch MARKER` (what a hostile checkpoint would do with a worse command)."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return os.system, (f"touch '{self.marker}'",)


def plant(path, marker, kind):
    """A checkpoint that looks like one of ours (right kind, version, keys) with the payload inside."""
    ck = {"kind": kind, "version": 1, "model": {"w": torch.zeros(1)}, "config": {}, "train_args": {},
          "run_config": {}, "history": [], "epoch": 1, "payload": _Payload(marker)}
    torch.save(ck, path)
    return path


def test_the_planted_file_is_live_without_weights_only(tmp_path):
    """The payload really runs when loaded the old way, so the tests below can fail."""
    marker = tmp_path / "ran"
    plant(tmp_path / "evil.pt", marker, "vogen-deepvo")
    torch.load(tmp_path / "evil.pt", weights_only=False)
    assert marker.exists()


# ---------------------------------------------------------------------------------------------------
# tiny synthetic datasets


def forward_poses(n):
    P = np.tile(np.eye(4), (n, 1, 1))
    P[:, 2, 3] = 0.8 * np.arange(n)
    P[:, 0, 3] = 0.05 * np.arange(n) ** 1.5
    return P


def deepvo_data(root, n=9, size=(64, 64)):
    import cv2

    from vo.dataset.kitti import write_poses

    d = root / "sequences" / "00" / "image_2"
    d.mkdir(parents=True)
    rng = np.random.default_rng(0)
    for k in range(n):
        cv2.imwrite(str(d / f"{k:06d}.png"), rng.integers(0, 255, (*size, 3), dtype=np.uint8))
    (root / "poses").mkdir()
    write_poses(root / "poses" / "00.txt", forward_poses(n))
    return root


def inpaint_data(root, n=3, size=(48, 64)):
    """image_2, background_2 and mask_2 (a box) of n frames: enough for inpaint and train-inpaint."""
    import cv2

    seq = root / "sequences" / "00"
    rng = np.random.default_rng(1)
    for f in ("image_2", "background_2", "mask_2"):
        (seq / f).mkdir(parents=True)
    for k in range(n):
        bg = rng.integers(0, 255, (*size, 3), dtype=np.uint8)
        img = bg.copy()
        img[10:30, 20:40] = 255
        m = np.zeros(size, np.uint8)
        m[10:30, 20:40] = 255
        cv2.imwrite(str(seq / "image_2" / f"{k:06d}.png"), img)
        cv2.imwrite(str(seq / "background_2" / f"{k:06d}.png"), bg)
        cv2.imwrite(str(seq / "mask_2" / f"{k:06d}.png"), m)
    return root


TINY_TRAIN = ["--img-size", "64x64", "--hidden", "8", "--channels-scale", "0.125", "--batch-size", "2",
              "--seq-len", "3,4", "--threads", "1", "--quiet"]
TINY_INPAINT = ["--ngf", "4", "--blocks", "1", "--crop", "32x48", "--batch", "2", "--quiet"]


def losses(run):
    import csv

    with open(run / "losses.csv") as f:
        return [(r["epoch"], r["train_loss"], r["val_loss"]) for r in csv.DictReader(f)]


def listing(d):
    return sorted(str(p.relative_to(d)) for p in d.rglob("*")) if d.exists() else None


# ---------------------------------------------------------------------------------------------------
# 1. every checkpoint entry point refuses a file that would run code


def _refused(args, marker, *watch):
    before = [listing(w) for w in watch]
    msg = one_line_exit_2(args, "refused")
    assert "posix.system" in msg and "could run code" in msg, msg
    assert not marker.exists(), "the planted payload ran"
    assert [listing(w) for w in watch] == before, "something was written"
    return msg


def test_predict_ckpt_refuses_code(tmp_path):
    marker = tmp_path / "ran"
    evil = plant(tmp_path / "best.pt", marker, "vogen-deepvo")
    data = deepvo_data(tmp_path / "d")
    msg = _refused(["predict", "--ckpt", evil, "--data", data, "--sequence", "00", "--out", tmp_path / "o" / "p.txt"],
                   marker, tmp_path / "d")
    assert str(evil) in msg and not (tmp_path / "o").exists()


def test_inpaint_ckpt_and_seg_ckpt_refuse_code(tmp_path):
    data = inpaint_data(tmp_path / "d")
    seq = data / "sequences" / "00"
    marker = tmp_path / "ran"
    evil = plant(tmp_path / "ffc.pt", marker, "vogen-ffc-inpainter")
    msg = _refused(["inpaint", "--data", data, "--sequence", "00", "--method", "ffc", "--ckpt", evil, "--quiet"],
                   marker, seq)
    assert str(evil) in msg
    evil_seg = plant(tmp_path / "seg.pt", marker, "vogen-dynamic-segnet")
    msg = _refused(["inpaint", "--data", data, "--sequence", "00", "--method", "telea", "--mask-source", "segnet",
                    "--seg-ckpt", evil_seg, "--quiet"], marker, seq)
    assert str(evil_seg) in msg


def test_train_flownet_and_resume_refuse_code(tmp_path):
    data = deepvo_data(tmp_path / "d")
    marker = tmp_path / "ran"
    evil = plant(tmp_path / "flownets.pth.tar", marker, "flownets")
    out = tmp_path / "run"
    msg = _refused(["train", "--data", data, "--sequences", "00", "--epochs", "1", "--flownet", evil, *TINY_TRAIN,
                    "--out", out], marker, tmp_path / "d")
    assert "--flownet" in msg and not out.exists()
    out.mkdir()
    plant(out / "last.pt", marker, "vogen-deepvo")
    _refused(["train", "--out", out, "--resume"], marker, out)            # options come from last.pt
    _refused(["train", "--data", data, "--sequences", "00", "--out", out, "--resume", *TINY_TRAIN], marker, out)


def test_train_inpaint_init_and_resume_refuse_code(tmp_path):
    data = inpaint_data(tmp_path / "d")
    marker = tmp_path / "ran"
    evil = plant(tmp_path / "init.pt", marker, "vogen-ffc-inpainter")
    out = tmp_path / "run"
    msg = _refused(["train-inpaint", "--data", data, "--sequences", "00", "--out", out, "--steps", "1",
                    "--init", evil, *TINY_INPAINT], marker, tmp_path / "d")
    assert str(evil) in msg and not out.exists()
    out.mkdir()
    plant(out / "last.pt", marker, "vogen-ffc-inpainter")
    _refused(["train-inpaint", "--data", data, "--sequences", "00", "--out", out, "--steps", "2", "--resume",
              *TINY_INPAINT], marker, out)


def test_saved_checkpoints_load_weights_only(tmp_path):
    """What train and train-inpaint write is plain: it loads with weights_only=True (and resumes)."""
    data = deepvo_data(tmp_path / "d")
    out = tmp_path / "run"
    code, _, err = vogen(["train", "--data", data, "--sequences", "00", "--epochs", "1", "--out", out, *TINY_TRAIN])
    assert code == 0, err
    for f in ("last.pt", "best.pt", "epoch_001.pt"):
        ck = torch.load(out / f, weights_only=True)
        assert ck["kind"] == "vogen-deepvo" and isinstance(ck["norm"]["mean"][0], float)
    assert not [p for p in out.iterdir() if ".tmp" in p.name]
    idata = inpaint_data(tmp_path / "i")
    run = tmp_path / "irun"
    code, _, err = vogen(["train-inpaint", "--data", idata, "--sequences", "00", "--out", run, "--steps", "1",
                          *TINY_INPAINT])
    assert code == 0, err
    for f in ("last.pt", "best.pt"):
        assert torch.load(run / f, weights_only=True)["kind"] == "vogen-ffc-inpainter"
    code, _, err = vogen(["train-inpaint", "--data", idata, "--sequences", "00", "--out", run, "--steps", "2",
                          "--resume", *TINY_INPAINT])
    assert code == 0, err


def test_plain_converts_what_weights_only_refuses(tmp_path):
    from dataclasses import dataclass
    from pathlib import Path

    from vo.checkpoint_io import plain

    @dataclass
    class Opt:
        p: Path
        x: np.float32

    obj = {"a": np.float64(1.5), "b": np.arange(3), "c": Path("x/y"), "d": (np.int64(2), {np.str_("k"): 1}),
           "e": Opt(Path("z"), np.float32(0.25)), "t": torch.ones(2)}
    p = plain(obj)
    torch.save(p, tmp_path / "p.pt")
    back = torch.load(tmp_path / "p.pt", weights_only=True)
    assert back["a"] == 1.5 and type(back["a"]) is float and back["b"] == [0, 1, 2] and back["c"] == "x/y"
    assert back["d"] == (2, {"k": 1}) and back["e"] == {"p": "z", "x": 0.25} and torch.equal(back["t"], torch.ones(2))
    with pytest.raises(TypeError, match="plain values"):
        plain({"f": object()})


# ---------------------------------------------------------------------------------------------------
# 2. train: atomic checkpoints, --resume with the run's own options


def test_train_checkpoint_write_failure_keeps_the_old_last_pt(tmp_path, monkeypatch):
    data = deepvo_data(tmp_path / "d")
    out = tmp_path / "run"
    assert vogen(["train", "--data", data, "--sequences", "00", "--epochs", "1", "--out", out, *TINY_TRAIN])[0] == 0
    old = (out / "last.pt").read_bytes()
    real_save = torch.save

    def full_disk(obj, f, *a, **k):              # last.pt: part of the file goes out, then the disk is full
        if "last.pt" not in str(f):
            return real_save(obj, f, *a, **k)
        with open(f, "wb") as fh:
            fh.write(b"PK\x03\x04partial")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(torch, "save", full_disk)
    msg = one_line_exit_2(["train", "--out", out, "--resume", "--epochs", "2", "--quiet"], "No space left on device")
    assert "last.pt" in msg and "unchanged" in msg
    monkeypatch.setattr(torch, "save", real_save)
    assert (out / "last.pt").read_bytes() == old
    assert not [p for p in out.iterdir() if ".tmp" in p.name]
    assert torch.load(out / "last.pt", weights_only=True)["epoch"] == 1
    assert vogen(["train", "--out", out, "--resume", "--epochs", "2", "--quiet"])[0] == 0     # and it goes on
    assert torch.load(out / "last.pt", weights_only=True)["epoch"] == 2


def test_train_resume_reuses_the_runs_options(tmp_path):
    data = deepvo_data(tmp_path / "d")
    full, part = tmp_path / "full", tmp_path / "part"
    opts = ["--data", data, "--sequences", "00", "--optimizer", "adam", "--lr", "1e-3", "--seed", "3", *TINY_TRAIN]
    assert vogen(["train", *opts, "--epochs", "2", "--out", full])[0] == 0
    assert vogen(["train", *opts, "--epochs", "2", "--out", part, "--time-budget", "1e-9"])[0] == 0
    assert torch.load(part / "last.pt", weights_only=True)["epoch"] == 1      # stopped by the budget
    # neither --data nor --sequences nor the model options again: all from the run
    code, out, err = vogen(["train", "--out", part, "--resume", "--quiet"])
    assert code == 0, err
    a, b = torch.load(full / "last.pt", weights_only=True), torch.load(part / "last.pt", weights_only=True)
    assert a["epoch"] == b["epoch"] == 2 and all(torch.equal(a["model"][k], b["model"][k]) for k in a["model"])
    assert losses(full) == losses(part)
    # done: a resume without a larger --epochs says so; an option given again must agree
    one_line_exit_2(["train", "--out", part, "--resume"], "already holds epoch 2 of --epochs 2")
    one_line_exit_2(["train", "--out", part, "--resume", "--epochs", "3", "--lr", "0.5"], "lr differ")
    code, _, err = vogen(["train", "--out", part, "--resume", "--epochs", "3", "--quiet"])
    assert code == 0, err
    one_line_exit_2(["train", "--out", tmp_path / "none", "--resume"], "does not exist")
    one_line_exit_2(["train", "--sequences", "00", "--out", tmp_path / "new"], "missing option --data")


# ---------------------------------------------------------------------------------------------------
# 3. predict and vo-classic: a full disk leaves the old pose file as it was


def _full_disk_mid_write(monkeypatch):
    import vo.dataset.kitti

    def write_poses(path, poses):
        with open(path, "w") as f:
            f.write("1 0 0 0 0 1 0 0 0 0 1 0\n")           # the first line goes out, then the disk is full
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(vo.dataset.kitti, "write_poses", write_poses)


def test_predict_full_disk_keeps_old_file(tmp_path, monkeypatch):
    data = deepvo_data(tmp_path / "d")
    run = tmp_path / "run"
    assert vogen(["train", "--data", data, "--sequences", "00", "--epochs", "1", "--out", run, *TINY_TRAIN])[0] == 0
    out = tmp_path / "est" / "00.txt"
    out.parent.mkdir()
    out.write_text("old poses\n")
    _full_disk_mid_write(monkeypatch)
    msg = one_line_exit_2(["predict", "--ckpt", run / "best.pt", "--data", data, "--sequence", "00", "--threads", "1",
                           "--out", out], "No space left on device")
    assert "unchanged" in msg and out.read_text() == "old poses\n"
    assert sorted(p.name for p in out.parent.iterdir()) == ["00.txt"]
    monkeypatch.undo()
    code, stdout, err = vogen(["predict", "--ckpt", run / "best.pt", "--data", data, "--sequence", "00",
                               "--threads", "1", "--out", out])
    assert code == 0, err
    assert len(out.read_text().splitlines()) == 9
    for opt, value in (("--window", "1"), ("--threads", "0")):
        one_line_exit_2(["predict", "--ckpt", run / "best.pt", "--data", data, "--sequence", "00", opt, value,
                         "--out", tmp_path / "bad.txt"], f"{opt} {value}: must be >= ")
    assert not (tmp_path / "bad.txt").exists()


def test_vo_classic_full_disk_keeps_old_file(tmp_path, monkeypatch):
    import cv2

    from test_classic_vo import K, synthetic_street
    from vo.dataset import kitti

    frames, poses = synthetic_street(n=5)
    seq = tmp_path / "d" / "sequences" / "00"
    (seq / "image_2").mkdir(parents=True)
    for k, f in enumerate(frames):
        cv2.imwrite(str(seq / "image_2" / f"{k:06d}.png"), f)
    kitti.write_calib(seq / "calib.txt", kitti.projection_matrices(K[0, 0], K[1, 1], K[0, 2], K[1, 2], 0.54))
    out = tmp_path / "c.txt"
    out.write_text("old poses\n")
    _full_disk_mid_write(monkeypatch)
    msg = one_line_exit_2(["vo-classic", "--data", tmp_path / "d", "--sequence", "00", "--quiet", "--out", out],
                          "No space left on device")
    assert "unchanged" in msg and out.read_text() == "old poses\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.txt", "d"]
    monkeypatch.undo()
    code, _, err = vogen(["vo-classic", "--data", tmp_path / "d", "--sequence", "00", "--quiet", "--out", out])
    assert code == 0, err
    assert len(out.read_text().splitlines()) == 5
    for h in ("nan", "inf", "-1", "0"):
        one_line_exit_2(["vo-classic", "--data", tmp_path / "d", "--sequence", "00", "--quiet",
                         "--camera-height", h, "--out", tmp_path / "h.txt"], "--camera-height")
    assert not (tmp_path / "h.txt").exists()


# ---------------------------------------------------------------------------------------------------
# 4. bad options: exit 2, one line, nothing written


@pytest.mark.parametrize("opt,value,needle", [
    ("--lr", "nan", "--lr nan: must be a finite number"),
    ("--lr", "inf", "--lr inf: must be a finite number"),
    ("--lr", "-1", "--lr -1: must be > 0"),
    ("--lr", "0", "--lr 0: must be > 0"),
    ("--rot-weight", "nan", "--rot-weight nan: must be a finite number"),
    ("--rot-weight", "-1", "--rot-weight -1: must be >= 0"),
    ("--rot-weight", "inf", "--rot-weight inf: must be a finite number"),
    ("--weight-decay", "nan", "--weight-decay nan: must be a finite number"),
    ("--weight-decay", "-1", "--weight-decay -1: must be >= 0"),
    ("--channels-scale", "nan", "--channels-scale nan"),
    ("--channels-scale", "inf", "--channels-scale inf"),
    ("--channels-scale", "1e6", "must be <= 8"),
    ("--time-budget", "nan", "--time-budget nan"),
    ("--time-budget", "-1", "--time-budget -1: must be > 0"),
    ("--threads", "0", "--threads 0: must be >= 1"),
    ("--seed", "-1", "--seed -1: must be >= 0"),
    ("--epochs", "0", "--epochs 0: must be >= 1"),
])
def test_train_bad_numbers(tmp_path, opt, value, needle):
    data = deepvo_data(tmp_path / "d")
    out = tmp_path / "run"
    args = ["train", "--data", data, "--sequences", "00", "--epochs", "1", "--out", out, *TINY_TRAIN]
    i = args.index(opt) if opt in args else None
    if i is not None:
        del args[i:i + 2]
    one_line_exit_2(args + [opt, value], needle)
    assert not out.exists()


@pytest.mark.parametrize("opt,value,needle", [
    ("--radius", "nan", "--radius nan: must be a finite number > 0"),
    ("--radius", "inf", "--radius inf: must be a finite number > 0"),
    ("--radius", "-1", "--radius -1: must be a finite number > 0"),
    ("--radius", "0", "--radius 0: must be a finite number > 0"),
    ("--radius", "1000", "<= 100 px"),
    ("--history", "0", "--history 0: must be a whole number from 1 to 100"),
    ("--history", "100000", "--history 100000: must be a whole number from 1 to 100"),
    ("--dilate", "100000", "--dilate 100000: must be a whole number from 0 to 255"),
    ("--dilate", "-1", "--dilate -1: must be a whole number from 0 to 255"),
    ("--seg-threshold", "nan", "--seg-threshold nan"),
    ("--seg-threshold", "1.5", "--seg-threshold 1.5"),
    ("--threads", "0", "--threads 0"),
])
def test_inpaint_bad_numbers(tmp_path, opt, value, needle):
    data = inpaint_data(tmp_path / "d")
    before = listing(data)
    one_line_exit_2(["inpaint", "--data", data, "--sequence", "00", "--method", "telea", "--quiet", opt, value],
                    needle)
    assert listing(data) == before


@pytest.mark.parametrize("opt,value,needle", [
    ("--lr", "nan", "--lr nan: must be a finite number > 0"),
    ("--lr", "-1", "--lr -1: must be a finite number > 0"),
    ("--dilate", "100000", "--dilate 100000: must be a whole number >= 0 and <= 255"),
    ("--dilate", "-1", "--dilate -1"),
    ("--actor-share", "nan", "--actor-share"),
    ("--seed", "-1", "--seed -1"),
    ("--ngf", "0", "--ngf 0"),
    ("--blocks", "-1", "--blocks -1"),
    ("--threads", "0", "--threads 0: must be a whole number >= 1"),
])
def test_train_inpaint_bad_numbers(tmp_path, opt, value, needle):
    data = inpaint_data(tmp_path / "d")
    out = tmp_path / "run"
    args = ["train-inpaint", "--data", data, "--sequences", "00", "--out", out, "--steps", "1", *TINY_INPAINT]
    if opt in args:
        i = args.index(opt)
        del args[i:i + 2]
    one_line_exit_2(args + [opt, value], needle)
    assert not out.exists()
