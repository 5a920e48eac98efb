"""open_sequence(): the one reader of a KITTI-layout sequence, for every consumer (check, weather,
batch, inpainting, DeepVO, classical VO, benchmarks)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vo.dataset import kitti, layout
from vo.dataset.errors import DatasetError
from vo.dataset.meta import read_meta, resolve_relative, verify_hashes


@dataclass
class Sequence:
    """A sequence folder on disk: ROOT/sequences/NAME, its poses file, and its vogen.yaml (`meta`,
    None for a KITTI sequence that vogen did not write)."""
    root: Path
    name: str
    dir: Path
    meta: dict | None

    @property
    def camera(self) -> dict | None:
        return (self.meta or {}).get("camera")

    @property
    def poses_file(self) -> Path:
        if self.meta and self.meta.get("poses_file"):
            return resolve_relative(self.dir, self.meta["poses_file"])
        return layout.poses_path(self.root, self.name)

    def frame_path(self, folder: str, index: int) -> Path:
        return self.dir / folder / layout.frame_name(index)

    def frame_files(self, folder: str) -> list[Path]:
        """The folder's PNG (or JPEG) frames, sorted; [] when there is no such folder."""
        d = self.dir / folder
        if not d.is_dir():
            return []
        return sorted(p for p in d.iterdir() if p.suffix.lower() in (".png", ".jpg", ".jpeg"))

    @property
    def frames(self) -> int:
        """Frame count: vogen.yaml's, or the number of image_2 frames of a plain KITTI sequence."""
        if self.meta and "frames" in self.meta:
            return int(self.meta["frames"])
        return len(self.frame_files("image_2"))

    def read_poses(self, frames: int | None = None) -> np.ndarray:
        """(N, 4, 4) poses; DatasetError when the file is missing, malformed, or has not `frames` lines."""
        path = self.poses_file
        if not path.is_file():
            raise DatasetError(f"sequence {self.name}: no ground-truth poses at {path}")
        poses = kitti.read_poses(path)
        if frames is not None and len(poses) != frames:
            raise DatasetError(f"sequence {self.name}: {path} has {len(poses)} poses but the image folder "
                               f"has {frames} frames")
        return poses

    def read_calib(self) -> dict:
        path = self.dir / layout.CALIB_FILE
        if not path.is_file():
            raise DatasetError(f"sequence {self.name}: no {layout.CALIB_FILE} in {self.dir}")
        return kitti.read_calib(path)

    def K(self) -> np.ndarray:
        """The left colour camera's intrinsics (P2's left 3x3)."""
        return self.read_calib()["P2"][:, :3].copy()

    def read_times(self) -> np.ndarray:
        return kitti.read_times(self.dir / layout.TIMES_FILE)

    def verify(self, files=None) -> list[str]:
        """Problems of the listed files (all of vogen.yaml's sha256 list, or those in `files`)."""
        hashes = dict((self.meta or {}).get("sha256") or {})
        if files is not None:
            hashes = {rel: d for rel, d in hashes.items() if rel in set(files)}
        return verify_hashes(self.dir, hashes)


def open_sequence(root: str | Path, name: str, require_meta: bool = False) -> Sequence:
    """ROOT/sequences/NAME; DatasetError (one line) when the name is not a KITTI sequence number, the
    folder does not exist, or (require_meta) it holds no complete vogen sequence."""
    root = Path(root)
    layout.check_sequence_name(name)
    seq_dir = layout.sequence_dir(root, name)
    if not seq_dir.is_dir():
        seq_root = root / layout.SEQUENCES
        have = sorted(p.name for p in seq_root.iterdir() if p.is_dir() and layout.is_sequence_name(p.name)) \
            if seq_root.is_dir() else []
        raise DatasetError(f"{root} has no sequence {name!r} (expected {seq_dir}"
                           + (f"; available: {', '.join(have)})" if have else ")"))
    meta = None
    if require_meta or (seq_dir / layout.META_FILE).is_file():
        meta = read_meta(seq_dir)
    return Sequence(root, name, seq_dir, meta)
