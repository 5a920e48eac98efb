"""Progress of a batch: what the engines report, what `run_batch` passes to its `on_progress` callback,
and the bar `vogen batch` draws from it.

The engines call a `Tracker` (frames rendered by a running job, a job finished, an attempt failed);
the tracker keeps the batch's totals and hands each change to `on_progress` as a `BatchProgress`.
`ProgressBar` is such a callback: one tqdm bar on stderr over all frames of the batch, and one line
per failed attempt.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass

from tqdm import tqdm

from generator.batch.plan import Job, Plan
from vo.progress import bars_enabled


@dataclass(frozen=True)
class BatchProgress:
    """One change of a batch's progress.

    event: "start" (before the first job; frames_done counts the sequences already complete),
    "frames" (a running job rendered `frames` more), "job_done", "job_failed" (an attempt failed:
    `message`, one line; `retrying`: the job runs again) or "end" (the engine has stopped)."""
    event: str
    frames_done: int       # frames of the batch that exist: complete sequences + what running jobs rendered
    frames_total: int
    jobs_done: int
    jobs_total: int
    job: Job | None = None
    frames: int = 0
    message: str = ""
    retrying: bool = False


class Tracker:
    """The batch's totals, updated by the engines; each update goes to `on_progress` (when given)."""

    def __init__(self, plan: Plan, states: dict[str, str], on_progress=None):
        self.plan = plan
        self.on_progress = on_progress
        frames = {v.sequence: j.frames for j, v in plan.variants}
        self.frames_total = sum(frames.values())
        self.frames_done = sum(frames[s] for s, st in states.items() if st == "done")
        self.jobs_total = len(plan.jobs)
        # Jobs complete at the start run too (run_job verifies them): a set, so that none counts twice.
        self._done = {j.index for j in plan.jobs if all(states[v.sequence] == "done" for v in j.variants)}
        self.live: dict[int, int] = {}      # job index -> frames its running attempt has rendered
        self.rendered_frames = 0            # frames rendered or composited by this run
        self.job_seconds: list[float] = []  # run_job's own seconds per finished job (benchmarks)
        self._emit("start")

    @property
    def jobs_done(self) -> int:
        return len(self._done)

    def _emit(self, event: str, job: Job | None = None, frames: int = 0, message: str = "",
              retrying: bool = False) -> None:
        if self.on_progress is not None:
            self.on_progress(BatchProgress(event, self.frames_done, self.frames_total, self.jobs_done,
                                           self.jobs_total, job, frames, message, retrying))

    def frames(self, job_index: int, n: int) -> None:
        self.live[job_index] = self.live.get(job_index, 0) + n
        self.frames_done += n
        self._emit("frames", self.plan.jobs[job_index], n)

    def job_done(self, job: Job, stats: dict) -> None:
        live = self.live.pop(job.index, 0)
        n = stats.get("frames", 0)
        # Skipped variants were counted at the start; composited frames arrive only here.
        self.frames_done += n - live
        self.rendered_frames += n
        self.job_seconds.append(float(stats.get("seconds", 0.0)))
        self._done.add(job.index)
        self._emit("job_done", job, n)

    def job_failed(self, job: Job, message: str, retrying: bool) -> None:
        self.frames_done -= self.live.pop(job.index, 0)
        self._emit("job_failed", job, message=message, retrying=retrying)

    def end(self) -> None:
        self._emit("end")


class ProgressBar:
    """An `on_progress` callback for `vogen batch`: a bar over all frames still to render (jobs
    done/total, frames/s and ETA) on stderr, unless `enabled` is false or TQDM_DISABLE is set, and a
    line `vogen batch: JOB failed: WHY; retrying|giving up` per failed attempt (always printed)."""

    def __init__(self, enabled: bool = True):
        self.enabled = enabled   # False: --no-progress / --quiet (TQDM_DISABLE is read when the bar starts)
        self.bar = None

    def __call__(self, p: BatchProgress) -> None:
        if p.event == "start":
            self.close()
            self.bar = tqdm(total=p.frames_total, initial=p.frames_done, unit="frame", desc="batch",
                            disable=not bars_enabled(self.enabled), file=sys.stderr, dynamic_ncols=True,
                            smoothing=0.1)
            self._post(p)
            return
        if self.bar is None:
            return
        if p.event == "end":
            self.close()
            return
        self.bar.update(p.frames_done - self.bar.n)
        if p.event == "job_done":
            self._post(p)
            self.bar.refresh()
        elif p.event == "job_failed":
            self.bar.write(f"vogen batch: {p.job.label()} failed: {p.message}"
                           + ("; retrying" if p.retrying else "; giving up"), file=sys.stderr)

    def _post(self, p: BatchProgress) -> None:
        self.bar.set_postfix_str(f"jobs {p.jobs_done}/{p.jobs_total}", refresh=False)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
