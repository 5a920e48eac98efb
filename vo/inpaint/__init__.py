"""Dynamic-object inpainting for VO: masks, inpainters behind one interface, metrics, training.

    from vo.inpaint import Frame, get_inpainter
    inp = get_inpainter("reproject+ffc", ckpt="runs/ffc/best.pt")
    out = inp(Frame(image, mask, depth, pose, K)).image

Methods: telea, ns (OpenCV), reproject (DynaSLAM-style, previous frames + depth + poses),
ffc (LaMa-style network), reproject+ffc, reproject+telea.  See vo/inpaint/base.py for conventions.
Never imports the renderer.
"""
from vo.inpaint.base import METHODS, Frame, InpaintError, Inpainter, InpaintResult, get_inpainter

__all__ = ["METHODS", "Frame", "InpaintError", "Inpainter", "InpaintResult", "get_inpainter"]
