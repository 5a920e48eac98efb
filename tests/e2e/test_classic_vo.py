"""Classical monocular VO: recovers a known synthetic motion (ray-cast textured street) with metric scale
from the camera height, and beats the trivial baselines on a short rendered sequence."""
from __future__ import annotations

import numpy as np
import pytest

from vo.baselines import constant_motion, mean_relative_motion, zero_motion
from vo.classic import ClassicOptions, run_classic_vo
from vo.deepvo.errors import VOError
from vo.se3 import relative_poses, so3_exp, so3_log

W, H = 416, 128
K = np.array([[240.97, 0, 203.54], [0, 244.72, 63.05], [0, 0, 1.0]])
CAM_H = 1.65


def _texture(seed):
    import cv2

    rng = np.random.default_rng(seed)
    t = rng.integers(0, 256, (512, 512)).astype(np.float32)
    return cv2.GaussianBlur(t, (0, 0), 1.2)


def synthetic_street(n=25, step=0.8, yaw_deg=0.8):
    """Frames of a street (textured road at y = +1.65 m, walls at x = +-7 m, a far wall) ray-cast for a
    camera driving forward `step` m per frame while turning `yaw_deg` per frame. Returns frames, poses."""
    import cv2

    texs = [_texture(s) for s in range(3)]
    poses = np.tile(np.eye(4), (n, 1, 1))
    for k in range(1, n):
        rel = np.eye(4)
        rel[:3, :3] = so3_exp([0, np.radians(yaw_deg), 0])
        rel[:3, 3] = [0, 0, step]
        poses[k] = poses[k - 1] @ rel
    u, v = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    rays_c = np.linalg.solve(K, np.stack([u.ravel(), v.ravel(), np.ones(u.size)]))
    frames = []
    for T in poses:
        d = T[:3, :3] @ rays_c
        c = T[:3, 3][:, None]
        big = 1e9
        with np.errstate(divide="ignore", invalid="ignore"):
            t_g = np.where(d[1] > 1e-6, (CAM_H - c[1]) / d[1], big)
            t_r = np.where(d[0] > 1e-6, (7.0 - c[0]) / d[0], big)
            t_l = np.where(d[0] < -1e-6, (-7.0 - c[0]) / d[0], big)
        t_all = np.stack([t_g, t_r, t_l])
        which = np.argmin(t_all, axis=0)
        t = np.min(t_all, axis=0)
        P = c + d * t
        img = np.zeros(u.size, np.float32)
        for w, (a, b) in enumerate([(0, 2), (2, 1), (2, 1)]):
            m = which == w
            tx = (P[a, m] / 0.04) % 512
            ty = (P[b, m] / 0.04) % 512
            img[m] = cv2.remap(texs[w], tx.astype(np.float32)[None], ty.astype(np.float32)[None],
                               cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)[0]
        far = t > 300
        img[far] = 200
        frames.append(np.clip(img.reshape(H, W), 0, 255).astype(np.uint8))
    return frames, poses


def test_recovers_a_known_synthetic_motion():
    frames, gt = synthetic_street()
    o = ClassicOptions()
    est = run_classic_vo(frames, K, o)
    rel_e, rel_g = relative_poses(est), relative_poses(gt)
    rot_err = np.degrees(np.linalg.norm(so3_log(np.swapaxes(rel_e[:, :3, :3], 1, 2) @ rel_g[:, :3, :3]), axis=1))
    assert np.median(rot_err) < 0.3, rot_err          # of 0.8 deg per frame
    norms = np.linalg.norm(rel_e[:, :3, 3], axis=1)
    assert np.median(np.abs(norms / 0.8 - 1)) < 0.08, norms           # metric scale from the camera height
    cosang = np.einsum("ij,ij->i", rel_e[:, :3, 3], rel_g[:, :3, 3]) / (norms * 0.8)
    assert np.median(np.degrees(np.arccos(np.clip(cosang, -1, 1)))) < 2.0
    path = 0.8 * (len(gt) - 1)
    err_end = np.linalg.norm(est[-1, :3, 3] - gt[-1, :3, 3])
    assert err_end < 0.08 * path, (err_end, o.stats)
    # the ORACLE scale is exact in norm
    o2 = ClassicOptions(scale="gt")
    est2 = run_classic_vo(frames, K, o2, gt_poses=gt)
    n2 = np.linalg.norm(relative_poses(est2)[:, :3, 3], axis=1)
    moved = n2 > 0
    np.testing.assert_allclose(n2[moved], 0.8, rtol=1e-9)


def test_standing_still_and_options():
    frames, _ = synthetic_street(n=4, step=0.0, yaw_deg=0.0)
    est = run_classic_vo(frames, K, ClassicOptions())
    np.testing.assert_allclose(est, np.tile(np.eye(4), (4, 1, 1)))
    with pytest.raises(VOError, match="oracle"):
        run_classic_vo(frames, K, ClassicOptions(scale="gt"))
    with pytest.raises(VOError, match="features"):
        run_classic_vo(frames, K, ClassicOptions(features="sift"))


def test_beats_trivial_baselines_on_a_rendered_sequence(tmp_path_factory, tmp_path):
    from click.testing import CliRunner

    from _vo_render import render_tiny
    from vo.eval import Trajectory, evaluate
    from vo.dataset.kitti import read_poses
    from generator.cli import main

    data = render_tiny(tmp_path_factory.getbasetemp())
    r = CliRunner().invoke(main, ["vo-classic", "--data", str(data), "--sequence", "00", "--quiet",
                                             "--out", str(tmp_path / "c.txt")])
    assert r.exit_code == 0, r.output
    assert "camera height 1.650 m" in r.output
    gt = read_poses(data / "poses" / "00.txt")
    est = read_poses(tmp_path / "c.txt")

    def ate(p):
        return evaluate(Trajectory(gt), Trajectory(p), align="none", kitti=False).ate_trans.rmse

    a_vo, a_zero = ate(est), ate(zero_motion(len(gt)))
    # constant velocity with the sequence's own mean motion: an oracle-flavoured baseline, still beaten
    a_cv = ate(constant_motion(len(gt), mean_relative_motion([gt])))
    assert a_vo < 0.5 * a_zero and a_vo < a_cv, (a_vo, a_zero, a_cv)
