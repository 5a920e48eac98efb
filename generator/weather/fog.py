"""Koschmieder fog in linear light: I = J t + A (1 - t), t = exp(-tau), tau = integral of beta along
the viewing ray (range r from z-depth and K, not z). Sky / no-depth pixels are infinitely far."""
from __future__ import annotations

import cv2
import numpy as np

from generator.weather.geometry import range_m, ray_norm, unit_rays
from generator.weather.workspace import scratch


def optical_depth(depth: np.ndarray, K: np.ndarray, beta_per_m: float, height_falloff: float = 0.0,
                  camera_height_m: float = 1.65, up_cam=(0.0, -1.0, 0.0)) -> np.ndarray:
    """tau per pixel (float32; inf through infinite homogeneous fog).

    Homogeneous: tau = beta r. Height fog (falloff k > 0): beta(h) = beta exp(-k h) with h the height above
    the road, so along a ray from the camera (height hc) with upward direction cosine mu,
    tau = beta exp(-k hc) r (1 - exp(-k r mu)) / (k r mu); upward sky rays get beta exp(-k hc) / (k mu).
    """
    r = range_m(depth, K)
    if beta_per_m <= 0:
        return np.zeros(depth.shape, np.float32)
    if height_falloff <= 0:
        return (np.float32(beta_per_m) * r).astype(np.float32)
    k = float(height_falloff)
    mu = unit_rays(depth.shape, K) @ np.asarray(up_cam, np.float32)  # upward component of each ray
    b0 = beta_per_m * np.exp(-k * camera_height_m)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        x = k * r * mu
        small = np.abs(x) < 1e-4
        factor = np.where(small, 1.0 - x / 2.0, -np.expm1(-x) / np.where(small, 1.0, x))
        tau = b0 * r * factor
        sky = ~np.isfinite(r)
        tau = np.where(sky, np.where(mu > 1e-6, b0 / (k * np.maximum(mu, 1e-6)), np.inf), tau)
    return tau.astype(np.float32)


def transmittance_homogeneous(depth: np.ndarray, K: np.ndarray, beta_per_m: float, ws=None) -> np.ndarray:
    """exp(-beta r) per pixel, 0 where there is no depth (the fast path of optical_depth + transmittance)."""
    d = np.ascontiguousarray(depth, np.float32)
    t = scratch(ws, "t", d.shape)
    t = cv2.multiply(d, ray_norm(d.shape, K), dst=t, scale=-float(beta_per_m))
    t = cv2.exp(t, dst=t)
    np.copyto(t, np.float32(0), where=d <= 0)
    return t


def transmittance(tau: np.ndarray) -> np.ndarray:
    t = cv2.exp(-np.ascontiguousarray(tau, np.float32)) if np.isfinite(tau).all() else np.exp(-tau)
    return t.astype(np.float32, copy=False)


def composite(lin: np.ndarray, t: np.ndarray, airlight, ws=None) -> np.ndarray:
    """J t + A (1 - t) = A + (J - A) t, per channel, float32."""
    A = tuple(float(a) for a in np.asarray(airlight, np.float64).reshape(3)) + (0.0,)
    lin = np.ascontiguousarray(lin, np.float32)
    t3 = cv2.merge([np.ascontiguousarray(t, np.float32)] * 3, dst=scratch(ws, "t3", lin.shape))
    out = cv2.subtract(lin, A, dst=scratch(ws, "comp", lin.shape))
    cv2.multiply(out, t3, dst=out)
    return cv2.add(out, A, dst=out)
