"""Whether to draw progress bars, for every vogen command (generator and vo/): the command's --quiet
or --no-progress, and the TQDM_DISABLE environment variable (tqdm's own name), which silences them all."""
from __future__ import annotations

import os

_OFF = ("", "0", "false", "no", "off")


def tqdm_disabled() -> bool:
    """True when TQDM_DISABLE is set to anything but '', 0, false, no or off (any case)."""
    return os.environ.get("TQDM_DISABLE", "").strip().lower() not in _OFF


def bars_enabled(wanted: bool = True) -> bool:
    """`wanted` (the command's flag), unless TQDM_DISABLE says no bars."""
    return bool(wanted) and not tqdm_disabled()
