"""Ego speed and yaw-rate distributions in traffic vs the real KITTI 00 ground truth.

    .venv/bin/python benchmarks/bench_traffic_kitti.py [--frames 4541] [--traffic 0 40] [--preset town]
        [--gt ../shared/data/kitti00/KITTI_00_gt.txt] [--seed 0]

KITTI 00 is 4541 frames at 10 Hz in a residential area (Karlsruhe); its speed comes from the
ground-truth camera positions, its yaw rate from the relative rotation about the camera's y axis.
The ego is simulated (MuJoCo, no rendering) with the same frame count at each --traffic level.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def kitti_profile(path: Path, fps: float = 10.0):
    P = np.loadtxt(path).reshape(-1, 3, 4)
    t = P[:, :, 3]
    speed = np.linalg.norm(np.diff(t, axis=0), axis=1) * fps
    R = P[:, :, :3]
    rel = np.einsum("kji,kjl->kil", R[:-1], R[1:])      # R_k^T R_k+1
    yaw = np.arctan2(rel[:, 0, 2], rel[:, 2, 2]) * fps  # about camera y (down)
    return speed, yaw


def stats(speed, yaw) -> dict:
    s, w = np.asarray(speed), np.abs(np.asarray(yaw))
    return {"mean": s.mean(), "std": s.std(), "p10": np.percentile(s, 10), "p50": np.percentile(s, 50),
            "p90": np.percentile(s, 90), "max": s.max(), "stopped": (s < 0.5).mean(),
            "yaw_mean": np.degrees(w.mean()), "yaw_p50": np.degrees(np.percentile(w, 50)),
            "yaw_p90": np.degrees(np.percentile(w, 90)), "yaw_p99": np.degrees(np.percentile(w, 99)),
            "yaw_gt5": (np.degrees(w) > 5).mean()}


def simulate(preset: str, seed: int, frames: int, level: float):
    from generator.simulation import simulate_ego
    from generator.traffic import TrafficRun
    from scenes.build import build_world
    from scenes.presets import load_preset

    world = build_world(preset, seed, min_route_length_m=frames / 10.0 * 36.0 + 200.0)
    run = TrafficRun(world, level, seed, 10.0, first_id=60000) if level > 0 else None
    t0 = time.perf_counter()
    traj = simulate_ego(world.route, frames, 10.0, seed=seed, params=load_preset(preset).get("simulation"),
                        traffic=run)
    return traj.speed_mps[1:], traj.yaw_rate[1:], time.perf_counter() - t0, run


def main() -> None:
    from scipy.stats import wasserstein_distance

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=4541)
    ap.add_argument("--traffic", type=float, nargs="+", default=[0.0, 40.0])
    ap.add_argument("--preset", default="town")
    ap.add_argument("--seed", type=int, default=0)
    # KITTI 00's ground truth is not part of the repository: the team's shared data folder beside the
    # checkout when it is there, else a path given with --gt.
    shared = ROOT.parent / "shared/data/kitti00/KITTI_00_gt.txt"
    ap.add_argument("--gt", default=str(shared) if shared.is_file() else None,
                    help="KITTI 00 ground-truth poses (default: ../shared/data/kitti00/KITTI_00_gt.txt)")
    args = ap.parse_args()
    if args.gt is None or not Path(args.gt).is_file():
        ap.exit(2, f"bench_traffic_kitti: error: KITTI 00 poses not found ({args.gt or shared}); "
                   f"pass --gt PATH to KITTI's poses/00.txt\n")
    ks, kw = kitti_profile(Path(args.gt))
    rows = [("KITTI 00 (real)", stats(ks, kw), None)]
    for lvl in args.traffic:
        s, w, sec, run = simulate(args.preset, args.seed, args.frames, lvl)
        note = f"{sec:.0f} s sim"
        if run is not None:
            note += f", {run.sim.counts['vehicles']} vehicles, {run.sim.counts['pedestrians']} pedestrians"
        rows.append((f"{args.preset} --traffic {lvl:g}", stats(s, w),
                     (wasserstein_distance(s, ks), np.degrees(wasserstein_distance(np.abs(w), np.abs(kw))), note)))
    print(f"ego speed (m/s) and |yaw rate| (deg/s) over {args.frames} frames at 10 Hz")
    print(f"{'':26} {'mean':>5} {'std':>5} {'p10':>5} {'p50':>5} {'p90':>5} {'max':>5} {'stop%':>6} | "
          f"{'|w|mean':>7} {'p50':>5} {'p90':>5} {'p99':>5} {'>5d/s%':>6} | W1 speed, W1 yaw")
    for name, st, extra in rows:
        line = (f"{name:26} {st['mean']:5.2f} {st['std']:5.2f} {st['p10']:5.2f} {st['p50']:5.2f} {st['p90']:5.2f} "
                f"{st['max']:5.2f} {100 * st['stopped']:6.1f} | {st['yaw_mean']:7.2f} {st['yaw_p50']:5.2f} "
                f"{st['yaw_p90']:5.2f} {st['yaw_p99']:5.2f} {100 * st['yaw_gt5']:6.1f} |")
        if extra:
            line += f" {extra[0]:.2f} m/s, {extra[1]:.2f} deg/s ({extra[2]})"
        print(line)


if __name__ == "__main__":
    main()
