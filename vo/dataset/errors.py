"""The one root of vogen's user-facing errors.

Every error a user can cause (bad input, a broken or incomplete dataset, a refused checkpoint)
derives from `VogenError`, in every package; the `vogen` command line turns it into one line,
`vogen: error: ...`, and exit status 2, in one place (generator/cli). It lives at the bottom floor so
that both the generator and the vo/ consumers can derive from it without importing each other.
"""
from __future__ import annotations


class VogenError(Exception):
    """Bad input or environment; the message is one line that says what and how to fix it."""


class DatasetError(VogenError):
    """A dataset on disk is malformed, incomplete or changed; the message names the file."""


# What the command line turns into one line and exit status 2 (evo's KNOWN_EXCEPTIONS, in
# evo/entry_points.py, is the model): our own errors, and what the operating system says about a
# file (a full disk, a vanished folder, no permission), with the file's name.
KNOWN_EXCEPTIONS = (VogenError, OSError)


def describe(error: BaseException) -> str:
    """The one-line message of a known exception."""
    if isinstance(error, OSError) and not isinstance(error, VogenError):
        where = f"{error.filename}: " if error.filename else ""
        return f"{where}{error.strerror or error}"
    text = " ".join(line.strip() for line in str(error).strip().splitlines())
    return text or type(error).__name__
