"""Expected failures of the DeepVO / classical-VO tools: the CLI prints one line and exits 2."""


class VOError(Exception):
    """Bad input, configuration or environment; the message is one line saying what and how to fix it."""
