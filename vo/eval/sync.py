"""Association of two timestamped trajectories (evo's nearest-stamp rule, without its O(N M) cost).

Rule (evo ``sync.associate_trajectories``, vo_eval notes section 1.2): the trajectory with fewer
stamps is the "short" one (on a tie, the estimate).  The estimate's stamps are shifted by
``offset``.  For each short stamp s, take the nearest long stamp l (ties to the earlier one) and
accept the pair if |l - s| <= max_diff (inclusive).  Matches are many-to-one (two short stamps may
share a long stamp) and follow the short trajectory's order; there is no interpolation.

Both stamp vectors must be strictly increasing (checked, with the file line of the first
offender), which makes the nearest stamp a binary search: O((N + M) log M) overall.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vo.eval.errors import EvalError
from vo.eval.trajectory import Trajectory


@dataclass
class Association:
    ref_idx: np.ndarray
    est_idx: np.ndarray
    max_diff: float
    offset: float

    @property
    def matched(self) -> int:
        return len(self.ref_idx)


def check_stamps(traj: Trajectory) -> None:
    """Strictly increasing, finite stamps; else an EvalError naming file and line."""
    s = traj.stamps
    if s is None:
        return
    bad = ~np.isfinite(s)
    if bad.any():
        i = int(np.argmax(bad))
        raise EvalError(f"{traj.where(i)}: timestamp is not finite")
    d = np.diff(s)
    if (d <= 0).any():
        i = int(np.argmax(d <= 0)) + 1
        if d[i - 1] == 0:
            raise EvalError(f"{traj.where(i)}: duplicate timestamp {float(s[i])!r} (as line "
                            f"{int(traj.lines[i - 1])}); pass --dedupe first or --dedupe last to keep "
                            "one pose per stamp")
        raise EvalError(f"{traj.where(i)}: timestamps not sorted (earlier than the previous line) {float(s[i])!r}")


DEDUPE = ("first", "last")


def drop_duplicate_stamps(traj: Trajectory, keep: str) -> tuple[Trajectory, int]:
    """Keep one pose of each run of equal consecutive stamps: the ``first`` or the ``last`` one.

    Only equal neighbours are merged, so an unsorted file stays unsorted (and check_stamps still
    names its line).  On a sorted file this is exactly what an evo user gets from
    ``traj.reduce_to_ids(np.unique(traj.timestamps, return_index=True)[1])`` (first) or the same
    on the reversed stamps (last): evo itself associates duplicates as they come (evo_traj
    --full_check only reports them).  Returns the trajectory and how many poses were dropped.
    """
    if keep not in DEDUPE:
        raise EvalError(f"unknown dedupe rule {keep!r}; choose first or last")
    s = traj.stamps
    if s is None or len(s) < 2:
        return traj, 0
    same = s[1:] == s[:-1]
    if not same.any():
        return traj, 0
    drop = np.concatenate(([False], same)) if keep == "first" else np.concatenate((same, [False]))
    return traj.subset(np.nonzero(~drop)[0]), int(drop.sum())


def matching_indices(short: np.ndarray, long: np.ndarray, max_diff: float):
    """Indices (i_short, i_long) of evo's nearest-stamp matches; `long` sorted ascending."""
    if len(long) == 0 or len(short) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    j = np.searchsorted(long, short, side="right")
    j = np.minimum(j, len(long) - 1)
    diff_ub = long[j] - short
    jm = np.maximum(j - 1, 0)
    diff_lb = np.where(j > 0, short - long[jm], np.inf)
    in_range = (short >= long[0] - max_diff) & (short <= long[-1] + max_diff)
    take_ub = (diff_ub <= max_diff) & (diff_ub < diff_lb)
    take_lb = ~take_ub & (diff_lb <= max_diff) & (diff_lb <= diff_ub)
    ok = in_range & (take_ub | take_lb)
    best = np.where(take_ub, j, jm)
    i_short = np.nonzero(ok)[0]
    return i_short, best[ok].astype(np.int64)


def associate(ref: Trajectory, est: Trajectory, max_diff: float = 0.01, offset: float = 0.0) -> Association:
    """Match estimate poses to reference poses by time; see the module docstring."""
    if ref.stamps is None or est.stamps is None:
        raise EvalError("association needs timestamps in both trajectories")
    if not (max_diff >= 0):
        raise EvalError(f"max time difference must be >= 0, got {max_diff}")
    check_stamps(ref)
    check_stamps(est)
    ref_is_long = len(ref) >= len(est)   # on equal length the estimate is the short one
    if ref_is_long:
        i_est, i_ref = matching_indices(est.stamps, ref.stamps - offset, max_diff)
    else:
        i_ref, i_est = matching_indices(ref.stamps, est.stamps + offset, max_diff)
    if len(i_ref) == 0:
        raise EvalError(f"no matching timestamps between {ref.name} and {est.name} within "
                        f"{max_diff} s (offset {offset} s); check units (s vs ns) or raise --max-diff")
    return Association(i_ref, i_est, max_diff, offset)
