"""MP4 files that play everywhere: H.264 (yuv420p, the profile browsers and players decode) through PyAV
when it is installed (`pip install av`: its wheels carry FFmpeg with libx264), else through OpenCV when
its FFmpeg build has an H.264 encoder (fourcc avc1 / H264), else MPEG-4 Part 2 (mp4v, what OpenCV's
pip wheels can always write, but browsers refuse) with a note saying so.
"""
from __future__ import annotations

import contextlib
import os
import sys
from fractions import Fraction
from pathlib import Path

import cv2
import numpy as np

from vo.log import get_logger

log = get_logger("video")

H264_FOURCCS = ("avc1", "H264")
PYAV_CODECS = ("libx264", "h264", "libopenh264")
FALLBACK_NOTE = "MPEG-4 Part 2 / mp4v, which browsers do not play: no H.264 encoder here; pip install av for one"


@contextlib.contextmanager
def _quiet_stderr():
    """Silence what FFmpeg and OpenCV print from C while an encoder is probed (file descriptor 2)."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _write_pyav(path: Path, first: np.ndarray, rest, fps: float, size: tuple[int, int]) -> str | None:
    """H.264 through PyAV; the encoder's name, or None when PyAV or a working H.264 encoder is missing
    (an encoder that fails on the first frame, such as a hardware one without its device, is skipped)."""
    try:
        import av
    except ImportError:
        log.debug("video: PyAV is not installed")
        return None
    w, h = size

    def encode(stream, container, rgb):
        frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(rgb[:h, :w]), format="rgb24")
        for packet in stream.encode(frame):
            container.mux(packet)

    for name in PYAV_CODECS:
        try:
            av.codec.Codec(name, "w")
        except Exception:              # noqa: BLE001  (PyAV's error types differ between versions)
            continue
        container = av.open(str(path), mode="w", format="mp4", options={"movflags": "+faststart"})
        try:
            try:
                stream = container.add_stream(name, rate=Fraction(fps).limit_denominator(1001))
                stream.width, stream.height, stream.pix_fmt = w, h, "yuv420p"
                if name == "libx264":
                    stream.options = {"crf": "20", "preset": "medium"}
                encode(stream, container, first)
            except Exception as e:     # noqa: BLE001
                log.debug("video: PyAV %s cannot encode (%s)", name, e)
                continue
            for rgb in rest:
                encode(stream, container, rgb)
            for packet in stream.encode():
                container.mux(packet)
        finally:
            container.close()
        return f"PyAV {name}"
    log.debug("video: PyAV has no working H.264 encoder (%s)", ", ".join(PYAV_CODECS))
    return None


def _open_opencv(path: Path, fps: float, size: tuple[int, int]):
    """(writer, fourcc): the first of H264_FOURCCS this OpenCV can open, else mp4v; (None, None)."""
    for fourcc in (*H264_FOURCCS, "mp4v"):
        with _quiet_stderr():
            vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, size)
        if vw.isOpened():
            return vw, fourcc
        vw.release()
        log.debug("video: OpenCV cannot encode %s", fourcc)
    return None, None


def write_mp4(path: str | Path, frames, fps: float, size: tuple[int, int]) -> tuple[bool, str]:
    """Encode `frames` (an iterable of H x W x 3 uint8 RGB arrays, cropped to `size` = (W, H), both
    even) into `path`; written to a temporary file first, so a failure leaves no half video.

    Returns (written, what): what is "H.264" or FALLBACK_NOTE, or why nothing was written.
    `frames` may be a generator: it is consumed once."""
    path = Path(path)
    w, h = size
    w, h = w - w % 2, h - h % 2                     # 4:2:0 needs even sizes
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    it = iter(frames)
    first = next(it, None)
    if first is None:
        return False, "no MP4: no frames"
    try:
        done = _write_pyav(tmp, first, it, fps, (w, h))
        if done is not None:
            os.replace(tmp, path)
            log.debug("video: %s written with %s", path, done)
            return True, "H.264"
        vw, fourcc = _open_opencv(tmp, fps, (w, h))
        if vw is None:
            return False, "no MP4: this OpenCV build has no mp4v encoder"
        try:
            for rgb in _chain(first, it):
                vw.write(np.ascontiguousarray(rgb[:h, :w, ::-1]))
        finally:
            vw.release()
        os.replace(tmp, path)
        log.debug("video: %s written with OpenCV %s", path, fourcc)
        return True, "H.264" if fourcc in H264_FOURCCS else FALLBACK_NOTE
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)


def _chain(first, rest):
    yield first
    yield from rest


def probe_codec(path: str | Path) -> str | None:
    """The codec name of an MP4's first video stream as FFmpeg reports it (h264, mpeg4...), via
    PyAV or OpenCV's FOURCC property; None when neither can tell."""
    try:
        import av
    except ImportError:
        cap = cv2.VideoCapture(str(path))
        try:
            code = int(cap.get(cv2.CAP_PROP_FOURCC))
        finally:
            cap.release()
        tag = "".join(chr((code >> 8 * i) & 0xFF) for i in range(4)).strip("\0 ").lower()
        return {"avc1": "h264", "h264": "h264", "mp4v": "mpeg4", "fmp4": "mpeg4"}.get(tag, tag or None)
    with av.open(str(path)) as c:
        return c.streams.video[0].codec_context.name
