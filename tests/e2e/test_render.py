"""The renderer's passes agree with each other: depth, intrinsics, poses, stereo, labels, background."""
import subprocess
import sys

import numpy as np
import pytest

from conftest import box_group, cam_pose, tiny_world
from vo.warp import inverse_warp


def K_of(c):
    return np.array([[c["fx"], 0, c["cx"]], [0, c["fy"], c["cy"]], [0, 0, 1.0]])


def test_depth_of_flat_ground_matches_intrinsics(renderer, small_camera):
    """On the ground plane, a pixel row v below the horizon sees z = h * fy / (v - cy) exactly."""
    out = renderer.render(cam_pose(-150.0, y=-60.0, yaw=-np.pi / 2))  # open ground, 140 m to its edge
    c = small_camera
    rows = np.arange(int(c["cy"]) + 6, c["height"])
    expect = 1.65 * c["fy"] / (rows - c["cy"])
    got = out["depth"][rows, c["width"] // 2]
    assert np.allclose(got, expect, rtol=2e-3), (got, expect)


def test_principal_point_convention(renderer, small_camera):
    """Half-pixel convention: the column of a vertical edge lands where K projects it (to 0.5 px)."""
    c = small_camera
    # Camera 20 m in front of the side of a building (facing -y) whose edge is at x = 5 - 4.5.
    pose = cam_pose(0.5, y=-12.0 + 3.0 - 20.0, z=5.0, yaw=np.pi / 2)  # looks along +y at face y=-15
    out = renderer.render(pose)
    inst = out["instance"][c["height"] // 2]
    cols = np.nonzero(inst == 1)[0]
    assert len(cols) > 0
    # Left edge of building 1 at world x = 0.5; camera x right = world -x... right = (s, -c) = (1, 0)
    pts = np.array([[0.5, -15.0, 5.0, 1.0]])
    cam = np.linalg.inv(pose) @ pts.T
    u = c["fx"] * cam[0] / cam[2] + c["cx"]
    assert abs(cols.min() - u[0]) <= 1.0


def test_temporal_warp_reproduces_next_frame(renderer, small_camera):
    K = K_of(small_camera)
    T0 = cam_pose(10.0, yaw=0.02)
    T1 = cam_pose(11.2, y=-1.70, yaw=0.05)
    a, b = renderer.render(T0), renderer.render(T1)
    warped, valid = inverse_warp(a["rgb"], a["depth"], b["depth"], K, np.linalg.inv(T0) @ T1)
    assert valid.mean() > 0.5
    err = np.abs(warped.astype(float) - b["rgb"])[valid].mean()
    # A wrong pose (10 cm off) must be clearly worse: the test can fail.
    T1_wrong = T1.copy()
    T1_wrong[:3, 3] += [0.0, 0.1, 0.0]
    w2, v2 = inverse_warp(a["rgb"], a["depth"], b["depth"], K, np.linalg.inv(T0) @ T1_wrong)
    err_wrong = np.abs(w2.astype(float) - b["rgb"])[v2].mean()
    no_warp = np.abs(a["rgb"].astype(float) - b["rgb"])[valid].mean()
    assert err < 6.0, err
    assert err < 0.6 * err_wrong and err < 0.3 * no_warp, (err, err_wrong, no_warp)


def test_stereo_agrees_through_baseline_and_depth(renderer, small_camera):
    K = K_of(small_camera)
    T_left = cam_pose(20.0)
    T_lr = np.eye(4)
    T_lr[0, 3] = 0.54
    left = renderer.render(T_left)
    right_rgb = renderer.render_rgb(T_left @ T_lr)
    right = renderer.render(T_left @ T_lr)
    assert np.array_equal(right_rgb, right["rgb"])
    warped, valid = inverse_warp(right_rgb, right["depth"], left["depth"], K, np.linalg.inv(T_lr))
    err = np.abs(warped.astype(float) - left["rgb"])[valid].mean()
    no_warp = np.abs(right_rgb.astype(float) - left["rgb"])[valid].mean()
    assert valid.mean() > 0.5 and err < 6.0 and err < 0.3 * no_warp, (err, no_warp)


def test_labels_are_exact_and_sky_is_labelled(renderer):
    out = renderer.render(cam_pose(30.0))
    sem, inst, depth = out["semantic"], out["instance"], out["depth"]
    assert set(np.unique(sem)) <= {0, 2, 10}
    assert (sem[depth == 0] == 10).all() and (depth[sem == 10] == 0).all()
    # Building pixels carry building ids 1..20, ground pixels id 0: nothing blended at the edges.
    assert set(np.unique(inst[sem == 2])) <= set(range(1, 21))
    assert (inst[sem == 0] == 0).all()


def test_dynamic_actor_mask_and_background(small_camera):
    from generator.render import Renderer
    from scenes.world import Actor

    rng = np.random.default_rng(1)
    r = Renderer(**small_camera)
    try:
        r.load_world(tiny_world())
        car = Actor(500, "car", [box_group("car", (0, 0, 0), (4.2, 1.8, 1.5), 13, 500, rng)], 4.2, 1.8, 1.5)
        r.add_actor(car)
        T_actor = np.eye(4)
        T_actor[:3, 3] = [40.0, -1.75, 0.0]
        r.set_actor_pose(500, T_actor)
        frame = r.render_frame(cam_pose(30.0))
        mask = frame["mask"]
        assert mask.sum() > 50
        assert (frame["instance"][mask] == 500).all() and (frame["semantic"][mask] == 13).all()
        # Outside the mask the background equals the image exactly; inside it shows what is behind.
        assert np.array_equal(frame["background_rgb"][~mask], frame["rgb"][~mask])
        assert np.array_equal(frame["background_depth"][~mask], frame["depth"][~mask])
        assert (frame["background_depth"][mask] > frame["depth"][mask]).mean() > 0.95
        # Out of view: the mask is empty and the background is the frame itself.
        T_actor[:3, 3] = [-50.0, -1.75, 0.0]
        r.set_actor_pose(500, T_actor)
        frame = r.render_frame(cam_pose(30.0))
        assert not frame["mask"].any()
        assert np.array_equal(frame["background_rgb"], frame["rgb"])
    finally:
        r.close()


def test_rendering_is_deterministic(renderer):
    a = renderer.render(cam_pose(12.3, yaw=0.1))
    b = renderer.render(cam_pose(12.3, yaw=0.1))
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_another_pyrender_version_is_refused_in_one_line(monkeypatch):
    """The patches are written against one pyrender; generator.pyrender_patches checks it at import."""
    from generator import pyrender_patches
    from generator.errors import UserError

    pyrender_patches.check_version()                      # the pinned version is the one installed
    monkeypatch.setattr(pyrender_patches, "_installed_pyrender", lambda: "0.1.46")
    with pytest.raises(UserError) as e:
        pyrender_patches.check_version()
    msg = str(e.value)
    assert "\n" not in msg and "pyrender 0.1.46 is installed" in msg and "pyrender==0.1.45" in msg
    monkeypatch.setattr(pyrender_patches, "_installed_pyrender", lambda: None)
    with pytest.raises(UserError, match="pyrender is not installed"):
        pyrender_patches.check_version()

    # at import, before anything is patched: the renderer's module cannot be imported with another version
    code = ("import importlib.metadata as m; real = m.version\n"
            "m.version = lambda name: '0.1.46' if name == 'pyrender' else real(name)\n"
            "from generator.errors import UserError\n"
            "try:\n    import generator.render\nexcept UserError as e:\n    print('refused:', e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.startswith("refused: pyrender 0.1.46 is installed") and out.count("\n") == 1
