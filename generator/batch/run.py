"""`vogen batch`: validate a plan, write the batch's index, run its jobs on a local pool or on Ray.

Output (DIR = --out):
    DIR/sequences/NN/..., DIR/poses/NN.txt   one KITTI sequence per (job, weather variant)
    DIR/index.csv                             sequence -> job, preset, seed, frames, traffic, weather,
                                              density, split
    DIR/splits.yaml                           train/val/test sequence numbers (by seed) for `vogen train`
    DIR/batch.yaml                            the expanded plan; a rerun must expand to the same jobs

The local engine is a pool of spawned worker processes (spawn, not fork: each worker creates its own
GL context, and pyrender/OSMesa is not fork-safe once GL is initialised), one job at a time per
worker, each on its own pipe, so the driver always knows which job a dead worker held. The Ray engine
submits the same `run_job` as Ray tasks with resource hints and Ray's own bounded retries. Both rely on
`run_job` being idempotent (see generator/batch/jobs.py).
"""
from __future__ import annotations

import csv
import io
import os
import signal
import sys
import threading
import time
from collections import deque
from pathlib import Path

from generator.batch.plan import Job, Plan, load_plan
from generator.errors import UserError

# Rough single-core cost model for --dry-run, measured (CPU seconds) on the
# project's 2-core machine: per job (scene build, simulation, GL upload, worker start), per frame of the
# clean render (all passes; proportional to the pixels, x STEREO_FACTOR with the right camera), and per
# frame of each weather variant composited over it (a share of a rendered frame: compositing, PNGs).
JOB_OVERHEAD_S = 3.0
FRAME_FIXED_S = 0.03
FRAME_PER_MPIXEL_S = 0.35
STEREO_FACTOR = 1.3
WEATHER_SHARE = 0.6


class BatchFailed(Exception):
    """Some jobs failed after their retries; the message is one line."""


# ----------------------------------------------------------------------------- validation

def validate_plan(plan: Plan) -> None:
    """Everything a job will ask of the renderer, checked up front (nothing is started on failure):
    the options, the presets and the simulation's parameters and step budget (pipeline.resolve_inputs)."""
    from generator.pipeline import RenderOptions, resolve_inputs
    from scenes.presets import PresetError, load_preset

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


def dry_run_text(plan: Plan, workers: int) -> str:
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


# ----------------------------------------------------------------------------- output folder

def _index_csv(plan: Plan) -> str:
    buf = io.StringIO()
    wr = csv.writer(buf, lineterminator="\n")
    wr.writerow(["sequence", "job", "preset", "seed", "frames", "traffic", "weather", "density", "split"])
    for job, v in plan.variants:
        wr.writerow([v.sequence, job.index, job.preset, job.seed, job.frames,
                     "" if job.traffic is None else f"{job.traffic:g}", v.weather, f"{v.density:g}",
                     plan.split_of_seed(job.seed)])
    return buf.getvalue()


def _splits_yaml(plan: Plan) -> str:
    import yaml

    by = {"train": [], "val": [], "test": []}
    for job, v in plan.variants:
        by[plan.split_of_seed(job.seed)].append(v.sequence)
    doc = {name: {"sequences": seqs, "seeds": plan.split[name], "arg": ",".join(seqs)}
           for name, seqs in by.items()}
    head = ("# vogen batch splits, by seed: every weather variant of a seed is in the seed's split.\n"
            "# DeepVO: vogen train --data DIR --sequences <train.arg> --val <val.arg>\n")
    return head + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)


def _batch_yaml(plan: Plan) -> str:
    import yaml

    doc = {"vogen_batch": 1, "fingerprint": plan.fingerprint(), **plan.normalized()}
    return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def inspect_out(plan: Plan, out: Path) -> dict:
    """State of DIR before running: refuses a folder that holds another batch or foreign sequences."""
    import yaml

    from generator.batch.jobs import variant_state

    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out} exists and is not a folder")
    ours = False
    by = out / "batch.yaml"
    if by.is_file():
        try:
            old = yaml.safe_load(by.read_text(encoding="utf-8")) or {}
        except (OSError, yaml.YAMLError) as e:
            raise UserError(f"{by}: unreadable ({e}); remove it or choose another --out") from None
        if not isinstance(old, dict) or old.get("fingerprint") != plan.fingerprint():
            raise UserError(f"--out {out} holds another batch (its batch.yaml expands to other jobs); "
                            f"rerun the plan that made it or choose another --out")
        ours = True
    states = {}
    for job, v in plan.variants:
        st = variant_state(out, job, v, verify=False)
        if st.startswith("other:"):
            raise UserError(f"{out / 'sequences' / v.sequence} holds another sequence ({st[6:].strip()}); "
                            f"choose another --out or first_sequence")
        if st == "partial" and not ours:
            raise UserError(f"{out} holds an incomplete sequence {v.sequence} that is not from this batch; "
                            f"remove it or choose another --out")
        states[v.sequence] = st
    return states


