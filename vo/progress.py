"""Whether to draw progress bars, for every vogen command (generator and vo/): the command's --quiet
or --no-progress, the `vogen -q` group option (set_quiet), and the TQDM_DISABLE environment variable
(tqdm's own name), which silences them all."""
from __future__ import annotations

import os

_OFF = ("", "0", "false", "no", "off")
_quiet = False


def set_quiet(quiet: bool) -> None:
    """`vogen -q`: no bars in this process, whatever the command's own flag (vo.log.configure)."""
    global _quiet
    _quiet = bool(quiet)


def tqdm_disabled() -> bool:
    """True when TQDM_DISABLE is set to anything but '', 0, false, no or off (any case)."""
    return os.environ.get("TQDM_DISABLE", "").strip().lower() not in _OFF


def bars_enabled(wanted: bool = True) -> bool:
    """`wanted` (the command's flag), unless `vogen -q` or TQDM_DISABLE says no bars."""
    return bool(wanted) and not _quiet and not tqdm_disabled()
