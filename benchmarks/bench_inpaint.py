"""Inpainting benchmark: every method on held-out renders (seeds not used in training).

    python benchmarks/bench_inpaint.py --ckpt runs/ffc/best.pt [--seeds 201,202,203] [--frames 20]
        [--size 620x188] [--masks auto|synthetic|gt] [--traffic N] [--figure bench_inpaint.png]

Masks: `gt` uses the renders' own mask_2 (moving traffic) against background_2; `synthetic` pastes
textured silhouettes (cars, vans, pedestrians, cyclists) moving across clean renders, a third of
them keeping their place in the image as a car driving ahead does, and scores against image_2
(exact: the clean render is the background); `auto` = gt when mask_2 has actors, else synthetic.
Columns: PSNR / SSIM / L1 inside the (dilated) mask and PSNR over the frame, pooled over all frames
of all sequences; the share of masked pixels left unknown; the share of ORB matches between
consecutive frames consistent with the true relative pose (all matches / matches touching a
mask); frames per CPU-second at 1241x376 (the frames upsampled 2x, one thread, median of 4).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
import sys
import time
from pathlib import Path

import numpy as np

from vo.dataset.layout import META_FILE

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
FFC_OPTIONS: dict = {}          # set from --ffc-flip


def render(cache: Path, seed: int, frames: int, w: int, h: int, traffic: int | None) -> Path:
    seq = f"{seed % 100:02d}"
    out = cache / (f"seed{seed}_{w}x{h}_{frames}" + (f"_t{traffic}" if traffic is not None else ""))
    if (out / "sequences" / seq / META_FILE).is_file():
        return out
    cmd = [sys.executable, "-m", "generator.cli", "render", "--preset", "town", "--seed", str(seed), "--frames",
           str(frames), "--width", str(w), "--height", str(h), "--sequence", seq, "--out", str(out),
           "--no-stereo", "--no-preview", "--overwrite"]
    if traffic is not None:
        cmd += ["--traffic", str(traffic)]
    subprocess.run(cmd, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    return out


def load(root: Path, seed: int):
    from vo.inpaint.data import load_frames, load_inputs, read_depth, read_mask

    info = load_inputs(root, f"{seed % 100:02d}")
    d = {"info": info, "image": load_frames(info, "image_2"), "depth": load_frames(info, "depth_2", read_depth),
         "background": load_frames(info, "background_2"),
         "bg_depth": load_frames(info, "background_depth_2", read_depth)}
    d["mask"] = load_frames(info, "mask_2", read_mask) if (info.seq_dir / "mask_2").is_dir() else None
    return d


def make_case(d, seed, mode, n_actors, dilate_px):
    from vo.inpaint.masks import dilate, moving_actor_masks

    n, h, w, _ = d["image"].shape
    use_gt = mode == "gt" or (mode == "auto" and d["mask"] is not None and d["mask"].any())
    if use_gt:
        masks = np.stack([dilate(m, dilate_px) for m in d["mask"]])
        return {"input": d["image"], "truth": d["background"], "masks": masks, "depth": d["depth"],
                "truth_depth": d["bg_depth"], "kind": "gt"}
    masks, paint = moving_actor_masks(n, h, w, seed=1000 + seed, n_actors=n_actors)
    comp = np.where(masks[..., None], paint, d["image"]).astype(np.uint8)
    masks = np.stack([dilate(m, dilate_px) for m in masks])
    return {"input": comp, "truth": d["image"], "masks": masks, "depth": d["depth"], "truth_depth": d["depth"],
            "kind": "synthetic"}


def run_method(name, case, info, ckpt):
    from vo.inpaint import Frame, get_inpainter

    inp = get_inpainter(name, ckpt=ckpt, **FFC_OPTIONS) if "ffc" in name else get_inpainter(name)
    inp.reset()
    outs, unk = [], []
    for i in range(len(case["input"])):
        r = inp(Frame(case["input"][i], case["masks"][i], case["depth"][i], info.poses[i], info.K, i))
        outs.append(r.image)
        unk.append(r.unknown)
    return np.stack(outs), np.stack(unk)


def fps(name, case, info, ckpt, n=4):
    import cv2

    from vo.inpaint import Frame, get_inpainter

    up = lambda a, interp: cv2.resize(a, (1241, 376), interpolation=interp)
    K = info.K.copy()
    K[0] *= 1241 / case["input"].shape[2]
    K[1] *= 376 / case["input"].shape[1]
    inp = get_inpainter(name, ckpt=ckpt, **FFC_OPTIONS) if "ffc" in name else get_inpainter(name)
    inp.reset()
    times = []
    for i in range(min(n + 2, len(case["input"]))):
        f = Frame(up(case["input"][i], cv2.INTER_LINEAR), up(case["masks"][i].astype(np.uint8), cv2.INTER_NEAREST) > 0,
                  up(case["depth"][i], cv2.INTER_NEAREST), info.poses[i], K, i)
        t0 = time.process_time()                   # CPU time: robust to other jobs on the machine
        inp(f)
        if i >= 2:                                  # history filled
            times.append(time.process_time() - t0)
    return 1.0 / float(np.median(times))


def score(outs, unk, cases, infos):
    from vo.inpaint.metrics import consistent_share, ssim_map

    se_m = se = n_m = n_all = 0.0
    ssim_m, ssim_all, l1_m, unk_n, mask_n = [], [], [], 0, 0
    tot = cons = tot_m = cons_m = 0
    for o, u, c, info in zip(outs, unk, cases, infos):
        for i in range(len(o)):
            m = c["masks"][i]
            d = (o[i].astype(np.float64) - c["truth"][i]) ** 2
            se += d.sum()
            n_all += d.size
            if m.any():
                se_m += d[m].sum()
                n_m += d[m].size
                smap = ssim_map(o[i], c["truth"][i])
                ssim_m.append(smap[m])
                l1_m.append(np.abs(o[i].astype(np.float64) - c["truth"][i])[m].ravel())
            ssim_all.append(ssim_map(o[i], c["truth"][i]).ravel()) if i % 4 == 0 else None
            unk_n += int(u[i].sum())
            mask_n += int(m.sum())
        cs = consistent_share(o, c["truth_depth"], info.poses, info.K, c["masks"])
        tot += cs["matches"]
        cons += cs["matches"] * cs["consistent_share"]
        tot_m += cs["mask_matches"]
        cons_m += cs["mask_matches"] * (cs["mask_consistent_share"] if cs["mask_matches"] else 0)
    p = lambda s, n: 10 * np.log10(255 ** 2 / (s / n)) if s > 0 else float("inf")
    return {"psnr_mask": p(se_m, n_m), "ssim_mask": float(np.concatenate(ssim_m).mean()),
            "l1_mask": float(np.concatenate(l1_m).mean()), "psnr": p(se, n_all),
            "ssim": float(np.concatenate(ssim_all).mean()), "unknown": unk_n / max(mask_n, 1),
            "consistent": cons / max(tot, 1), "consistent_mask": cons_m / max(tot_m, 1), "matches": tot}


def figure(path, cases, results, order, seq_k=0, frame=None):
    import cv2

    c = cases[seq_k]
    if frame is None:
        frame = int(np.argmax([m.sum() for m in c["masks"]][3:])) + 3
    tiles = [("input (actors)", c["input"][frame])]
    tiles += [(name, results[name][seq_k][frame]) for name in order]
    tiles.append(("truth", c["truth"][frame]))
    rows = []
    for label, img in tiles:
        t = img.copy()
        cnt, _ = cv2.findContours(c["masks"][frame].astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        if label != "truth":
            cv2.drawContours(t, cnt, -1, (0, 255, 255), 1)
        cv2.putText(t, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(t, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1, cv2.LINE_AA)
        rows.append(t)
    if len(rows) % 2:
        rows.append(np.zeros_like(rows[0]))
    grid = np.vstack([np.hstack(rows[i:i + 2]) for i in range(0, len(rows), 2)])
    cv2.imwrite(str(path), grid)
    return frame


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ckpt", default=None, help="FFC checkpoint (without it the ffc rows are skipped)")
    ap.add_argument("--seeds", default="201,202,203")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--size", default="620x188")
    ap.add_argument("--masks", choices=["auto", "synthetic", "gt"], default="auto")
    ap.add_argument("--traffic", type=int, default=None,
                    help="render with --traffic N (default: 0 for synthetic masks, 90 for gt/auto)")
    ap.add_argument("--actors", type=int, default=3, help="synthetic actors per sequence")
    ap.add_argument("--dilate", type=int, default=2)
    ap.add_argument("--cache", default=str(Path(tempfile.gettempdir()) / "vogen_bench_inpaint"),
                    help="where the held-out renders are kept between runs")
    ap.add_argument("--figure", default=str(ROOT / "benchmarks" / "bench_inpaint.png"))
    ap.add_argument("--seg-ckpt", default=None, help="also score the segmentation net (IoU of the dynamic classes)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--no-fps", action="store_true")
    ap.add_argument("--ffc-flip", action="store_true", help="ffc rows: average with the mirrored frame's prediction")
    ap.add_argument("--methods", default=None, help="only these methods, comma-separated (default: all)")
    a = ap.parse_args(argv)
    import cv2
    import torch

    torch.set_num_threads(1)
    cv2.setNumThreads(1)
    FFC_OPTIONS["flip_average"] = a.ffc_flip
    w, h = (int(v) for v in a.size.split("x"))
    if a.traffic is None:
        a.traffic = 0 if a.masks == "synthetic" else 90
    seeds = [int(s) for s in a.seeds.split(",")]
    cache = Path(a.cache)
    cache.mkdir(parents=True, exist_ok=True)
    methods = ["telea", "ns", "reproject", "reproject+telea"]
    if a.ckpt:
        methods += ["ffc", "reproject+ffc"]
    if a.methods:
        methods = [m for m in a.methods.split(",") if m in methods]
    cases, infos = [], []
    for s in seeds:
        d = load(render(cache, s, a.frames, w, h, a.traffic), s)
        cases.append(make_case(d, s, a.masks, a.actors, a.dilate))
        infos.append(d["info"])
    kinds = sorted({c["kind"] for c in cases})
    results, rows = {}, {}
    for name in methods:
        t0 = time.perf_counter()
        res = [run_method(name, c, info, a.ckpt) for c, info in zip(cases, infos)]
        results[name] = [r[0] for r in res]
        rows[name] = score(results[name], [r[1] for r in res], cases, infos)
        rows[name]["fps"] = None if a.no_fps else fps(name, cases[0], infos[0], a.ckpt)
        print(f"  {name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    for label, outs in (("actors kept (no inpainting)", [c["input"] for c in cases]),
                        ("true background", [c["truth"] for c in cases])):
        rows[label] = score(outs, [np.zeros(c["masks"].shape, bool) for c in cases], cases, infos)
        rows[label]["fps"] = None
    n_frames = sum(len(c["input"]) for c in cases)
    share = float(np.mean([c["masks"].mean() for c in cases]))
    print(f"\nInpainting on held-out seeds {a.seeds} ({n_frames} frames {w}x{h}, masks: {', '.join(kinds)}, "
          f"{100 * share:.1f}% of pixels masked, dilate {a.dilate} px)\n")
    hdr = (f"| {'method':<28} | PSNR mask (dB) | SSIM mask | L1 mask | PSNR frame | unknown | "
           f"consistent ORB (all / near mask) | fps 1241x376 |")
    print(hdr)
    print("|" + "|".join("-" * (len(x)) for x in hdr.split("|")[1:-1]) + "|")
    for name, r in rows.items():
        f = "-" if r["fps"] is None else f"{r['fps']:.1f}"
        print(f"| {name:<28} | {r['psnr_mask']:14.2f} | {r['ssim_mask']:9.4f} | {r['l1_mask']:7.2f} | "
              f"{r['psnr']:10.2f} | {100 * r['unknown']:6.1f}% | {100 * r['consistent']:14.1f}% / "
              f"{100 * r['consistent_mask']:5.1f}% | {f:>12} |")
    if a.seg_ckpt:
        from vo.inpaint.data import load_frames
        from vo.inpaint.masks import DYNAMIC_TRAIN_IDS
        from vo.inpaint.segnet import load_segnet, predict_mask

        net = load_segnet(a.seg_ckpt)
        inter = union = tp = pos = 0
        t0 = time.process_time()
        n_img = 0
        for info in infos:
            sem = load_frames(info, "semantic_2", lambda p: cv2.imread(str(p), cv2.IMREAD_UNCHANGED))
            for i in range(info.frames):
                pred = predict_mask(net, cv2.imread(str(info.path("image_2", i))), 0.85)
                gt = np.isin(sem[i], DYNAMIC_TRAIN_IDS)
                inter += int((pred & gt).sum())
                union += int((pred | gt).sum())
                pos += int(gt.sum())
                n_img += 1
        print(f"\nsegmentation net {a.seg_ckpt}: IoU of the dynamic classes {inter / max(union, 1):.3f}, "
              f"recall {inter / max(pos, 1):.3f} on {n_img} held-out frames "
              f"({n_img / (time.process_time() - t0):.1f} frames per CPU-second at {w}x{h})")
    if a.figure:
        order = [m for m in methods]
        fr = figure(a.figure, cases, results, order)
        print(f"\nfigure: {a.figure} (seed {seeds[0]}, frame {fr}: input, {', '.join(order)}, truth)")
    if a.json:
        Path(a.json).write_text(json.dumps({"rows": rows, "seeds": seeds, "size": [w, h], "masks": kinds}, indent=1))
    return rows


if __name__ == "__main__":
    main()
