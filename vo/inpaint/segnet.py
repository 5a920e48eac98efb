"""A small segmentation network for the dynamic classes (cars, pedestrians, cyclists), trained on
vogen's semantic labels, so the inpainting pipeline also runs on sequences without masks.

A three-level U-Net (16-32-64 channels, ~0.1 M parameters): image (BGR, [0, 1]) -> one logit per
pixel, "dynamic class" (Cityscapes trainIds 11-18)."""
from __future__ import annotations

import numpy as np
import torch

from vo.inpaint.ffc import load_checkpoint

SEG_KIND = "vogen-dynamic-segnet"
SEG_DEFAULT_CONFIG = {"width": 16, "channel_order": "bgr"}


def build_segnet(config: dict):
    nn = torch.nn

    def block(a, b):
        return nn.Sequential(nn.Conv2d(a, b, 3, padding=1, bias=False), nn.BatchNorm2d(b), nn.ReLU(True),
                             nn.Conv2d(b, b, 3, padding=1, bias=False), nn.BatchNorm2d(b), nn.ReLU(True))

    class SegNet(nn.Module):
        def __init__(self, width=16, **_):
            super().__init__()
            w = width
            self.e1, self.e2, self.e3 = block(3, w), block(w, 2 * w), block(2 * w, 4 * w)
            self.d2, self.d1 = block(6 * w, 2 * w), block(3 * w, w)
            self.head = nn.Conv2d(w, 1, 1)
            self.pool = nn.MaxPool2d(2)

        def forward(self, x):
            h, wd = x.shape[-2:]
            ph, pw = (-h) % 4, (-wd) % 4
            if ph or pw:
                x = nn.functional.pad(x, (0, pw, 0, ph), mode="replicate")
            a = self.e1(x)
            b = self.e2(self.pool(a))
            c = self.e3(self.pool(b))
            up = lambda t, ref: nn.functional.interpolate(t, size=ref.shape[-2:], mode="bilinear", align_corners=False)
            b2 = self.d2(torch.cat([up(c, b), b], 1))
            a2 = self.d1(torch.cat([up(b2, a), a], 1))
            return self.head(a2)[..., :h, :wd]

    return SegNet(**config)


def load_segnet(path):
    model, _ = load_checkpoint(path, kind=SEG_KIND, build=build_segnet)
    return model


def predict_mask(model, image_u8: np.ndarray, threshold: float = 0.5) -> np.ndarray:
    with torch.no_grad():
        x = torch.from_numpy(np.ascontiguousarray(image_u8)).permute(2, 0, 1)[None].float() / 255.0
        p = torch.sigmoid(model(x))[0, 0].numpy()
    return p > threshold
