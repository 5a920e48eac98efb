"""A trajectory: stacked poses, optional timestamps, and where each pose came from."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Trajectory:
    """Poses (N, 4, 4) float64, camera-to-world, in file order.

    ``stamps`` is None for files without time (KITTI without times.txt); ``lines`` holds the
    1-based source line of each pose so errors can name it; ``name`` is the file (for messages).
    """

    poses: np.ndarray
    stamps: np.ndarray | None = None
    name: str = "trajectory"
    lines: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self):
        self.poses = np.asarray(self.poses, dtype=np.float64)
        if self.poses.ndim != 3 or self.poses.shape[1:] != (4, 4):
            raise ValueError(f"{self.name}: poses must be (N, 4, 4), got {self.poses.shape}")
        if self.stamps is not None:
            self.stamps = np.asarray(self.stamps, dtype=np.float64)
            if self.stamps.shape != (len(self.poses),):
                raise ValueError(f"{self.name}: {len(self.stamps)} stamps for {len(self.poses)} poses")
        if self.lines is None:
            self.lines = np.arange(1, len(self.poses) + 1)

    def __len__(self) -> int:
        return len(self.poses)

    @property
    def positions(self) -> np.ndarray:
        return self.poses[:, :3, 3]

    def subset(self, idx: np.ndarray) -> "Trajectory":
        return Trajectory(self.poses[idx], None if self.stamps is None else self.stamps[idx],
                          self.name, self.lines[idx])

    def where(self, i: int) -> str:
        """'file:line' of pose i."""
        return f"{self.name}:{int(self.lines[i])}"

    def path_distances(self) -> np.ndarray:
        """Cumulative path length d_i = sum_{k<i} ||p_{k+1} - p_k|| (d_0 = 0), float64."""
        steps = np.linalg.norm(np.diff(self.positions, axis=0), axis=1)
        return np.concatenate(([0.0], np.cumsum(steps)))
