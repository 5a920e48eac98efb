"""A plan checked before anything runs, and the `--dry-run` listing with its cost estimate.

`validate_plan` asks of every distinct render of the plan what `vogen render` would check before
building a world (generator.pipeline.resolve_inputs): nothing is started or written when it fails.
`dry_run_text` lists the expanded sequences and a rough single-core cost.
"""
from __future__ import annotations

import os

from generator.batch.plan import Plan
from generator.errors import UserError
from generator.pipeline import RenderOptions, resolve_inputs
from scenes.presets import PresetError, load_preset

# Rough single-core cost model for --dry-run, measured (CPU seconds) on the
# project's 2-core machine: per job (scene build, simulation, GL upload, worker start), per frame of the
# clean render (all passes; proportional to the pixels, x STEREO_FACTOR with the right camera), and per
# frame of each weather variant composited over it (a share of a rendered frame: compositing, PNGs).
JOB_OVERHEAD_S = 3.0
FRAME_FIXED_S = 0.03
FRAME_PER_MPIXEL_S = 0.35
STEREO_FACTOR = 1.3
WEATHER_SHARE = 0.6


def validate_plan(plan: Plan) -> None:
    """Everything a job will ask of the renderer, checked up front (nothing is started on failure):
    the options, the presets and the simulation's parameters and step budget (pipeline.resolve_inputs)."""
    if not plan.traffic_supported and any(j.traffic is not None for j in plan.jobs):
        raise UserError(f"{plan.source}: the traffic axis is not available in this version of vogen "
                        f"(the renderer has no traffic option yet); remove 'traffic'")
    for p in sorted({j.preset for j in plan.jobs}):
        try:
            load_preset(p)
        except PresetError as e:
            raise UserError(f"{plan.source}: presets: {e}") from None
    seen = set()
    for job in plan.jobs:
        for v in job.variants:
            kw = job.render_kwargs(v)
            key = tuple(sorted((k, repr(x)) for k, x in kw.items() if k != "sequence" and k != "seed"))
            if key in seen:
                continue
            seen.add(key)
            try:
                o = RenderOptions(**kw)
            except TypeError as e:
                raise UserError(f"{plan.source}: {e}") from None
            try:
                resolve_inputs(o, check_gl=False)
            except UserError as e:
                raise UserError(f"{plan.source}: {job.label()}, weather {v.weather}: {e}") from None


def default_workers(workers: int | None) -> int:
    """--workers, or all cores."""
    return workers or (os.cpu_count() or 1)


def estimate_seconds(plan: Plan) -> float:
    """Single-core seconds for the whole plan (rough; see the constants above)."""
    opts = plan.options
    w, h = opts.get("width", 1241), opts.get("height", 376)
    per_frame = FRAME_FIXED_S + FRAME_PER_MPIXEL_S * w * h / 1e6
    if opts.get("stereo", True):
        per_frame *= STEREO_FACTOR
    total = 0.0
    for job in plan.jobs:
        weathered = sum(v.weather != "clear" for v in job.variants)
        total += JOB_OVERHEAD_S + job.frames * per_frame * (1 + WEATHER_SHARE * weathered)
    return total


def _fmt_s(s: float) -> str:
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


def dry_run_text(plan: Plan, workers: int | None = None) -> str:
    """The `--dry-run` listing: one row per sequence, the fixed options and the estimated cost with
    `workers` parallel jobs (default: all cores)."""
    workers = default_workers(workers)
    lines = [f"{len(plan.jobs)} jobs, {len(plan.variants)} sequences "
             f"({sum(j.frames * len(j.variants) for j in plan.jobs)} frames):"]
    lines.append(f"{'seq':>5}  {'job':>4}  {'preset':<10} {'seed':>6} {'frames':>6} {'traffic':>7}  "
                 f"{'weather':<12} {'density':>7}  split")
    for job, v in plan.variants:
        t = "-" if job.traffic is None else f"{job.traffic:g}"
        lines.append(f"{v.sequence:>5}  {job.index:>4}  {job.preset:<10} {job.seed:>6} {job.frames:>6} "
                     f"{t:>7}  {v.weather:<12} {v.density:>7g}  {plan.split_of_seed(job.seed)}")
    if plan.options:
        lines.append("fixed options: " + ", ".join(f"{k}={v}" for k, v in sorted(plan.options.items())))
    s = estimate_seconds(plan)
    lines.append(f"estimated cost: {_fmt_s(s)} on one core, about {_fmt_s(s / max(1, workers))} with "
                 f"{workers} workers (rough model: {JOB_OVERHEAD_S:g} s per job + frames x pixels)")
    return "\n".join(lines)
