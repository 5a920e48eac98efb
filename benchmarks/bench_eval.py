"""Benchmark: vo.eval (ATE + RPE + KITTI drift) against evo's Python API on the same data.

Two data sets:
  * the real KITTI 00 pair (ground truth and ORB-SLAM2, 4541 poses, no timestamps), from
    KITTI_DIR (default /work/shared/data/kitti00);
  * a generated pair of N (default 200,000) timestamped poses, with jittered stamps, so that
    association is part of the work.

Per data set and per tool: association (stamped data), SE(3) Umeyama alignment, APE translation
and rotation angle (deg), RPE translation and rotation angle (delta 1 frame); vo.eval also computes
the full-pose APE and the KITTI drift, which evo does not have (so the ratio is conservative).
The numbers of both tools are compared (max relative difference printed), then the timings and the
ratio evo / ours.  File reading is timed separately and not part of the ratio.

    .venv/bin/python benchmarks/bench_eval.py [--kitti-dir DIR] [--n 200000] [--repeat 3]
"""
from __future__ import annotations

import argparse
import copy
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from vo.eval import Trajectory, evaluate  # noqa: E402
from vo.dataset.kitti import read_poses  # noqa: E402

STATS = ("rmse", "mean", "median", "std", "min", "max", "sse")


def generated_pair(n: int, seed: int = 0):
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    dt = 0.1
    yaw = np.cumsum(np.convolve(rng.normal(0, 0.02, n + 200), np.ones(200) / 200, "same")[:n])
    R = Rotation.from_euler("YXZ", np.stack([yaw, 0.01 * np.sin(np.arange(n) * 1e-3),
                                             0.01 * np.cos(np.arange(n) * 7e-4)], 1)).as_matrix()
    gt = np.tile(np.eye(4), (n, 1, 1))
    gt[:, :3, :3] = R
    gt[:, :3, 3] = np.cumsum(R[:, :, 2] * 10 * dt, axis=0)
    rel = np.linalg.inv(gt[:-1]) @ gt[1:]
    noise = np.tile(np.eye(4), (n - 1, 1, 1))
    noise[:, :3, :3] = Rotation.from_rotvec(rng.normal(0, 2e-4, (n - 1, 3))).as_matrix()
    noise[:, :3, 3] = rng.normal(0, 5e-3, (n - 1, 3))
    rel = rel @ noise
    est = np.empty_like(gt)
    est[0] = gt[0]
    # integrate the perturbed relative motions (setup only, not timed)
    for k in range(n - 1):
        est[k + 1] = est[k] @ rel[k]
    t_gt = np.arange(n) * dt + 1000.0
    t_est = t_gt + rng.uniform(-0.003, 0.003, n)
    return gt, est, t_gt, t_est


def run_ours(gt, est, t_gt=None, t_est=None):
    ev = evaluate(Trajectory(gt, t_gt, "gt"), Trajectory(est, t_est, "est"), align="se3", rpe_delta=1)
    return {"ape_t": ev.ate_trans.as_dict(), "ape_r": ev.ate_rot.as_dict(),
            "rpe_t": ev.rpe_trans.as_dict(), "rpe_r": ev.rpe_rot.as_dict(),
            "kitti": (ev.kitti.t_rel_pct, ev.kitti.r_rel_deg_per_100m, ev.kitti.segments)}


def run_evo(ref, est):
    from evo.core import metrics, sync

    ref = copy.deepcopy(ref)
    est = copy.deepcopy(est)
    if hasattr(ref, "timestamps"):
        ref, est = sync.associate_trajectories(ref, est, max_diff=0.01)
    est.align(ref)
    out = {}
    for key, rel in (("ape_t", metrics.PoseRelation.translation_part),
                     ("ape_r", metrics.PoseRelation.rotation_angle_deg)):
        m = metrics.APE(rel)
        m.process_data((ref, est))
        out[key] = m.get_all_statistics()
    for key, rel in (("rpe_t", metrics.PoseRelation.translation_part),
                     ("rpe_r", metrics.PoseRelation.rotation_angle_deg)):
        m = metrics.RPE(rel, 1, metrics.Unit.frames)
        m.process_data((ref, est))
        out[key] = m.get_all_statistics()
    return out


