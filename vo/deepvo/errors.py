"""Expected failures of the DeepVO / classical-VO tools: the CLI prints one line and exits 2."""
from vo.dataset.errors import VogenError


class VOError(VogenError):
    """Bad input, configuration or environment; the message is one line saying what and how to fix it."""
