"""The generator's user-facing error: a VogenError (the one root, vo/dataset/errors.py), so the
`vogen` command line prints it as one line and exits with status 2."""
from vo.dataset.errors import VogenError


class UserError(VogenError):
    """Bad input or environment; the message is one line that says what and how to fix it."""
