"""Night: lower scene irradiance, the ego car's low beams, and a camera sensor model.

Scene: the clean linear image is read as radiance under daylight (E_day = 10 000 lx). At night the ambient
irradiance is k E_day (k from the density), and each headlight adds I(angle) cos(i) / d^2 with a low-beam
pattern (peak 12 000 cd, 2 deg below the horizon, Gaussian widths 12 deg horizontal, 4 deg vertical).

Sensor: electrons e = Poisson(L Q) with L the linear value at the fixed exposure and Q = 10 000 e- for
a linear value of 1 (full well); read noise N(0, sigma_r^2), sigma_r = 3 e-; analog gain g = min(1/k, g_max)
(auto-exposure at a fixed exposure time); output g (e + read) / Q. So the variance of the output is
g^2 (L Q + sigma_r^2) / Q^2.
"""
from __future__ import annotations

import numpy as np

from generator.weather.geometry import unit_rays

E_DAY_LX = 10000.0
HEADLIGHT_CD = 12000.0
HEADLIGHT_SIGMA_H_DEG, HEADLIGHT_SIGMA_V_DEG, HEADLIGHT_TILT_DEG = 12.0, 4.0, 2.0
# lamps in the camera frame (x right, y down, z forward): camera on the roof front, lamps ahead and below
HEADLIGHTS_CAM = ((-0.75, 0.95, 1.2), (0.75, 0.95, 1.2))
FULL_WELL_E = 10000.0
READ_NOISE_E = 3.0


def headlight_irradiance(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Irradiance from both low beams, in units of E_day, on the surface each pixel sees (0 on sky).
    Surfaces are taken to face the lamp (cos = 1) except the road plane (normal = camera -y)."""
    d = unit_rays(depth.shape, K)
    valid = depth > 0
    r = depth.astype(np.float32) / np.maximum(d[..., 2], 1e-6)
    P = d * r[..., None]
    E = np.zeros(depth.shape, np.float32)
    sh, sv, tilt = (np.radians(x) for x in (HEADLIGHT_SIGMA_H_DEG, HEADLIGHT_SIGMA_V_DEG, HEADLIGHT_TILT_DEG))
    for lamp in HEADLIGHTS_CAM:
        L = P - np.asarray(lamp, np.float32)
        dist2 = np.maximum((L ** 2).sum(-1), 0.25)
        dist = np.sqrt(dist2)
        ah = np.arctan2(L[..., 0], np.maximum(L[..., 2], 1e-3))
        av = np.arctan2(L[..., 1], np.hypot(L[..., 0], L[..., 2])) - tilt  # y down: positive = below
        I = HEADLIGHT_CD * np.exp(-0.5 * ((ah / sh) ** 2 + (av / sv) ** 2))
        I[L[..., 2] <= 0] = 0.0
        # road-ish surfaces (below the lamp, nearly level with the road): cosine of incidence on the plane
        cos = np.where(P[..., 1] > 1.2, np.clip(L[..., 1] / dist, 0.0, 1.0), 1.0)
        E += (I * cos / dist2).astype(np.float32)
    E[~valid] = 0.0
    return E / np.float32(E_DAY_LX)


def scene(lin: np.ndarray, depth: np.ndarray, K: np.ndarray, k: float, headlights: bool = True) -> np.ndarray:
    scale = np.full(depth.shape, np.float32(k))
    if headlights:
        scale = scale + headlight_irradiance(depth, K)
    return lin * scale[..., None]


def gain_for(k: float, gain_max: float) -> float:
    return float(min(1.0 / max(k, 1e-12), gain_max))


def sensor(lin: np.ndarray, rng: np.random.Generator, gain: float, full_well_e: float = FULL_WELL_E,
           read_noise_e: float = READ_NOISE_E) -> np.ndarray:
    """Shot noise, read noise and gain; returns float32 linear (not clipped)."""
    mean_e = np.clip(lin, 0, None).astype(np.float64) * full_well_e
    e = rng.poisson(mean_e).astype(np.float64)
    e += rng.normal(0.0, read_noise_e, size=e.shape)
    return (gain * e / full_well_e).astype(np.float32)


def noise_variance(lin_value: float, gain: float, full_well_e: float = FULL_WELL_E,
                   read_noise_e: float = READ_NOISE_E) -> float:
    """The model's variance of sensor() output for a flat input `lin_value`."""
    return gain ** 2 * (lin_value * full_well_e + read_noise_e ** 2) / full_well_e ** 2