def best_time(fn, repeat):
    best, out = float("inf"), None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def max_rel_diff(ours, theirs, coord_scale):
    """Largest relative difference, and whether every statistic agrees to 1e-9 relative or, for
    values near zero, to float64's resolution of the coordinates (4 eps max|p|: evo forms
    relative poses as -R^T t_i + R^T t_j and so loses that much absolutely; we subtract first)."""
    worst, where, ok = 0.0, "", True
    floor = 4 * np.finfo(float).eps * coord_scale
    for key in ("ape_t", "ape_r", "rpe_t", "rpe_r"):
        for s in STATS:
            a, b = ours[key][s], float(theirs[key][s])
            d = abs(a - b) / max(abs(b), 1e-300)
            ok &= abs(a - b) <= 1e-9 * abs(b) + (floor if key.endswith("_t") else 0.0) + 1e-14
            if d > worst:
                worst, where = d, f"{key}.{s}: ours {a!r} evo {b!r}"
    return worst, where, ok


def report(name, n, t_ours, t_evo, ours, theirs, coord_scale):
    diff, where, ok = max_rel_diff(ours, theirs, coord_scale)
    print(f"\n== {name}: {n} poses")
    print(f"  ATE trans rmse  ours {ours['ape_t']['rmse']:.9f}   evo {float(theirs['ape_t']['rmse']):.9f}")
    print(f"  ATE rot rmse    ours {ours['ape_r']['rmse']:.9f}   evo {float(theirs['ape_r']['rmse']):.9f}")
    print(f"  RPE trans rmse  ours {ours['rpe_t']['rmse']:.9f}   evo {float(theirs['rpe_t']['rmse']):.9f}")
    print(f"  RPE rot rmse    ours {ours['rpe_r']['rmse']:.9f}   evo {float(theirs['rpe_r']['rmse']):.9f}")
    print(f"  KITTI drift     ours t_rel {ours['kitti'][0]:.6f} %  r_rel {ours['kitti'][1]:.6f} deg/100m "
          f"({ours['kitti'][2]} segments; evo: n/a)")
    print(f"  max relative difference over 28 statistics: {diff:.2e} ({where})")
    print(f"  agreement: {'identical (1e-9 relative, or float64 resolution of the coordinates)' if ok else 'MISMATCH'}")
    print(f"  time  ours (ATE+RPE+KITTI drift) {t_ours * 1e3:9.1f} ms   evo (ATE+RPE) {t_evo * 1e3:9.1f} ms   "
          f"ratio evo/ours {t_evo / t_ours:6.1f}x", flush=True)
    return ok


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kitti-dir", default="/work/shared/data/kitti00")
    ap.add_argument("--n", type=int, default=200_000, help="poses of the generated pair")
    ap.add_argument("--repeat", type=int, default=3, help="runs of ours (best is kept); evo runs once on --n")
    args = ap.parse_args(argv)

    from evo.core.trajectory import PoseTrajectory3D
    from evo.tools import file_interface

    ok = True
    gt_path = os.path.join(args.kitti_dir, "KITTI_00_gt.txt")
    est_path = os.path.join(args.kitti_dir, "KITTI_00_ORB.txt")
    if os.path.exists(gt_path) and os.path.exists(est_path):
        t = time.perf_counter()
        gt, est = read_poses(gt_path), read_poses(est_path)
        t_read_ours = time.perf_counter() - t
        t = time.perf_counter()
        e_gt = file_interface.read_kitti_poses_file(gt_path)
        e_est = file_interface.read_kitti_poses_file(est_path)
        t_read_evo = time.perf_counter() - t
        print(f"KITTI 00 file reading (not in the ratio): ours {t_read_ours * 1e3:.1f} ms, evo {t_read_evo * 1e3:.1f} ms")
        t_ours, ours = best_time(lambda: run_ours(gt, est), args.repeat)
        t_evo, theirs = best_time(lambda: run_evo(e_gt, e_est), max(1, args.repeat))
        ok &= report("KITTI 00 (GT vs ORB-SLAM2)", len(gt), t_ours, t_evo, ours, theirs,
                     np.abs(gt[:, :3, 3]).max())
    else:
        print(f"KITTI 00 pair not found in {args.kitti_dir}; skipping it")

    print(f"\ngenerating a {args.n}-pose timestamped pair ...", flush=True)
    gt, est, t_gt, t_est = generated_pair(args.n)
    e_gt = PoseTrajectory3D(poses_se3=list(gt), timestamps=t_gt)
    e_est = PoseTrajectory3D(poses_se3=list(est), timestamps=t_est)
    t_ours, ours = best_time(lambda: run_ours(gt, est, t_gt, t_est), args.repeat)
    t_evo, theirs = best_time(lambda: run_evo(e_gt, e_est), 1)
    ok &= report("generated pair with association", args.n, t_ours, t_evo, ours, theirs,
                 np.abs(gt[:, :3, 3]).max())
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
