"""Training the FFC inpainter (and the dynamic-class segmentation net) on sequences vogen renders.

Pairs: input = image_2, target = background_2 (identical where no actor is in view), hole = the
actor mask (mask_2, dilated) united with random masks: LaMa-style strokes and boxes, and synthetic
actor silhouettes; on clean renders the random holes alone give exact pairs. `actor_share` of the
samples (when the frame has actors) are instead a crop around a real actor with its mask alone:
the holes vogen inpaint meets on traffic.  Random crops with
horizontal flips.  Loss: L1 inside the hole plus 0.1 x L1 of the image gradients inside the hole.

RUN_DIR receives log.csv (step, loss, validation score, lr, seconds), last.pt (every --ckpt-every
steps and at the end), best.pt (best validation score) and args.json.  --resume continues from
last.pt: model, optimiser, step and every random stream, so a resumed run ends with the same
weights as an uninterrupted one.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import cv2
import numpy as np
import torch
from tqdm import tqdm

from vo.checkpoint_io import load_plain, plain, save_atomic
from vo.inpaint.base import InpaintError
from vo.inpaint.data import load_inputs, read_image, read_mask
from vo.inpaint.ffc import CKPT_KIND, CKPT_VERSION, DEFAULT_CONFIG, build_model, load_checkpoint
from vo.inpaint.masks import DYNAMIC_TRAIN_IDS, _actor_shape, dilate, training_mask
from vo.inpaint.pipeline import MAX_DILATE_PX      # the bound of `vogen inpaint --dilate`
from vo.inpaint.segnet import SEG_DEFAULT_CONFIG, SEG_KIND, build_segnet


@dataclass
class TrainArgs:
    model: str = "ffc"                    # ffc | segnet
    steps: int = 2000
    batch: int = 8
    crop_h: int = 96
    crop_w: int = 160
    lr: float = 2e-3
    seed: int = 0
    ckpt_every: int = 200
    dilate: int = 2
    val_frames: float = 0.1               # share of each sequence's last frames held out for validation
    threads: int = 1
    config: dict = field(default_factory=dict)
    init: str | None = None               # start from these weights (same configuration), fresh optimiser
    actor_share: float = 0.0              # share of samples that are a real actor's mask alone, crop around it


def _load_sequences(data, sequences, model: str):
    frames = []
    for seq in sequences:
        info = load_inputs(data, seq)
        need = ["background_2"] if model == "ffc" else ["semantic_2"]
        for f in need:
            if not (info.seq_dir / f).is_dir():
                raise InpaintError(f"sequence {seq}: no {f}/ folder (needed to train {model})")
        has_mask = (info.seq_dir / "mask_2").is_dir()
        for i in range(info.frames):
            img = read_image(info.path("image_2", i))
            rec = {"seq": seq, "i": i, "image": img}
            if model == "ffc":
                bg = read_image(info.path("background_2", i))
                if bg.shape != img.shape:
                    raise InpaintError(f"{info.path('background_2', i)}: size differs from image_2")
                m = read_mask(info.path("mask_2", i)) if has_mask else np.zeros(img.shape[:2], bool)
                rec["background"] = img if np.array_equal(bg, img) else bg
                rec["actor"] = m
            else:
                s = cv2.imread(str(info.path("semantic_2", i)), cv2.IMREAD_UNCHANGED)
                if s is None:
                    raise InpaintError(f"{info.path('semantic_2', i)}: missing or unreadable")
                rec["target"] = np.isin(s, DYNAMIC_TRAIN_IDS)
            frames.append(rec)
    return frames


def _split(frames, share):
    by_seq: dict[str, list] = {}
    for r in frames:
        by_seq.setdefault(r["seq"], []).append(r)
    train, val = [], []
    for recs in by_seq.values():
        n_val = int(round(len(recs) * share)) if len(recs) > 2 else 0
        train += recs[: len(recs) - n_val]
        val += recs[len(recs) - n_val:]
    return train, (val or train[-1:])


def _crop_origin(rng, shape, ch, cw, focus=None, always=False):
    h, w = shape
    if focus is not None and focus.any() and (always or rng.uniform() < 0.5):
        ys, xs = np.nonzero(focus)
        k = rng.integers(0, len(ys))
        y = int(np.clip(ys[k] - ch // 2 + rng.integers(-ch // 4, ch // 4 + 1), 0, h - ch))
        x = int(np.clip(xs[k] - cw // 2 + rng.integers(-cw // 4, cw // 4 + 1), 0, w - cw))
        return y, x
    return int(rng.integers(0, h - ch + 1)), int(rng.integers(0, w - cw + 1))


def _silhouette_mask(h, w, rng):
    m = np.zeros((h, w), bool)
    for _ in range(int(rng.integers(1, 3))):
        kind = int(rng.integers(0, 4))
        bh = int(rng.uniform(0.1, 0.8) * h)          # far pedestrians to a car filling the crop
        bw = int(bh * (rng.uniform(1.4, 2.2) if kind < 2 else rng.uniform(0.4, 0.9)))
        bh, bw = max(bh, 4), max(min(bw, w), 3)
        s = _actor_shape(bh, bw, kind)
        y, x = int(rng.integers(-bh // 4, h - bh // 2)), int(rng.integers(-bw // 4, w - bw // 2))
        ys, xs, ye, xe = max(y, 0), max(x, 0), min(y + bh, h), min(x + bw, w)
        if ye > ys and xe > xs:
            m[ys:ye, xs:xe] |= s[ys - y:ye - y, xs - x:xe - x]
    return m


def sample_ffc(rng, frames, a: TrainArgs):
    """One batch: images (B, H, W, 3) uint8, targets, masks (B, H, W) bool."""
    ch, cw = a.crop_h, a.crop_w
    imgs, tgts, masks = [], [], []
    for _ in range(a.batch):
        r = frames[int(rng.integers(0, len(frames)))]
        img, bg, actor = r["image"], r["background"], r["actor"]
        if img.shape[0] < ch or img.shape[1] < cw:
            raise InpaintError(f"frames of {img.shape[1]}x{img.shape[0]} are smaller than the crop {cw}x{ch}")
        only_actor = a.actor_share > 0 and actor.any() and rng.uniform() < a.actor_share
        y, x = _crop_origin(rng, img.shape[:2], ch, cw, actor, always=only_actor)
        sl = (slice(y, y + ch), slice(x, x + cw))
        hole = dilate(actor[sl], a.dilate) if actor[sl].any() else np.zeros((ch, cw), bool)
        kind = 1.0 if only_actor else rng.uniform()
        if kind < 0.45:
            hole = hole | training_mask(ch, cw, rng)
        elif kind < 0.9:
            hole = hole | _silhouette_mask(ch, cw, rng)
        if hole.mean() < 0.01:
            hole = hole | training_mask(ch, cw, rng)
        i, t = img[sl], bg[sl]
        if rng.uniform() < 0.5:
            i, t, hole = i[:, ::-1], t[:, ::-1], hole[:, ::-1]
        imgs.append(i)
        tgts.append(t)
        masks.append(hole)
    return np.stack(imgs), np.stack(tgts), np.stack(masks)


def sample_seg(rng, frames, a: TrainArgs):
    ch, cw = a.crop_h, a.crop_w
    imgs, tgts = [], []
    for _ in range(a.batch):
        r = frames[int(rng.integers(0, len(frames)))]
        y, x = _crop_origin(rng, r["image"].shape[:2], ch, cw, r["target"])
        i, t = r["image"][y:y + ch, x:x + cw], r["target"][y:y + ch, x:x + cw]
        if rng.uniform() < 0.5:
            i, t = i[:, ::-1], t[:, ::-1]
        imgs.append(i)
        tgts.append(t)
    return np.stack(imgs), np.stack(tgts)


def _to_t(imgs):
    return torch.from_numpy(np.ascontiguousarray(imgs)).permute(0, 3, 1, 2).float() / 255.0


def ffc_loss(pred, target, mask):
    """L1 inside the hole + 0.1 * L1 of the x/y gradients inside the hole (per hole pixel)."""
    m = mask
    n = m.sum().clamp_min(1.0)
    l1 = ((pred - target).abs() * m).sum() / (3 * n)
    dx = lambda t: t[..., :, 1:] - t[..., :, :-1]
    dy = lambda t: t[..., 1:, :] - t[..., :-1, :]
    mx = m[..., :, 1:] * m[..., :, :-1]
    my = m[..., 1:, :] * m[..., :-1, :]
    g = (((dx(pred) - dx(target)).abs() * mx).sum() / (3 * mx.sum().clamp_min(1.0))
         + ((dy(pred) - dy(target)).abs() * my).sum() / (3 * my.sum().clamp_min(1.0)))
    return l1 + 0.1 * g


def seg_loss(logits, target):
    t = target.float()
    pos = t.mean().clamp(1e-3, 0.5)
    bce = torch.nn.functional.binary_cross_entropy_with_logits(logits, t, pos_weight=(1 - pos) / pos)
    p = torch.sigmoid(logits)
    dice = 1 - (2 * (p * t).sum() + 1) / (p.sum() + t.sum() + 1)
    return bce + dice


VAL_CROPS = 64     # a few crops make best.pt a coin toss: 8 crops moved the score by +-0.3 dB step to step


def _val_set(frames, a: TrainArgs, seed):
    rng = np.random.default_rng(seed + 7919)
    b = TrainArgs(**{**asdict(a), "batch": max(VAL_CROPS, a.batch)})
    return sample_ffc(rng, frames, b) if a.model == "ffc" else sample_seg(rng, frames, b)


def _validate(model, val, a: TrainArgs) -> float:
    """FFC: PSNR inside the holes (dB); segnet: IoU of the dynamic class.  Higher is better."""
    model.eval()
    with torch.no_grad():
        if a.model == "ffc":
            imgs, tgts, masks = val
            m = torch.from_numpy(masks.astype(np.float32))[:, None]
            y = model(_to_t(imgs), m)
            y8 = torch.round(y * 255)
            t8 = _to_t(tgts) * 255
            mse = (((y8 - t8) ** 2) * m).sum() / (3 * m.sum())
            score = float(10 * torch.log10(255.0 ** 2 / mse.clamp_min(1e-8)))
        else:
            imgs, tgts = val
            p = (model(_to_t(imgs))[:, 0] > 0).numpy()
            inter, union = (p & tgts).sum(), (p | tgts).sum()
            score = float(inter / union) if union else 1.0
    model.train()
    return score


def _save(path: Path, obj) -> None:
    save_atomic(obj, path, InpaintError)        # temp file + os.replace; disk full: one-line error


def _comparable(d: dict) -> dict:
    return {k: v for k, v in d.items() if k not in ("steps", "ckpt_every", "threads")}


def _check_args(a: TrainArgs) -> None:
    """Refuse NaN/inf and out-of-range options before anything is read or written."""
    def num(name, v, lo, hi=None, lo_open=False):
        x = float(v)
        if not math.isfinite(x) or (x <= lo if lo_open else x < lo) or (hi is not None and x > hi):
            rng = f"{'>' if lo_open else '>='} {lo:g}" + (f" and <= {hi:g}" if hi is not None else "")
            kind = "whole number" if isinstance(v, int) else "finite number"
            raise InpaintError(f"{name} {x:g}: must be a {kind} {rng}")

    num("--lr", a.lr, 0.0, lo_open=True)
    num("--actor-share", a.actor_share, 0.0, 1.0)
    num("val_frames", a.val_frames, 0.0, 0.9)
    num("--dilate", a.dilate, 0, MAX_DILATE_PX)
    num("--seed", a.seed, 0)
    num("--threads", a.threads, 1)
    cfg = a.config or {}
    if "ngf" in cfg:
        num("--ngf", cfg["ngf"], 1, 1024)
    if "n_blocks" in cfg:
        num("--blocks", cfg["n_blocks"], 0, 64)


def train(data, sequences, out, args: TrainArgs, resume: bool = False, progress: bool = True,
          stop_at: int | None = None, time_budget_s: float | None = None) -> dict:
    """Train (or resume) into `out`; returns {'step', 'best', 'last', 'val', 'seconds', ...}.

    `stop_at` / `time_budget_s` end this call early (after a checkpoint), as an interruption would;
    the schedule still follows `args.steps`, so --resume later continues the same run."""
    if args.model not in ("ffc", "segnet"):
        raise InpaintError(f"unknown model {args.model!r} (ffc or segnet)")
    if not sequences:
        raise InpaintError("no training sequences given (--sequences 00 01 ...)")
    if args.steps < 1 or args.batch < 1 or args.crop_h < 16 or args.crop_w < 16:
        raise InpaintError("--steps and --batch must be >= 1 and the crop at least 16x16")
    _check_args(args)
    torch.set_num_threads(max(1, int(args.threads)))
    kind = CKPT_KIND if args.model == "ffc" else SEG_KIND
    defaults = DEFAULT_CONFIG if args.model == "ffc" else SEG_DEFAULT_CONFIG
    args.config = {**defaults, **(args.config or {})}
    out = Path(out)
    last_p, best_p = out / "last.pt", out / "best.pt"
    if resume:
        if not last_p.is_file():
            raise InpaintError(f"--resume: no {last_p} to resume from")
        ck = load_plain(last_p, InpaintError, "--resume: checkpoint")      # weights only: runs no code
        if not isinstance(ck, dict) or "train_args" not in ck:
            raise InpaintError(f"--resume: {last_p} is not a vogen train-inpaint checkpoint")
        if ck.get("kind") != kind:
            raise InpaintError(f"--resume: {last_p} is a {ck.get('kind')!r} checkpoint, not {kind!r}")
        old = _comparable({**asdict(TrainArgs()), **ck["train_args"]})   # fields added later: defaults
        new = _comparable(asdict(args))
        if old != new or ck.get("sequences") != list(sequences):
            diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
            if ck.get("sequences") != list(sequences):
                diff.append("sequences")
            raise InpaintError(f"--resume: {last_p} was trained with another configuration "
                               f"(differs in: {', '.join(diff)})")
    elif last_p.exists():
        raise InpaintError(f"{out} already holds a run (last.pt); pass --resume or pick another --out")

    frames = _load_sequences(data, sequences, args.model)
    train_frames, val_frames = _split(frames, args.val_frames)
    val = _val_set(val_frames, args, args.seed)

    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    model = build_model(args.config) if args.model == "ffc" else build_segnet(args.config)
    opt = torch.optim.Adam(model.parameters(), lr=args.lr, betas=(0.9, 0.99))
    step, best, history = 0, -np.inf, []
    if args.init and not resume:
        init_model, init_ck = load_checkpoint(args.init, kind=kind,
                                              build=build_model if args.model == "ffc" else build_segnet)
        if init_ck.get("config") != args.config:
            raise InpaintError(f"--init {args.init}: its configuration {init_ck.get('config')} differs from "
                               f"this run's {args.config}")
        model.load_state_dict(init_model.state_dict())
    if resume:
        model.load_state_dict(ck["model"])
        opt.load_state_dict(ck["optimizer"])
        step, best = int(ck["step"]), float(ck["best"])
        torch.set_rng_state(ck["rng_torch"])
        rng.bit_generator.state = ck["rng_np"]
    out.mkdir(parents=True, exist_ok=True)
    (out / "args.json").write_text(json.dumps({"data": str(data), "sequences": list(sequences), **asdict(args)},
                                              indent=1))
    log_p = out / "log.csv"
    if not resume or not log_p.exists():
        log_p.write_text("step,loss,val,lr,seconds\n")
    model.train()

    def checkpoint(val_score):
        nonlocal best
        # plain values and tensors only: every loader reads it with weights_only=True
        ck = {**plain({"kind": kind, "version": CKPT_VERSION, "config": args.config, "step": step,
                       "best": max(best, val_score), "val": val_score, "train_args": asdict(args),
                       "sequences": list(sequences), "rng_np": rng.bit_generator.state}),
              "model": model.state_dict(), "optimizer": plain(opt.state_dict()), "rng_torch": torch.get_rng_state()}
        _save(last_p, ck)
        if val_score > best:
            best = val_score
            _save(best_p, {k: ck[k] for k in ("kind", "version", "config", "model", "step", "val",
                                              "train_args", "sequences")})

    bar = None
    if progress:
        bar = tqdm(total=args.steps, initial=step, desc=f"train {args.model}", unit="step")
    t0 = time.perf_counter()
    losses = []
    val_score = float("nan")
    try:
        end = args.steps if stop_at is None else min(args.steps, int(stop_at))
        while step < end:
            lr = float(args.lr * (0.05 + 0.95 * 0.5 * (1 + np.cos(np.pi * step / args.steps))))
            for g in opt.param_groups:
                g["lr"] = lr
            if args.model == "ffc":
                imgs, tgts, masks = sample_ffc(rng, train_frames, args)
                m = torch.from_numpy(masks.astype(np.float32))[:, None]
                loss = ffc_loss(model(_to_t(imgs), m), _to_t(tgts), m)
            else:
                imgs, tgts = sample_seg(rng, train_frames, args)
                loss = seg_loss(model(_to_t(imgs)), torch.from_numpy(tgts)[:, None])
            opt.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            opt.step()
            step += 1
            losses.append(float(loss.detach()))
            if bar is not None:
                bar.update(1)
                bar.set_postfix(loss=f"{np.mean(losses[-20:]):.4f}", val=f"{val_score:.3f}")
            over_time = time_budget_s is not None and time.perf_counter() - t0 > time_budget_s
            if step % args.ckpt_every == 0 or step == end or over_time:
                val_score = _validate(model, val, args)
                with open(log_p, "a") as f:
                    f.write(f"{step},{np.mean(losses[-args.ckpt_every:]):.6f},{val_score:.4f},{lr:.6g},"
                            f"{time.perf_counter() - t0:.1f}\n")
                history.append((step, val_score))
                checkpoint(val_score)
                if over_time:
                    break
    finally:
        if bar is not None:
            bar.close()
    return {"step": step, "best": str(best_p), "last": str(last_p), "val": val_score, "best_val": best,
            "seconds": time.perf_counter() - t0, "history": history, "final_loss": losses[-1] if losses else None}
