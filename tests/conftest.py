"""Shared fixtures: a tiny hand-made world (independent of scenes/) and geometry helpers.

Tiers: tests/unit/ holds the pure modules (formats, maths, validation, the architecture), tests/e2e/
renders, trains and runs the command line. Everything under e2e/ is marked `slow`, as are unit tests
marked one by one, so `pytest -m "not slow"` is the quick loop (under 2 minutes on 2 cores); CI
(`bash run.sh test`) runs everything.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")

_E2E = Path(__file__).resolve().parent / "e2e"


@pytest.fixture(scope="module")
def one_torch_thread():
    """torch on one thread for a module's tests (small models: threads only add contention), restored after."""
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)


def pytest_collection_modifyitems(config, items):
    for item in items:
        if _E2E in Path(str(item.fspath)).resolve().parents:
            item.add_marker(pytest.mark.slow)


def _noise_texture(rng, size=256):
    import cv2

    base = rng.integers(0, 256, (size // 8, size // 8, 3), dtype=np.uint8)
    tex = cv2.resize(base, (size, size), interpolation=cv2.INTER_CUBIC)
    fine = rng.integers(-40, 40, (size, size, 3))
    return np.clip(tex.astype(int) + fine, 0, 255).astype(np.uint8)


def box_group(name, centre, size, semantic, instance, rng, textured=True):
    """A closed box as a MeshGroup (un-shared vertices, UVs in metres)."""
    import trimesh

    from scenes.world import MeshGroup

    m = trimesh.creation.box(size)
    m.apply_translation((centre[0], centre[1], centre[2] + size[2] / 2))
    v = np.asarray(m.vertices, np.float32)[np.asarray(m.faces).reshape(-1)]
    f = np.arange(len(v), dtype=np.uint32).reshape(-1, 3)
    n = np.repeat(np.asarray(m.face_normals), 3, axis=0)
    uv = np.where(np.abs(n[:, :1]) > 0.5, v[:, 1:3], np.where(np.abs(n[:, 1:2]) > 0.5, v[:, [0, 2]], v[:, :2]))
    shade = np.clip(150 + 80 * n @ np.array([0.3, 0.5, 0.8]), 0, 255).astype(np.uint8)
    shade = np.repeat(shade[:, None], 3, axis=1)
    return MeshGroup(name, v, f, uv.astype(np.float32) / 4.0, shade,
                     _noise_texture(rng) if textured else None,
                     np.full(len(v), semantic, np.uint8), np.full(len(v), instance, np.uint16))


def ground_group(rng, half=200.0):
    from scenes.world import MeshGroup

    v = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]], np.float32)
    f = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
    return MeshGroup("ground", v, f, (v[:, :2] / 3.0).astype(np.float32), np.full((4, 3), 220, np.uint8),
                     _noise_texture(rng), np.zeros(4, np.uint8), np.zeros(4, np.uint16))


def tiny_world(seed=0):
    """A textured ground and a street of textured boxes on both sides of the x axis."""
    from scenes.world import RoadGraph, Route, World

    rng = np.random.default_rng(seed)
    groups = [ground_group(rng)]
    inst = 1
    for side in (-1, 1):
        for x in np.arange(5, 120, 12.0):
            h = float(rng.uniform(4, 15))
            groups.append(box_group(f"b{inst}", (x, side * 12.0, 0), (9.0, 6.0, h), 2, inst, rng))
            inst += 1
    pts = np.stack([np.linspace(0, 200, 201), np.full(201, -1.75)], axis=1)
    route = Route(pts, np.full(201, 10.0), False)
    return World(seed, "tiny", groups, RoadGraph(np.zeros((0, 2)), []), route, (140, 180, 230),
                 np.array([0.3, 0.5, 0.8]))


def cam_pose(x, y=-1.75, z=1.65, yaw=0.0):
    """CV camera (x right, y down, z forward) at (x, y, z), looking along +x rotated by yaw."""
    c, s = np.cos(yaw), np.sin(yaw)
    fwd = np.array([c, s, 0.0])
    right = np.array([s, -c, 0.0])
    down = np.array([0.0, 0.0, -1.0])
    T = np.eye(4)
    T[:3, :3] = np.stack([right, down, fwd], axis=1)
    T[:3, 3] = [x, y, z]
    return T


@pytest.fixture(scope="session")
def small_camera():
    # KITTI 00 intrinsics scaled to 1/4 resolution.
    s = 0.25
    return dict(width=310, height=94, fx=718.856 * s, fy=718.856 * s, cx=607.1928 * s, cy=185.2157 * s)


@pytest.fixture(scope="session")
def renderer(small_camera):
    from generator.render import Renderer

    r = Renderer(**small_camera)
    r.load_world(tiny_world())
    yield r
    r.close()
