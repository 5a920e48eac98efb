"""The robustness grid (the paper's Table I, extended): VO systems x perturbation conditions.

    vogen bench robustness [--config benchmarks/robustness.yaml] [--out DIR]

Stages, each cached under OUT/cache/ by a key that hashes its parameters and its inputs' keys, so an
interrupted run resumes and adding a system only computes that system:
1. render   one clean render per test sequence (and one per condition that changes the world:
            traffic, road roughness), with `vogen render`;
2. weather  each weather condition composited over the clean render with `vogen weather`
            (never a re-render: cost grows with conditions x frames);
3. inpaint  for systems that ask for it, `vogen inpaint` over each condition;
4. predict  each system is a command line that writes a KITTI pose file; placeholders
            {vogen} {data} {sequence} {out} {images} are filled in (so users plug in their own VO);
5. eval     `vo.eval.evaluate` against the ground truth: ATE RMSE (translation m, rotation deg) and
            KITTI t_rel / r_rel.
Outputs: robustness.csv, robustness.md (rows: conditions; columns per system), degradation.png
(error against density per weather kind), trajectories/<condition>.png, and one summary score per
system: the mean over perturbed conditions of error / clean error (ImageNet-C's relative
corruption error, on ATE translation RMSE).
"""
from __future__ import annotations

import csv
import hashlib
import json
import math
import shlex
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml

DEFAULT_CONFIG = Path(__file__).resolve().parent / "robustness.yaml"
WORLD_KEYS = ("traffic", "road_roughness")      # conditions that need their own render
WEATHER_KEYS = ("weather", "density")


class GridError(Exception):
    pass


@dataclass
class Condition:
    name: str
    weather: str | None = None
    density: float | None = None
    traffic: float | None = None
    road_roughness: float | None = None

    @property
    def world(self) -> dict:
        return {k: getattr(self, k) for k in WORLD_KEYS if getattr(self, k) is not None}


@dataclass
class System:
    name: str
    command: str
    images: str = "image_2"
    inpaint: str | None = None
    requires: list[str] = field(default_factory=list)  # files that must exist (checkpoints)


def _key(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:16]


def load_config(path: Path) -> dict:
    try:
        cfg = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as e:
        raise GridError(f"cannot read {path}: {e}") from None
    if not isinstance(cfg, dict):
        raise GridError(f"{path}: expected a mapping")
    for key in ("sequences", "conditions", "systems"):
        if not isinstance(cfg.get(key), list) or not cfg[key]:
            raise GridError(f"{path}: '{key}' must be a non-empty list")
    conds = []
    for c in cfg["conditions"]:
        unknown = set(c) - {"name", *WORLD_KEYS, *WEATHER_KEYS}
        if unknown or "name" not in c:
            raise GridError(f"{path}: condition {c}: needs a name; unknown key(s) {sorted(unknown)}")
        conds.append(Condition(**c))
    if conds[0].weather or conds[0].world:
        raise GridError(f"{path}: the first condition must be the clean reference")
    systems = []
    for s in cfg["systems"]:
        unknown = set(s) - {"name", "command", "images", "inpaint", "requires"}
        if unknown or "name" not in s or "command" not in s:
            raise GridError(f"{path}: system {s.get('name')}: needs name and command; unknown {sorted(unknown)}")
        systems.append(System(**s))
    cfg["conditions"], cfg["systems"] = conds, systems
    cfg.setdefault("render", {})
    return cfg


