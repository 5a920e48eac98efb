"""The frozen robustness mini-grid: its stored table is reproduced within the stated tolerance.

A change in the generator, the weather or the classical VO that moves these numbers fails here; if it is
intended, re-freeze with `python -m benchmarks.robustness_mini --update` and commit the table."""
import csv

from benchmarks.robustness_mini import RTOL, TABLE, compare, compute


def test_mini_grid_matches_its_frozen_table():
    with open(TABLE, newline="") as f:
        frozen = list(csv.DictReader(f))
    assert len(frozen) == 4
    problems = compare(compute(), frozen)
    assert not problems, f"outside rtol {RTOL}:\n" + "\n".join(problems)


def test_compare_flags_a_moved_number():
    with open(TABLE, newline="") as f:
        frozen = list(csv.DictReader(f))
    moved = [dict(r) for r in frozen]
    moved[1]["ate_trans_rmse_m"] = str(float(moved[1]["ate_trans_rmse_m"]) * (1 + 10 * RTOL))
    assert compare(moved, frozen) and not compare(frozen, frozen)
