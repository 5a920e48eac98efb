"""Compiled per-pixel kernels for the rain path (numba).

Why numba: rain touches every pixel with several effects at once (wet road, extinction, streaks,
sRGB encoding). As a chain of whole-frame NumPy/OpenCV passes that is ~15 passes over 5 MB float
buffers, dominated by memory traffic; one fused loop reads each input once and writes uint8 out.
The arithmetic is the same as the pass-by-pass path (`rain.py`, `fog.py`, `color.py`): the decode
table, Koschmieder transmittance (tabulated in range, linearly interpolated: relative error below
1e-5 at the densest fog), Garg-Nayar streak blending and the exact table-plus-threshold encoder.

Determinism: every output pixel is computed independently (rows split over threads), and the
splat is a sequential loop in a fixed order, so results do not depend on the thread count.
`cache=True` keeps the compiled code beside this file (first use compiles in a few seconds).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from generator.weather.geometry import _GOLD, _M1, _M2  # one definition of the hash constants

T_STEP_M = 1.0 / 32.0       # transmittance table step in range (m)


def transmittance_table(beta_per_m: float, r_max_m: float) -> np.ndarray:
    """t(r) = exp(-beta r) at r = k * T_STEP_M, k = 0..n (float32)."""
    n = int(np.ceil(r_max_m / T_STEP_M)) + 2
    return np.exp(-beta_per_m * T_STEP_M * np.arange(n)).astype(np.float32)


@njit(parallel=True, cache=True, nogil=True, boundscheck=False)
def rain_composite(rgb, depth, kfac, ttab, sky_t, tmap, use_tmap, full, half, pad, use_cov, A, E, semantic,
                   use_wet, wet, F, refl, refl_row0, mirror_src, dec, enc_tab, enc_thr, enc_lo, enc_n):
    """One weathered frame, uint8 (H, W, 3), from the clean uint8 frame.

    Per pixel, in linear light: J = dec[rgb]; on road/sidewalk (semantic 0/1) with use_wet,
    J <- J (1 - 0.4 W) + W F R (R: the blurred mirrored scene, rows refl_row0.. of `refl`, the
    airlight where mirror_src < 0); t = tmap (use_tmap) or the table of exp(-beta r) at
    r = depth * kfac (sky_t where depth <= 0: 0 through any fog or rain); C = the streak coverage (use_cov, else 0): the
    full-resolution layer plus 1/4 of the half-resolution one, bilinearly upsampled (as
    cv2.resize INTER_LINEAR), both padded by `pad` (splat_streaks), clipped to 1; then
    I = J t (1 - C) + A (1 - C - t (1 - C)) + E C, encoded to sRGB exactly (color.ENC_BIT_*).
    Each row runs in three simple loops (weights, radiance, encoding) that the compiler vectorises."""
    h, w = depth.shape
    out = np.empty((h, 3 * w), np.uint8)
    rgbf = rgb.reshape(h, 3 * w)
    inv_step = np.float32(1.0 / T_STEP_M)
    nt = ttab.shape[0] - 2
    dry = np.float32(1.0 - 0.4 * wet)
    wf = np.float32(wet)
    one = np.float32(1.0)
    zero = np.float32(0.0)
    A0, A1, A2 = A[0], A[1], A[2]
    E0, E1, E2 = E[0], E[1], E[2]
    for i in prange(h):
        a = np.empty(w, np.float32)
        b = np.empty(w, np.float32)
        c = np.empty(w, np.float32)
        x = np.empty(3 * w, np.float32)
        # 1. extinction and streak weights
        m0 = (i >> 1) + pad                       # half-resolution rows of the upsampling
        m1 = m0 - 1 if (i & 1) == 0 else m0 + 1
        for j in range(w):
            if use_tmap:
                t = tmap[i, j]
            else:
                z = depth[i, j]
                r = z * kfac[i, j] * inv_step
                k = min(np.int32(r), nt)
                t0 = ttab[k]
                t = t0 + (ttab[k + 1] - t0) * (r - np.float32(k))
                t = t if z > zero else sky_t
            cj = zero
            if use_cov:
                n0 = (j >> 1) + pad
                n1 = n0 - 1 if (j & 1) == 0 else n0 + 1
                up = (np.float32(0.75) * (np.float32(0.75) * half[m0, n0] + np.float32(0.25) * half[m0, n1])
                      + np.float32(0.25) * (np.float32(0.75) * half[m1, n0] + np.float32(0.25) * half[m1, n1]))
                cj = min(full[i + pad, j + pad] + np.float32(0.25) * up, one)
            a[j] = t * (one - cj)
            b[j] = one - cj - a[j]
            c[j] = cj
        # 2. radiance (the wet road first)
        for j in range(w):
            x[3 * j] = dec[rgbf[i, 3 * j]]
            x[3 * j + 1] = dec[rgbf[i, 3 * j + 1]]
            x[3 * j + 2] = dec[rgbf[i, 3 * j + 2]]
        src = mirror_src[i]
        if use_wet and src >= 0:
            for j in range(w):
                if semantic[i, j] <= 1:
                    fr = wf * F[i, j]
                    for ch in range(3):
                        x[3 * j + ch] = x[3 * j + ch] * dry + fr * refl[src - refl_row0, j, ch]
        elif use_wet:                  # the mirror leaves the image: it sees the airlight
            for j in range(w):
                if semantic[i, j] <= 1:
                    fr = wf * F[i, j]
                    x[3 * j] = x[3 * j] * dry + fr * A0
                    x[3 * j + 1] = x[3 * j + 1] * dry + fr * A1
                    x[3 * j + 2] = x[3 * j + 2] * dry + fr * A2
        for j in range(w):
            aj, bj, cj = a[j], b[j], c[j]
            x[3 * j] = x[3 * j] * aj + A0 * bj + E0 * cj
            x[3 * j + 1] = x[3 * j + 1] * aj + A1 * bj + E1 * cj
            x[3 * j + 2] = x[3 * j + 2] * aj + A2 * bj + E2 * cj
        # 3. exact sRGB encoding from the float's bits
        xi = x.view(np.int32)
        for m in range(3 * w):
            idx = min(max((xi[m] >> 13) - enc_lo, 0), enc_n - 1)
            out[i, m] = enc_tab[idx] + np.uint8(x[m] >= enc_thr[idx])
    return out.reshape(h, w, 3)


@njit(cache=True, nogil=True)
def frame_stats(rgb, depth, kfac, ttab, sky_t, tmap, use_tmap, A, semantic, use_wet, dec, step):
    """(mean of the extinguished frame over every `step`-th row and column (linear, per channel),
    first and last+1 row holding road or sidewalk (semantic 0/1; (0, 0) without))."""
    h, w = depth.shape
    inv_step = np.float32(1.0 / T_STEP_M)
    nt = ttab.shape[0] - 2
    s0 = s1 = s2 = 0.0
    n = 0
    for i in range(0, h, step):
        for j in range(0, w, step):
            if use_tmap:
                t = np.float64(tmap[i, j])
            else:
                z = depth[i, j]
                if z <= 0:
                    t = np.float64(sky_t)
                else:
                    r = z * kfac[i, j] * inv_step
                    k = min(np.int32(r), nt)
                    t = np.float64(ttab[k] + (ttab[k + 1] - ttab[k]) * (r - np.float32(k)))
            s0 += A[0] + (dec[rgb[i, j, 0]] - A[0]) * t
            s1 += A[1] + (dec[rgb[i, j, 1]] - A[1]) * t
            s2 += A[2] + (dec[rgb[i, j, 2]] - A[2]) * t
            n += 1
    r0, r1 = 0, 0
    if use_wet:
        r0 = h
        for i in range(h):
            for j in range(w):
                if semantic[i, j] <= 1:
                    if r0 == h:
                        r0 = i
                    r1 = i + 1
                    break
        if r0 == h:
            r0 = 0
    return s0 / n, s1 / n, s2 / n, r0, r1


@njit(cache=True, nogil=True)
def reflection_source(rgb, semantic, r0, r1, sky_label, A, dec):
    """Rows r0..r1 of the scene in linear light with sky pixels replaced by the airlight (float32)."""
    w = rgb.shape[1]
    out = np.empty((r1 - r0, w, 3), np.float32)
    for i in range(r1 - r0):
        for j in range(w):
            if semantic[r0 + i, j] == sky_label:
                for ch in range(3):
                    out[i, j, ch] = A[ch]
            else:
                for ch in range(3):
                    out[i, j, ch] = dec[rgb[r0 + i, j, ch]]
    return out


@njit(cache=True, nogil=True)
def _class_of(we, edges):
    k = 0
    while k < edges.shape[0] and we >= edges[k]:
        k += 1
    return k


def gaussian_taps(sigmas_px, radius: int) -> np.ndarray:
    """(len(sigmas), 2 radius + 1) discrete Gaussians, each normalised to 1 and cut at 3 sigma
    (sigma 0: a single tap)."""
    out = np.zeros((len(sigmas_px), 2 * radius + 1), np.float64)
    d = np.arange(-radius, radius + 1)
    for k, s in enumerate(sigmas_px):
        if s <= 0:
            out[k, radius] = 1.0
            continue
        r = min(int(np.ceil(3 * s)), radius)
        g = np.where(np.abs(d) <= r, np.exp(-0.5 * (d / s) ** 2), 0.0)
        out[k] = g / g.sum()
    return out.astype(np.float32)


@njit(cache=True, nogil=True)
def splat_streaks(X, V, D, R, cam, vc, wc, fx, fy, cx, cy, exposure_s, coc_px_m, z_min, w_min, depth, edges,
                  sigmas, taps, radii, n_full, full, half, pad):
    """Sample each kept drop's path over the exposure and splat its image area, blurred to its disc.

    X, V: drop positions at t (m) and velocities (m/s) in the field's frame; R, cam: the camera's
    rotation and centre in that frame; vc, wc: its linear (m/s) and angular (rad/s) velocity in its
    own axes; D: diameters (mm). A drop is drawn when it is in front (z > z_min), wide enough
    (f D / z >= w_min px) and its streak can reach the image.
    Samples are 1 px apart along the streak (wider for discs that are blurred anyway:
    1.3 sigma of the drop's class), at most 400 per drop; a sample behind the scene
    (depth nearer, 0 = sky never occludes) is dropped. Each sample's area goes to its four
    bilinear neighbours convolved with its width class's Gaussian (`taps`: one row per class, at
    the class's resolution, nonzero within `radii[k]` of the centre), which equals splatting then
    blurring each class layer, without
    the whole-frame blurs. Classes < n_full go to `full`, the wider ones to `half` (half
    resolution; the caller upsamples it). Both are padded by `pad` >= the taps' radius + 1."""
    h, w = depth.shape
    f32 = np.float32
    rad = (taps.shape[1] - 1) // 2
    a0w, a1w, a2w = f32(wc[0]), f32(wc[1]), f32(wc[2])
    rot = a0w != 0 or a1w != 0 or a2w != 0
    wnorm = np.sqrt(a0w * a0w + a1w * a1w + a2w * a2w)
    wx = np.zeros(2 * rad + 2, np.float32)
    wy = np.zeros(2 * rad + 2, np.float32)
    for d in range(X.shape[0]):
        # camera coordinates at t (float64 as the field, then float32 for the samples)
        e0, e1, e2 = X[d, 0] - cam[0], X[d, 1] - cam[1], X[d, 2] - cam[2]
        xc = e0 * R[0, 0] + e1 * R[1, 0] + e2 * R[2, 0]
        yc = e0 * R[0, 1] + e1 * R[1, 1] + e2 * R[2, 1]
        zc = e0 * R[0, 2] + e1 * R[1, 2] + e2 * R[2, 2]
        if not (zc > z_min):
            continue
        wpx64 = fx * D[d] * 1e-3 / zc
        if wpx64 < w_min * 0.999:
            continue
        vxc = V[d, 0] * R[0, 0] + V[d, 1] * R[1, 0] + V[d, 2] * R[2, 0] - vc[0]
        vyc = V[d, 0] * R[0, 1] + V[d, 1] * R[1, 1] + V[d, 2] * R[2, 1] - vc[1]
        vzc = V[d, 0] * R[0, 2] + V[d, 1] * R[1, 2] + V[d, 2] * R[2, 2] - vc[2]
        weff64 = np.sqrt(wpx64 * wpx64 + (coc_px_m / zc) ** 2)
        speed64 = (np.sqrt(vxc * vxc + vyc * vyc + vzc * vzc)
                   + np.float64(wnorm) * np.sqrt(xc * xc + yc * yc + zc * zc))
        lpx64 = fx * speed64 * exposure_s / zc
        m = lpx64 + 2 + weff64
        u00 = fx * xc / zc + cx
        v00 = fy * yc / zc + cy
        if not (u00 > -m and u00 < w + m and v00 > -m and v00 < h + m):
            continue
        x0, y0, z0 = f32(xc), f32(yc), f32(zc)
        vx, vy, vz = f32(vxc), f32(vyc), f32(vzc)
        weff = f32(weff64)
        lpx = f32(lpx64)
        spacing = max(f32(1.0), f32(1.3) * sigmas[_class_of(weff, edges)])
        ns = int(np.ceil(lpx / spacing)) + 1
        ns = min(max(ns, 2), 400)
        for s in range(ns):
            tau = f32(exposure_s) * ((f32(s) + f32(0.5)) / f32(ns) - f32(0.5))
            px = x0 + vx * tau
            py = y0 + vy * tau
            pz = z0 + vz * tau
            if rot:
                b0, b1, b2 = a0w * tau, a1w * tau, a2w * tau
                px, py, pz = px - (b1 * pz - b2 * py), py - (b2 * px - b0 * pz), pz - (b0 * py - b1 * px)
            if not (pz > f32(z_min)):
                continue
            inv = f32(1.0) / pz
            u = f32(fx) * px * inv + f32(cx)
            v = f32(fy) * py * inv + f32(cy)
            if not (u > -1 and u < w and v > -1 and v < h):
                continue
            ui = min(max(int(np.rint(u)), 0), w - 1)
            vi = min(max(int(np.rint(v)), 0), h - 1)
            sz = depth[vi, ui]
            if sz > 0 and pz >= sz:
                continue
            wd = f32(fx * 1e-3) * f32(D[d]) * inv
            area = f32(np.pi / 4) * wd * wd / f32(ns)
            we = np.sqrt(wd * wd + (f32(coc_px_m) * inv) ** 2)
            k = _class_of(we, edges)
            if k >= n_full:            # half resolution: pixel centre i at full-resolution 2 i + 0.5
                u = (u + f32(0.5)) * f32(0.5) - f32(0.5)
                v = (v + f32(0.5)) * f32(0.5) - f32(0.5)
            u0 = int(np.floor(u))
            v0 = int(np.floor(v))
            fu = u - f32(u0)
            fv = v - f32(v0)
            # separable footprint: (bilinear tent at the sample) * Gaussian, offsets -rk .. rk + 1
            rk = radii[k]
            for o in range(2 * rk + 2):
                q = o + rad - rk
                g0 = taps[k, q] if q < 2 * rad + 1 else f32(0.0)
                g1 = taps[k, q - 1] if q >= 1 else f32(0.0)
                wx[o] = (f32(1.0) - fu) * g0 + fu * g1
                wy[o] = ((f32(1.0) - fv) * g0 + fv * g1) * area
            y, x = v0 + pad - rk, u0 + pad - rk
            if k < n_full:
                for oy in range(2 * rk + 2):
                    for ox in range(2 * rk + 2):
                        full[y + oy, x + ox] += wy[oy] * wx[ox]
            else:
                for oy in range(2 * rk + 2):
                    for ox in range(2 * rk + 2):
                        half[y + oy, x + ox] += wy[oy] * wx[ox]


# -- the drop field ------------------------------------------------------------------------------

_SALT = np.uint64(0x632BE59BD9B4E019)   # _u01: salt s XORs s * _SALT into the hash, one stream per s


@njit(cache=True, nogil=True)
def _mix64(x):
    """The splitmix64 finaliser of one uint64 (xor-shift 30, x _M1, xor-shift 27, x _M2, xor-shift 31)."""
    x ^= x >> np.uint64(30)
    x *= _M1
    x ^= x >> np.uint64(27)
    x *= _M2
    x ^= x >> np.uint64(31)
    return x


@njit(cache=True, nogil=True)
def _u01(h, salt):
    """A uniform float64 in [0, 1) from hash h: the top 53 bits of _mix64(h ^ salt * _SALT); each salt
    (1 the drop count, 2-4 the position, 5 the diameter) gives an independent draw from one hash."""
    x = _mix64(h ^ (np.uint64(salt) * _SALT))
    return np.float64(x >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True, nogil=True)
def _cell_hash(k, g0, g1, g2, hk, ci, cell, V, t, planes_N, planes_d, cull):
    """(inside, hash) of class k's cell (g0, g1, g2): inside when its centre lies within cull[k] of
    any camera's frustum; the hash folds the class index and g0, g1, g2 into hk = _mix64(key), one at a
    time: h = _mix64(h ^ (value + _GOLD)), so it depends on (key, class, cell) alone."""
    c0 = (g0 + 0.5) * cell[k] + V[k, 0] * t
    c1 = (g1 + 0.5) * cell[k] + V[k, 1] * t
    c2 = (g2 + 0.5) * cell[k] + V[k, 2] * t
    inside = False
    for p in range(planes_N.shape[0]):
        ok = True
        for q in range(6):
            if (planes_N[p, k, q, 0] * c0 + planes_N[p, k, q, 1] * c1 + planes_N[p, k, q, 2] * c2
                    + planes_d[p, k, q]) < -cull[k]:
                ok = False
                break
        if ok:
            inside = True
            break
    if not inside:
        return False, np.uint64(0)
    h = _mix64(hk ^ (np.uint64(ci[k]) + _GOLD))
    h = _mix64(h ^ (np.uint64(g0) + _GOLD))
    h = _mix64(h ^ (np.uint64(g1) + _GOLD))
    h = _mix64(h ^ (np.uint64(g2) + _GOLD))
    return True, h


@njit(cache=True, nogil=True)
def field_drops(key, ci, a, b, lam, cell, V, t, i0, cnt, planes_N, planes_d, cull, poisson_cdf):
    """The drops of every class's cells whose centre lies within `cull` of a camera's frustum, in the
    order class, then x, y, z. A cell's drop count is the Poisson draw u = _u01(h, 1) of its hash h
    (_cell_hash); drop j's position and diameter are _u01(hj, 2..5) with hc = _mix64(_mix64(0) ^ (h + _GOLD))
    and hj = _mix64(hc ^ (j + _GOLD)), so a cell holds the same drops whichever frame or camera asks.
    Returns world positions at t (N, 3), diameters (mm), class index per drop. Two passes over the
    cells (count, then fill) so the output is allocated once."""
    hk = _mix64(key)
    h0 = _mix64(np.uint64(0))
    total = 0
    for fill in (False, True):
        if fill:
            X = np.empty((total, 3))
            D = np.empty(total)
            K = np.empty(total, np.int64)
        n = 0
        for k in range(ci.shape[0]):
            for g0 in range(i0[k, 0], i0[k, 0] + cnt[k, 0]):
                for g1 in range(i0[k, 1], i0[k, 1] + cnt[k, 1]):
                    for g2 in range(i0[k, 2], i0[k, 2] + cnt[k, 2]):
                        inside, h = _cell_hash(k, g0, g1, g2, hk, ci, cell, V, t, planes_N, planes_d, cull)
                        if not inside:
                            continue
                        count = np.searchsorted(poisson_cdf, _u01(h, 1), side="right")
                        if not fill:
                            total += count
                            continue
                        hc = _mix64(h0 ^ (h + _GOLD))
                        for j in range(count):
                            hj = _mix64(hc ^ (np.uint64(j) + _GOLD))
                            X[n, 0] = (g0 + _u01(hj, 2)) * cell[k] + V[k, 0] * t
                            X[n, 1] = (g1 + _u01(hj, 3)) * cell[k] + V[k, 1] * t
                            X[n, 2] = (g2 + _u01(hj, 4)) * cell[k] + V[k, 2] * t
                            D[n] = a[k] - np.log1p(-_u01(hj, 5) * (1.0 - np.exp(-lam * (b[k] - a[k])))) / lam
                            K[n] = k
                            n += 1
    return X, D, K
