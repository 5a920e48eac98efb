"""Annotations in the KITTI tracking style: the objects.txt header and one line per visible object
(moving actors and the parked cars of the world)."""
from __future__ import annotations

import math

import numpy as np

KITTI_CLASS = {"car": "Car", "van": "Van", "truck": "Truck", "person": "Pedestrian", "bicycle": "Cyclist"}
OBJECTS_HEADER = ("# frame track_id type truncated occluded alpha bbox_left bbox_top bbox_right bbox_bottom "
                  "height width length x y z rotation_y moving  (KITTI tracking style; camera = image_2)")


def object_lines(frame: int, objects, T_world_cam: np.ndarray, K: np.ndarray, instance: np.ndarray) -> list[str]:
    """One line per object with visible pixels. `objects`: (track id, kind, moving, x, y, z, yaw,
    L, W, H) in the world frame (x, y, z = bottom centre)."""
    H_img, W_img = instance.shape
    counts = np.bincount(instance.ravel(), minlength=65536)
    T_cam_world = np.linalg.inv(T_world_cam)
    out = []
    for (tid, kind, moving, x, y, z, yaw, L, W, Hh) in objects:
        n_vis = int(counts[int(tid)])
        if n_vis == 0:
            continue
        c, s = math.cos(yaw), math.sin(yaw)
        loc = np.array([[sx * L / 2, sy * W / 2, sz * Hh] for sx in (-1, 1) for sy in (-1, 1) for sz in (0, 1)])
        R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        pw = loc @ R.T + [x, y, z]
        pc = (T_cam_world[:3, :3] @ pw.T).T + T_cam_world[:3, 3]
        bottom = T_cam_world[:3, :3] @ np.array([x, y, z]) + T_cam_world[:3, 3]
        # rotation_y: around the camera's y axis (down), 0 = facing camera x (right)
        fwd_c = T_cam_world[:3, :3] @ np.array([c, s, 0.0])
        rot_y = -math.atan2(fwd_c[2], fwd_c[0])
        alpha = rot_y - math.atan2(bottom[0], bottom[2])
        alpha = (alpha + math.pi) % (2 * math.pi) - math.pi
        front = pc[:, 2] > 0.1
        if front.all():
            uv = (K @ pc.T).T
            uv = uv[:, :2] / uv[:, 2:3]
            x1, y1 = uv.min(axis=0)
            x2, y2 = uv.max(axis=0)
            area = max((x2 - x1) * (y2 - y1), 1e-9)
            cx1, cy1 = max(x1, 0), max(y1, 0)
            cx2, cy2 = min(x2, W_img - 1), min(y2, H_img - 1)
            inside = max(cx2 - cx1, 0) * max(cy2 - cy1, 0)
            trunc = float(np.clip(1 - inside / area, 0, 1))
            box_px = max(inside, 1.0)
        else:
            vs, us = np.nonzero(instance == tid)
            cx1, cy1, cx2, cy2 = us.min(), vs.min(), us.max(), vs.max()
            trunc = 1.0
            box_px = max((cx2 - cx1 + 1) * (cy2 - cy1 + 1), 1)
        # occlusion: visible pixels against the (clipped) box area, a silhouette fills ~70 % of it
        ratio = n_vis / (0.7 * box_px)
        occl = 0 if ratio > 0.75 else (1 if ratio > 0.35 else 2)
        out.append(f"{frame} {int(tid)} {KITTI_CLASS.get(kind, 'Misc')} {trunc:.2f} {occl} {alpha:.2f} "
                   f"{cx1:.2f} {cy1:.2f} {cx2:.2f} {cy2:.2f} {Hh:.2f} {W:.2f} {L:.2f} "
                   f"{bottom[0]:.2f} {bottom[1]:.2f} {bottom[2]:.2f} {rot_y:.2f} {int(bool(moving))}")
    return out


def parked_cars(world) -> list[tuple]:
    """(instance id, x, y, yaw, L, W, H, z0) of the world's parked cars (`World.parked_cars`, as the
    layout placed them), by instance id. yaw is the car's true heading in [-pi, pi), as for moving cars
    (KITTI's rotation_y is a heading, not a box angle; earlier versions folded it into [-pi/2, pi/2),
    which turned half the parked cars around)."""
    return [(c.instance, c.x, c.y, (c.yaw + math.pi) % (2 * math.pi) - math.pi, c.length_m, c.width_m,
             c.height_m, c.z0) for c in sorted(world.parked_cars, key=lambda c: c.instance)]


def parked_objects(world) -> list[tuple]:
    """The parked cars as `object_lines` objects (static cars)."""
    return [(i, "car", False, x, y, z0, yaw, L, W, H) for (i, x, y, yaw, L, W, H, z0) in parked_cars(world)]
