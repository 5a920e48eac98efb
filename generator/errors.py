"""User-facing errors: the CLI prints one line and exits with status 2."""


class UserError(Exception):
    """Bad input or environment; the message is one line that says what and how to fix it."""
