"""One batch job, run inside a worker (a local pool process or a Ray task).

A job is one clean render (preset, seed, frames, traffic) plus its weather variants; each variant is one
output sequence `DIR/sequences/NN`. A variant is finished when its `vogen.yaml` exists (the writer
writes it last), its parameters are the job's and `check_sequence` finds nothing wrong (every file's
sha256). `run_job` skips finished variants, removes the leftovers of an interrupted attempt
(`.NN.partial-PID` staging folders, a sequence folder without `vogen.yaml`, an orphan `poses/NN.txt`) and
renders the rest, so running a job again after any interruption gives the same bytes.
"""
from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

from generator.batch.plan import Job, Variant

SCRATCH = ".vogen-batch"  # DIR/.vogen-batch/clean-<job>: a clean render no variant keeps


def _meta(seq_dir: Path) -> dict | None:
    import yaml

    try:
        meta = yaml.safe_load((seq_dir / "vogen.yaml").read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return None
    return meta if isinstance(meta, dict) else None


def meta_mismatch(meta: dict, job: Job, v: Variant) -> str | None:
    """Why a finished sequence's vogen.yaml is not this variant (None when it is)."""
    want = {"seed": job.seed, "preset": job.preset, "frames": job.frames, "sequence": v.sequence}
    for k, val in want.items():
        if meta.get(k) != val:
            return f"{k} {meta.get(k)!r}, not {val!r}"
    w = meta.get("weather") or {}
    if not isinstance(w, dict) or w.get("kind") != v.weather or float(w.get("density", -1)) != v.density:
        return f"weather {w!r}, not {v.weather} density {v.density:g}"
    cam = meta.get("camera") or {}
    opts = dict(job.options)
    for k in ("width", "height"):
        if k in opts and cam.get(k) != opts[k]:
            return f"camera {k} {cam.get(k)!r}, not {opts[k]!r}"
    if "stereo" in opts and meta.get("stereo") != opts["stereo"]:
        return f"stereo {meta.get('stereo')!r}, not {opts['stereo']!r}"
    return None


def variant_state(out: Path, job: Job, v: Variant, verify: bool = True) -> str:
    """'done', 'absent' (nothing there), 'partial' (leftovers to remove) or 'other: why'."""
    seq_dir = out / "sequences" / v.sequence
    leftovers = list((out / "sequences").glob(f".{v.sequence}.partial-*")) + list(
        (out / "sequences").glob(f".{v.sequence}.old-*")) if (out / "sequences").is_dir() else []
    if (seq_dir / "vogen.yaml").is_file():
        meta = _meta(seq_dir)
        why = "unreadable vogen.yaml" if meta is None else meta_mismatch(meta, job, v)
        if why:
            return f"other: {why}"
        if verify:
            from generator.check import check_sequence

            if check_sequence(seq_dir, deep=False):
                return "partial"
        return "done"  # stale leftovers beside a finished sequence are removed by remove_leftovers
    if seq_dir.exists() or leftovers or (out / "poses" / f"{v.sequence}.txt").exists():
        return "partial"
    return "absent"


def remove_leftovers(out: Path, v: Variant) -> None:
    """Staging folders of earlier attempts at this variant (never the sequence itself)."""
    seqs = out / "sequences"
    if seqs.is_dir():
        for p in list(seqs.glob(f".{v.sequence}.partial-*")) + list(seqs.glob(f".{v.sequence}.old-*")):
            shutil.rmtree(p, ignore_errors=True)


def clean_variant(out: Path, v: Variant) -> None:
    """Remove whatever an unfinished attempt at this variant left (never a finished sequence of it:
    callers only call this for variants that are not done)."""
    seqs = out / "sequences"
    remove_leftovers(out, v)
    if seqs.is_dir():
        if (seqs / v.sequence).exists():
            shutil.rmtree(seqs / v.sequence, ignore_errors=True)
    poses = out / "poses" / f"{v.sequence}.txt"
    if poses.exists():
        poses.unlink()


def scratch_dir(out: Path, job: Job) -> Path:
    return out / SCRATCH / f"clean-{job.index:05d}"


def clean_job(out: Path, job: Job) -> None:
    """Remove the leftovers of every unfinished variant of `job` (after a failed attempt)."""
    for v in job.variants:
        if variant_state(out, job, v, verify=False) != "done":
            clean_variant(out, v)
    shutil.rmtree(scratch_dir(out, job), ignore_errors=True)


def _weather_api():
    """The weather module's compositing (`vogen weather`), or None where this vogen has none."""
    try:
        from generator.weather.composite import build_spec, weather_sequence
    except ImportError:
        return None

    def composite(src_root: Path, src_seq: str, out: Path, job: Job, v: Variant, scratch: Path) -> Path:
        """Weather variant `v` over the clean render SRC_ROOT/sequences/SRC_SEQ, written as OUT/sequences/NN.

        `weather_sequence` keeps the source's sequence number (and `vogen.yaml` records it), so the clean
        render is presented under the variant's number: a folder of links to the clean files and a copy
        of its vogen.yaml with `sequence: NN`, exactly what a clean render as NN would be."""
        import yaml

        src = src_root / "sequences" / src_seq
        view_root = scratch / f"view-{v.sequence}"
        shutil.rmtree(view_root, ignore_errors=True)
        view = view_root / "sequences" / v.sequence
        view.mkdir(parents=True)
        meta = yaml.safe_load((src / "vogen.yaml").read_text(encoding="utf-8"))
        for p in src.iterdir():
            if p.name != "vogen.yaml" and not p.name.startswith("."):
                os.symlink(p.resolve(), view / p.name)
        (view_root / "poses").mkdir()
        os.symlink((src_root / "poses" / f"{src_seq}.txt").resolve(), view_root / "poses" / f"{v.sequence}.txt")
        meta["sequence"] = v.sequence
        meta["poses_file"] = f"../../poses/{v.sequence}.txt"
        # the view's poses file has the new number: its hash entry follows (weather verifies them all)
        meta["sha256"] = {(meta["poses_file"] if rel.startswith("..") else rel): digest
                          for rel, digest in meta["sha256"].items()}
        (view / "vogen.yaml").write_text(yaml.safe_dump(meta, sort_keys=False), encoding="utf-8")
        spec = build_spec(v.weather, v.density, seed=job.seed)
        try:
            return weather_sequence(str(view_root), v.sequence, str(out), True, spec, inside_batch=True)
        finally:
            shutil.rmtree(view_root, ignore_errors=True)

    return composite


CRASH_ENV = "VOGEN_BATCH_TEST_CRASH"  # tests: a marker path; the first job to create it dies mid-render


def _crash_once() -> None:
    """Fault injection for the tests: SIGKILL this worker at its first rendered frame, once per marker."""
    marker = os.environ.get(CRASH_ENV)
    if not marker:
        return
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return
    os.write(fd, str(os.getpid()).encode())
    os.close(fd)
    import signal

    os.kill(os.getpid(), signal.SIGKILL)


def _install_frame_hook(on_frames):
    """Report rendered frames to `on_frames(n)` by wrapping the pipeline's progress bar factory."""
    from generator import pipeline

    orig = getattr(pipeline, "_progress", None)
    if orig is None or (on_frames is None and not os.environ.get(CRASH_ENV)):
        return lambda: None

    class _Bar:
        def update(self, n=1):
            _crash_once()
            if on_frames is not None:
                on_frames(n)

        def close(self):
            pass

    pipeline._progress = lambda total, enabled, desc: _Bar()

    def restore():
        pipeline._progress = orig

    return restore


def _render(job: Job, v: Variant, out: Path, sequence: str | None = None, weather: str | None = None,
            density: float | None = None, hooked: bool = False) -> Path:
    from generator.pipeline import RenderOptions, render_sequence

    kw = job.render_kwargs(v)
    if weather is not None:
        kw.update(weather=weather, density=density)
    if sequence is not None:
        kw["sequence"] = sequence
    # progress=True only feeds the frame hook (the pipeline's own bar is replaced by it).
    kw.update(out_dir=str(out), overwrite=True, progress=hooked, inside_batch=True)
    return render_sequence(RenderOptions(**kw))


def run_job(job_dict: dict, out_dir: str, on_frames=None) -> dict:
    """Make every variant of a job exist and be complete. Returns counts and seconds."""
    job = Job.from_dict(job_dict)
    out = Path(out_dir)
    t0 = time.perf_counter()
    todo = []
    for v in job.variants:
        state = variant_state(out, job, v)
        if state == "done":
            remove_leftovers(out, v)
        else:
            clean_variant(out, v)
            todo.append(v)
    stats = {"job": job.index, "pid": os.getpid(), "skipped": len(job.variants) - len(todo),
             "rendered": 0, "composited": 0, "frames": 0}
    if not todo:
        stats["seconds"] = time.perf_counter() - t0
        return stats
    restore = _install_frame_hook(on_frames)
    hooked = on_frames is not None
    try:
        api = _weather_api()
        weathered = [v for v in todo if v.weather != "clear"]
        if api is None or not weathered:
            # Without the weather module's compositing (or with nothing to composite), each variant is
            # rendered with its weather directly: byte-identical to composite-over-clean by design.
            for v in todo:
                _render(job, v, out, hooked=hooked)
                stats["rendered"] += 1
                stats["frames"] += job.frames
        else:
            clear = next((v for v in job.variants if v.weather == "clear"), None)
            if clear is not None:
                if clear in todo:
                    _render(job, clear, out, hooked=hooked)
                    stats["rendered"] += 1
                    stats["frames"] += job.frames
                src_root, src_seq = out, clear.sequence
            else:
                src_root, src_seq = scratch_dir(out, job), "00"
                shutil.rmtree(src_root, ignore_errors=True)
                _render(job, job.variants[0], src_root, sequence="00", weather="clear", density=0.0,
                        hooked=hooked)
                stats["rendered"] += 1
                stats["frames"] += job.frames
            for v in weathered:
                api(src_root, src_seq, out, job, v, scratch_dir(out, job))
                stats["composited"] += 1
                stats["frames"] += job.frames
            shutil.rmtree(scratch_dir(out, job), ignore_errors=True)
    except BaseException:
        # Leave nothing half-written behind (the writer removes its own staging; this catches the rest).
        try:
            for v in todo:
                if variant_state(out, job, v, verify=False) != "done":
                    clean_variant(out, v)
            shutil.rmtree(scratch_dir(out, job), ignore_errors=True)
        finally:
            restore()
        raise
    restore()
    stats["seconds"] = time.perf_counter() - t0
    return stats
