"""Nothing the user had is lost: the writer's staged swap, interrupted at every step, and its repair."""
import errno
import fcntl
import os

import numpy as np
import pytest

from generator import writer as W
from generator.check import check_dataset, check_sequence
from generator.errors import UserError
from vo.dataset import kitti
from vo.dataset import meta as meta_io

H, WD = 6, 8


def _write(root, label: int, overwrite=False):
    """A tiny complete sequence 00 whose pixels and poses carry `label`."""
    w = W.SequenceWriter(root, "00", stereo=False, overwrite=overwrite)
    for k in range(2):
        rgb = np.full((H, WD, 3), label, np.uint8)
        depth = np.full((H, WD), 1.0 + label, np.float32)
        w.write_frame(k, {"rgb": rgb, "depth": depth, "instance": np.zeros((H, WD), np.uint16),
                          "semantic": np.zeros((H, WD), np.uint8), "mask": np.zeros((H, WD), bool),
                          "background_rgb": rgb, "background_depth": depth})
    poses = np.tile(np.eye(4), (2, 1, 1))
    poses[1, 2, 3] = label
    try:
        return w.finish(poses, np.array([0.0, 0.1]), kitti.projection_matrices(5.0, 5.0, 4.0, 3.0, 0.5),
                        {"label": label, "camera": {"width": WD, "height": H, "fx": 5.0, "fy": 5.0,
                                                    "cx": 4.0, "cy": 3.0}})
    except BaseException:
        w.abort()
        raise


def _label(root) -> tuple[int, float]:
    seq = root / "sequences" / "00"
    meta = kitti.read_poses(root / "poses" / "00.txt")
    import yaml

    return yaml.safe_load((seq / "vogen.yaml").read_text())["label"], float(meta[1, 2, 3])


class _Killed(BaseException):
    """Stands for SIGKILL: raised at a rename, with abort() disabled so nothing cleans up."""


def _renames_in_overwrite(tmp_path) -> int:
    calls = []
    real = W._rename
    root = tmp_path / "count"
    _write(root, 1)
    W._rename = lambda a, b: (calls.append(1), real(a, b))
    try:
        _write(root, 2, overwrite=True)
    finally:
        W._rename = real
    return len(calls)


def test_an_overwrite_failing_at_any_step_leaves_the_old_sequence(tmp_path, monkeypatch):
    steps = _renames_in_overwrite(tmp_path)
    assert steps == 5   # vogen.yaml into the stage, old out, old poses out, new poses in, new in
    for step in range(steps):
        root = tmp_path / f"full-{step}"
        _write(root, 1)
        calls = []
        real = W._rename

        def failing(a, b, step=step):
            calls.append(1)
            if len(calls) == step + 1:
                raise OSError(errno.ENOSPC, "No space left on device", str(b))
            return real(a, b)

        monkeypatch.setattr(W, "_rename", failing)
        with pytest.raises(OSError):
            _write(root, 2, overwrite=True)
        monkeypatch.setattr(W, "_rename", real)
        assert _label(root) == (1, 1.0), f"failure at step {step}"
        assert check_sequence(root / "sequences" / "00") == []
        assert sorted(p.name for p in (root / "sequences").iterdir()) == ["00"]


@pytest.mark.parametrize("step", range(6))
def test_a_kill_at_any_step_is_repaired_by_the_next_run(tmp_path, monkeypatch, step):
    """Killed at rename `step` (5 = after the last rename, before the old copy is removed): the
    repair gives either the old or the new sequence, complete and consistent with its poses."""
    root = tmp_path / "data"
    _write(root, 1)
    calls = []
    real = W._rename

    def killing(a, b):
        calls.append(1)
        if len(calls) == step + 1:
            raise _Killed()
        return real(a, b)

    monkeypatch.setattr(W, "_rename", killing)
    monkeypatch.setattr(W.SequenceWriter, "abort", lambda self: None)
    if step == 5:
        monkeypatch.setattr(W.shutil, "rmtree", lambda *a, **k: (_ for _ in ()).throw(_Killed()))
    with pytest.raises(_Killed):
        _write(root, 2, overwrite=True)
    monkeypatch.undo()
    assert W.interrupted_leftovers(root) == []          # the writer (this process) is still alive
    monkeypatch.setattr(W, "_pid_alive", lambda pid: False)
    assert W.interrupted_leftovers(root)
    lines, ok = check_dataset(str(root))
    assert not ok and any("incomplete: interrupted render" in line for line in lines)
    # the next render of the sequence repairs first (prepare_output), then refuses without --overwrite
    from generator.writer import prepare_output

    with pytest.raises(UserError, match="already holds sequence 00"):
        prepare_output(root, "00", overwrite=False)
    assert W.interrupted_leftovers(root) == []
    assert _label(root) == ((2, 2.0) if step == 5 else (1, 1.0))
    assert check_sequence(root / "sequences" / "00") == []
    assert sorted(p.name for p in (root / "sequences").iterdir()) == ["00"]


def test_check_reports_a_killed_first_render_and_repairs_it(tmp_path, monkeypatch):
    root = tmp_path / "data"
    (root / "sequences" / ".03.partial-4000000").mkdir(parents=True)
    monkeypatch.setattr(W, "_pid_alive", lambda pid: False)
    lines, ok = check_dataset(str(root))
    assert not ok and lines == ["03: incomplete: interrupted render (.03.partial-4000000); render it "
                                "again or run vogen check --repair"]
    lines, ok = check_dataset(str(root), repair=True)
    assert "repaired" in lines[0] and not (root / "sequences" / ".03.partial-4000000").exists()
    with pytest.raises(UserError, match="holds no sequence"):
        check_dataset(str(root))


def test_check_of_a_batch_folder_with_unfinished_sequences_fails(tmp_path):
    root = tmp_path / "data"
    _write(root, 1)
    (root / "index.csv").write_text("sequence,job\n00,0\n01,1\n")
    lines, ok = check_dataset(str(root))
    assert not ok and any("1 of 2 planned sequences are not complete (01)" in line for line in lines)
    (root / "index.csv").write_text("sequence,job\n00,0\n")
    assert check_dataset(str(root))[1]


def test_render_respects_a_running_batch_lock(tmp_path):
    from generator.writer import prepare_output

    root = tmp_path / "data"
    root.mkdir()
    fd = os.open(root / W.BATCH_LOCK, os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    try:
        with pytest.raises(UserError, match="running vogen batch"):
            prepare_output(root, "00", overwrite=True)
        prepare_output(root, "00", overwrite=True, inside_batch=True)
    finally:
        os.close(fd)
    prepare_output(root, "00", overwrite=True)   # released


def test_metadata_floats_are_rounded_and_tiny_values_are_zero():
    m = meta_io.round_metadata({"a": 0.1 + 0.2, "b": [3.999962851905186e-23, -1.0], "c": np.float64(1 / 3),
                              "d": True, "e": np.int64(7), "f": (1.1077518387025975e-05,)})
    assert m == {"a": 0.3, "b": [0.0, -1.0], "c": 0.333333333333, "d": True, "e": 7, "f": [1.1077518387e-05]}
    assert meta_io.round_metadata(m) == m
