"""Preview MP4s (H.264 through PyAV or OpenCV, else mp4v with a note) and vogen's messages through
logging (`vogen -q` / `-v`, the same `vogen: note:` / `vogen: warning:` text as before)."""
from __future__ import annotations

import logging
import os
import sys

import cv2
import numpy as np
import pytest
from click.testing import CliRunner

from generator import video
from generator.cli import main
from vo import log, progress


def frames(n=12, size=(47, 65)):
    rng = np.random.default_rng(0)
    base = rng.integers(0, 256, (*size, 3), dtype=np.uint8)
    return [np.roll(base, 3 * k, axis=1) for k in range(n)]


def decoded(path):
    cap = cv2.VideoCapture(str(path))
    out = []
    while True:
        ok, f = cap.read()
        if not ok:
            break
        out.append(f)
    cap.release()
    return out


def test_opencv_path_without_pyav_is_mp4v_with_a_note_or_h264(tmp_path, monkeypatch, capfd):
    monkeypatch.setitem(sys.modules, "av", None)               # as if PyAV were not installed
    out = tmp_path / "a.mp4"
    ok, what = video.write_mp4(out, iter(frames()), 10.0, (65, 47))
    assert ok and out.is_file() and not list(tmp_path.glob(".*"))     # no temporary file left
    got = decoded(out)
    assert len(got) == 12 and got[0].shape == (46, 64, 3)             # cropped to even sizes
    assert what in ("H.264", video.FALLBACK_NOTE)
    assert video.probe_codec(out) == ("h264" if what == "H.264" else "mpeg4")
    assert capfd.readouterr().err == ""        # FFmpeg's complaints while probing encoders are silenced


def test_pyav_writes_h264(tmp_path):
    av = pytest.importorskip("av")
    out = tmp_path / "b.mp4"
    ok, what = video.write_mp4(out, frames(), 10.0, (65, 47))
    assert ok and what == "H.264"
    with av.open(str(out)) as c:
        s = c.streams.video[0]
        assert s.codec_context.name == "h264" and s.codec_context.pix_fmt == "yuv420p"
        assert (s.codec_context.width, s.codec_context.height) == (64, 46)
        assert sum(1 for _ in c.decode(video=0)) == 12


def test_no_frames(tmp_path):
    assert video.write_mp4(tmp_path / "c.mp4", [], 10.0, (64, 46)) == (False, "no MP4: no frames")


@pytest.fixture
def fresh_logging():
    yield
    log.configure(0)


def test_messages_keep_their_text_and_levels(capsys, fresh_logging):
    w = log.get_logger("writer")
    w.info("%s: %s", "out", "removed the staging folder")
    log.get_logger("traffic").warning("traffic: 3 cars did not fit")
    w.debug("hidden")
    assert capsys.readouterr().err.splitlines() == ["vogen: note: out: removed the staging folder",
                                                    "vogen: warning: traffic: 3 cars did not fit"]
    log.configure(-1)
    w.info("silenced")
    w.warning("kept")
    assert capsys.readouterr().err == "vogen: warning: kept\n" and not progress.bars_enabled()
    log.configure(1)
    w.debug("shown")
    assert capsys.readouterr().err == "vogen: debug: shown\n" and progress.bars_enabled()


def test_an_application_can_take_the_records(capsys, fresh_logging, caplog):
    saved = list(logging.getLogger("vogen").handlers)
    try:
        log.enable_propagation()
        with caplog.at_level(logging.INFO, logger="vogen"):
            log.get_logger("writer").info("through the root")
        assert "vogen: note:" not in capsys.readouterr().err             # not printed by us
        assert ("vogen.writer", logging.INFO, "through the root") in caplog.record_tuples
    finally:
        lg = logging.getLogger("vogen")
        lg.handlers[:] = saved
        lg.propagate = False


def test_writer_note_goes_through_logging(tmp_path, monkeypatch, capsys, fresh_logging):
    from generator import writer

    monkeypatch.setattr(writer, "recover_interrupted", lambda root, seq: ["removed an interrupted render"])
    writer.prepare_output(tmp_path, "00", overwrite=False)
    assert capsys.readouterr().err == f"vogen: note: {tmp_path}: removed an interrupted render\n"
    log.configure(-1)
    writer.prepare_output(tmp_path, "00", overwrite=False)
    assert capsys.readouterr().err == ""


def test_group_quiet_and_verbose(tmp_path, monkeypatch):
    import click

    seen = {}

    @click.command("probe-log")
    def probe():
        seen["bars"] = progress.bars_enabled(True)
        seen["env"] = os.environ.get("TQDM_DISABLE")
        log.get_logger("probe").info("a note")
        log.get_logger("probe").debug("a detail")

    monkeypatch.delenv("TQDM_DISABLE", raising=False)
    main.add_command(probe)
    try:
        r = CliRunner().invoke(main, ["probe-log"])
        assert r.exit_code == 0 and seen == {"bars": True, "env": None}
        assert r.stderr == "vogen: note: a note\n"
        r = CliRunner().invoke(main, ["-q", "probe-log"])
        assert r.exit_code == 0 and seen == {"bars": False, "env": "1"} and r.stderr == ""
        assert "TQDM_DISABLE" not in os.environ and progress.bars_enabled()     # restored afterwards
        r = CliRunner().invoke(main, ["-v", "probe-log"])
        assert "vogen: debug: a detail" in r.stderr and "vogen: debug: vogen " in r.stderr
        assert "vogen: note: a note" in r.stderr
    finally:
        main.commands.pop("probe-log", None)