class _Lock:
    """An exclusive lock on DIR (one batch per output folder at a time)."""

    def __init__(self, out: Path):
        from generator.writer import BATCH_LOCK

        self.path = out / BATCH_LOCK
        self.fd = None

    def __enter__(self):
        import fcntl

        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise UserError(f"another vogen batch is writing to {self.path.parent}; wait for it "
                                f"or choose another --out") from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                self.fd = fd
                return self
            os.close(fd)

    def __exit__(self, *exc):
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass
        os.close(self.fd)


# ----------------------------------------------------------------------------- progress

class Progress:
    """One bar over all frames still to render; jobs done/total, frames/s and ETA."""

    def __init__(self, plan: Plan, states: dict, enabled: bool):
        from tqdm import tqdm

        from generator.progress import bars_enabled

        enabled = bars_enabled(enabled)   # --no-progress / --quiet, or TQDM_DISABLE

        self.total_jobs = len(plan.jobs)
        frames = {v.sequence: j.frames for j, v in plan.variants}
        done_frames = sum(frames[s] for s, st in states.items() if st == "done")
        self.jobs_done = sum(all(states[v.sequence] == "done" for v in j.variants) for j in plan.jobs)
        self.live: dict[int, int] = {}
        self.rendered_frames = 0
        self.job_seconds: list[float] = []  # run_job's own seconds per finished job (benchmarks)
        self.t0 = time.perf_counter()
        self.bar = tqdm(total=sum(frames.values()), initial=done_frames, unit="frame", desc="batch",
                        disable=not enabled, file=sys.stderr, dynamic_ncols=True, smoothing=0.1)
        self._post()

    def _post(self):
        self.bar.set_postfix_str(f"jobs {self.jobs_done}/{self.total_jobs}", refresh=False)

    def frames(self, job: int, n: int):
        self.live[job] = self.live.get(job, 0) + n
        self.bar.update(n)

    def job_done(self, job: Job, stats: dict):
        live = self.live.pop(job.index, 0)
        n = stats.get("frames", 0)
        # Skipped variants were counted in `initial`; composited frames arrive only here.
        self.bar.update(n - live)
        self.rendered_frames += n
        self.job_seconds.append(float(stats.get("seconds", 0.0)))
        self.jobs_done += 1
        self._post()
        self.bar.refresh()

    def job_failed(self, job: Job, message: str, retrying: bool):
        live = self.live.pop(job.index, 0)
        if live:
            self.bar.update(-live)
        self.bar.write(f"vogen batch: {job.label()} failed: {message}"
                       + ("; retrying" if retrying else "; giving up"), file=sys.stderr)

    def close(self):
        self.bar.close()


# ----------------------------------------------------------------------------- local engine

def _one_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return f"{type(e).__name__}: {text[0]}" if text else type(e).__name__


def _watch_parent(parent: int) -> None:
    """Exit when the driver is gone (so an orphan never keeps writing into DIR after a kill)."""
    try:
        import ctypes

        ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG (Linux)
    except (OSError, AttributeError):
        pass

    def loop():
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(1.0)

    threading.Thread(target=loop, daemon=True).start()


