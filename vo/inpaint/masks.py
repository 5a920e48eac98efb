"""Masks: random training masks (LaMa-style strokes and boxes), synthetic moving actors for
evaluation on clean renders, dilation, and the mask sources a sequence can take its masks from."""
from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from vo.inpaint.base import InpaintError

DYNAMIC_TRAIN_IDS = (11, 12, 13, 14, 15, 16, 17, 18)   # person, rider, car, truck, bus, train, motorcycle, bicycle


def dilate(mask: np.ndarray, px: int) -> np.ndarray:
    if px <= 0:
        return mask.astype(bool)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * px + 1, 2 * px + 1))
    return cv2.dilate(mask.astype(np.uint8), k) > 0


def irregular_mask(h: int, w: int, rng: np.random.Generator, min_times=1, max_times=5, max_width=None,
                   max_len=None, max_angle=4, max_vertex=5) -> np.ndarray:
    """Random brush strokes of connected segments (widths and lengths scale with the image)."""
    s = min(h, w) / 256.0
    max_width = max_width if max_width is not None else max(4, int(40 * s))
    max_len = max_len if max_len is not None else max(8, int(120 * s))
    m = np.zeros((h, w), np.uint8)
    for _ in range(int(rng.integers(min_times, max_times + 1))):
        x, y = int(rng.integers(0, w)), int(rng.integers(0, h))
        for j in range(int(rng.integers(1, max_vertex + 1))):
            angle = 0.01 + rng.uniform(0, max_angle)
            if j % 2 == 0:
                angle = 2 * np.pi - angle
            length = 4 + rng.uniform(0, max_len)
            bw = int(2 + rng.integers(0, max_width))
            x2 = int(np.clip(x + length * np.sin(angle), 0, w - 1))
            y2 = int(np.clip(y + length * np.cos(angle), 0, h - 1))
            cv2.line(m, (x, y), (x2, y2), 1, bw)
            x, y = x2, y2
    return m > 0


def box_mask(h: int, w: int, rng: np.random.Generator, min_times=1, max_times=3, min_frac=0.08,
             max_frac=0.4) -> np.ndarray:
    m = np.zeros((h, w), bool)
    for _ in range(int(rng.integers(min_times, max_times + 1))):
        bh = int(rng.uniform(min_frac, max_frac) * h) + 1
        bw = int(rng.uniform(min_frac, max_frac) * w) + 1
        y, x = int(rng.integers(0, max(h - bh, 1))), int(rng.integers(0, max(w - bw, 1)))
        m[y:y + bh, x:x + bw] = True
    return m


def training_mask(h: int, w: int, rng: np.random.Generator, max_area=0.5) -> np.ndarray:
    """LaMa-style mixture: strokes, boxes or both; never more than `max_area` of the image."""
    for _ in range(10):
        kind = rng.integers(0, 3)
        m = np.zeros((h, w), bool)
        if kind in (0, 2):
            m |= irregular_mask(h, w, rng)
        if kind in (1, 2):
            m |= box_mask(h, w, rng, max_times=2)
        if 0.01 < m.mean() <= max_area:
            return m
    return m


