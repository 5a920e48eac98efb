"""PNG plots of an evaluation (matplotlib, Agg backend; imported only for --plot).

* ``<name>_path_xz.png``: bird's-eye x-z view of the reference and the aligned estimate
  (KITTI camera frame: x right, z forward), as the devkit's plot_path.
* ``<name>_ate.png``: ATE translation error along the reference path length, with rmse/mean/median.
* ``<name>_kitti_length.png`` / ``<name>_kitti_speed.png``: t_rel (%) and r_rel (deg/100 m) per
  segment length and per speed (km/h), as the devkit's tl/rl and ts/rs plots (bins with >= 3
  segments only).
"""
from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", Path(name).stem) or "estimate"


def plot_evaluation(ev, out_dir: str | Path, label: str | None = None) -> list[Path]:
    """Write the PNGs of one vo.eval.Evaluation into out_dir; returns the written paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    base = label or _slug(ev.estimate)
    written = []
    ref = ev.reference_poses[:, :3, 3]
    est = ev.aligned_estimate[:, :3, 3]

    fig, ax = plt.subplots(figsize=(7, 7))
    ax.plot(ref[:, 0], ref[:, 2], "r-", lw=1.2, label="Ground truth")
    ax.plot(est[:, 0], est[:, 2], "b-", lw=1.0, label=f"Estimate ({ev.alignment.method} aligned)")
    ax.plot(ref[0, 0], ref[0, 2], "ks", ms=6, label="Start")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    ax.set_title(f"{Path(ev.estimate).name}: ATE rmse {ev.ate_trans.rmse:.3f} m")
    p = out_dir / f"{base}_path_xz.png"
    fig.savefig(p, dpi=110, bbox_inches="tight")
    plt.close(fig)
    written.append(p)

    dist = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(ref, axis=0), axis=1))))
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(dist, ev.ape.trans_m, "b-", lw=0.8, label="ATE translation")
    for key, style in (("rmse", "r--"), ("mean", "g-."), ("median", "m:")):
        ax.axhline(getattr(ev.ate_trans, key), color=style[0], ls=style[1:], lw=1,
                   label=f"{key} {getattr(ev.ate_trans, key):.3f} m")
    ax.set_xlabel("distance along the reference path [m]")
    ax.set_ylabel("error [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    p = out_dir / f"{base}_ate.png"
    fig.savefig(p, dpi=110, bbox_inches="tight")
    plt.close(fig)
    written.append(p)

    k = ev.kitti
    if k is not None and k.segments:
        for kind, rows, xkey, xlabel, scale in (
            ("length", [r for r in k.per_length if r["n"] >= 3], "length_m", "Path length [m]", 1.0),
            ("speed", k.per_speed, "speed_mps", "Speed [km/h]", 3.6),
        ):
            if not rows:
                continue
            x = np.array([r[xkey] for r in rows]) * scale
            fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.5))
            a1.plot(x, [r["t_rel_pct"] for r in rows], "bo-")
            a1.set_ylabel("Translation error [%]")
            a2.plot(x, [r["r_rel_deg_per_100m"] for r in rows], "bo-")
            a2.set_ylabel("Rotation error [deg/100 m]")
            for a in (a1, a2):
                a.set_xlabel(xlabel)
                a.grid(True, alpha=0.3)
            fig.suptitle(f"{Path(ev.estimate).name}: KITTI drift per {kind}")
            p = out_dir / f"{base}_kitti_{kind}.png"
            fig.savefig(p, dpi=110, bbox_inches="tight")
            plt.close(fig)
            written.append(p)
    return written
