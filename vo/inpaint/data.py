"""Reading a vogen / KITTI-layout sequence for inpainting (no renderer imports)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vo.inpaint.base import InpaintError

DEPTH_SCALE = 256.0   # vogen's depth_2 encoding: uint16 metres * 256 (generator/writer.py)


@dataclass
class SequenceInfo:
    root: Path
    seq: str
    seq_dir: Path
    frames: int
    K: np.ndarray | None
    poses: np.ndarray | None

    def path(self, folder: str, i: int) -> Path:
        return self.seq_dir / folder / f"{i:06d}.png"


def open_sequence(data: str | Path, seq: str, image_folder: str = "image_2") -> SequenceInfo:
    from vo import kitti

    root = Path(data)
    sdir = root / "sequences" / seq
    if not sdir.is_dir():
        raise InpaintError(f"{root} has no sequence {seq!r} (expected {sdir})")
    idir = sdir / image_folder
    n = len(sorted(idir.glob("*.png"))) if idir.is_dir() else 0
    if n == 0:
        raise InpaintError(f"{idir}: no PNG frames")
    K = None
    if (sdir / "calib.txt").is_file():
        try:
            K = kitti.read_calib(sdir / "calib.txt")["P2"][:, :3].copy()
        except kitti.KittiFormatError as e:
            raise InpaintError(str(e)) from None
    poses = None
    pfile = root / "poses" / f"{seq}.txt"
    if pfile.is_file():
        try:
            poses = kitti.read_poses(pfile)
        except kitti.KittiFormatError as e:
            raise InpaintError(str(e)) from None
    return SequenceInfo(root, seq, sdir, n, K, poses)


def read_image(path: Path) -> np.ndarray:
    import cv2

    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise InpaintError(f"{path}: missing or unreadable image")
    return img


def read_depth(path: Path) -> np.ndarray:
    import cv2

    d = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if d is None or d.ndim != 2:
        raise InpaintError(f"{path}: missing or not a uint16 depth PNG")
    return d.astype(np.float32) / DEPTH_SCALE


def read_mask(path: Path) -> np.ndarray:
    import cv2

    m = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if m is None:
        raise InpaintError(f"{path}: missing or unreadable mask")
    return (m.max(axis=2) if m.ndim == 3 else m) > 0


def load_frames(info: SequenceInfo, folder: str, reader=read_image, frames=None) -> np.ndarray:
    idx = range(info.frames) if frames is None else frames
    return np.stack([reader(info.path(folder, i)) for i in idx])
