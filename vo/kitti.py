"""The KITTI odometry layout: read and write poses, calib.txt and times.txt.

This is the one module that knows the file formats; it imports neither pyrender nor torch, so the
generator (writer) and every consumer in vo/ share it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np


def sha256_file(path: str | Path) -> str:
    """sha256 of a file, streamed (vogen.yaml lists one per file of a sequence)."""
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


# vogen.yaml: derived floats are written with this many significant digits, and magnitudes below
# METADATA_ZERO as 0, so last-ulp noise of a dependency (MuJoCo's solver, numpy's summation order)
# never reaches the file. 12 digits keep every value well inside the regression tolerance (1e-9).
METADATA_DIGITS = 12
METADATA_ZERO = 1e-12


def round_metadata(obj):
    """A copy of `obj` (nested dicts, lists, tuples) with every float rounded for vogen.yaml:
    METADATA_DIGITS significant digits, |x| < METADATA_ZERO as 0.0; numpy scalars become Python
    numbers, tuples lists. Idempotent: rounding a rounded value changes nothing."""
    if isinstance(obj, dict):
        return {k: round_metadata(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [round_metadata(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        if not np.isfinite(x):
            return x
        if abs(x) < METADATA_ZERO:
            return 0.0
        return float(f"{x:.{METADATA_DIGITS}g}")
    return obj


def dump_metadata(meta: dict) -> str:
    """vogen.yaml's text: keys in insertion order, floats rounded by `round_metadata`."""
    import yaml

    return yaml.safe_dump(round_metadata(meta), sort_keys=False, default_flow_style=None, width=100)


def verify_hashes(seq_dir: str | Path, hashes: dict) -> list[str]:
    """Problems (one line each; empty = all good) of a sequence's files against vogen.yaml's sha256
    list; paths starting with `..` (the poses file) are relative to the sequence folder."""
    seq_dir = Path(seq_dir)
    problems = []
    for rel, digest in hashes.items():
        p = (seq_dir / rel).resolve() if str(rel).startswith("..") else seq_dir / rel
        if not p.is_file():
            problems.append(f"{p}: listed in vogen.yaml but missing")
        elif sha256_file(p) != digest:
            problems.append(f"{p}: sha256 differs from vogen.yaml (file changed)")
    return problems


class KittiFormatError(ValueError):
    """A KITTI file is malformed; the message names the file, the line and the problem."""


def format_row(values) -> str:
    """12 (or any number of) floats in KITTI's `%e` style with 12 decimals, as the devkit's files."""
    return " ".join(f"{float(v):.12e}" for v in values)


def write_poses(path: str | Path, poses: np.ndarray) -> None:
    """Write (N, 4, 4) or (N, 3, 4) poses as N lines of 12 floats (row-major 3x4)."""
    poses = np.asarray(poses, dtype=np.float64)
    with open(path, "w", encoding="ascii") as f:
        for p in poses:
            f.write(format_row(p[:3, :4].reshape(-1)) + "\n")


def parse_finite(path, lineno: int, tokens: list[str], error: type[Exception]) -> list[float]:
    """Tokens of one line as finite floats; `error` names the file and line of the first bad token.
    Shared by every pose-file reader in vo/ (KITTI here, TUM and EuRoC in vo/tools/readers.py)."""
    out = []
    for tok in tokens:
        try:
            v = float(tok)
        except ValueError:
            raise error(f"{path}:{lineno}: not a number: {tok!r}") from None
        if not np.isfinite(v):
            raise error(f"{path}:{lineno}: non-finite value {tok!r}")
        out.append(v)
    return out


def _parse_floats(path: Path, lineno: int, tokens: list[str], expected: int) -> list[float]:
    if len(tokens) != expected:
        raise KittiFormatError(f"{path}:{lineno}: expected {expected} numbers, found {len(tokens)}")
    return parse_finite(path, lineno, tokens, KittiFormatError)


def read_poses(path: str | Path) -> np.ndarray:
    """Read a KITTI pose file into (N, 4, 4) float64. Strict: every line must hold 12 finite numbers."""
    return read_poses_with_lines(path)[0]


