"""The Ray engine: the same `run_job` as Ray tasks, with the plan's resource hints and Ray's own
bounded retries (a task whose worker dies is retried by Ray; its leftovers are removed by the next
attempt, since `run_job` is idempotent). Ray is an optional extra (`pip install 'vogen[ray]'`): it is
imported by `start_ray` only, when a batch runs with `--engine ray`.
"""
from __future__ import annotations

import logging
import os
import socket
import sys
import tempfile
from pathlib import Path

from generator.batch.jobs import clean_job, failure_line, run_job
from generator.batch.plan import Job, Plan
from generator.batch.progress import Tracker
from generator.errors import UserError


def _import_ray():
    try:
        import ray  # the optional extra: only here, so that the local engine never needs it
    except ImportError:
        raise UserError("--engine ray needs Ray: pip install 'vogen[ray]' (or pip install ray)") from None
    return ray


def _check_reachable(address: str) -> None:
    a = address
    if a in ("auto", "local"):
        return
    if a.startswith("ray://"):
        a = a[len("ray://"):]
    host, sep, port = a.rpartition(":")
    if not sep or not port.isdigit() or not host:
        raise UserError(f"--ray-address {address!r}: expected HOST:PORT, ray://HOST:PORT or auto")
    try:
        with socket.create_connection((host, int(port)), timeout=5.0):
            pass
    except OSError as e:
        raise UserError(f"--ray-address {address}: cannot reach a Ray cluster there "
                        f"({e.strerror or e}); start one with 'ray start --head' or fix the address") from None


class _native_stderr_quiet:
    """Send file descriptor 2 to a scratch file for a while (what Ray prints there is dropped)."""

    def __enter__(self):
        sys.stderr.flush()
        self.saved = os.dup(2)
        self.tmp = tempfile.TemporaryFile()
        os.dup2(self.tmp.fileno(), 2)
        return self

    def __exit__(self, *exc):
        sys.stderr.flush()
        os.dup2(self.saved, 2)
        os.close(self.saved)
        self.tmp.close()


def start_ray(address: str | None, workers: int | None):
    """Connect to Ray; returns the module and whether we started or joined it ourselves (then the
    caller shuts it down). A process already connected to Ray (a notebook, a test) keeps its Ray."""
    ray = _import_ray()
    if ray.is_initialized():
        if address:
            raise UserError("--ray-address given, but this process is already connected to Ray")
        return ray, False

    if address:
        _check_reachable(address)
    kw = dict(include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING,
              configure_logging=True)
    try:
        with _native_stderr_quiet():  # Ray's C++ core logs each failed connection attempt to fd 2
            if address:
                ray.init(address=address, **kw)
            else:
                ray.init(num_cpus=workers or os.cpu_count() or 1, **kw)
    except Exception as e:  # noqa: BLE001 - Ray raises many kinds; all mean "no cluster"
        raise UserError(f"cannot start Ray{f' at {address}' if address else ''}: {failure_line(e)}") from None
    return ray, True


def _ray_job(job_dict: dict, out_dir: str) -> dict:
    try:
        return run_job(job_dict, out_dir)
    except UserError as e:  # bad input: returned, not raised, so that Ray does not retry it
        return {"fatal": str(e)}


def run_ray(ray, plan: Plan, out: Path, jobs: list[Job], progress: Tracker) -> list[str]:
    """Runs `jobs` as Ray tasks; returns the failure lines (empty when all finished)."""
    res = plan.resources
    opts = {"num_cpus": res.get("num_cpus", 1), "max_retries": plan.retries, "retry_exceptions": True}
    if "memory_gb" in res:
        opts["memory"] = int(res["memory_gb"] * 2 ** 30)
    task = ray.remote(**opts)(_ray_job)
    refs = {task.remote(j.to_dict(), str(out)): j for j in jobs}
    pending = list(refs)
    failures = []
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1, timeout=1.0)
            for r in done:
                job = refs[r]
                try:
                    stats = ray.get(r)
                    if "fatal" in stats:
                        clean_job(out, job)
                        progress.job_failed(job, stats["fatal"], False)
                        failures.append(f"{job.label()}: {stats['fatal']}")
                    else:
                        progress.job_done(job, stats)
                except Exception as e:  # noqa: BLE001 - a RayTaskError/WorkerCrashedError after retries
                    clean_job(out, job)
                    msg = failure_line(getattr(e, "cause", None) or e)
                    progress.job_failed(job, msg, False)
                    failures.append(f"{job.label()}: {msg} (after {plan.retries + 1} attempts)")
    except BaseException:
        for r in pending:
            ray.cancel(r, force=True)
        raise
    return failures
