"""The frozen robustness mini-grid: a small grid whose table is stored and must be reproduced.

    python -m benchmarks.robustness_mini [--update]

Runs `benchmarks/frozen/robustness-mini.yaml` into a temporary folder and compares ATE (translation, rotation) per
condition and system with `benchmarks/frozen/robustness-mini.csv` within RTOL; `--update` rewrites the table.
"""
from __future__ import annotations

import csv
import math
import sys
import tempfile
from pathlib import Path

from benchmarks.regress import FROZEN_DIR
from benchmarks.robustness import run_grid

CONFIG = FROZEN_DIR / "robustness-mini.yaml"
TABLE = FROZEN_DIR / "robustness-mini.csv"
COLUMNS = ("condition", "system", "ate_trans_rmse_m", "ate_rot_rmse_deg")
RTOL = 1e-6  # the grid is deterministic on one machine kind; this absorbs printing round-off only


def compute() -> list[dict]:
    with tempfile.TemporaryDirectory(prefix="vogen-mini-grid-") as tmp:
        run_grid(CONFIG, Path(tmp) / "out", echo=lambda *_: None)
        with open(Path(tmp) / "out" / "robustness.csv", newline="") as f:
            return [{k: r[k] for k in COLUMNS} for r in csv.DictReader(f)]


def compare(rows: list[dict], frozen: list[dict]) -> list[str]:
    problems = []
    key = lambda r: (r["condition"], r["system"])  # noqa: E731
    have, want = {key(r): r for r in rows}, {key(r): r for r in frozen}
    for k in sorted(set(have) | set(want)):
        if k not in have or k not in want:
            problems.append(f"{k}: {'missing' if k not in have else 'not in the frozen table'}")
            continue
        for col in COLUMNS[2:]:
            a, b = float(have[k][col]), float(want[k][col])
            if not (math.isclose(a, b, rel_tol=RTOL, abs_tol=1e-9) or (math.isnan(a) and math.isnan(b))):
                problems.append(f"{k} {col}: {a:.9g}, frozen {b:.9g}")
    return problems


def main() -> int:
    rows = compute()
    if "--update" in sys.argv:
        with open(TABLE, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS)
            w.writeheader()
            w.writerows(rows)
        print(f"froze {len(rows)} rows into {TABLE}")
        return 0
    with open(TABLE, newline="") as f:
        problems = compare(rows, list(csv.DictReader(f)))
    print("\n".join(problems) if problems else f"identical within {RTOL:g} ({len(rows)} rows)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
