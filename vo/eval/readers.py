"""Trajectory readers for TUM and EuRoC files, and KITTI through vo.dataset.kitti (the one KITTI module).

Part of vo.eval (no click, no CLI), so `vo.eval.evaluate` accepts file paths; `vogen eval` reads its
files here too.

Every reader is strict and returns a vo.eval.Trajectory whose ``lines`` are the 1-based file lines,
so later checks (unsorted stamps, invalid rotations) can name them too.  Errors are
TrajectoryFormatError (or vo.dataset.kitti.KittiFormatError) with one line "FILE:LINE: problem".

* TUM: ``timestamp tx ty tz qx qy qz qw`` (quaternion w last), separated by spaces, tabs or
  commas; ``#`` lines and blank lines are skipped.
* EuRoC ``data.csv``: ``t[ns], px, py, pz, qw, qx, qy, qz[, ...]`` (w first, at least 8 columns),
  stamps in nanoseconds, converted to seconds.
* KITTI: 12 numbers a line (row-major 3x4), ``#`` lines and blank lines skipped; stamps from a
  times.txt when given, else none (poses are then paired by frame index).

``detect_format`` tells them apart by content, not by separator: see its docstring.

Quaternions are normalised; a zero (or non-finite) quaternion is an error, not silently identity.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from vo.dataset import kitti
from vo.dataset.errors import VogenError
from vo.dataset.kitti import parse_finite
from vo.eval.trajectory import Trajectory

FORMATS = ("kitti", "tum", "euroc")
_SPLIT = re.compile(r"[\s,]+")


class TrajectoryFormatError(VogenError, ValueError):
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
    if any(ln.lstrip().startswith("#") for ln in _read_lines(path)):
        # vo.dataset.kitti reads our own (comment-free) pose files; other tools' files may carry '#' lines
        m, lines = _parse_table(path, 12, 12, "KITTI: a row-major 3x4 pose")
        poses = np.tile(np.eye(4), (len(m), 1, 1))
        poses[:, :3, :] = m.reshape(-1, 3, 4)
    else:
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


def _header_order(comment: str) -> str | None:
    """'euroc' / 'tum' when a '#' header names the columns (w-first or w-last quaternion), else None.

    EuRoC: ``#timestamp [ns],p_RS_R_x [m],...,q_RS_w [],q_RS_x [],...``; TUM: ``# timestamp tx ty tz
    qx qy qz qw``.  Units in brackets are ignored; column 4 (or 7) ending in ``w`` decides.
    """
    fields = [f for f in _SPLIT.split(re.sub(r"\[[^\]]*\]", " ", comment.lstrip("#"))) if f]
    names = [re.sub(r"[^a-z]", "", f.lower()) for f in fields]
    if len(names) < 8 or not names[0].startswith("t") or not names[4].startswith("q"):
        return None
    if names[4].endswith("w"):
        return "euroc"
    if names[7].endswith("w"):
        return "tum"
    return None


def _is_integer_token(tok: str) -> bool:
    return re.fullmatch(r"[+-]?\d+", tok) is not None


NS_STAMPS = 1e15   # EuRoC stamps are nanoseconds (since 1970: ~1.4e18); TUM stamps are seconds (~1.3e9)


def detect_format(path: str | Path) -> str:
    """kitti, tum or euroc, from the file's content (its first data line and '#' header) and suffix.

    * EuRoC: the first stamp is nanoseconds (>= 1e15), or a header names a w-first quaternion
      (``q_RS_w`` before ``q_RS_x``) and the stamp is an integer; at least 8 columns.
    * TUM: 8 columns, the stamp in seconds (< 1e15, with a fraction or whitespace-separated).
    * KITTI: 12 columns, no EuRoC sign, and not a ``.csv`` (pass --format kitti for that).
    Whatever fits none of them, or more than one (a comma-separated file with an integer stamp
    below 1e15, a header contradicting the stamps), is a TrajectoryFormatError asking for --format.
    """
    path = Path(path)
    header = None
    for k, raw in enumerate(_read_lines(path), 1):
        s = raw.strip()
        if not s:
            continue
        if s.startswith("#"):
            header = _header_order(s) or header
            continue
        toks = [t for t in _SPLIT.split(s) if t]
        n = len(toks)
        csv = path.suffix.lower() == ".csv"
        commas = "," in s
        try:
            t0 = float(toks[0])
        except ValueError:
            t0 = None
        ns = t0 is not None and abs(t0) >= NS_STAMPS
        integer = _is_integer_token(toks[0])
        where = f"{path}:{k}"
        if ns and header == "tum":
            raise TrajectoryFormatError(f"{where}: the header names TUM columns (qw last) but the timestamp "
                                        f"{toks[0]} is in nanoseconds (EuRoC); pass --format tum or --format euroc")
        if header == "euroc" and not (integer or ns):
            raise TrajectoryFormatError(f"{where}: the header names EuRoC columns (qw first) but the timestamp "
                                        f"{toks[0]} is not integer nanoseconds; pass --format euroc or --format tum")
        if (ns or header == "euroc") and n >= 8:
            return "euroc"
        if n == 12 and not csv and not ns:
            return "kitti"
        if n == 8 and not ns:
            if not integer or header == "tum" or not (csv or commas):
                return "tum"
            raise TrajectoryFormatError(f"{where}: cannot tell TUM from EuRoC: comma-separated, 8 columns, "
                                        f"integer timestamp {toks[0]} (EuRoC stamps are nanoseconds >= 1e15, "
                                        "TUM stamps seconds); pass --format tum or --format euroc")
        if n == 12 and csv:
            raise TrajectoryFormatError(f"{where}: a .csv with 12 columns and no EuRoC nanosecond stamp or "
                                        "header; pass --format kitti (or --format euroc)")
        raise TrajectoryFormatError(f"{where}: unknown format: {n} columns (KITTI has 12, TUM 8, "
                                    "EuRoC >= 8 comma-separated with nanosecond stamps); pass --format")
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
