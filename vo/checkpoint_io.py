"""Checkpoints that cannot run code: plain data in, `torch.load(weights_only=True)` out, atomic saves.

A `.pt` file is a pickle; loading one with `weights_only=False` runs whatever Python object it names
(a planted `os.system` call, say).  Every vogen checkpoint therefore holds only what the weights-only
unpickler accepts: tensors, ints, floats, bools, str, None, lists, tuples and dicts of those
(`plain()` converts numpy arrays and scalars, paths and dataclasses before a save), and every loader
goes through `load_plain`, which refuses any other file with one line naming it.  Nothing is
allowlisted with `torch.serialization.add_safe_globals`.
"""
from __future__ import annotations

import dataclasses
import os
import pickle
import re
from pathlib import Path

import numpy as np
import torch


def plain(obj):
    """`obj` with numpy arrays/scalars, paths, sets and dataclasses turned into plain Python values
    (tensors are kept as they are).  Not for state dicts: pass those to torch.save as they are."""
    if isinstance(obj, np.generic):          # before float: np.float64 is a float subclass
        return obj.item()
    if obj is None or isinstance(obj, (bool, int, float, str, bytes)):
        return obj
    if isinstance(obj, dict):
        return {plain(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        vals = [plain(v) for v in obj]
        return vals if isinstance(obj, list) else tuple(vals)
    if isinstance(obj, (set, frozenset)):
        return sorted(plain(v) for v in obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return plain(dataclasses.asdict(obj))
    if isinstance(obj, torch.Tensor):
        return obj
    raise TypeError(f"cannot store a {type(obj).__name__} in a checkpoint (plain values and tensors only)")


def load_plain(path, error: type[Exception], what: str = "checkpoint", map_location="cpu", mmap: bool = False):
    """torch.load(path, weights_only=True); every failure is `error` with one line naming the file.

    A file that needs a Python object the weights-only unpickler does not allow (a class, a function
    such as os.system, a numpy scalar) is refused and nothing of it runs.  `mmap`: map the tensors
    instead of reading them (cheap when only the metadata is wanted)."""
    try:
        return torch.load(path, map_location=map_location, weights_only=True, mmap=mmap)
    except pickle.UnpicklingError as e:
        m = re.search(r"GLOBAL ([\w.]+)", str(e))
        if m:
            raise error(f"{what} {path}: refused: it needs the Python object {m.group(1)} to load, and loading "
                        f"it could run code (vogen loads checkpoints of tensors and plain values only)") from None
        raise error(f"{what} {path}: not readable (not a checkpoint of tensors and plain values)") from None
    except Exception as e:  # noqa: BLE001 - any other unreadable file is the same user error
        first = str(e).strip().splitlines()[0][:160] if str(e).strip() else ""
        raise error(f"{what} {path}: not readable ({type(e).__name__}{': ' + first if first else ''})") from None


def save_atomic(obj, path, error: type[Exception]) -> None:
    """torch.save(obj) to a temporary file in path's folder, then os.replace: `path` is either its old
    content or the complete new one, never a torn file.  A failed write (disk full) removes the
    temporary file and raises `error` with one line."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        torch.save(obj, tmp)
        os.replace(tmp, path)
    except (OSError, RuntimeError) as e:
        tmp.unlink(missing_ok=True)
        msg = getattr(e, "strerror", None) or (str(e).strip().splitlines() or [type(e).__name__])[0]
        raise error(f"cannot write {path}: {msg} (the previous {path.name}, if any, is unchanged)") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
