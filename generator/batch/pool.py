"""The local engine: a pool of spawned worker processes on this machine.

Spawn, not fork: each worker creates its own GL context, and pyrender/OSMesa is not fork-safe once GL
is initialised. Each worker runs one job at a time and has its own pipe, so the driver always knows
which job a dead worker held: that job's leftovers are removed (generator.batch.jobs.clean_job) and it
is queued again until the plan's retries are spent. A UserError inside a job (bad input, the same on
every attempt) is never retried.
"""
from __future__ import annotations

import ctypes
import multiprocessing as mp
import os
import signal
import threading
import time
from collections import deque
from multiprocessing.connection import wait
from pathlib import Path

from generator.batch.jobs import clean_job, failure_line, run_job
from generator.batch.plan import Job, Plan
from generator.batch.progress import Tracker
from generator.errors import UserError

PR_SET_PDEATHSIG = 1  # prctl(2), Linux


def _watch_parent(parent: int) -> None:
    """Exit when the driver is gone (so an orphan never keeps writing into DIR after a kill)."""
    try:
        ctypes.CDLL(None).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass

    def loop():
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(1.0)

    threading.Thread(target=loop, daemon=True).start()


def _worker_main(conn, out_dir: str, parent: int) -> None:
    """A pool worker: jobs arrive on `conn`; frames, results and errors go back on it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the driver handles Ctrl-C and stops us with SIGTERM

    def _term(*_):
        raise SystemExit(143)  # unwinds the render: the writer removes its staging folder

    signal.signal(signal.SIGTERM, _term)
    _watch_parent(parent)

    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        idx = job["index"]
        try:
            stats = run_job(job, out_dir, on_frame=lambda k, total: conn.send(("frames", idx, 1)))
            conn.send(("done", idx, stats))
        except SystemExit:
            raise
        except UserError as e:  # bad input: the same on every attempt, never retried
            conn.send(("fatal", idx, str(e)))
        except BaseException as e:  # noqa: BLE001 - reported to the driver, which retries
            conn.send(("error", idx, failure_line(e)))


class _Worker:
    def __init__(self, ctx, out: Path):
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child, str(out), os.getpid()), daemon=True,
                                name="vogen-batch-worker")
        self.proc.start()
        child.close()
        self.job: Job | None = None

    def stop(self, timeout: float = 10.0) -> None:
        if self.proc.is_alive():
            try:
                self.conn.send(None)
            except OSError:
                pass
            if self.job is not None:
                self.proc.terminate()
        self.proc.join(timeout)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join()
        self.conn.close()


def run_local(plan: Plan, out: Path, jobs: list[Job], workers: int, progress: Tracker) -> list[str]:
    """Runs `jobs` on `workers` spawned processes; returns the failure lines (empty when all finished)."""
    ctx = mp.get_context("spawn")
    queue = deque(jobs)
    attempts: dict[int, int] = {}
    failures: list[str] = []
    pool = [_Worker(ctx, out) for _ in range(max(1, min(workers, len(jobs))))]

    def failed(w: _Worker, message: str, fatal: bool = False) -> None:
        job = w.job
        w.job = None
        clean_job(out, job)
        retry = attempts[job.index] <= plan.retries and not fatal
        progress.job_failed(job, message, retry)
        if retry:
            queue.append(job)
        else:
            failures.append(f"{job.label()}: {message} (after {attempts[job.index]} attempts)")

    try:
        while queue or any(w.job for w in pool):
            for i, w in enumerate(pool):
                if w.job is None and queue:
                    job = queue[0]
                    try:
                        w.conn.send(job.to_dict())
                    except OSError:  # died while idle: replace it; the job was not started
                        w.stop(1.0)
                        pool[i] = _Worker(ctx, out)
                        continue
                    queue.popleft()
                    attempts[job.index] = attempts.get(job.index, 0) + 1
                    w.job = job
            busy = [w for w in pool if w.job is not None]
            wait([w.conn for w in busy] + [w.proc.sentinel for w in busy], timeout=1.0)
            for i, w in enumerate(pool):
                if w.job is None:
                    continue
                dead = False
                try:
                    while w.job is not None and w.conn.poll():
                        kind, idx, payload = w.conn.recv()
                        if kind == "frames":
                            progress.frames(idx, payload)
                        elif kind == "done":
                            progress.job_done(w.job, payload)
                            w.job = None
                        elif kind in ("error", "fatal"):
                            failed(w, payload, fatal=kind == "fatal")
                except (EOFError, OSError):
                    dead = True
                if w.job is not None and (dead or not w.proc.is_alive()):
                    w.proc.join(5)
                    code = w.proc.exitcode
                    how = f"signal {-code}" if code is not None and code < 0 else f"exit code {code}"
                    failed(w, f"worker process {w.proc.pid} died ({how})")
                    w.stop(1.0)
                    pool[i] = _Worker(ctx, out)
    finally:
        in_flight = [w.job for w in pool if w.job is not None]
        for w in pool:
            w.stop()
        for job in in_flight:  # an interrupted job leaves nothing half-written
            clean_job(out, job)
    return failures
