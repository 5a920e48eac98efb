"""Reading the small YAML files a user gives (scene presets, batch plans): bounded, and with numbers
read the way people write them.

- `read_small_text(path, label)`: a regular file of at most MAX_INPUT_BYTES (1 MiB), UTF-8; anything
  else (a device such as /dev/zero, a FIFO, a folder, a larger file) is refused with a one-line
  `VogenError` before it is read.
- `safe_load(text)`: `yaml.safe_load`, except that numbers in exponent notation without a dot or
  without a sign in the exponent (`1e9`, `1.0e9`, `2E-3`), which PyYAML's YAML 1.1 rules read as
  strings, are floats (as in YAML 1.2). Quoted values stay strings; `.nan` / `.inf` stay floats, so
  every consumer still checks finiteness.
"""
from __future__ import annotations

import os
import re
import stat
from pathlib import Path

import yaml

from vo.dataset.errors import VogenError

MAX_INPUT_BYTES = 1 << 20  # 1 MiB: presets and plans are a few kB

# YAML 1.2 core-schema floats with an exponent (the ones YAML 1.1 misses); PyYAML's own float and
# int resolvers run first, so everything they read is unchanged.
_EXP_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")


class _Loader(yaml.SafeLoader):
    pass


_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _EXP_FLOAT, list("-+0123456789."))


def safe_load(text: str):
    """`yaml.safe_load` with YAML 1.2 exponent floats (see the module docstring)."""
    return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)


def read_small_text(path: str | Path, label: str, limit: int = MAX_INPUT_BYTES,
                    error: type[VogenError] = VogenError) -> str:
    """The text of a regular file of at most `limit` bytes; `error` (a VogenError class; one line,
    starting with `label`) otherwise. FileNotFoundError and IsADirectoryError are raised as `error` too."""
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))  # a FIFO must not block the open
    except FileNotFoundError:
        raise error(f"{label}: file not found") from None
    except IsADirectoryError:
        raise error(f"{label}: is a directory, not a YAML file") from None
    except OSError as e:
        raise error(f"{label}: cannot read: {e.strerror or e}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise error(f"{label}: is a directory, not a YAML file")
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{label}: not a regular file (a device, pipe or socket); give a YAML file")
        if st.st_size > limit:
            raise error(f"{label}: {st.st_size} bytes, larger than the {limit // 1024} KiB a YAML "
                            f"file here may have")
        with os.fdopen(fd, "rb", closefd=True) as f:
            fd = -1
            data = f.read(limit + 1)
    except OSError as e:
        raise error(f"{label}: cannot read: {e.strerror or e}") from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(data) > limit:  # grew while being read
        raise error(f"{label}: larger than the {limit // 1024} KiB a YAML file here may have")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise error(f"{label}: not UTF-8 text ({e.reason} at byte {e.start})") from None
