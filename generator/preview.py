"""A preview mosaic of a sequence: colour, depth, semantic and instance passes of a few frames."""
from __future__ import annotations

import cv2
import numpy as np

# Cityscapes colours of the 19 trainIds (index = trainId).
CITYSCAPES_PALETTE = np.array([
    (128, 64, 128), (244, 35, 232), (70, 70, 70), (102, 102, 156), (190, 153, 153), (153, 153, 153),
    (250, 170, 30), (220, 220, 0), (107, 142, 35), (152, 251, 152), (70, 130, 180), (220, 20, 60),
    (255, 0, 0), (0, 0, 142), (0, 0, 70), (0, 60, 100), (0, 80, 100), (0, 0, 230), (119, 11, 32),
], dtype=np.uint8)


def colorize_semantic(semantic: np.ndarray) -> np.ndarray:
    lut = np.zeros((256, 3), np.uint8)
    lut[: len(CITYSCAPES_PALETTE)] = CITYSCAPES_PALETTE
    return lut[semantic]


def colorize_instance(instance: np.ndarray) -> np.ndarray:
    """A fixed pseudo-random colour per id (0 stays black)."""
    ids = instance.astype(np.uint32)
    h = (ids * np.uint32(2654435761)) & np.uint32(0xFFFFFF)
    rgb = np.stack([(h >> 16) & 255, (h >> 8) & 255, h & 255], axis=-1).astype(np.uint8)
    rgb[ids == 0] = 0
    return rgb


def colorize_depth(depth: np.ndarray, near_m: float = 2.0, far_m: float = 150.0) -> np.ndarray:
    """Log-depth colour map (near = bright), black where there is no depth."""
    valid = depth > 0
    inv = np.zeros_like(depth, dtype=np.float32)
    inv[valid] = np.clip(1.0 - np.log(np.maximum(depth[valid], near_m) / near_m) / np.log(far_m / near_m),
                         0, 1)
    img = cv2.applyColorMap((inv * 255).astype(np.uint8), cv2.COLORMAP_MAGMA)[..., ::-1]
    img[~valid] = 0
    return img


def preview_row(frame: dict, scale: float = 0.5) -> np.ndarray:
    tiles = [frame["rgb"], colorize_depth(frame["depth"]), colorize_semantic(frame["semantic"]),
             colorize_instance(frame["instance"])]
    h, w = frame["rgb"].shape[:2]
    size = (max(1, int(w * scale)), max(1, int(h * scale)))
    return np.concatenate([cv2.resize(t, size, interpolation=cv2.INTER_AREA) for t in tiles], axis=1)


def mosaic(rows: list[np.ndarray]) -> np.ndarray:
    return np.concatenate(rows, axis=0)


def preview_indices(frames: int, count: int = 4) -> list[int]:
    return sorted(set(np.linspace(0, frames - 1, min(count, frames)).round().astype(int).tolist()))


def encode_png_rgb(img: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(img[..., ::-1]))
    if not ok:
        raise RuntimeError("PNG encoding failed for the preview")
    return buf.tobytes()
