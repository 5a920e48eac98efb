"""OpenCV's classical inpainting: Telea's fast marching and Navier-Stokes (cv2.inpaint)."""
from __future__ import annotations

import cv2
import numpy as np

from vo.inpaint.base import Frame, Inpainter


class _CV2Inpainter(Inpainter):
    flag = cv2.INPAINT_TELEA

    def __init__(self, radius: float = 3.0, **_):
        self.radius = float(radius)

    def _fill(self, holed: np.ndarray, mask: np.ndarray, frame: Frame):
        out = cv2.inpaint(holed, mask.astype(np.uint8) * 255, self.radius, self.flag)
        return out, np.zeros_like(mask)


class TeleaInpainter(_CV2Inpainter):
    name = "telea"
    flag = cv2.INPAINT_TELEA


class NSInpainter(_CV2Inpainter):
    name = "ns"
    flag = cv2.INPAINT_NS
