"""Error statistics with evo's conventions (vo_eval notes section 1.6).

For errors e_1..e_N (float64):

    rmse   = sqrt( (1/N) sum e_i^2 )
    mean   = (1/N) sum e_i
    median = numpy median (mean of the two middle values when N is even)
    std    = sqrt( (1/N) sum (e_i - mean)^2 )      population std, ddof = 0
    min, max
    sse    = sum e_i^2
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

STAT_NAMES = ("rmse", "mean", "median", "std", "min", "max", "sse")


@dataclass(frozen=True)
class Stats:
    rmse: float
    mean: float
    median: float
    std: float
    min: float
    max: float
    sse: float
    n: int = 0

    def as_dict(self) -> dict:
        d = asdict(self)
        d.pop("n")
        return d


def compute_stats(errors: np.ndarray) -> Stats:
    e = np.asarray(errors, dtype=np.float64)
    if e.size == 0:
        raise ValueError("no errors to summarise")
    sq = e ** 2
    return Stats(
        rmse=math.sqrt(float(np.mean(sq))),
        mean=float(np.mean(e)),
        median=float(np.median(e)),
        std=float(np.std(e)),
        min=float(np.min(e)),
        max=float(np.max(e)),
        sse=float(np.sum(sq)),
        n=int(e.size),
    )
