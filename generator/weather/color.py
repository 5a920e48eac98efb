"""sRGB <-> linear light.

colour-science is the reference (IEC 61966-2-1 via `colour.cctf_decoding/encoding`); the fast path is a
256-entry decode table and an exact table-plus-threshold encoder. `tests/test_weather_color.py` checks that
both agree with colour-science.
"""
from __future__ import annotations

import cv2
import numpy as np

from generator.weather.workspace import scratch


def decode_reference(u8: np.ndarray) -> np.ndarray:
    """uint8 sRGB -> float64 linear, with colour-science (slow; the reference)."""
    import colour  # not at the top: colour-science takes ~2 s to import and only the references use it

    return np.asarray(colour.cctf_decoding(np.asarray(u8, np.float64) / 255.0, function="sRGB"))


def encode_reference(lin: np.ndarray) -> np.ndarray:
    """float linear -> uint8 sRGB (round to nearest), with colour-science (slow; the reference)."""
    import colour  # not at the top: see decode_reference

    v = np.asarray(colour.cctf_encoding(np.clip(np.asarray(lin, np.float64), 0, 1), function="sRGB"))
    return np.rint(v * 255.0).astype(np.uint8)


def _eotf(v: np.ndarray) -> np.ndarray:  # encoded [0, 1] -> linear, float64 (same formula as colour)
    v = np.asarray(v, np.float64)
    return np.where(v <= 0.040449936, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def _build_tables():
    decode = _eotf(np.arange(256) / 255.0).astype(np.float32)
    # Decision boundaries in linear light: code k+1 starts where 255 * encode(x) = k + 0.5.
    bounds = _eotf((np.arange(255) + 0.5) / 255.0)
    # Encoder: an 8-bit index g = round(255 sqrt(x)) splits [0, 1] into 256 bins; each bin (widened by
    # 1e-5 against rounding) holds at most two boundaries, so code(x) = base[g] + (x >= t1[g]) + (x >= t2[g])
    # is exact: the number of boundaries at or below x.
    g = np.arange(256)
    lo = (np.clip(g - 0.5, 0, None) / 255.0) ** 2 * (1 - 1e-5)
    hi = ((g + 0.5) / 255.0) ** 2 * (1 + 1e-5) + 1e-12
    base = np.searchsorted(bounds, lo, side="right").astype(np.uint8)
    thr = np.full((256, 2), np.inf)
    for i in range(256):
        inside = bounds[(bounds > lo[i]) & (bounds < hi[i])]
        assert len(inside) <= 2
        thr[i, : len(inside)] = inside
    return decode, base, thr[:, 0].astype(np.float32), thr[:, 1].astype(np.float32)


DECODE_LUT, _ENC_BASE, _ENC_T1, _ENC_T2 = _build_tables()


def _build_bit_tables(shift: int = 13):
    """The same exact encoder indexed by a float32's bits (for the compiled kernels: no square root,
    two lookups): bits >> 13 keeps the exponent and 10 mantissa bits, bins 0.1 % wide in relative
    terms, narrower than the spacing of the 255 (float32) code boundaries, so each bin holds at most
    one: code(x) = tab[i] + (x >= thr[i]), i = clamp((bits >> 13) - lo, 0, n - 1). Bin 0 gathers every
    x < 2^-14 (code 0: the first boundary is 1.5e-4) and negatives; the last bin starts at 1.0 (255).
    NaN is not handled (the kernels never produce it)."""
    b32 = np.unique(np.concatenate([_ENC_T1[np.isfinite(_ENC_T1)], _ENC_T2[np.isfinite(_ENC_T2)]]))
    lo = int(np.array([2.0 ** -14], np.float32).view(np.int32)[0]) >> shift
    hi = int(np.array([1.0], np.float32).view(np.int32)[0]) >> shift
    n = hi - lo + 1
    first = ((np.arange(n) + lo) << shift).astype(np.int32).view(np.float32)
    last = (((np.arange(n) + lo + 1) << shift) - 1).astype(np.int32).view(np.float32)
    below = np.searchsorted(b32, first, side="right")
    inside = np.searchsorted(b32, last, side="right") - below
    assert inside.max() <= 1 and b32[0] > 2.0 ** -14
    tab = below.astype(np.uint8)
    tab[0] = 0
    thr = np.full(n, np.float32(3e38), np.float32)
    thr[inside == 1] = b32[below[inside == 1]]
    return tab, thr, lo, n


ENC_BIT_TAB, ENC_BIT_THR, ENC_BIT_LO, ENC_BIT_N = _build_bit_tables()


def decode(u8: np.ndarray, ws=None) -> np.ndarray:
    """uint8 sRGB (any shape) -> float32 linear [0, 1] through the 256-entry table."""
    u8 = np.ascontiguousarray(u8, dtype=np.uint8)
    if u8.ndim == 3 and u8.shape[2] in (1, 3, 4) and u8.shape[0] * u8.shape[1] > 0:
        return cv2.LUT(u8, DECODE_LUT, dst=scratch(ws, "decode", u8.shape))
    return DECODE_LUT[u8]


def encode(lin: np.ndarray, ws=None) -> np.ndarray:
    """float linear -> uint8 sRGB, rounded to the nearest code exactly as `encode_reference`
    (clipped to [0, 1]; NaN -> 0), with OpenCV table lookups (no power function per pixel).
    The result is always a new array (`ws` only holds the intermediates)."""
    x = np.ascontiguousarray(lin, dtype=np.float32)
    shape = x.shape
    x = x.reshape(shape[0], -1) if x.ndim >= 2 else x.reshape(1, -1)
    s2 = x.shape
    x = cv2.threshold(x, 0.0, 0.0, cv2.THRESH_TOZERO, dst=scratch(ws, "enc_x", s2))[1]  # negatives, NaN -> 0
    # above 1: g saturates at 255, whose base is 255 with no threshold left, so no clip is needed
    y = cv2.sqrt(x, dst=scratch(ws, "enc_y", s2))
    g = cv2.convertScaleAbs(y, dst=scratch(ws, "enc_g", s2, np.uint8), alpha=255.0)  # round(255 sqrt(x))
    code = cv2.LUT(g, _ENC_BASE)
    # compare() gives 255 for true; in uint8 arithmetic, subtracting 255 adds 1
    m = scratch(ws, "enc_m", s2, np.uint8)
    for table in (_ENC_T1, _ENC_T2):
        thr = cv2.LUT(g, table, dst=y)          # y is free again: reuse it for the thresholds
        np.subtract(code, cv2.compare(x, thr, cv2.CMP_GE, dst=m), out=code)
    return code.reshape(shape)


def luminance(lin_rgb) -> float:
    """Relative luminance Y of linear sRGB / Rec. 709 primaries."""
    r, g, b = (float(c) for c in np.asarray(lin_rgb, np.float64).reshape(3))
    return 0.2126 * r + 0.7152 * g + 0.0722 * b
