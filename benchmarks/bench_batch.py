"""Batch benchmark: jobs per hour and frames/s of `vogen batch --engine local` with 1 and 2 workers,
the scaling ratio (target: 2 workers >= 1.7x one), the per-job overhead of the pool against rendering
the same jobs in one process, and optionally the Ray engine on the same plan.

    .venv/bin/python benchmarks/bench_batch.py [--jobs 6] [--frames 20] [--size 620x188] [--ray]
                                               [--weather fog:50] [--json]

Every run writes into its own temporary folder. CPU seconds (user + sys of the workers) are printed
beside the wall time: on a machine shared with other work, the wall-time ratio measures the share of
the cores we got, the CPU time what the jobs cost.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def plan_text(jobs: int, frames: int, size: str, weather: str | None) -> str:
    w, h = (int(x) for x in size.lower().split("x"))
    wx = "[clear]"
    if weather:
        kind, dens = weather.split(":")
        wx = f"[clear, {{kind: {kind}, density: {float(dens):g}}}]"
    return (f"presets: [town]\nseeds: {{from: 1, to: {jobs}}}\nframes: {frames}\nweather: {wx}\n"
            f"width: {w}\nheight: {h}\npreview: false\n")


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(plan: Path, engine: str, workers: int) -> dict:
    from generator.batch.run import run_batch

    with tempfile.TemporaryDirectory() as tmp:
        cpu0 = children_cpu()
        t0 = time.perf_counter()
        s = run_batch(str(plan), str(Path(tmp) / "data"), engine=engine, workers=workers)
        wall = time.perf_counter() - t0
        cpu = children_cpu() - cpu0
    return {"engine": engine, "workers": workers, "wall_s": wall, "jobs": s.jobs, "frames": s.frames,
            "jobs_per_h": s.jobs / wall * 3600, "frames_per_s": s.frames / wall,
            "job_s_mean": sum(s.job_seconds) / len(s.job_seconds), "workers_cpu_s": cpu}


def in_process(plan: Path) -> dict:
    """The same jobs rendered one after the other in this process (no pool): the baseline."""
    from generator.batch.jobs import run_job
    from generator.batch.plan import load_plan

    p = load_plan(plan)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        for j in p.jobs:
            run_job(j.to_dict(), tmp)
        return {"wall_s": time.perf_counter() - t0, "jobs": len(p.jobs)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=6)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--size", default="620x188")
    ap.add_argument("--weather", default=None, help="add a composited variant per job, e.g. fog:50")
    ap.add_argument("--ray", action="store_true", help="also run --engine ray with 2 workers")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
    with tempfile.TemporaryDirectory() as tmp:
        plan = Path(tmp) / "plan.yaml"
        plan.write_text(plan_text(a.jobs, a.frames, a.size, a.weather))
        load0 = os.getloadavg()[0]
        base = in_process(plan)
        rows = [run(plan, "local", 1), run(plan, "local", 2)]
        if a.ray:
            rows.append(run(plan, "ray", 2))
        load1 = os.getloadavg()[0]
    one, two = rows[0], rows[1]
    result = {"plan": {"jobs": a.jobs, "frames": a.frames, "size": a.size, "weather": a.weather},
              "in_process_s": base["wall_s"], "runs": rows,
              "scaling_2_over_1": one["wall_s"] / two["wall_s"],
              "pool_overhead_per_job_s": (one["wall_s"] - base["wall_s"]) / a.jobs,
              "cpus": os.cpu_count(), "loadavg_before_after": [load0, load1]}
    if a.json:
        print(json.dumps(result, indent=2))
        return
    print(f"plan: {a.jobs} jobs x {a.frames} frames at {a.size}" + (f", + {a.weather}" if a.weather else "")
          + f"; {os.cpu_count()} CPUs, load average {load0:.1f} before, {load1:.1f} after")
    print(f"in one process, serial: {base['wall_s']:.1f} s")
    print(f"{'engine':<7} {'workers':>7} {'wall s':>8} {'jobs/h':>8} {'frames/s':>9} {'s/job':>7} {'CPU s':>7}")
    for r in rows:
        print(f"{r['engine']:<7} {r['workers']:>7} {r['wall_s']:>8.1f} {r['jobs_per_h']:>8.0f} "
              f"{r['frames_per_s']:>9.2f} {r['job_s_mean']:>7.2f} {r['workers_cpu_s']:>7.1f}")
    print(f"scaling 2 workers / 1 worker: {result['scaling_2_over_1']:.2f}x (target >= 1.7x)")
    print(f"pool overhead per job (1 worker vs in-process): {result['pool_overhead_per_job_s']:+.2f} s")


if __name__ == "__main__":
    main()
