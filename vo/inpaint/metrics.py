"""Inpainting metrics against the true background: PSNR, SSIM and L1 inside the mask and over the
whole frame, and the VO-relevant share of ORB matches between consecutive frames that agree with
the true relative pose."""
from __future__ import annotations

import cv2
import numpy as np


def _as_float(a):
    return np.asarray(a, dtype=np.float64)


def l1(pred: np.ndarray, truth: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Mean absolute error in 8-bit levels (over the mask's pixels and all channels)."""
    d = np.abs(_as_float(pred) - _as_float(truth))
    if mask is not None:
        d = d[mask.astype(bool)]
    return float(d.mean()) if d.size else float("nan")


def psnr(pred: np.ndarray, truth: np.ndarray, mask: np.ndarray | None = None, peak: float = 255.0) -> float:
    d = (_as_float(pred) - _as_float(truth)) ** 2
    if mask is not None:
        d = d[mask.astype(bool)]
    if not d.size:
        return float("nan")
    mse = d.mean()
    return float("inf") if mse == 0 else float(10 * np.log10(peak ** 2 / mse))


def ssim_map(pred: np.ndarray, truth: np.ndarray, peak: float = 255.0) -> np.ndarray:
    """Wang et al. 2004 SSIM, Gaussian window 11 / sigma 1.5, averaged over channels -> (H, W)."""
    x, y = _as_float(pred), _as_float(truth)
    if x.ndim == 2:
        x, y = x[..., None], y[..., None]
    c1, c2 = (0.01 * peak) ** 2, (0.03 * peak) ** 2
    g = lambda a: cv2.GaussianBlur(a, (11, 11), 1.5, borderType=cv2.BORDER_REFLECT)
    out = np.zeros(x.shape[:2])
    for c in range(x.shape[2]):
        a, b = x[..., c], y[..., c]
        mu_a, mu_b = g(a), g(b)
        saa = g(a * a) - mu_a ** 2
        sbb = g(b * b) - mu_b ** 2
        sab = g(a * b) - mu_a * mu_b
        out += ((2 * mu_a * mu_b + c1) * (2 * sab + c2)) / ((mu_a ** 2 + mu_b ** 2 + c1) * (saa + sbb + c2))
    return out / x.shape[2]


def ssim(pred: np.ndarray, truth: np.ndarray, mask: np.ndarray | None = None) -> float:
    m = ssim_map(pred, truth)
    if mask is not None:
        m = m[mask.astype(bool)]
    return float(m.mean()) if m.size else float("nan")


def image_metrics(pred, truth, mask) -> dict:
    """{'psnr_mask', 'ssim_mask', 'l1_mask', 'psnr', 'ssim', 'l1'}."""
    smap = ssim_map(pred, truth)
    mask = mask.astype(bool)
    return {"psnr_mask": psnr(pred, truth, mask), "ssim_mask": float(smap[mask].mean()) if mask.any() else float("nan"),
            "l1_mask": l1(pred, truth, mask), "psnr": psnr(pred, truth), "ssim": float(smap.mean()),
            "l1": l1(pred, truth)}


def _orb(nfeatures):
    return cv2.ORB_create(nfeatures=nfeatures, edgeThreshold=15, patchSize=15, fastThreshold=10)


def orb_matches(img0, img1, nfeatures: int = 1500):
    """Cross-checked Hamming matches -> (pts0 (M, 2), pts1 (M, 2)) in pixels."""
    orb = _orb(nfeatures)
    g0 = cv2.cvtColor(img0, cv2.COLOR_BGR2GRAY) if img0.ndim == 3 else img0
    g1 = cv2.cvtColor(img1, cv2.COLOR_BGR2GRAY) if img1.ndim == 3 else img1
    k0, d0 = orb.detectAndCompute(g0, None)
    k1, d1 = orb.detectAndCompute(g1, None)
    if d0 is None or d1 is None or not len(k0) or not len(k1):
        return np.zeros((0, 2)), np.zeros((0, 2))
    ms = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True).match(d0, d1)
    p0 = np.array([k0[m.queryIdx].pt for m in ms], np.float64).reshape(-1, 2)
    p1 = np.array([k1[m.trainIdx].pt for m in ms], np.float64).reshape(-1, 2)
    return p0, p1


def pose_consistent(p0, p1, depth0, K, T_1_0, tol_px: float = 2.0) -> np.ndarray:
    """Which matches agree with the true motion: with depth at p0 (true background depth of frame 0),
    the reprojection into frame 1 must land within tol_px of p1; without depth (sky), p1 must lie
    within tol_px of the epipolar line.  T_1_0 maps frame-0 camera coordinates to frame 1."""
    if not len(p0):
        return np.zeros(0, bool)
    h, w = depth0.shape
    ui = np.clip(np.rint(p0[:, 0]).astype(int), 0, w - 1)
    vi = np.clip(np.rint(p0[:, 1]).astype(int), 0, h - 1)
    z = depth0[vi, ui].astype(np.float64)
    Kinv = np.linalg.inv(K)
    rays = np.c_[p0, np.ones(len(p0))] @ Kinv.T
    R, t = T_1_0[:3, :3], T_1_0[:3, 3]
    X1 = (rays * z[:, None]) @ R.T + t
    with np.errstate(divide="ignore", invalid="ignore"):
        proj = X1 @ K.T
        uv = proj[:, :2] / proj[:, 2:3]
    reproj_ok = (z > 0) & (X1[:, 2] > 0) & (np.linalg.norm(uv - p1, axis=1) <= tol_px)
    tx = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
    F = Kinv.T @ tx @ R @ Kinv
    x0 = np.c_[p0, np.ones(len(p0))]
    x1 = np.c_[p1, np.ones(len(p1))]
    lines = x0 @ F.T
    with np.errstate(divide="ignore", invalid="ignore"):
        dist = np.abs(np.sum(lines * x1, axis=1)) / np.linalg.norm(lines[:, :2], axis=1)
    if np.linalg.norm(t) < 1e-9:                       # pure rotation: the points map by a homography
        H = K @ R @ Kinv
        q = x0 @ H.T
        dist = np.linalg.norm(q[:, :2] / q[:, 2:3] - p1, axis=1)
    epi_ok = (z <= 0) & (dist <= tol_px)
    return reproj_ok | epi_ok


def consistent_share(frames, depths, poses, K, masks=None, tol_px: float = 2.0, nfeatures: int = 1500) -> dict:
    """Over consecutive pairs (i, i+1): the share of ORB matches consistent with the true relative
    pose, over the whole frame and among the matches touching the (current or next) mask."""
    tot = cons = tot_m = cons_m = 0
    for i in range(len(frames) - 1):
        p0, p1 = orb_matches(frames[i], frames[i + 1], nfeatures)
        if not len(p0):
            continue
        T_1_0 = np.linalg.inv(poses[i + 1]) @ poses[i]
        ok = pose_consistent(p0, p1, depths[i], K, T_1_0, tol_px)
        tot += len(ok)
        cons += int(ok.sum())
        if masks is not None:
            h, w = masks[i].shape
            a = masks[i][np.clip(np.rint(p0[:, 1]).astype(int), 0, h - 1), np.clip(np.rint(p0[:, 0]).astype(int), 0, w - 1)]
            b = masks[i + 1][np.clip(np.rint(p1[:, 1]).astype(int), 0, h - 1), np.clip(np.rint(p1[:, 0]).astype(int), 0, w - 1)]
            near = a | b
            tot_m += int(near.sum())
            cons_m += int((ok & near).sum())
    return {"matches": tot, "consistent_share": cons / tot if tot else float("nan"),
            "mask_matches": tot_m, "mask_consistent_share": cons_m / tot_m if tot_m else float("nan")}