def _worker_main(conn, out_dir: str, parent: int) -> None:
    """A local pool worker: jobs arrive on `conn`; frames, results and errors go back on it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the driver handles Ctrl-C and stops us with SIGTERM

    def _term(*_):
        raise SystemExit(143)  # unwinds the render: the writer removes its staging folder

    signal.signal(signal.SIGTERM, _term)
    _watch_parent(parent)
    from generator.batch.jobs import run_job

    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        idx = job["index"]
        try:
            stats = run_job(job, out_dir, on_frames=lambda n: conn.send(("frames", idx, n)))
            conn.send(("done", idx, stats))
        except SystemExit:
            raise
        except UserError as e:  # bad input: the same on every attempt, never retried
            conn.send(("fatal", idx, str(e)))
        except BaseException as e:  # noqa: BLE001 - reported to the driver, which retries
            conn.send(("error", idx, _one_line(e)))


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


def run_local(plan: Plan, out: Path, jobs: list[Job], workers: int, progress: Progress) -> list[str]:
    """Runs `jobs` on `workers` spawned processes; returns the failure lines (empty when all finished)."""
    import multiprocessing as mp
    from multiprocessing.connection import wait

    from generator.batch.jobs import clean_job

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


# ----------------------------------------------------------------------------- Ray engine

def _import_ray():
    try:
        import ray
    except ImportError:
        raise UserError("--engine ray needs Ray: pip install 'vogen[ray]' (or pip install ray)") from None
    return ray


def _check_reachable(address: str) -> None:
    import socket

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


def start_ray(address: str | None, workers: int | None):
    """Connect to Ray (returns the module and whether we started or joined it ourselves)."""
    ray = _import_ray()
    import logging

    if ray.is_initialized():  # a caller (notebook, test) already connected: use its Ray as it is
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
        raise UserError(f"cannot start Ray{f' at {address}' if address else ''}: {_one_line(e)}") from None
    return ray, True


class _native_stderr_quiet:
    """Send file descriptor 2 to a scratch file for a while (what Ray prints there is dropped)."""

    def __enter__(self):
        import tempfile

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


def _ray_job(job_dict: dict, out_dir: str) -> dict:
    from generator.batch.jobs import run_job

    try:
        return run_job(job_dict, out_dir)
    except UserError as e:  # bad input: returned, not raised, so that Ray does not retry it
        return {"fatal": str(e)}


def run_ray(ray, plan: Plan, out: Path, jobs: list[Job], progress: Progress) -> list[str]:
    from generator.batch.jobs import clean_job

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
                    msg = _one_line(getattr(e, "cause", None) or e)
                    progress.job_failed(job, msg, False)
                    failures.append(f"{job.label()}: {msg} (after {plan.retries + 1} attempts)")
    except BaseException:
        for r in pending:
            ray.cancel(r, force=True)
        raise
    return failures


# ----------------------------------------------------------------------------- driver

def _remove_empty_scratch(out: Path) -> None:
    from generator.batch.jobs import SCRATCH

    scratch = out / SCRATCH
    if scratch.is_dir() and not any(scratch.iterdir()):
        scratch.rmdir()


def run_batch(plan_path: str, out_dir: str, engine: str = "local", workers: int | None = None,
              ray_address: str | None = None, dry_run: bool = False, progress: bool = True,
              echo=print) -> dict:
    plan = load_plan(plan_path)
    if engine not in ("local", "ray"):
        raise UserError(f"--engine {engine!r}: use local or ray")
    if workers is not None and workers < 1:
        raise UserError(f"--workers must be >= 1, got {workers}")
    if ray_address and engine != "ray":
        raise UserError("--ray-address needs --engine ray")
    n_workers = workers or (os.cpu_count() or 1)
    if dry_run:
        echo(dry_run_text(plan, n_workers))
        validate_plan(plan)  # after the listing, so an unrunnable plan still shows its expansion
        return {"dry_run": True, "jobs": len(plan.jobs), "sequences": len(plan.variants)}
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
        with _Lock(out):
            _write_atomic(out / "batch.yaml", _batch_yaml(plan))
            _write_atomic(out / "index.csv", _index_csv(plan))
            _write_atomic(out / "splits.yaml", _splits_yaml(plan))
            todo = [j for j in plan.jobs if any(states[v.sequence] != "done" for v in j.variants)]
            # Jobs that look finished are run too (cheaply): run_job verifies every file's sha256 and
            # redoes a sequence whose files changed.
            bar = Progress(plan, states, progress)
            try:
                if engine == "local":
                    failures = run_local(plan, out, plan.jobs, n_workers, bar)
                else:
                    failures = run_ray(ray, plan, out, plan.jobs, bar)
            finally:
                bar.close()
                _remove_empty_scratch(out)
    except BaseException:
        if own_ray:  # our local Ray is gone with its workers: remove what their cancelled jobs left
            ray.shutdown()
            own_ray = False
            from generator.batch.jobs import clean_job

            for job in plan.jobs:
                clean_job(out, job)
            _remove_empty_scratch(out)
        raise
    finally:
        if own_ray:
            ray.shutdown()
    secs = time.perf_counter() - t0
    summary = {"jobs": len(plan.jobs), "sequences": len(plan.variants), "todo_jobs": len(todo),
               "seconds": secs, "frames": bar.rendered_frames, "failures": failures,
               "job_seconds": bar.job_seconds}
    if failures:
        raise BatchFailed(f"{len(failures)} of {len(plan.jobs)} jobs failed: {failures[0]}"
                          + (f" (and {len(failures) - 1} more)" if len(failures) > 1 else "")
                          + "; rerun the same command to retry them")
    rate = bar.rendered_frames / secs if secs > 0 else 0.0
    echo(f"batch: {len(plan.variants)} sequences complete in {out} ({len(todo)} of {len(plan.jobs)} jobs "
         f"run, {bar.rendered_frames} frames in {secs:.1f} s, {rate:.1f} frames/s); "
         f"index {out / 'index.csv'}, splits {out / 'splits.yaml'}")
    return summary


def batch_cli(plan, out_dir, engine, workers, ray_address, dry_run, progress) -> None:
    import click

    if out_dir is None and not dry_run:
        raise UserError("--out DIR is required (except with --dry-run)")
    try:
        run_batch(plan, out_dir, engine, workers, ray_address, dry_run, progress, echo=click.echo)
    except BatchFailed as e:
        click.echo(f"vogen: batch failed: {e}", err=True)
        sys.exit(1)
