"""Trajectory readers for TUM and EuRoC files, and KITTI through vo.kitti (the one KITTI module).

Every reader is strict and returns a vo.eval.Trajectory whose ``lines`` are the 1-based file lines,
so later checks (unsorted stamps, invalid rotations) can name them too.  Errors are
TrajectoryFormatError (or vo.kitti.KittiFormatError) with one line "FILE:LINE: problem".

* TUM: ``timestamp tx ty tz qx qy qz qw`` (quaternion w last), separated by spaces, tabs or
  commas; ``#`` lines and blank lines are skipped.
* EuRoC ``data.csv``: ``t[ns], px, py, pz, qw, qx, qy, qz[, ...]`` (w first, at least 8 columns),
  stamps in nanoseconds, converted to seconds.
* KITTI: 12 numbers a line (row-major 3x4); stamps from a times.txt when given, else none (poses
  are then paired by frame index).

Quaternions are normalised; a zero (or non-finite) quaternion is an error, not silently identity.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from vo import kitti
from vo.kitti import parse_finite
from vo.eval.trajectory import Trajectory

FORMATS = ("kitti", "tum", "euroc")
_SPLIT = re.compile(r"[\s,]+")


class TrajectoryFormatError(ValueError):
    """A trajectory file is malformed; the message names the file, the line and the problem."""


def quat_to_matrix(q_wxyz: np.ndarray) -> np.ndarray:
    """Unit quaternions (N, 4) as w, x, y, z -> rotation matrices (N, 3, 3)."""
    q = q_wxyz / np.linalg.norm(q_wxyz, axis=1, keepdims=True)
    w, x, y, z = q.T
    R = np.empty((len(q), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - z * w)
    R[:, 0, 2] = 2 * (x * z + y * w)
    R[:, 1, 0] = 2 * (x * y + z * w)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - x * w)
    R[:, 2, 0] = 2 * (x * z - y * w)
    R[:, 2, 1] = 2 * (y * z + x * w)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def _read_lines(path: Path) -> list[str]:
    try:
        with open(path, encoding="utf-8-sig", errors="replace") as f:
            return f.read().split("\n")
    except OSError as e:
        raise TrajectoryFormatError(f"{path}: cannot read: {e.strerror or e}") from None


def _parse_table(path: Path, min_cols: int, max_cols: int | None, what: str):
    """Numeric rows (list of lists) and their line numbers; '#' and blank lines skipped."""
    rows, lines = [], []
    for k, raw in enumerate(_read_lines(path), 1):
        s = raw.strip()
        if not s or s.startswith("#"):
            continue
        toks = [t for t in _SPLIT.split(s) if t]
        n = len(toks)
        if n < min_cols or (max_cols is not None and n > max_cols):
            want = f"{min_cols}" if max_cols == min_cols else f"at least {min_cols}"
            raise TrajectoryFormatError(f"{path}:{k}: expected {want} numbers ({what}), found {n}")
        rows.append(parse_finite(path, k, toks[: (max_cols or min_cols)], TrajectoryFormatError))
        lines.append(k)
    if not rows:
        raise TrajectoryFormatError(f"{path}: empty trajectory file (no pose lines)")
    return np.array(rows, dtype=np.float64), np.array(lines, dtype=np.int64)


def _from_quat(path: Path, stamps, xyz, q_wxyz, lines) -> Trajectory:
    norm = np.linalg.norm(q_wxyz, axis=1)
    bad = ~(norm > 1e-9)
    if bad.any():
        i = int(np.argmax(bad))
        raise TrajectoryFormatError(f"{path}:{lines[i]}: zero quaternion (norm {norm[i]:.3g}) is not a rotation")
    poses = np.tile(np.eye(4), (len(xyz), 1, 1))
    poses[:, :3, :3] = quat_to_matrix(q_wxyz)
    poses[:, :3, 3] = xyz
    return Trajectory(poses, stamps, str(path), lines)


def read_tum(path: str | Path) -> Trajectory:
    path = Path(path)
    m, lines = _parse_table(path, 8, 8, "TUM: t tx ty tz qx qy qz qw")
    return _from_quat(path, m[:, 0], m[:, 1:4], m[:, [7, 4, 5, 6]], lines)


def read_euroc(path: str | Path) -> Trajectory:
    path = Path(path)
    m, lines = _parse_table(path, 8, None, "EuRoC: t[ns], px, py, pz, qw, qx, qy, qz")
    return _from_quat(path, m[:, 0] / 1e9, m[:, 1:4], m[:, 4:8], lines)


def read_kitti(path: str | Path, times: str | Path | None = None) -> Trajectory:
    path = Path(path)
    try:
        poses, lines = kitti.read_poses_with_lines(path)
    except OSError as e:
        raise TrajectoryFormatError(f"{path}: cannot read: {e.strerror or e}") from None
    stamps = None
    if times is not None:
        try:
            stamps = kitti.read_times(times)
        except OSError as e:
            raise TrajectoryFormatError(f"{times}: cannot read: {e.strerror or e}") from None
        if len(stamps) != len(poses):
            raise TrajectoryFormatError(f"{times}: {len(stamps)} timestamps for the {len(poses)} poses of {path}")
    return Trajectory(poses, stamps, str(path), lines)


def detect_format(path: str | Path) -> str:
    """kitti (12 numbers), tum (8), euroc (.csv or >= 8 comma-separated) from the first data line."""
    path = Path(path)
    for k, raw in enumerate(_read_lines(path), 1):
        s = raw.strip()
        if not s or s.startswith("#"):
            continue
        n = len([t for t in _SPLIT.split(s) if t])
        if n == 12:
            return "kitti"
        if path.suffix.lower() == ".csv" or ("," in s and n >= 8):
            return "euroc"
        if n == 8:
            return "tum"
        raise TrajectoryFormatError(f"{path}:{k}: unknown format: {n} columns (KITTI has 12, TUM 8, "
                                    "EuRoC >= 8 comma-separated); pass --format")
    raise TrajectoryFormatError(f"{path}: empty trajectory file (no pose lines)")


def read_trajectory(path: str | Path, fmt: str = "auto", times: str | Path | None = None) -> Trajectory:
    """Read a trajectory file in the given format ('auto' guesses from the first data line)."""
    if fmt == "auto":
        fmt = detect_format(path)
    if fmt == "kitti":
        return read_kitti(path, times)
    if times is not None:
        raise TrajectoryFormatError(f"{path}: a times file only applies to KITTI pose files, not {fmt}")
    if fmt == "tum":
        return read_tum(path)
    if fmt == "euroc":
        return read_euroc(path)
    raise TrajectoryFormatError(f"{path}: unknown format {fmt!r}; choose one of {', '.join(FORMATS)}")
