"""Errors of the evaluation maths. The CLI turns them into one line and exit status 2."""
from __future__ import annotations

from vo.dataset.errors import VogenError


class EvalError(VogenError, ValueError):
    """The inputs cannot be evaluated (degenerate, mismatched, invalid rotations, ...).

    The message is one line; when the problem sits in a file it names the file and the line.
    """


class DegenerateError(EvalError):
    """Umeyama alignment is not possible: the positions are static or collinear."""
