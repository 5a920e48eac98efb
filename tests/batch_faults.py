"""Fault injection for the batch tests: a real worker process dies with SIGKILL in the middle of a job.

`arm(marker)` wraps the render call of a batch job (generator.batch.jobs.render_sequence) so that the
first process to hand a frame to the writer (render_sequence's `on_frame`) creates MARKER (holding its
PID) and kills itself; every later process, and every later frame, finds MARKER and renders normally.
The job is then half-written (a staging folder with frame 0), as after any crash.

Local pool, through the command line::

    python tests/batch_faults.py MARKER batch PLAN --out DIR ...

runs `vogen batch ...` with every pool worker armed: spawned workers import their parent's main
module (this file, as `__mp_main__`, with the parent's argv) before they take a job.

Ray: `ray.init(..., runtime_env=ray_runtime_env(MARKER))` arms every Ray worker process when it starts
(Ray's worker_process_setup_hook; this module travels by value, Ray's workers need not import it).
"""
from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARKER_ENV = "VOGEN_TEST_BATCH_CRASH_MARKER"  # read by this module only (the Ray hook's argument)


def _crash_once(marker: str) -> None:
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return
    os.write(fd, str(os.getpid()).encode())
    os.close(fd)
    os.kill(os.getpid(), signal.SIGKILL)


def arm(marker: str) -> None:
    """Make this process die at its first rendered frame, once per `marker` over all processes."""
    from generator.batch import jobs

    render = jobs.render_sequence

    def render_sequence(o, on_frame=None):
        def frame(k, total):
            _crash_once(marker)
            if on_frame is not None:
                on_frame(k, total)

        return render(o, on_frame=frame)

    jobs.render_sequence = render_sequence


def _arm_from_env() -> None:
    arm(os.environ[MARKER_ENV])


def ray_runtime_env(marker: str | Path) -> dict:
    """`runtime_env` for ray.init: every Ray worker process is armed with `marker` when it starts."""
    from ray import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    return {"worker_process_setup_hook": _arm_from_env, "env_vars": {MARKER_ENV: str(marker)}}


if __name__ in ("__main__", "__mp_main__"):
    sys.path.insert(0, str(ROOT))
    if __name__ == "__mp_main__":  # a spawned pool worker of the command below: armed before its first job
        arm(sys.argv[1])
    else:
        from generator.cli import main

        main(sys.argv[2:], prog_name="vogen")
