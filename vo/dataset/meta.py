"""vogen.yaml: the description of a sequence (every resolved parameter, the encodings, the sha256 of
every file), read, hashed, rounded and written in one place.

The file is written last, atomically, so its presence means the sequence is complete. Readers go
through `read_meta` (one line on a broken file); writers through `dump_metadata`, which rounds the
derived floats (see `round_metadata`).
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np
import yaml

from vo.dataset.errors import DatasetError
from vo.dataset.layout import META_FILE

def sha256_file(path: str | Path) -> str:
    """sha256 of a file, streamed (vogen.yaml lists one per file of a sequence)."""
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
    if isinstance(obj, str):
        return str(obj)   # a str subclass (torch's TorchVersion) is not representable in YAML
    return obj


def dump_metadata(meta: dict) -> str:
    """vogen.yaml's text: keys in insertion order, floats rounded by `round_metadata`."""
    return yaml.safe_dump(round_metadata(meta), sort_keys=False, default_flow_style=None, width=100)


def resolve_relative(seq_dir: str | Path, rel: str) -> Path:
    """A path vogen.yaml lists relative to the sequence folder (`../../poses/NN.txt`), resolved by
    name, not through symlinks: ROOT/sequences/NN/../../poses is ROOT/poses even when NN is a link."""
    return Path(os.path.normpath(Path(seq_dir) / rel))


def verify_hashes(seq_dir: str | Path, hashes: dict) -> list[str]:
    """Problems (one line each; empty = all good) of a sequence's files against vogen.yaml's sha256
    list; paths starting with `..` (the poses file) are relative to the sequence folder."""
    seq_dir = Path(seq_dir)
    problems = []
    for rel, digest in hashes.items():
        p = resolve_relative(seq_dir, rel)
        if not p.is_file():
            problems.append(f"{p}: listed in vogen.yaml but missing")
        elif sha256_file(p) != digest:
            problems.append(f"{p}: sha256 differs from vogen.yaml (file changed)")
    return problems


def parse_meta(text: str):
    """vogen.yaml's text -> its tree (yaml.safe_load: plain data only, never Python objects)."""
    return yaml.safe_load(text)


def read_meta(seq_dir: str | Path, required: tuple[str, ...] = ()) -> dict:
    """The parsed vogen.yaml of a sequence folder; DatasetError (one line naming the file) when it is
    missing, unreadable, not a mapping, or lacks one of `required`'s keys."""
    path = Path(seq_dir) / META_FILE
    if not path.is_file():
        raise DatasetError(f"{Path(seq_dir)}: no {META_FILE} (incomplete or not a vogen sequence)")
    try:
        meta = parse_meta(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise DatasetError(f"{path}: unreadable metadata ({first})") from None
    if not isinstance(meta, dict):
        raise DatasetError(f"{path}: unreadable metadata (not a mapping)")
    missing = [k for k in required if k not in meta]
    if missing:
        raise DatasetError(f"{path}: unreadable metadata (no {', '.join(missing)})")
    return meta


def write_meta(seq_dir: str | Path, meta: dict) -> Path:
    """Write vogen.yaml atomically (a temporary file, then a rename): a reader sees the old file or
    the complete new one. Returns its path."""
    path = Path(seq_dir) / META_FILE
    tmp = path.with_name(f".{META_FILE}.tmp-{os.getpid()}")
    try:
        tmp.write_text(dump_metadata(meta), encoding="utf-8")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path
