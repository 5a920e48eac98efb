"""Running a batch: validate the plan, check and lock the output folder, write its index, run the jobs
on the local pool or on Ray, and return what was done.

Output (DIR = out_dir):
    DIR/sequences/NN/..., DIR/poses/NN.txt   one KITTI sequence per (job, weather variant)
    DIR/index.csv, DIR/splits.yaml, DIR/batch.yaml   see generator.batch.output

Modules: plan (the plan format, expanded to jobs), validate (checks before anything runs, the dry-run
listing), output (DIR's state, lock and index), jobs (one job, idempotent), pool (the local engine),
ray_engine (the Ray engine), progress (what the engines report, the bar).

Every job of the plan is run, also those whose sequences look finished: `run_job` verifies every file's
sha256 (cheap) and redoes a sequence whose files changed, so a rerun after any interruption completes
the batch with the bytes an uninterrupted run writes.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from generator.batch.jobs import clean_job
from generator.batch.output import OutputLock, inspect_out, remove_empty_scratch, write_index
from generator.batch.plan import Plan, load_plan
from generator.batch.pool import run_local
from generator.batch.progress import ProgressBar, Tracker
from generator.batch.ray_engine import run_ray, start_ray
from generator.batch.validate import default_workers, dry_run_text, validate_plan
from generator.errors import UserError

ENGINES = ("local", "ray")


@dataclass
class BatchResult:
    """What a finished `run_batch` did."""
    out: Path                    # DIR, resolved
    jobs: int                    # jobs of the plan
    sequences: int               # sequences of the plan (all complete now)
    todo_jobs: int               # jobs that had sequences to make when the run started
    frames: int                  # frames rendered or composited by this run
    seconds: float               # wall time of the run (from the engine's start)
    job_seconds: list[float] = field(default_factory=list)  # run_job's own seconds per job
    failures: list[str] = field(default_factory=list)       # one line per failed job (BatchFailed)

    def summary(self) -> str:
        """The line `vogen batch` prints on success."""
        rate = self.frames / self.seconds if self.seconds > 0 else 0.0
        return (f"batch: {self.sequences} sequences complete in {self.out} ({self.todo_jobs} of {self.jobs} "
                f"jobs run, {self.frames} frames in {self.seconds:.1f} s, {rate:.1f} frames/s); "
                f"index {self.out / 'index.csv'}, splits {self.out / 'splits.yaml'}")


class BatchFailed(Exception):
    """Some jobs failed after their retries; the message is one line, `result` holds the details.
    Not a UserError: `vogen batch` exits with status 1 (a rerun retries the failed jobs)."""

    def __init__(self, result: BatchResult):
        f = result.failures
        super().__init__(f"{len(f)} of {result.jobs} jobs failed: {f[0]}"
                         + (f" (and {len(f) - 1} more)" if len(f) > 1 else "")
                         + "; rerun the same command to retry them")
        self.result = result


def open_plan(plan_path: str | Path, engine: str = "local", workers: int | None = None,
              ray_address: str | None = None) -> Plan:
    """The plan file, expanded, with the run's arguments checked (UserError, one line, on either).
    The renderer's checks are `validate_plan`'s."""
    plan = load_plan(plan_path)
    if engine not in ENGINES:
        raise UserError(f"--engine {engine!r}: use local or ray")
    if workers is not None and workers < 1:
        raise UserError(f"--workers must be >= 1, got {workers}")
    if ray_address and engine != "ray":
        raise UserError("--ray-address needs --engine ray")
    return plan


def run_batch(plan_path: str | Path, out_dir: str | Path, engine: str = "local", workers: int | None = None,
              ray_address: str | None = None, on_progress=None) -> BatchResult:
    """Make every sequence of the plan exist and be complete in `out_dir`.

    engine "local": `workers` spawned processes (default: all cores); "ray": Ray tasks, on the cluster
    at `ray_address` or on a local Ray started with `workers` CPUs (this process's Ray when it is
    already connected). `on_progress(BatchProgress)` is called on every change of progress
    (generator.batch.progress; ProgressBar draws `vogen batch`'s bar). Raises UserError (one line) on
    bad input, before anything is written, and BatchFailed when jobs failed after their retries."""
    plan = open_plan(plan_path, engine, workers, ray_address)
    validate_plan(plan)
    out = Path(out_dir).resolve()
    states = inspect_out(plan, out)
    ray, own_ray = start_ray(ray_address, workers) if engine == "ray" else (None, False)
    t0 = time.perf_counter()
    try:
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise UserError(f"cannot create --out {out}: {e.strerror or e}") from None
        with OutputLock(out):
            write_index(plan, out)
            todo = [j for j in plan.jobs if any(states[v.sequence] != "done" for v in j.variants)]
            tracker = Tracker(plan, states, on_progress)
            try:
                if engine == "local":
                    failures = run_local(plan, out, plan.jobs, default_workers(workers), tracker)
                else:
                    failures = run_ray(ray, plan, out, plan.jobs, tracker)
            finally:
                tracker.end()
                remove_empty_scratch(out)
    except BaseException:
        if own_ray:  # our local Ray is gone with its workers: remove what their cancelled jobs left
            ray.shutdown()
            own_ray = False
            for job in plan.jobs:
                clean_job(out, job)
            remove_empty_scratch(out)
        raise
    finally:
        if own_ray:
            ray.shutdown()
    result = BatchResult(out, len(plan.jobs), len(plan.variants), len(todo), tracker.rendered_frames,
                         time.perf_counter() - t0, tracker.job_seconds, failures)
    if failures:
        raise BatchFailed(result)
    return result
