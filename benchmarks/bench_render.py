"""Render benchmark: frames per second of the whole `vogen render` pipeline at 1241x376 with every
output written, the share of each stage, and peak memory for 100 and 1000 frames.

    .venv/bin/python benchmarks/bench_render.py [--frames 100 1000] [--preset town] [--traffic 0 60]

`--traffic` levels (default 0 = empty streets, the historical baseline); with several levels each
frame count runs at each level and the frame-rate ratio to the first level is printed (target for
--traffic 60: >= 70 % of the empty-street rate).

Each run is a separate process (peak RSS is per process), rendering into a temporary folder.
Target on a 2-core machine: >= 5 frames/s for the default preset, memory flat in sequence length.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile

CHILD = r"""
import json, resource, sys, time
from generator.pipeline import RenderOptions, render_sequence
frames, preset, out, traffic = int(sys.argv[1]), sys.argv[2], sys.argv[3], float(sys.argv[4])
o = RenderOptions(preset=preset, frames=frames, out_dir=out, progress=False, preview=True, traffic=traffic)
t0 = time.perf_counter()
render_sequence(o)
wall = time.perf_counter() - t0
ru = resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({"wall": wall, "stages": o.stage_times, "cpu": ru.ru_utime + ru.ru_stime,
                  "maxrss_mb": ru.ru_maxrss / 1024}))
"""


def run(frames: int, preset: str, traffic: float = 0.0) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        r = subprocess.run([sys.executable, "-c", CHILD, str(frames), preset, tmp, str(traffic)],
                           capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"render failed:\n{r.stderr}")
        return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, nargs="+", default=[100, 1000])
    ap.add_argument("--preset", default="town")
    ap.add_argument("--traffic", type=float, nargs="+", default=[0.0],
                    help="traffic levels 0..100 (0 = empty streets); the first is the reference")
    args = ap.parse_args()
    print(f"vogen render benchmark: preset {args.preset}, 1241x376, stereo, all outputs written")
    ref: dict = {}
    for n, lvl in [(n, lvl) for n in args.frames for lvl in args.traffic]:
        res = run(n, args.preset, lvl)
        st = res["stages"]
        loop = st["render"] + st["write_wait"]
        rate = n / res["wall"]
        ref.setdefault(n, (rate, res["cpu"]))
        print(f"\n{n} frames, --traffic {lvl:g}: wall {res['wall']:.1f} s, {rate:.2f} frames/s overall "
              f"({100 * rate / ref[n][0]:.0f} % of --traffic {args.traffic[0]:g}; by CPU time "
              f"{100 * ref[n][1] / res['cpu']:.0f} %), "
              f"{n / loop:.2f} frames/s in the frame loop; peak RSS {res['maxrss_mb']:.0f} MB")
        print(f"  CPU time {res['cpu']:.1f} s = {1000 * res['cpu'] / n:.0f} ms/frame (all threads); "
              f"on 2 otherwise idle cores that bounds the rate at {2 * n / res['cpu']:.1f} frames/s "
              f"(the machine is shared: wall-clock rates drift with its load)")
        print(f"  set-up: scene {st['scene']:.2f} s, simulation {st['simulation']:.2f} s "
              f"({n / max(st['simulation'], 1e-9):.0f} frames/s), GL upload {st['upload']:.2f} s, "
              f"finish {st['finish']:.2f} s")
        total = res["wall"]
        print("  share of wall time (main thread):")
        for name, sec in list(st["passes"].items()) + [("waiting for the encoder", st["write_wait"])]:
            print(f"    {name:<24} {sec:7.2f} s  {100 * sec / total:5.1f} %  {1000 * sec / n:6.1f} ms/frame")
        print(f"  PNG encoding + sha256 + write on 2 threads (overlaps rendering): {st['encode_threads']:.2f} s "
              f"thread time, {1000 * st['encode_threads'] / n:.1f} ms/frame")


if __name__ == "__main__":
    main()
