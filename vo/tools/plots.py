"""PNG plots of an evaluation (matplotlib, Agg backend; imported only for --plot).

* ``<name>_path_xz.png``: bird's-eye x-z view of the reference and the aligned estimate
  (KITTI camera frame: x right, z forward), as the devkit's plot_path.
* ``<name>_ate.png``: ATE translation error along the reference path length, with rmse/mean/median.
* ``<name>_kitti_length.png`` / ``<name>_kitti_speed.png``: t_rel (%) and r_rel (deg/100 m) per
  segment length and per speed (km/h), as the devkit's tl/rl and ts/rs plots (bins with >= 3
  segments only).

Every PNG carries the tEXt chunk ``Software: vogen eval``.  ``check_plot_dir`` (called before
anything is computed) refuses a --plot path that is a file, and any existing PNG of these names
that vogen eval did not write unless ``overwrite``; our own are replaced.  Each PNG is written to a
temporary file and renamed, and a plot of ours that this evaluation does not produce (no KITTI
segment this time) is removed, so the directory never mixes two runs.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from vo.eval.errors import EvalError

KINDS = ("path_xz", "ate", "kitti_length", "kitti_speed")
MARK = b"vogen eval"


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", Path(name).stem) or "estimate"


def plot_files(out_dir: str | Path, base: str) -> list[Path]:
    """Every PNG plot_evaluation may write for one estimate (label ``base``)."""
    return [Path(out_dir) / f"{base}_{kind}.png" for kind in KINDS]


def is_our_plot(path: str | Path) -> bool:
    """True when path is a PNG whose ``Software`` tEXt chunk says vogen eval wrote it."""
    try:
        with open(path, "rb") as f:
            if f.read(8) != b"\x89PNG\r\n\x1a\n":
                return False
            while True:
                head = f.read(8)
                if len(head) < 8:
                    return False
                n, kind = int.from_bytes(head[:4], "big"), head[4:]
                if kind in (b"IDAT", b"IEND") or n > 1 << 20:
                    return False
                data = f.read(n)
                f.read(4)                                    # crc
                if kind == b"tEXt":
                    key, _, value = data.partition(b"\0")
                    if key == b"Software" and value == MARK:
                        return True
    except OSError:
        return False


def check_plot_dir(out_dir: str | Path, bases: list[str], overwrite: bool = False) -> None:
    """EvalError (one line) when the PNGs for ``bases`` could not be written into out_dir as asked."""
    d = Path(out_dir)
    if d.exists() and not d.is_dir():
        raise EvalError(f"--plot {d}: exists and is not a directory (--plot takes a directory for the PNGs)")
    probe = d
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise EvalError(f"--plot {d}: cannot create the directory, {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise EvalError(f"--plot {d}: {probe} is not writable")
    if not d.is_dir():
        return
    for base in bases:
        for p in plot_files(d, base):
            if p.is_dir():
                raise EvalError(f"--plot {d}: {p.name} is a directory, where a plot would go")
            if (p.exists() or p.is_symlink()) and not overwrite and not is_our_plot(p):
                raise EvalError(f"--plot {d}: {p.name} exists and was not written by vogen eval; pass "
                                "--overwrite to replace it, or choose another --plot directory")


def _save(fig, path: Path) -> None:
    import matplotlib.pyplot as plt

    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight", metadata={"Software": MARK.decode()})
        os.replace(tmp, path)
    except OSError as e:
        raise EvalError(f"cannot write plot {path}: {e.strerror or e}") from None
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()


def plot_evaluation(ev, out_dir: str | Path, label: str | None = None) -> list[Path]:
    """Write the PNGs of one vo.eval.Evaluation into out_dir; returns the written paths.

    Call check_plot_dir first: this replaces whatever has these names.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise EvalError(f"cannot create the plot directory {out_dir}: {e.strerror or e}") from None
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
    _save(fig, p)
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
    _save(fig, p)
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
            _save(fig, p)
            written.append(p)
    for p in plot_files(out_dir, base):          # a previous run's plot this run does not make
        if p not in written and p.is_file() and is_our_plot(p):
            p.unlink()
    return written
