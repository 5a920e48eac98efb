"""`vogen weather SRC --sequence NN --weather ... --out DST`: weather over an already rendered sequence.

Reads SRC's clean colour (image_2_clean when SRC is itself weathered, else image_2), its decoded depth,
semantic labels, poses and camera; copies every label file byte for byte; writes the weathered colour,
the clean colour (image_*_clean), preview, calib, times, poses and vogen.yaml exactly as `vogen render
--weather` would, so DST is byte-identical to a direct render with the same weather.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import cv2
import numpy as np
from tqdm import tqdm
from vo.dataset import kitti
from vo.dataset.encodings import decode_depth
from vo.dataset.layout import META_FILE
from vo.dataset.meta import verify_hashes
from vo.dataset.sequence import open_sequence
from vo.progress import bars_enabled

from generator.errors import UserError
from generator.preview import encode_png_rgb, mosaic, preview_indices, preview_row
from generator.weather.sequence import SequenceWeather
from generator.writer import SequenceWriter, prepare_output

WRITER_KEYS = ("frames", "encodings", "poses_file", "sha256")  # added by SequenceWriter.finish
IMAGE_FOLDERS = ("image_2", "image_3", "image_2_clean", "image_3_clean")
REGENERATED = ("calib.txt", "times.txt", "preview.png")  # written anew (identically) by the writer


def copied_files(meta: dict) -> list[str]:
    """Every file of SRC (from its sha256 list) that weather does not change: labels, depth, masks,
    background, object lists...; not the colour images, the pose file or what the writer regenerates."""
    out = []
    for rel in meta.get("sha256", {}):
        if rel.startswith("..") or rel in REGENERATED or rel.split("/")[0] in IMAGE_FOLDERS:
            continue
        out.append(rel)
    return out


def read_png(path: Path) -> np.ndarray:
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise UserError(f"{path}: missing or not a readable PNG")
    return np.ascontiguousarray(img[..., ::-1]) if img.ndim == 3 else img


def load_source(src: str, sequence: str) -> dict:
    """The clean sequence to composite over (vo.dataset.open_sequence), and what weather needs of it."""
    s = open_sequence(src, sequence, require_meta=True)
    root, seq, meta = s.root, s.dir, s.meta
    try:
        enc = dict(meta["encodings"])
        frames = int(meta["frames"])
        camera = meta["camera"]
    except (KeyError, TypeError, ValueError) as e:
        raise UserError(f"{seq / META_FILE}: unreadable metadata ({e})") from None
    if "depth_2" not in enc or not (seq / "depth_2").is_dir():
        raise UserError(f"{seq} has no depth (depth_2): weather needs the depth of every pixel")
    src_kind = (meta.get("weather") or {}).get("kind", "clear")
    if "image_2_clean" in enc:
        clean = ("image_2_clean", "image_3_clean")
    elif src_kind == "clear":
        clean = ("image_2", "image_3")
    else:
        raise UserError(f"{seq} is weathered ({src_kind}) and holds no clean images (image_2_clean)")
    stereo = bool(meta.get("stereo", "image_3" in enc))
    return {"root": root, "seq": seq, "meta": meta, "frames": frames, "camera": camera, "stereo": stereo,
            "clean": clean, "preview": (seq / "preview.png").is_file()}


def weather_sequence(src: str, sequence: str, out_dir: str, overwrite: bool, spec,
                     inside_batch: bool = False, progress: bool = False) -> Path:
    """`progress`: a bar on stderr (`vogen weather` without --quiet; TQDM_DISABLE silences it)."""
    s = load_source(src, sequence)
    if Path(out_dir).resolve() == s["root"].resolve():
        raise UserError("--out must differ from SRC (the source sequence is read while DST is written)")
    meta_src = s["meta"]
    # A corrupted source would be composited into an output whose own hashes are all fine.
    bad = verify_hashes(s["seq"], dict(meta_src.get("sha256") or {}))
    if bad:
        more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
        raise UserError(f"source is damaged: {bad[0]}{more}; re-render it or run vogen check {src}")
    if spec.seed is None:
        spec.seed = int(meta_src.get("seed", 0))
    try:
        poses = kitti.read_poses((s["seq"] / meta_src.get("poses_file", f"../../poses/{sequence}.txt")).resolve())
        times = kitti.read_times(s["seq"] / "times.txt")
        calib = kitti.read_calib(s["seq"] / "calib.txt")
    except (OSError, kitti.KittiFormatError) as e:
        raise UserError(f"{s['seq']}: {e}") from None
    if len(poses) != s["frames"]:
        raise UserError(f"{s['seq']}: {len(poses)} poses for {s['frames']} frames")
    root = prepare_output(out_dir, sequence, overwrite, inside_batch)
    sky = (meta_src.get("scene") or {}).get("sky_color", [168, 196, 226])
    wx = SequenceWeather(spec, s["camera"], poses, float(meta_src["fps"]), sky,
                         meta_src.get("up_in_pose_frame", [0.0, -1.0, 0.0]), s["stereo"])
    # flow and disparity are geometry: copied with the labels, listed as SRC lists them
    writer = SequenceWriter(root, sequence, stereo=s["stereo"], overwrite=overwrite, clean_images=spec.active,
                            flow="flow_2" in meta_src.get("encodings", {}))
    n = s["frames"]
    preview_at = set(preview_indices(n)) if s["preview"] else set()
    rows = []
    seq = s["seq"]
    img_folders = [f for f in ("image_2", "image_3", "image_2_clean", "image_3_clean") if f in writer.folders]
    try:
        for rel in copied_files(meta_src):
            (writer.stage / rel).parent.mkdir(parents=True, exist_ok=True)
            try:
                data = (seq / rel).read_bytes()
            except OSError as e:
                raise UserError(f"{seq / rel}: {e.strerror or e}") from None
            writer.write_file(rel, data)
        bar = tqdm(total=n, desc=f"weather {spec.text}", unit="frame", disable=not bars_enabled(progress),
                   file=sys.stderr, dynamic_ncols=True)
        for k in range(n):
            name = f"{k:06d}.png"
            frame = {"rgb": read_png(seq / s["clean"][0] / name),
                     "depth": decode_depth(read_png(seq / "depth_2" / name)),
                     "semantic": read_png(seq / "semantic_2" / name) if (seq / "semantic_2").is_dir() else None}
            if s["stereo"]:
                frame["rgb_right"] = read_png(seq / s["clean"][1] / name)
            frame = wx.apply_frame(k, frame)
            writer.write_frame(k, frame, only=img_folders)
            if k in preview_at:
                frame["instance"] = read_png(seq / "instance_2" / name)
                rows.append(preview_row(frame))
            bar.update(1)
        bar.close()
        writer.flush()
        if rows:
            writer.write_file("preview.png", encode_png_rgb(mosaic(rows)))
        meta = {key: v for key, v in meta_src.items() if key not in WRITER_KEYS}
        meta["weather"] = wx.metadata() if spec.active else {"kind": spec.text, "density": spec.density}
        return writer.finish(poses, times, {key: calib[key] for key in ("P0", "P1", "P2", "P3")}, meta)
    except BaseException:
        writer.abort()
        raise


