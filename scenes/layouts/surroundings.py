"""What lies around every layout: the terrain, the far ring of buildings (town) and the hills."""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from scenes import objects as ob
from scenes.layouts.common import rounded_rect
from scenes.mesh import MeshBuilder, arc_length, resample, vertex_normals
from scenes.world import CITYSCAPES_TRAIN_IDS as ID
from scenes.world import RoadGraph


def surroundings(p, rng, mb: MeshBuilder, roads: RoadGraph, info: dict):
    """Terrain, the far ring of buildings (town) and hills. Depends on the road network only (never on
    the route, which has its own random stream)."""
    g = p["ground"]
    ids = info["ids"]
    pts = np.concatenate([e.centerline for e in roads.edges])
    x0, y0, x1, y1 = info["extent"]
    x0, y0 = min(x0, pts[:, 0].min()), min(y0, pts[:, 1].min())
    x1, y1 = max(x1, pts[:, 0].max()), max(y1, pts[:, 1].max())
    m = g["margin_m"]
    X0, Y0, X1, Y1 = x0 - m, y0 - m, x1 + m, y1 + m
    quad = [[X0, Y0, -0.03], [X1, Y0, -0.03], [X1, Y1, -0.03], [X0, Y1, -0.03]]
    mb.quad("grass", quad, np.array(quad)[:, :2], (0.92, 0.95, 0.9), ID["terrain"])
    if g["far_ring"] and p["layout"] == "grid":
        # distant buildings on a rounded ring around the town
        for d_out in (70.0, 150.0):
            rr = rounded_rect(x0 - d_out, y0 - d_out, x1 + d_out, y1 + d_out, 60.0, n=4)
            rr = resample(rr, 1.0, closed=True)
            s = arc_length(np.concatenate([rr, rr[:1]]))
            pos = rng.uniform(0, 30.0)
            while pos < s[-1] - 30:
                k = int(np.searchsorted(s, pos))
                k = min(k, len(rr) - 1)
                a = rr[k]
                bw = rng.uniform(18, 40)
                k2 = min(int(np.searchsorted(s, pos + bw)), len(rr) - 1)
                b = rr[k2]
                if np.linalg.norm(b - a) > 8:
                    h = rng.uniform(14, 45) * (1.3 if d_out > 100 else 1.0)
                    ob.building(mb, rng, a, b, rng.uniform(15, 30), h, "industrial" if rng.random() < 0.3 else "city",
                                ids(), z0=0.0)
                pos += bw + rng.uniform(2, 25)
    # hills beyond everything: 300-650 m from the route, outside the built-up extent
    tree = cKDTree(np.concatenate([resample(e.centerline, 10.0) for e in roads.edges]))
    lo_d, hi_d = info.get("hill_band", (320.0, 650.0))
    ex0, ey0, ex1, ey1 = info.get("extent", (x0, y0, x1, y1))
    placed = 0
    for _ in range(g["hills"] * 30):
        if placed >= g["hills"]:
            break
        q = rng.uniform([x0 - hi_d, y0 - hi_d], [x1 + hi_d, y1 + hi_d])
        d = tree.query(q)[0]
        inside = ex0 - 150 < q[0] < ex1 + 150 and ey0 - 150 < q[1] < ey1 + 150
        if lo_d <= d <= hi_d and not inside:
            rad = rng.uniform(90, 200)
            _hill(mb, rng, q[0], q[1], min(rad, d - 150), rng.uniform(25, 70) * min(1.0, (d - 150) / 200))
            placed += 1


def _hill(mb, rng, x, y, radius, height, rings=4, sectors=14):
    r = np.linspace(0, 1, rings + 1)[1:]
    a = np.linspace(0, 2 * np.pi, sectors, endpoint=False)
    R, A = np.meshgrid(r, a, indexing="ij")
    wob = 1 + 0.15 * np.sin(3 * A + rng.uniform(0, 6)) + 0.08 * np.sin(5 * A + rng.uniform(0, 6))
    px = x + radius * R * wob * np.cos(A)
    py = y + radius * R * wob * np.sin(A)
    pz = height * np.exp(-3.0 * R ** 2) - height * np.exp(-3.0)
    v = np.concatenate([[[x, y, height * (1 - np.exp(-3.0))]], np.column_stack([px.ravel(), py.ravel(), pz.ravel()])])
    faces = []
    for j in range(sectors):
        faces.append([0, 1 + j, 1 + (j + 1) % sectors])
    for i in range(rings - 1):
        for j in range(sectors):
            a0 = 1 + i * sectors + j
            a1 = 1 + i * sectors + (j + 1) % sectors
            b0, b1 = a0 + sectors, a1 + sectors
            faces += [[a0, b0, b1], [a0, b1, a1]]
    faces = np.array(faces)
    n = vertex_normals(v, faces)          # smooth normals
    tint = np.array([0.8, 0.9, 0.85]) * rng.uniform(0.8, 1.1)
    mb.add("foliage", v, faces, v[:, :2] * 0.5, tint, ID["vegetation"], 0, normals=n)