class Grid:
    def __init__(self, cfg: dict, out: Path, echo=print):
        self.cfg, self.out, self.echo = cfg, Path(out), echo
        self.cache = self.out / "cache"
        self.stage_seconds: dict[str, float] = {}
        self.vogen = f"{shlex.quote(sys.executable)} -m generator.cli"

    # -- running steps ------------------------------------------------------------------------------
    def _run(self, stage: str, cmd: str) -> None:
        t0 = time.perf_counter()
        r = subprocess.run(cmd, shell=True, capture_output=True, text=True)
        self.stage_seconds[stage] = self.stage_seconds.get(stage, 0.0) + time.perf_counter() - t0
        if r.returncode != 0:
            tail = (r.stderr or r.stdout).strip().splitlines()[-1:] or ["(no output)"]
            raise GridError(f"{stage} failed ({cmd}): {tail[0]}")

    def render(self, seq: dict, world: dict) -> Path:
        params = {**self.cfg["render"], **seq, **world}
        root = self.cache / "render" / _key(params)
        if not (root / "sequences" / "00" / "vogen.yaml").is_file():
            if root.exists():
                shutil.rmtree(root)
            args = [f"--{k.replace('_', '-')} {shlex.quote(str(v))}" for k, v in params.items()]
            self._run("render", f"{self.vogen} render {' '.join(args)} --sequence 00 --no-preview "
                                f"--out {shlex.quote(str(root))}")
        return root

    def weather(self, src: Path, cond: Condition) -> Path:
        if not cond.weather:
            return src
        root = self.cache / "weather" / _key([src.name, cond.weather, cond.density])
        if not (root / "sequences" / "00" / "vogen.yaml").is_file():
            if root.exists():
                shutil.rmtree(root)
            self._run("weather", f"{self.vogen} weather {shlex.quote(str(src))} --sequence 00 "
                                 f"--weather {cond.weather} --density {cond.density} --out {shlex.quote(str(root))}")
        return root

    def inpaint(self, data: Path, method: str) -> Path:
        root = self.cache / "inpaint" / _key([data.name, data.parent.name, method])
        if not (root / "sequences" / "00" / "vogen.yaml").is_file():
            if root.exists():
                shutil.rmtree(root)
            shutil.copytree(data, root)
            self._run("inpaint", f"{self.vogen} inpaint --data {shlex.quote(str(root))} --sequence 00 "
                                 f"--method {shlex.quote(method)}")
        return root

    def predict(self, system: System, data: Path) -> Path:
        out = self.cache / "predict" / system.name / f"{_key([system.command, system.images, data.name, data.parent.name])}.txt"
        if not out.is_file():
            out.parent.mkdir(parents=True, exist_ok=True)
            tmp = out.with_suffix(".partial")
            cmd = system.command.format(vogen=self.vogen, data=shlex.quote(str(data)), sequence="00",
                                        out=shlex.quote(str(tmp)), images=system.images)
            self._run("predict", cmd)
            tmp.replace(out)
        return out

    # -- the grid -----------------------------------------------------------------------------------
    def run(self) -> list[dict]:
        from tqdm import tqdm

        from vo import kitti
        from vo.eval import EvalError, Trajectory, evaluate

        conds, systems = self.cfg["conditions"], self.cfg["systems"]
        ready = []
        for s in systems:
            missing = [p for p in s.requires if not Path(p).exists()]
            if missing:
                self.echo(f"skipping system {s.name}: missing {', '.join(missing)}")
            else:
                ready.append(s)
        if not ready:
            raise GridError("no system can run (see the messages above)")
        rows = []
        total = len(self.cfg["sequences"]) * len(conds) * len(ready)
        bar = tqdm(total=total, desc="robustness grid", unit="run", file=sys.stderr)
        for seq in self.cfg["sequences"]:
            clean = self.render(seq, {})
            for cond in conds:
                base = self.render(seq, cond.world) if cond.world else clean
                data = self.weather(base, cond)
                gt = kitti.read_poses(data / "poses" / "00.txt")
                for s in ready:
                    src = self.inpaint(data, s.inpaint) if s.inpaint else data
                    est_path = self.predict(s, src)
                    t0 = time.perf_counter()
                    est = kitti.read_poses(est_path)
                    try:
                        res = evaluate(Trajectory(gt, name="gt"), Trajectory(est, name=s.name), align="se3")
                    except EvalError as e:  # e.g. a system that reports no motion: no SE(3) alignment
                        self.echo(f"{s.name} on {cond.name}: not evaluable ({e})")
                        res = None
                    self.stage_seconds["eval"] = self.stage_seconds.get("eval", 0.0) + time.perf_counter() - t0
                    rows.append(_row(seq, cond, s, res, est_path, data / "poses" / "00.txt"))
                    bar.update(1)
        bar.close()
        return rows


def _row(seq: dict, cond: Condition, s: System, res, est_path: Path, gt_path: Path) -> dict:
    kit = res.kitti if res is not None else None
    nan = float("nan")
    return {
        "sequence": f"{seq.get('preset', 'town')}-{seq.get('seed', 0)}",
        "condition": cond.name, "weather": cond.weather or "", "density": cond.density,
        "system": s.name,
        "ate_trans_rmse_m": res.ate_trans.rmse if res is not None else nan,
        "ate_rot_rmse_deg": res.ate_rot.rmse if res is not None else nan,
        "t_rel_pct": kit.t_rel_pct if kit is not None else None,
        "r_rel_deg_per_100m": kit.r_rel_deg_per_100m if kit is not None else None,
        "estimate": str(est_path), "ground_truth": str(gt_path),
    }