def _actor_shape(h: int, w: int, kind: int) -> np.ndarray:
    """A silhouette (car, van, pedestrian, cyclist) in an (h, w) box."""
    m = np.zeros((h, w), np.uint8)
    if kind in (0, 1):                                     # car / van: body + cabin + wheels
        cabin = 0.45 if kind == 0 else 0.75
        y_body = int(h * 0.45)
        cv2.rectangle(m, (0, y_body), (w - 1, int(h * 0.88)), 1, -1)
        cv2.rectangle(m, (int(w * (0.5 - cabin / 2)), 0), (int(w * (0.5 + cabin / 2)), y_body), 1, -1)
        r = max(1, int(h * 0.14))
        for cx in (int(w * 0.2), int(w * 0.8)):
            cv2.circle(m, (cx, h - r - 1), r, 1, -1)
    else:                                                  # pedestrian / cyclist: head, torso, legs
        cv2.circle(m, (w // 2, max(1, h // 10)), max(1, h // 10), 1, -1)
        cv2.rectangle(m, (int(w * 0.25), h // 5), (int(w * 0.75), int(h * 0.6)), 1, -1)
        if kind == 2:
            cv2.rectangle(m, (int(w * 0.3), int(h * 0.6)), (int(w * 0.48), h - 1), 1, -1)
            cv2.rectangle(m, (int(w * 0.52), int(h * 0.6)), (int(w * 0.7), h - 1), 1, -1)
        else:
            r = max(1, int(h * 0.2))
            cv2.circle(m, (r, h - r - 1), r, 1, max(1, r // 3))
            cv2.circle(m, (w - r - 1, h - r - 1), r, 1, max(1, r // 3))
    return m > 0


def moving_actor_masks(n_frames: int, h: int, w: int, seed: int, n_actors: int = 3,
                       follow_share: float = 0.34) -> tuple[np.ndarray, np.ndarray]:
    """Synthetic dynamic actors for clean renders, where image_2 is the true background.

    Returns (masks (N, H, W) bool, paint (N, H, W, 3) uint8): each actor is a silhouette with its own
    texture moving across the frame (crossing traffic, pedestrians); a share `follow_share` of them
    keep their place in the image (a car driving ahead at our speed: its background is never seen).
    `paint` is the actor's colour, to composite over the clean image (image * ~mask + paint * mask)."""
    rng = np.random.default_rng(seed)
    masks = np.zeros((n_frames, h, w), bool)
    paint = np.zeros((n_frames, h, w, 3), np.uint8)
    for a in range(n_actors):
        kind = int(rng.integers(0, 4))
        scale = rng.uniform(0.25, 0.45) * h
        bh = int(scale if kind < 2 else scale * 1.3)
        bw = int(scale * rng.uniform(1.6, 2.2)) if kind < 2 else int(scale * (0.45 if kind == 2 else 0.9))
        bh, bw = max(bh, 4), max(bw, 3)
        shape = _actor_shape(bh, bw, kind)
        base = rng.integers(30, 226, 3)
        tex = np.clip(base + rng.normal(0, 25, (bh, bw, 3)), 0, 255).astype(np.uint8)
        tex = cv2.GaussianBlur(tex, (3, 3), 0)
        y = int(rng.uniform(0.45, 0.85) * h) - bh        # stands on the lower half
        follow = rng.uniform() < follow_share
        x0 = rng.uniform(0, w - bw)
        vx = 0.0 if follow else rng.choice([-1, 1]) * rng.uniform(0.01, 0.025) * w
        for i in range(n_frames):
            x = int(round(x0 + vx * i + (rng.normal(0, 0.3) if follow else 0.0)))
            if vx != 0:                                   # wrap around, so actors stay in view
                x = int((x + bw) % (w + bw)) - bw
            ys, xs = max(y, 0), max(x, 0)
            ye, xe = min(y + bh, h), min(x + bw, w)
            if ye <= ys or xe <= xs:
                continue
            sub = shape[ys - y:ye - y, xs - x:xe - x]
            masks[i, ys:ye, xs:xe] |= sub
            paint[i, ys:ye, xs:xe][sub] = tex[ys - y:ye - y, xs - x:xe - x][sub]
    return masks, paint


# ---------------------------------------------------------------- mask sources
class MaskSource:
    """Where the masks of a sequence come from: frame index (and image) -> (H, W) bool."""

    name = "base"

    def __call__(self, index: int, image: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class FolderMaskSource(MaskSource):
    """A folder of PNG masks (vogen's mask_2: 255 = dynamic actor); non-zero = hole."""

    name = "gt"

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise InpaintError(f"no mask folder {self.folder} (render with moving actors, or pick "
                               f"--mask-source semantic or segnet)")

    def __call__(self, index, image):
        p = self.folder / f"{index:06d}.png"
        m = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
        if m is None:
            raise InpaintError(f"{p}: missing or unreadable mask")
        if m.ndim == 3:
            m = m.max(axis=2)
        return m > 0


class SemanticMaskSource(MaskSource):
    """Dynamic classes of a semantic label folder (Cityscapes trainIds)."""

    name = "semantic"

    def __init__(self, folder: str | Path, classes=DYNAMIC_TRAIN_IDS):
        self.folder = Path(folder)
        self.classes = np.array(classes, np.uint8)
        if not self.folder.is_dir():
            raise InpaintError(f"no semantic folder {self.folder}")

    def __call__(self, index, image):
        p = self.folder / f"{index:06d}.png"
        s = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
        if s is None:
            raise InpaintError(f"{p}: missing or unreadable label image")
        return np.isin(s, self.classes)


class SegNetMaskSource(MaskSource):
    """The small segmentation network (vo.inpaint.segnet) for sequences without labels."""

    name = "segnet"

    def __init__(self, ckpt: str | Path, threshold: float = 0.85):
        # not at the top: the network needs torch (the optional `vo` extra), which the other mask
        # sources, the pipeline and training masks never load
        from vo.inpaint.segnet import load_segnet, predict_mask

        self.model = load_segnet(ckpt)
        self._predict = predict_mask
        self.threshold = float(threshold)

    def __call__(self, index, image):
        return self._predict(self.model, image, self.threshold)
