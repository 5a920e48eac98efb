"""`vogen bench train-robust`: build the weather-augmentation set and train the Robust DeepVO.

    vogen bench train-robust [--config benchmarks/train_robust.yaml] [--out runs/robust-deepvo]

Stages (each resumable; wall time per stage is printed and stored in RUN_DIR/train_robust.json):
1. data     `vogen batch RUN_DIR/plan.yaml --out RUN_DIR/data`: clean renders of the training seeds and
            their weather variants (composited by the weather pass, never re-rendered); splits.yaml
            holds the `vogen train --sequences/--val` arguments. A rerun skips finished sequences.
2. inpaint  `vogen inpaint --method M` on every sequence (default reproject+telea): the training images
            are the *inpainted weather variants* (inpainted_2), as the grid's robust-deepvo system sees them.
3. train    `vogen train --data RUN_DIR/data --images inpainted_2 --out RUN_DIR ...` (RUN_DIR/best.pt is
            what benchmarks/robustness.yaml's robust-deepvo system loads); an interrupted training is
            continued with --resume.
"""
from __future__ import annotations

import json
import shlex
import subprocess
import sys
import time
from pathlib import Path

import yaml

from vo.dataset.errors import VogenError
from vo.dataset.layout import META_FILE

DEFAULT_CONFIG = Path(__file__).resolve().parent / "train_robust.yaml"
DEFAULT_OUT = Path("runs/robust-deepvo")


class TrainRobustError(VogenError):
    """The robust-training recipe cannot go on (one line)."""


def load_config(path: Path) -> dict:
    try:
        cfg = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as e:
        raise TrainRobustError(f"cannot read {path}: {' '.join(str(e).split())}") from None
    if not isinstance(cfg, dict) or not isinstance(cfg.get("plan"), dict):
        raise TrainRobustError(f"{path}: expected a mapping with a 'plan' (a `vogen batch` plan)")
    unknown = set(cfg) - {"plan", "inpaint", "train"}
    if unknown:
        raise TrainRobustError(f"{path}: unknown key(s) {sorted(unknown)}")
    cfg.setdefault("inpaint", {"method": "reproject+telea"})
    cfg.setdefault("train", {})
    if not isinstance(cfg["train"], dict) or not isinstance(cfg["inpaint"], dict):
        raise TrainRobustError(f"{path}: 'train' and 'inpaint' must be mappings of command options")
    for forbidden in ("data", "sequences", "val", "images", "out", "resume"):
        if forbidden in cfg["train"]:
            raise TrainRobustError(f"{path}: train.{forbidden} is set by train-robust itself")
    return cfg


def _options(opts: dict) -> list[str]:
    args = []
    for k, v in opts.items():
        flag = "--" + str(k).replace("_", "-")
        if isinstance(v, bool):
            args.append(flag if v else "--no-" + flag[2:])
        elif v is not None:
            args += [flag, str(v)]
    return args


def _run(cmd: list[str], echo, quiet=False) -> None:
    echo("$ " + " ".join(shlex.quote(c) for c in cmd))
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL if quiet else None, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        tail = (r.stderr or "").strip().splitlines()[-1:] or ["(no output)"]
        raise TrainRobustError(f"{cmd[3] if len(cmd) > 3 else cmd[0]} failed: {tail[0]}")


def train_robust(config: Path, out: Path, echo=print, quiet: bool = False) -> dict:
    """`quiet`: the training step runs with --quiet (no progress bar, no per-epoch lines)."""
    cfg = load_config(config)
    out = Path(out)
    data = out / "data"
    out.mkdir(parents=True, exist_ok=True)
    vogen = [sys.executable, "-m", "generator.cli"]
    seconds: dict[str, float] = {}

    # 1. the augmentation set
    t0 = time.perf_counter()
    plan = out / "plan.yaml"
    plan.write_text(yaml.safe_dump(cfg["plan"], sort_keys=False), encoding="utf-8")
    _run(vogen + ["batch", str(plan), "--out", str(data), "--no-progress"], echo, quiet=True)
    seconds["data"] = time.perf_counter() - t0
    splits = yaml.safe_load((data / "splits.yaml").read_text(encoding="utf-8"))
    train_arg = (splits.get("train") or {}).get("arg")
    val_arg = (splits.get("val") or {}).get("arg")
    if not train_arg:
        raise TrainRobustError(f"{data}/splits.yaml: the plan leaves no training sequences")

    # 2. inpainting (a marker per sequence records the method, so a rerun skips finished ones)
    t0 = time.perf_counter()
    method = str(cfg["inpaint"].get("method", "reproject+telea"))
    extra = _options({k: v for k, v in cfg["inpaint"].items() if k != "method"})
    seqs = sorted(p.name for p in (data / "sequences").iterdir() if (p / META_FILE).is_file())
    wanted = set(train_arg.split(",")) | set((val_arg or "").split(",")) - {""}
    for i, seq in enumerate(s for s in seqs if s in wanted):
        marker = data / "sequences" / seq / "inpainted_2.json"
        want = {"method": method, "options": extra}
        if marker.is_file() and json.loads(marker.read_text()) == want:
            continue
        echo(f"inpaint {seq} ({i + 1}/{len(wanted)})")
        _run(vogen + ["inpaint", "--data", str(data), "--sequence", seq, "--method", method, "--quiet", *extra],
             echo, quiet=True)
        marker.write_text(json.dumps(want))
    seconds["inpaint"] = time.perf_counter() - t0

    # 3. training
    t0 = time.perf_counter()
    cmd = vogen + ["train", "--data", str(data), "--sequences", train_arg, "--images", "inpainted_2",
                   "--out", str(out), *_options(cfg["train"])]
    if val_arg:
        cmd += ["--val", val_arg]
    if (out / "last.pt").is_file():
        cmd.append("--resume")
    if quiet:
        cmd.append("--quiet")
    _run(cmd, echo)
    seconds["train"] = time.perf_counter() - t0
    summary = {"config": str(config), "out": str(out), "train": train_arg, "val": val_arg,
               "images": "inpainted_2", "inpaint": method, "seconds": seconds}
    (out / "train_robust.json").write_text(json.dumps(summary, indent=1), encoding="utf-8")
    echo("wall time per stage: " + ", ".join(f"{k} {v:.0f} s" for k, v in seconds.items())
         + f"; checkpoint: {out / 'best.pt'}")
    return summary