def summarize(rows: list[dict]) -> tuple[dict, list[str]]:
    """Relative corruption error per system, and the fog/rain 75-vs-25 physics checks."""
    by = {}
    for r in rows:
        by.setdefault((r["system"], r["sequence"]), {})[r["condition"]] = r
    scores, checks = {}, []
    for (system, seq), conds in by.items():
        clean = next(iter(conds.values()))  # the first condition is the clean reference
        ref = max(clean["ate_trans_rmse_m"], 1e-9)
        rel = [c["ate_trans_rmse_m"] / ref for name, c in conds.items() if c is not clean]
        scores.setdefault(system, []).extend(rel)
        for kind in ("fog", "rain"):
            lo = [c for c in conds.values() if c["weather"] == kind and c["density"] == 25]
            hi = [c for c in conds.values() if c["weather"] == kind and c["density"] == 75]
            if lo and hi:
                ok = hi[0]["ate_trans_rmse_m"] > lo[0]["ate_trans_rmse_m"]
                checks.append(f"{system} on {seq}: {kind} 75 {'>' if ok else '<='} {kind} 25 "
                              f"({hi[0]['ate_trans_rmse_m']:.3f} vs {lo[0]['ate_trans_rmse_m']:.3f} m)"
                              + ("" if ok else "  <- expected physics NOT reproduced"))
    return {s: sum(v) / len(v) for s, v in scores.items() if v}, checks


def write_reports(rows: list[dict], out: Path, stage_seconds: dict, echo=print) -> None:
    out.mkdir(parents=True, exist_ok=True)
    fields = list(rows[0].keys())
    with open(out / "robustness.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    scores, checks = summarize(rows)
    systems = sorted({r["system"] for r in rows})
    conds = list(dict.fromkeys(r["condition"] for r in rows))

    def fmt(v):
        return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3f}"

    lines = ["# Robustness grid", "",
             "ATE RMSE after SE(3) alignment (rotation deg / translation m) and KITTI t_rel (%) / r_rel "
             "(deg/100 m; n/a when the sequence is shorter than 100 m), mean over test sequences.", ""]
    head = "| condition | " + " | ".join(f"{s} rot | {s} trans | {s} t_rel | {s} r_rel" for s in systems) + " |"
    lines += [head, "|" + "---|" * (1 + 4 * len(systems))]
    for c in conds:
        cells = []
        for s in systems:
            sel = [r for r in rows if r["condition"] == c and r["system"] == s]
            for k in ("ate_rot_rmse_deg", "ate_trans_rmse_m", "t_rel_pct", "r_rel_deg_per_100m"):
                vals = [r[k] for r in sel if r[k] is not None]
                cells.append(fmt(sum(vals) / len(vals)) if vals else "n/a")
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    lines += ["", "Summary (mean over perturbed conditions of ATE translation RMSE / clean; 1 = unaffected):", ""]
    lines += [f"- {s}: {scores[s]:.2f}" for s in systems if s in scores]
    lines += ["", "Expected physics (error at density 75 above density 25):", ""] + [f"- {c}" for c in checks]
    lines += ["", "Wall time per stage: " + ", ".join(f"{k} {v:.1f} s" for k, v in stage_seconds.items())]
    (out / "robustness.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    _plots(rows, out)
    echo("\n".join(lines))


def _plots(rows: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from vo import kitti

    systems = sorted({r["system"] for r in rows})
    kinds = sorted({r["weather"] for r in rows if r["weather"]})
    if kinds:
        fig, axes = plt.subplots(1, len(kinds), figsize=(4.5 * len(kinds), 3.5), squeeze=False)
        for ax, kind in zip(axes[0], kinds):
            for s in systems:
                clean = [r["ate_trans_rmse_m"] for r in rows if r["system"] == s and r["condition"] == rows[0]["condition"]]
                pts = sorted((r["density"], r["ate_trans_rmse_m"]) for r in rows if r["system"] == s and r["weather"] == kind)
                xs = [0] + [p[0] for p in pts]
                ys = [float(np.mean(clean))] + [p[1] for p in pts]
                ax.plot(xs, ys, marker="o", label=s)
            ax.set_title(kind)
            ax.set_xlabel("density")
            ax.set_ylabel("ATE translation RMSE (m)")
            ax.grid(alpha=0.3)
        axes[0][0].legend()
        fig.tight_layout()
        fig.savefig(out / "degradation.png", dpi=120)
        plt.close(fig)
    traj_dir = out / "trajectories"
    traj_dir.mkdir(exist_ok=True)
    for cond in dict.fromkeys(r["condition"] for r in rows):
        sel = [r for r in rows if r["condition"] == cond]
        fig, ax = plt.subplots(figsize=(5, 5))
        gt = kitti.read_poses(sel[0]["ground_truth"])
        ax.plot(gt[:, 0, 3], gt[:, 2, 3], "k--", label="ground truth")
        for r in sel:
            est = kitti.read_poses(r["estimate"])
            ax.plot(est[:, 0, 3], est[:, 2, 3], label=r["system"])
        ax.set_title(cond)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
        ax.axis("equal")
        ax.legend()
        fig.savefig(traj_dir / f"{cond}.png", dpi=100)
        plt.close(fig)


def run_grid(config: Path, out: Path, echo=print) -> None:
    cfg = load_config(config)
    grid = Grid(cfg, out, echo)
    rows = grid.run()
    write_reports(rows, out, grid.stage_seconds, echo)