def read_poses_with_lines(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Like read_poses, plus the 1-based file line of each pose (blank lines are skipped).

    A UTF-8 byte-order mark is ignored. Unlike the devkit's fscanf loop, a short line never merges
    with the next one and a non-numeric token is an error naming the line, not an endless loop.
    """
    path = Path(path)
    with open(path, encoding="utf-8-sig", errors="replace") as f:
        lines = f.read().split("\n")        # universal newlines: the same numbering as iterating f
    numbered = [(k, ln) for k, ln in enumerate(lines, 1) if ln.strip()]
    if not numbered:
        raise KittiFormatError(f"{path}: empty pose file")
    m = None
    if all(len(ln.split()) == 12 for _, ln in numbered):      # fast path: numpy parses the numbers
        try:
            m = np.array(" ".join(ln for _, ln in numbered).split(), dtype=np.float64)
        except ValueError:
            m = None
        if m is not None and not np.isfinite(m).all():
            m = None
    if m is None:                                              # slow path: find the bad line
        m = np.array([_parse_floats(path, k, ln.split(), 12) for k, ln in numbered], dtype=np.float64)
    m = m.reshape(-1, 3, 4)
    out = np.tile(np.eye(4), (len(m), 1, 1))
    out[:, :3, :] = m
    return out, np.array([k for k, _ in numbered], dtype=np.int64)


def write_times(path: str | Path, times: np.ndarray) -> None:
    with open(path, "w", encoding="ascii") as f:
        for t in np.asarray(times, dtype=np.float64):
            f.write(f"{t:.6e}\n")


def read_times(path: str | Path) -> np.ndarray:
    path = Path(path)
    out = []
    with open(path, encoding="utf-8", errors="replace") as f:
        for lineno, line in enumerate(f, 1):
            if line.strip():
                out.append(_parse_floats(path, lineno, line.split(), 1)[0])
    return np.array(out, dtype=np.float64)


def projection_matrices(fx: float, fy: float, cx: float, cy: float, baseline_m: float) -> dict:
    """P0..P3 of a rectified rig whose reference (left) camera is at the origin.

    We render colour only; P0/P1 (KITTI's grey pair) are written equal to P2/P3 so tools that read
    P0 or P2 both get the reference camera. Pi = K [I | t_i], with t = (-b, 0, 0) for the right camera,
    so Pi[0, 3] = -fx * b as in KITTI.
    """
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=np.float64)
    left = K @ np.hstack([np.eye(3), np.zeros((3, 1))])
    right = K @ np.hstack([np.eye(3), np.array([[-baseline_m], [0.0], [0.0]])])
    return {"P0": left, "P1": right, "P2": left, "P3": right}


# Tr maps the (virtual) Velodyne frame (x forward, y left, z up, at the reference camera) to the
# reference camera (x right, y down, z forward). We have no LiDAR; this keeps tools that read Tr working.
TR_VELO_TO_CAM = np.array([[0, -1, 0, 0], [0, 0, -1, 0], [1, 0, 0, 0]], dtype=np.float64)


def write_calib(path: str | Path, matrices: dict, tr: np.ndarray = TR_VELO_TO_CAM) -> None:
    with open(path, "w", encoding="ascii") as f:
        for key in ("P0", "P1", "P2", "P3"):
            f.write(f"{key}: {format_row(np.asarray(matrices[key]).reshape(-1))}\n")
        f.write(f"Tr: {format_row(np.asarray(tr)[:3, :4].reshape(-1))}\n")


def read_calib(path: str | Path) -> dict:
    """calib.txt -> {"P0": (3,4), ..., "Tr": (3,4)}."""
    path = Path(path)
    out = {}
    with open(path, encoding="utf-8", errors="replace") as f:
        for lineno, line in enumerate(f, 1):
            if not line.strip():
                continue
            key, sep, rest = line.partition(":")
            if not sep:
                raise KittiFormatError(f"{path}:{lineno}: expected 'KEY: 12 numbers'")
            out[key.strip()] = np.array(_parse_floats(path, lineno, rest.split(), 12)).reshape(3, 4)
    for key in ("P0", "P1", "P2", "P3"):
        if key not in out:
            raise KittiFormatError(f"{path}: missing {key}")
    return out
