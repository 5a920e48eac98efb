"""vogen's messages through Python `logging`: the logger "vogen" and its children ("vogen.writer", ...).

Each record prints as one line on stderr, `vogen: <word>: <message>`, with the word of its level:
debug, note (INFO), warning, error. The `vogen` command's -q shows warnings and errors only (and no
progress bars), -v adds the debug messages; without the command (vogen used as a library) notes and
warnings print as they always did.

As libraries with their own command line do (transformers' logging is the model), the "vogen" logger
has its own stderr handler and does not propagate; an application that wants the records in its own
logging setup calls `enable_propagation()` (our handler goes, the records reach the root's handlers).

Light on purpose (logging and sys only): `vogen --help` imports it.
"""
from __future__ import annotations

import logging
import sys

from vo.progress import set_quiet

NAME = "vogen"
WORDS = {logging.DEBUG: "debug", logging.INFO: "note", logging.WARNING: "warning", logging.ERROR: "error",
         logging.CRITICAL: "error"}


def format_record(record: logging.LogRecord) -> str:
    word = WORDS.get(record.levelno, record.levelname.lower())
    return f"{NAME}: {word}: {record.getMessage()}"


class DefaultHandler(logging.Handler):
    """vogen's own stderr lines (sys.stderr at the time of the record: pytest's and click's captures
    see them)."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            print(format_record(record), file=sys.stderr, flush=True)
        except Exception:              # noqa: BLE001  (logging's rule: never raise from a handler)
            self.handleError(record)


_root = logging.getLogger(NAME)
if not any(isinstance(h, DefaultHandler) for h in _root.handlers):
    _root.addHandler(DefaultHandler())
    _root.propagate = False
if _root.level == logging.NOTSET:
    _root.setLevel(logging.INFO)


def enable_propagation() -> None:
    """Hand vogen's records to the application's logging (the root logger's handlers) instead of
    printing them as `vogen: ...` lines."""
    for h in [h for h in _root.handlers if isinstance(h, DefaultHandler)]:
        _root.removeHandler(h)
    _root.propagate = True


def get_logger(name: str | None = None) -> logging.Logger:
    """The "vogen" logger, or its child "vogen.<name>"."""
    return logging.getLogger(f"{NAME}.{name}" if name else NAME)


def configure(verbosity: int = 0) -> None:
    """The `vogen` group's -q / -v: verbosity < 0 shows warnings and errors only and switches progress
    bars off (vo.progress), 0 adds notes (the default), > 0 adds debug messages."""
    level = logging.WARNING if verbosity < 0 else logging.DEBUG if verbosity > 0 else logging.INFO
    _root.setLevel(level)
    set_quiet(verbosity < 0)
