"""`vogen preview OUT --sequence NN`: a mosaic PNG (and an MP4, H.264 where it can: generator/video.py)
of a sequence.

Each row is one frame: the colour camera (weathered when the sequence has weather), the clean colour
next to it when image_2_clean exists, and the depth."""
from __future__ import annotations

import struct
import zlib
from pathlib import Path

import cv2
import numpy as np

from generator.errors import UserError
from generator.preview import colorize_depth, encode_png_rgb, preview_indices
from generator.video import write_mp4
from vo.dataset.encodings import decode_depth
from vo.dataset.sequence import open_sequence

# Every mosaic carries this PNG text chunk, so a later `vogen preview --out` recognises its own file
# and never overwrites anything else (a dataset frame, a figure) that happens to sit at that path.
PREVIEW_TAG = (b"Software", b"vogen preview")


def tag_png(png: bytes) -> bytes:
    """Insert PREVIEW_TAG as a tEXt chunk right after IHDR (PNG spec 1.2, section 11.3.4.3)."""
    body = b"tEXt" + PREVIEW_TAG[0] + b"\0" + PREVIEW_TAG[1]
    chunk = struct.pack(">I", len(body) - 4) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)
    end_ihdr = 8 + 4 + 4 + 13 + 4   # signature, IHDR length, type, data, CRC
    return png[:end_ihdr] + chunk + png[end_ihdr:]


def is_preview(path: Path) -> bool:
    try:
        with open(path, "rb") as f:
            head = f.read(256)
    except OSError:
        return False
    return b"tEXt" + PREVIEW_TAG[0] + b"\0" + PREVIEW_TAG[1] in head


def write_preview(root: str, sequence: str, count: int, out_path: str | None, video: bool) -> str:
    """Write the mosaic PNG (and the MP4 next to it); returns what was written, as one line."""
    sq = open_sequence(root, sequence, require_meta=True)
    seq = sq.dir
    if count < 1:
        raise UserError(f"--frames must be >= 1, got {count}")
    names = sorted(p.name for p in (seq / "image_2").glob("*.png"))
    if not names:
        raise UserError(f"{seq / 'image_2'} holds no frames")
    has_clean = (seq / "image_2_clean").is_dir()
    has_depth = (seq / "depth_2").is_dir()

    def tiles(name):
        t = [cv2.imread(str(seq / "image_2" / name))[..., ::-1]]
        if has_clean:
            t.append(cv2.imread(str(seq / "image_2_clean" / name))[..., ::-1])
        if has_depth:
            t.append(colorize_depth(decode_depth(cv2.imread(str(seq / "depth_2" / name), -1))))
        return np.concatenate(t, axis=1)

    out = Path(out_path) if out_path else seq / "mosaic.png"
    if out.suffix.lower() != ".png":
        raise UserError(f"--out must be a .png file, got {out}")
    mp4 = out.with_suffix(".mp4")
    ours = out.is_file() and is_preview(out)
    if out.exists() and not ours:
        raise UserError(f"{out} exists and is not a vogen preview; choose another --out")
    if video and mp4.exists() and not ours:
        raise UserError(f"{mp4} exists and belongs to no vogen preview; choose another --out")
    rows = [tiles(names[i]) for i in preview_indices(len(names), count)]
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(f".{out.name}.tmp")
        tmp.write_bytes(tag_png(encode_png_rgb(np.concatenate(rows, axis=0))))
        tmp.replace(out)
    except OSError as e:
        raise UserError(f"cannot write {out}: {e.strerror or e}") from None
    msg = f"wrote {out}"
    if video:
        h, w = tiles(names[0]).shape[:2]
        fps = float(sq.meta.get("fps", 10.0))
        try:
            written, what = write_mp4(mp4, (tiles(name) for name in names), fps, (w, h))
        except OSError as e:
            raise UserError(f"cannot write {mp4}: {e.strerror or e}") from None
        msg += f" and {mp4} ({what})" if written else f" ({what})"
    return msg
