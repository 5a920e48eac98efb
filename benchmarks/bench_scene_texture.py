"""Scene texture benchmark: is there enough texture for feature-based VO?

For each preset, builds the world, renders N clean frames along the ego route at 1241x376 with KITTI
00's P2 intrinsics (camera 1.65 m above the ego lane, looking along the route) and prints, per preset,
the median number of ORB keypoints (`cv2.ORB_create(nfeatures=3000)` on the grey image) and the
share of an 8x4 grid of cells holding >= 5 keypoints. Target: median >= 1000 keypoints, >= 60% cells.

    .venv/bin/python benchmarks/bench_scene_texture.py [--presets town suburb highway] [--frames 40]
        [--seed 0] [--width 1241 --height 376] [--save DIR]
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

KITTI = dict(fx=718.856, fy=718.856, cx=607.1928, cy=185.2157, width=1241, height=376)


def poses_along(route, n: int, height: float = 1.65) -> list[np.ndarray]:
    """CV camera-to-world poses (x right, y down, z forward) at n places along the route."""
    P = route.points
    m = len(P)
    idx = np.linspace(0, m, n, endpoint=False).astype(int) if route.closed else np.linspace(0, m - 9, n).astype(int)
    out = []
    for i in idx:
        a = P[i]
        b = P[(i + 4) % m] if route.closed else P[min(i + 4, m - 1)]
        t = (b - a) / np.linalg.norm(b - a)
        T = np.eye(4)
        T[:3, 2] = [t[0], t[1], 0.0]
        T[:3, 1] = [0.0, 0.0, -1.0]
        T[:3, 0] = np.cross(T[:3, 1], T[:3, 2])
        T[:3, 3] = [a[0], a[1], height]
        out.append(T)
    return out


def orb_figures(rgb: np.ndarray) -> tuple[int, float]:
    import cv2

    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    kp = cv2.ORB_create(nfeatures=3000).detect(gray, None)
    h, w = gray.shape
    cells = np.zeros((4, 8), int)
    for k in kp:
        cells[min(3, int(k.pt[1] * 4 / h)), min(7, int(k.pt[0] * 8 / w))] += 1
    return len(kp), float((cells >= 5).mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="+", default=["town", "suburb", "highway"])
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--width", type=int, default=KITTI["width"])
    ap.add_argument("--height", type=int, default=KITTI["height"])
    ap.add_argument("--gl", default=os.environ.get("PYOPENGL_PLATFORM", "osmesa"))
    ap.add_argument("--save", type=Path, default=None, help="write the frames as PNG into this folder")
    a = ap.parse_args()

    from generator.render import Renderer
    from scenes.build import build_world

    s = a.width / KITTI["width"]
    print(f"scene texture benchmark: {a.width}x{a.height}, seed {a.seed}, {a.frames} frames per preset")
    print(f"{'preset':10s} {'build s':>8s} {'groups':>6s} {'triangles':>9s} {'route m':>8s} "
          f"{'median kp':>9s} {'min kp':>6s} {'median cells':>12s} {'min cells':>9s} {'ms/frame':>8s}")
    ok = True
    for name in a.presets:
        t0 = time.perf_counter()
        world = build_world(name, a.seed)
        t_build = time.perf_counter() - t0
        r = Renderer(a.width, a.height, KITTI["fx"] * s, KITTI["fy"] * s, KITTI["cx"] * s, KITTI["cy"] * s,
                     gl=a.gl)
        r.load_world(world)
        kps, cov = [], []
        t0 = time.perf_counter()
        for k, T in enumerate(poses_along(world.route, a.frames)):
            rgb = r.render_rgb(T)
            n, c = orb_figures(rgb)
            kps.append(n)
            cov.append(c)
            if a.save:
                import cv2

                a.save.mkdir(parents=True, exist_ok=True)
                cv2.imwrite(str(a.save / f"{name}_{k:03d}.png"), rgb[..., ::-1])
        t_render = (time.perf_counter() - t0) / a.frames
        r.close()
        tris = sum(len(g.faces) for g in world.meshes)
        med_kp, med_cov = float(np.median(kps)), float(np.median(cov))
        ok &= med_kp >= 1000 and med_cov >= 0.6
        print(f"{name:10s} {t_build:8.2f} {len(world.meshes):6d} {tris:9d} {world.params['route_length_m']:8.0f} "
              f"{med_kp:9.0f} {min(kps):6d} {med_cov:12.2f} {min(cov):9.2f} {t_render * 1000:8.0f}")
    print("target (median >= 1000 keypoints, >= 60% of cells):", "met" if ok else "NOT met")


if __name__ == "__main__":
    main()
