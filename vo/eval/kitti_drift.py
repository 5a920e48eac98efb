"""KITTI odometry drift: t_rel (%) and r_rel (deg / 100 m), the devkit's definitions.

Devkit ``evaluate_odometry.cpp`` (vo_eval notes section 2.2), on frame-aligned GT poses G_i and
estimate poses P_i (no alignment; the segment-relative form removes the global frame):

    d_0 = 0,  d_i = d_{i-1} + || g_i - g_{i-1} ||                cumulative GT path length
    for first = 0, 10, 20, ... (< N) and L in 100, 200, ..., 800 m:
        last = the first i >= first with d_i > d_first + L (strict); no such i: skip
        dG = G_first^-1 G_last,  dP = P_first^-1 P_last          (general 4x4 inverse)
        E  = dP^-1 dG
        r  = arccos(clip((E_00 + E_11 + E_22 - 1) / 2, -1, 1))    [rad]
        t  = || trans(E) ||                                       [m]
        segment error: (r / L, t / L), speed = L / (0.1 (last - first + 1))  [m/s, 10 Hz]
    t_rel = 100 * mean_segments(t / L)                  [%]
    r_rel = 100 * (180 / pi) * mean_segments(r / L)     [deg / 100 m]

The means are pooled over all segments (the devkit's stats.txt).  Per length L: mean over the
segments of that length; per speed s = 2, 4, ..., 24 m/s: mean over segments with |speed - s| < 2
(overlapping bins); the devkit writes a bin only when it holds at least 3 segments.

``precision="devkit"`` reproduces the devkit's single-precision arithmetic (section 2.4): float32
path-length accumulation and segment search, float32 trace sum, d = float(0.5 (sum - 1.0))
evaluated in double, float32 acos and norm, float32 division by L and float32 running sums; its
``stats_txt`` is the devkit's printed ``"%f %f"`` line (t ratio, r rad/m).  ``"float64"`` (default)
does the same steps in double precision.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vo.eval.errors import EvalError
from vo.se3 import affine_inv

LENGTHS = (100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0)
SPEEDS = tuple(float(s) for s in range(2, 26, 2))
STEP = 10
MIN_BIN = 3
RAD2DEG = 180.0 / np.pi


@dataclass
class KittiDrift:
    """Per-segment arrays and the pooled devkit means."""

    first: np.ndarray        # first frame of each segment
    last: np.ndarray
    length: np.ndarray       # L (m)
    speed: np.ndarray        # m/s at 10 Hz
    t_err: np.ndarray        # t / L (ratio)
    r_err: np.ndarray        # r / L (rad/m)
    precision: str = "float64"
    t_rel_pct: float | None = None
    r_rel_deg_per_100m: float | None = None
    per_length: list = field(default_factory=list)   # [{"length", "n", "t_rel_pct", "r_rel_deg_per_100m"}]
    per_speed: list = field(default_factory=list)    # [{"speed_mps", "n", ...}] (bins with n >= 3)
    stats_txt: str | None = None

    @property
    def segments(self) -> int:
        return int(len(self.t_err))

    def as_dict(self) -> dict:
        return {"t_rel_pct": self.t_rel_pct, "r_rel_deg_per_100m": self.r_rel_deg_per_100m,
                "segments": self.segments, "precision": self.precision,
                "per_length": self.per_length, "per_speed": self.per_speed,
                "stats_txt": self.stats_txt}


def _path_distances(gt: np.ndarray, f32: bool) -> np.ndarray:
    diff = gt[1:, :3, 3] - gt[:-1, :3, 3]
    if f32:
        diff = diff.astype(np.float32)
        steps = np.sqrt(diff[:, 0] * diff[:, 0] + diff[:, 1] * diff[:, 1] + diff[:, 2] * diff[:, 2])
        # np.cumsum accumulates sequentially, in float32 for a float32 input: like the devkit's loop
        return np.concatenate((np.zeros(1, np.float32), np.cumsum(steps, dtype=np.float32)))
    steps = np.sqrt(diff[:, 0] * diff[:, 0] + diff[:, 1] * diff[:, 1] + diff[:, 2] * diff[:, 2])
    return np.concatenate(([0.0], np.cumsum(steps)))


def _seq_mean(x: np.ndarray, f32: bool) -> float:
    if f32:
        total = np.cumsum(x.astype(np.float32), dtype=np.float32)[-1]
        return float(np.float32(total / np.float32(len(x))))
    return float(np.mean(x))


def kitti_drift(gt: np.ndarray, est: np.ndarray, lengths=LENGTHS, step: int = STEP,
                precision: str = "float64") -> KittiDrift:
    """Devkit segment errors of frame-aligned poses gt, est (both (N, 4, 4))."""
    if precision not in ("float64", "devkit"):
        raise EvalError(f"unknown precision {precision!r}; choose float64 or devkit")
    if len(gt) != len(est):
        raise EvalError(f"KITTI drift needs equal pose counts ({len(gt)} vs {len(est)})")
    f32 = precision == "devkit"
    n = len(gt)
    ftype = np.float32 if f32 else np.float64
    dist = _path_distances(gt, f32)
    firsts = np.arange(0, n, step)
    seg_first, seg_last, seg_len = [], [], []
    for L in lengths:
        Lf = ftype(L)
        target = (dist[firsts] + Lf).astype(ftype)
        last = np.searchsorted(dist, target, side="right")    # first i with dist[i] > target
        ok = last < n
        seg_first.append(firsts[ok])
        seg_last.append(last[ok])
        seg_len.append(np.full(int(ok.sum()), L))
    # devkit order: by first frame, then by length
    first = np.concatenate(seg_first)
    last = np.concatenate(seg_last)
    length = np.concatenate(seg_len)
    order = np.lexsort((np.concatenate([np.full(len(f), k) for k, f in enumerate(seg_first)]), first))
    first, last, length = first[order], last[order], length[order]
    if len(first) == 0:
        return KittiDrift(first, last, length, np.zeros(0), np.zeros(0), np.zeros(0), precision)

    dG = affine_inv(gt[first]) @ gt[last]
    dP = affine_inv(est[first]) @ est[last]
    E = affine_inv(dP) @ dG
    if f32:
        a, b, c = (E[:, k, k].astype(np.float32) for k in range(3))
        s = (a + b) + c                                    # float sum
        d = (0.5 * (s.astype(np.float64) - 1.0)).astype(np.float32)
        r = np.arccos(np.clip(d, np.float32(-1.0), np.float32(1.0)))
        tx, ty, tz = (E[:, k, 3].astype(np.float32) for k in range(3))
        t = np.sqrt(tx * tx + ty * ty + tz * tz)
        Lf = length.astype(np.float32)
        r_err, t_err = r / Lf, t / Lf
        speed = (length / (0.1 * (last - first + 1).astype(np.float64))).astype(np.float32)
    else:
        tr = E[:, 0, 0] + E[:, 1, 1] + E[:, 2, 2]
        r = np.arccos(np.clip(0.5 * (tr - 1.0), -1.0, 1.0))
        t = np.linalg.norm(E[:, :3, 3], axis=1)
        r_err, t_err = r / length, t / length
        speed = length / (0.1 * (last - first + 1))

    out = KittiDrift(first, last, length.astype(np.float64), speed.astype(np.float64),
                     t_err.astype(np.float64), r_err.astype(np.float64), precision)
    t_mean = _seq_mean(t_err, f32)
    r_mean = _seq_mean(r_err, f32)
    out.t_rel_pct = 100.0 * t_mean
    out.r_rel_deg_per_100m = 100.0 * RAD2DEG * r_mean
    out.stats_txt = f"{t_mean:f} {r_mean:f}"
    for L in lengths:
        m = np.abs(length - L) < 1.0
        if m.any():
            out.per_length.append({"length_m": float(L), "n": int(m.sum()),
                                   "t_rel_pct": 100.0 * _seq_mean(t_err[m], f32),
                                   "r_rel_deg_per_100m": 100.0 * RAD2DEG * _seq_mean(r_err[m], f32)})
    for sp in SPEEDS:
        m = np.abs(speed.astype(np.float64) - sp) < 2.0
        if m.sum() >= MIN_BIN:
            out.per_speed.append({"speed_mps": sp, "n": int(m.sum()),
                                  "t_rel_pct": 100.0 * _seq_mean(t_err[m], f32),
                                  "r_rel_deg_per_100m": 100.0 * RAD2DEG * _seq_mean(r_err[m], f32)})
    return out
