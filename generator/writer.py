"""Writes one KITTI odometry sequence, streaming frame by frame.

Layout (OUT is the dataset root):
    OUT/sequences/NN/image_2/%06d.png      left colour, 8-bit sRGB
    OUT/sequences/NN/image_3/%06d.png      right colour (stereo)
    OUT/sequences/NN/depth_2/%06d.png      uint16, z-depth in metres x 256, 0 = no depth (sky, > 255.99 m)
    OUT/sequences/NN/instance_2/%06d.png   uint16 instance id, 0 = stuff
    OUT/sequences/NN/semantic_2/%06d.png   uint8 Cityscapes trainId (10 = sky)
    OUT/sequences/NN/mask_2/%06d.png       uint8, 255 = dynamic actor, 0 = static
    OUT/sequences/NN/background_2/%06d.png       static background colour (dynamic actors removed)
    OUT/sequences/NN/background_depth_2/%06d.png static background depth, as depth_2
    OUT/sequences/NN/calib.txt, times.txt, preview.png, vogen.yaml
    OUT/poses/NN.txt

Frames are written into a hidden staging folder; the sequence appears under its real name only when
complete, and `vogen.yaml` (with the sha256 of every file) is written last, so its presence means the
sequence is complete. PNG encoding runs on a small thread pool (OpenCV releases the GIL), overlapping
with rendering.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import time
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path

import cv2
import numpy as np
import yaml

from vo import kitti
from vo.kitti import sha256_file  # noqa: F401  (re-exported: generator.check uses it)

DEPTH_SCALE = 256.0
PNG_PARAMS = [cv2.IMWRITE_PNG_COMPRESSION, 1]
# Colour: a fixed Paeth filter instead of libpng's adaptive choice: about a third faster to encode at
# 2% larger files (measured on 1241x376 town frames).
PNG_PARAMS_RGB = PNG_PARAMS + [cv2.IMWRITE_PNG_FILTER, cv2.IMWRITE_PNG_FILTER_PAETH]

# folder -> (key in the renderer's frame dict, encoding documented in vogen.yaml)
FOLDERS = {
    "image_2": ("rgb", "png rgb8 sRGB"),
    "image_3": ("rgb_right", "png rgb8 sRGB"),
    "depth_2": ("depth", "png uint16 z-depth metres*256, 0 = no depth"),
    "instance_2": ("instance", "png uint16 instance id, 0 = stuff, stable across frames"),
    "semantic_2": ("semantic", "png uint8 Cityscapes trainId, 10 = sky, 255 = void"),
    "mask_2": ("mask", "png uint8 255 = dynamic actor, 0 = static"),
    "background_2": ("background_rgb", "png rgb8 sRGB, dynamic actors removed"),
    "background_depth_2": ("background_depth", "png uint16 z-depth metres*256, dynamic actors removed"),
    # only in weathered sequences (SequenceWriter(clean_images=True)): the colour before the weather
    "image_2_clean": ("rgb_clean", "png rgb8 sRGB, clean render (before weather)"),
    "image_3_clean": ("rgb_right_clean", "png rgb8 sRGB, clean render (before weather)"),
}
_RGB_KEYS = ("rgb", "rgb_right", "background_rgb", "rgb_clean", "rgb_right_clean")


def encode_depth(depth: np.ndarray) -> np.ndarray:
    """Metres -> uint16 (x 256, rounded); 0 where there is no depth or it does not fit (>= 256 m)."""
    d = np.rint(depth.astype(np.float64) * DEPTH_SCALE)
    d[(depth <= 0) | (d > 65535)] = 0
    return d.astype(np.uint16)


def decode_depth(png: np.ndarray) -> np.ndarray:
    return png.astype(np.float32) / DEPTH_SCALE


def _to_png_array(key: str, value: np.ndarray) -> np.ndarray:
    if key in _RGB_KEYS:
        return np.ascontiguousarray(value[..., ::-1])  # OpenCV writes BGR
    if key in ("depth", "background_depth"):
        return encode_depth(value)
    if key == "mask":
        return value.astype(np.uint8) * 255
    return value


def _encode(key: str, value: np.ndarray) -> bytes:
    params = PNG_PARAMS_RGB if key in _RGB_KEYS else PNG_PARAMS
    ok, buf = cv2.imencode(".png", _to_png_array(key, value), params)
    if not ok:
        raise RuntimeError(f"PNG encoding failed for {key}")
    return buf.tobytes()


class SequenceWriter:
    """Streams frames of sequence `NN` into `root`; `finish()` makes it appear atomically."""

    def __init__(self, root: Path, sequence: str, stereo: bool, overwrite: bool = False,
                 workers: int = 2, clean_images: bool = False):
        self.root = Path(root)
        self.sequence = sequence
        self.final_dir = self.root / "sequences" / sequence
        self.poses_path = self.root / "poses" / f"{sequence}.txt"
        self.stage = self.root / "sequences" / f".{sequence}.partial-{os.getpid()}"
        self.folders = [f for f in FOLDERS if (stereo or not f.startswith("image_3"))
                        and (clean_images or not f.endswith("_clean"))]
        self.overwrite = overwrite
        self.hashes: dict[str, str] = {}
        self.frames = 0
        self._encode_times: list[float] = []  # per file, appended by the encoder threads
        self._pool = ThreadPoolExecutor(max_workers=workers)
        self._pending: list[Future] = []
        if self.stage.exists():
            shutil.rmtree(self.stage)
        for folder in self.folders:
            (self.stage / folder).mkdir(parents=True)

    def _write_bytes(self, rel: str, data: bytes) -> None:
        with open(self.stage / rel, "wb") as f:
            f.write(data)
        self.hashes[rel] = hashlib.sha256(data).hexdigest()

    def _encode_and_write(self, rels: list[str], key: str, value: np.ndarray) -> None:
        t0 = time.perf_counter()
        data = _encode(key, value)
        for rel in rels:
            self._write_bytes(rel, data)
        self._encode_times.append(time.perf_counter() - t0)  # list.append is atomic

    @property
    def encode_seconds(self) -> float:
        """Encoding and writing time summed over the encoder threads (for benchmarks)."""
        return float(sum(self._encode_times))

    def write_frame(self, index: int, frame: dict, only: list[str] | None = None) -> None:
        """Queue every pass of frame `index` for encoding; bounded, so memory stays flat.

        A pass that is the very same array as another (the background of a frame without dynamic
        actors is the frame itself) is encoded once and written twice. `only`: a subset of the folders
        (the others are written by the caller with write_file, e.g. copied by `vogen weather`)."""
        same: dict[tuple[int, str], list[str]] = {}
        for folder in (self.folders if only is None else [f for f in self.folders if f in only]):
            key = FOLDERS[folder][0]
            kind = "depth" if "depth" in key else key if key in ("mask", "semantic", "instance") else "rgb"
            same.setdefault((id(frame[key]), kind), []).append(folder)
        for folders in same.values():
            key = FOLDERS[folders[0]][0]
            rels = [f"{folder}/{index:06d}.png" for folder in folders]
            self._pending.append(self._pool.submit(self._encode_and_write, rels, key, frame[key]))
        self.frames = max(self.frames, index + 1)
        # Keep at most ~2 frames in flight: the renderer never runs far ahead of the disk.
        limit = 2 * len(same)
        while len(self._pending) > limit:
            self._pending.pop(0).result()

    def flush(self) -> None:
        for fut in self._pending:
            fut.result()
        self._pending.clear()

    def write_file(self, rel: str, data: bytes) -> None:
        self._write_bytes(rel, data)

    def finish(self, poses: np.ndarray, times: np.ndarray, calib: dict, metadata: dict) -> Path:
        """Write calib, times, poses and finally vogen.yaml; then move the sequence into place."""
        self.flush()
        self._pool.shutdown()
        kitti.write_calib(self.stage / "calib.txt", calib)
        kitti.write_times(self.stage / "times.txt", times)
        poses_stage = self.stage / "poses.txt"
        kitti.write_poses(poses_stage, poses)
        for rel in ("calib.txt", "times.txt"):
            self.hashes[rel] = sha256_file(self.stage / rel)
        poses_hash = sha256_file(poses_stage)

        meta = dict(metadata)
        meta["frames"] = self.frames
        meta["encodings"] = {f: FOLDERS[f][1] for f in self.folders}
        meta["poses_file"] = f"../../poses/{self.sequence}.txt"
        files = {rel: self.hashes[rel] for rel in sorted(self.hashes)}
        files[meta["poses_file"]] = poses_hash
        meta["sha256"] = files

        # Move into place: the poses file first, the sequence folder next (vogen.yaml inside it is the
        # completion mark, so it goes in last of all).
        self.poses_path.parent.mkdir(parents=True, exist_ok=True)
        old = None
        if self.final_dir.exists():
            if not self.overwrite:
                raise FileExistsError(self.final_dir)
            old = self.final_dir.with_name(f".{self.sequence}.old-{os.getpid()}")
            os.replace(self.final_dir, old)
        os.replace(poses_stage, self.poses_path)
        os.replace(self.stage, self.final_dir)
        text = yaml.safe_dump(meta, sort_keys=False, default_flow_style=None, width=100)
        tmp = self.final_dir / ".vogen.yaml.tmp"
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, self.final_dir / "vogen.yaml")
        if old is not None:
            shutil.rmtree(old)
        return self.final_dir

    def abort(self) -> None:
        """Remove everything this writer staged (on error or Ctrl-C)."""
        for fut in self._pending:
            fut.cancel()
        self._pool.shutdown(wait=True, cancel_futures=True)
        shutil.rmtree(self.stage, ignore_errors=True)
