"""Reading a vogen / KITTI-layout sequence for inpainting (no renderer imports)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from vo.dataset.encodings import decode_depth
from vo.dataset.layout import CALIB_FILE
from vo.dataset.sequence import Sequence, open_sequence
from vo.inpaint.base import InpaintError


@dataclass
class SequenceInfo:
    """What inpainting reads of a sequence (vo.dataset.Sequence) with its calibration and poses
    loaded: K and poses are None where the files are absent (a plain image sequence)."""
    sequence: Sequence
    frames: int
    K: np.ndarray | None
    poses: np.ndarray | None

    @property
    def seq(self) -> str:
        return self.sequence.name

    @property
    def seq_dir(self) -> Path:
        return self.sequence.dir

    @property
    def meta(self) -> dict | None:
        return self.sequence.meta

    def path(self, folder: str, i: int) -> Path:
        return self.sequence.frame_path(folder, i)


def load_inputs(data: str | Path, seq: str, image_folder: str = "image_2") -> SequenceInfo:
    """The sequence through vo.dataset.open_sequence; its frame count from `image_folder`."""
    s = open_sequence(data, seq)
    n = len(s.frame_files(image_folder))
    if n == 0:
        raise InpaintError(f"{s.dir / image_folder}: no PNG frames")
    K = s.K() if (s.dir / CALIB_FILE).is_file() else None
    poses = s.read_poses() if s.poses_file.is_file() else None
    return SequenceInfo(s, n, K, poses)


def read_image(path: Path) -> np.ndarray:
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise InpaintError(f"{path}: missing or unreadable image")
    return img


def read_depth(path: Path) -> np.ndarray:
    d = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if d is None or d.ndim != 2:
        raise InpaintError(f"{path}: missing or not a uint16 depth PNG")
    return decode_depth(d)


def read_mask(path: Path) -> np.ndarray:
    m = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if m is None:
        raise InpaintError(f"{path}: missing or unreadable mask")
    return (m.max(axis=2) if m.ndim == 3 else m) > 0


def load_frames(info: SequenceInfo, folder: str, reader=read_image, frames=None) -> np.ndarray:
    idx = range(info.frames) if frames is None else frames
    return np.stack([reader(info.path(folder, i)) for i in idx])
