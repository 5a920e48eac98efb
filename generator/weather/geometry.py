"""Camera geometry the effects share: ray lengths, ego motion from poses, the right view's depth,
and the seeded random streams of the effects (with the drop field's hash constants). Rotations: vo.se3."""
from __future__ import annotations

import zlib
from functools import lru_cache

import numpy as np

from scenes.rng import stream
from vo.se3 import so3_log_single


def K_matrix(camera: dict) -> np.ndarray:
    return np.array([[camera["fx"], 0, camera["cx"]], [0, camera["fy"], camera["cy"]], [0, 0, 1.0]])


@lru_cache(maxsize=8)
def _ray_norm(w: int, h: int, fx: float, fy: float, cx: float, cy: float) -> np.ndarray:
    u = (np.arange(w, dtype=np.float64) - cx) / fx
    v = (np.arange(h, dtype=np.float64) - cy) / fy
    n = np.sqrt(1.0 + u[None, :] ** 2 + v[:, None] ** 2).astype(np.float32)
    n.setflags(write=False)
    return n


def ray_norm(shape, K: np.ndarray) -> np.ndarray:
    """||K^-1 (u, v, 1)|| per pixel: range = z-depth * this."""
    h, w = shape[:2]
    return _ray_norm(int(w), int(h), float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2]))


@lru_cache(maxsize=8)
def _unit_rays(w, h, fx, fy, cx, cy):
    u = (np.arange(w, dtype=np.float64) - cx) / fx
    v = (np.arange(h, dtype=np.float64) - cy) / fy
    d = np.stack(np.broadcast_arrays(u[None, :], v[:, None], np.ones((h, w))), axis=-1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    d = d.astype(np.float32)
    d.setflags(write=False)
    return d


def unit_rays(shape, K: np.ndarray) -> np.ndarray:
    h, w = shape[:2]
    return _unit_rays(int(w), int(h), float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2]))


def range_m(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Distance along the viewing ray from z-depth; inf where depth is 0 (sky, beyond 256 m)."""
    r = depth.astype(np.float32) * ray_norm(depth.shape, K)
    r[depth <= 0] = np.inf
    return r


# -- ego motion ----------------------------------------------------------------------------------

def ego_velocity(poses: np.ndarray, k: int, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Linear (m/s) and angular (rad/s) velocity of camera k, in camera k's axes, by central
    differences of the poses (one-sided at the ends; zero for a single frame)."""
    n = len(poses)
    if n < 2:
        return np.zeros(3), np.zeros(3)
    a, b = max(k - 1, 0), min(k + 1, n - 1)
    dt = (b - a) / fps
    Ta = np.linalg.inv(poses[k]) @ poses[a]
    Tb = np.linalg.inv(poses[k]) @ poses[b]
    v = (Tb[:3, 3] - Ta[:3, 3]) / dt
    w = so3_log_single(Ta[:3, :3].T @ Tb[:3, :3]) / dt
    return v, w


# -- the right camera's view --------------------------------------------------------------------

_SKY_Q = 65535  # depth PNG steps (1/256 m); the last step (255.996 m) is read as sky, as beyond 256 m


def right_view(depth: np.ndarray, labels: np.ndarray | None, K: np.ndarray, baseline_m: float):
    """Depth (and uint8 labels) of the right camera, forward-warped from the left view (z-buffered: the
    nearest surface wins); holes (disocclusions, the strip the left camera does not see) take the farther
    of their row neighbours. Depth is handled in the 1/256 m steps of the depth PNG, so (depth, label)
    pack into one int32 key and a single minimum-scatter resolves visibility."""
    h, w = depth.shape
    q = np.rint(depth * np.float32(256.0)).astype(np.int32)
    q[(q <= 0) | (q > _SKY_Q)] = _SKY_Q
    key = q << 8
    if labels is not None:
        key |= labels.astype(np.int32) & 0xFF
    disp = np.float32(K[0, 0] * baseline_m * 256.0) / q.astype(np.float32)
    disp[q == _SKY_Q] = 0.0
    ur = np.rint(np.arange(w, dtype=np.float32)[None, :] - disp).astype(np.int32)
    ok = (ur >= 0) & (ur < w)
    flat = (np.arange(h, dtype=np.int32)[:, None] * w + ur)[ok]
    empty = np.iinfo(np.int32).max
    best = np.full(h * w, empty, np.int32)
    np.minimum.at(best, flat, key[ok])
    best = best.reshape(h, w)
    holes = best == empty
    if holes.any():
        cols = np.arange(w, dtype=np.int32)[None, :]
        left = np.maximum.accumulate(np.where(holes, np.int32(-1), cols), axis=1)
        right = np.minimum.accumulate(np.where(holes, np.int32(w), cols)[:, ::-1], axis=1)[:, ::-1]
        lv = np.where(left >= 0, np.take_along_axis(best, np.maximum(left, 0), axis=1), -1)
        rv = np.where(right < w, np.take_along_axis(best, np.minimum(right, w - 1), axis=1), -1)
        fill = np.maximum(lv, rv)                          # the farther neighbour (larger key)
        fill[fill < 0] = _SKY_Q << 8                       # an empty row: sky
        best = np.where(holes, fill, best)
    qd = best >> 8
    out = qd.astype(np.float32) * np.float32(1 / 256.0)
    out[qd >= _SKY_Q] = 0.0
    return out, (None if labels is None else (best & 0xFF).astype(labels.dtype))


# -- random numbers: (seed, effect, frame) keyed, never call-order dependent ---------------------

def effect_seed_sequence(seed: int, effect: str, *keys: int) -> np.random.SeedSequence:
    """A SeedSequence derived from the `weather` stream of `seed` (scenes.rng) for one effect and
    integer keys (frame index, camera index)."""
    base = stream(seed, "weather").bit_generator.seed_seq
    return np.random.SeedSequence(base.entropy, spawn_key=(zlib.crc32(effect.encode()), *map(int, keys)))


def effect_rng(seed: int, effect: str, *keys: int) -> np.random.Generator:
    return np.random.default_rng(effect_seed_sequence(seed, effect, *keys))


def effect_key(seed: int, effect: str) -> np.uint64:
    return effect_seed_sequence(seed, effect).generate_state(1, np.uint64)[0]


# splitmix64's constants (the finaliser's multipliers, the golden-ratio increment) for the rain drop
# field's cell hash, which generator/weather/kernels.py compiles (_mix64, _cell_hash, _u01).
_M1, _M2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
_GOLD = np.uint64(0x9E3779B97F4A7C15)
