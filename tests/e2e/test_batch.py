"""`vogen batch`: plan expansion, bad input, local vs Ray, killed workers, resume."""
from __future__ import annotations

import hashlib
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from batch_faults import ray_runtime_env
from click.testing import CliRunner

from generator.batch.plan import load_plan_text
from generator.cli import main

ROOT = Path(__file__).resolve().parents[2]
VOGEN = [sys.executable, "-m", "generator.cli"]
# `vogen` with every local pool worker armed to die at its first frame, once per marker file
VOGEN_FAULTY = [sys.executable, str(ROOT / "tests" / "batch_faults.py")]

# A small town (2 x 2 blocks, no far ring, no trees) so the scene builds in well under a second.
TINY_PRESET = "base: town\nblocks: {x: 2, y: 2}\nground: {far_ring: false, hills: 0}\ntrees: {spacing_m: 0}\n"


def _weather_kinds() -> list[str]:
    try:
        from generator.weather import KINDS
    except ImportError:
        return ["clear"]
    return list(KINDS)


# clear plus fog where the weather module has it (then the fog variant is composited over the clean render)
WEATHER = "[{kind: clear}, {kind: fog, density: 50}]" if "fog" in _weather_kinds() else "[{kind: clear}]"


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("plan")
    (d / "tiny.yaml").write_text(TINY_PRESET)
    (d / "plan.yaml").write_text(
        f"presets: [tiny.yaml]\nseeds: [1, 2]\nweather: {WEATHER}\nframes: 3\n"
        f"width: 310\nheight: 94\npreview: false\n")
    return d


def tree_hashes(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def same_tree(got: dict[str, str], want: dict[str, str]) -> bool:
    """Equal file sets and bytes; on a difference, say which files (the first few)."""
    diff = sorted(k for k in set(got) | set(want) if got.get(k) != want.get(k))
    assert not diff, f"{len(diff)} files differ, e.g. " + ", ".join(
        f"{k} ({'missing' if k not in got else 'extra' if k not in want else 'bytes'})" for k in diff[:6])
    return True


def run_cli(*args, timeout=180, crash_marker=None):
    """`vogen ARGS` in a subprocess; with `crash_marker`, the first pool worker to render a frame is
    SIGKILLed (tests/batch_faults.py)."""
    cmd = VOGEN if crash_marker is None else VOGEN_FAULTY + [str(crash_marker)]
    return subprocess.run(cmd + list(args), cwd=ROOT, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def reference(plan_dir, tmp_path_factory):
    """An uninterrupted local run with 2 workers: the bytes every other run must reproduce."""
    out = tmp_path_factory.mktemp("ref") / "data"
    r = run_cli("batch", str(plan_dir / "plan.yaml"), "--out", str(out), "--workers", "2", "--no-progress")
    assert r.returncode == 0, r.stderr
    return out, tree_hashes(out)


# ----------------------------------------------------------------------------- plan expansion

MINIMAL = "{presets: [town], seeds: [1, 2], weather: [{kind: clear}, {kind: fog, density: 50}], frames: 20}"


def test_minimal_plan_expands_as_documented():
    plan = load_plan_text(MINIMAL)
    assert len(plan.jobs) == 2 and len(plan.variants) == 4
    got = [(v.sequence, j.preset, j.seed, j.frames, v.weather, v.density) for j, v in plan.variants]
    assert got == [("00", "town", 1, 20, "clear", 0.0), ("01", "town", 1, 20, "fog", 50.0),
                   ("02", "town", 2, 20, "clear", 0.0), ("03", "town", 2, 20, "fog", 50.0)]


def test_dry_run_prints_jobs_and_cost(tmp_path):
    p = tmp_path / "p.yaml"
    p.write_text(MINIMAL)
    r = CliRunner().invoke(main, ["batch", str(p), "--dry-run", "--workers", "2"])
    lines = r.output.splitlines()
    assert lines[0].startswith("2 jobs, 4 sequences (80 frames)")
    rows = [ln.split() for ln in lines[2:6]]
    assert [row[0] for row in rows] == ["00", "01", "02", "03"]
    assert [(row[3], row[6], row[7]) for row in rows] == [("1", "clear", "0"), ("1", "fog", "50"),
                                                           ("2", "clear", "0"), ("2", "fog", "50")]
    assert any(ln.startswith("estimated cost:") for ln in lines)
    assert r.exit_code == (0 if "fog" in _weather_kinds() else 2)
    assert not (tmp_path / "out").exists()


def test_axes_product_order_ranges_and_splits():
    plan = load_plan_text(
        "presets: [town, suburb]\nseeds: {from: 10, to: 19}\nframes: [5, 8]\n"
        "weather: [clear, {kind: fog, density: [25, 75]}]\nsplit: {val: 0.2, test: [19]}\n"
        "first_sequence: 50\n")
    assert len(plan.jobs) == 2 * 10 * 2 and len(plan.variants) == 120
    first = [(j.preset, j.seed, j.frames, v.weather, v.density, v.sequence) for j, v in plan.variants[:7]]
    assert first == [("town", 10, 5, "clear", 0.0, "050"), ("town", 10, 5, "fog", 25.0, "051"),
                     ("town", 10, 5, "fog", 75.0, "052"), ("town", 10, 8, "clear", 0.0, "053"),
                     ("town", 10, 8, "fog", 25.0, "054"), ("town", 10, 8, "fog", 75.0, "055"),
                     ("town", 11, 5, "clear", 0.0, "056")]
    assert plan.variants[-1][1].sequence == "169"
    assert plan.split["test"] == [19] and len(plan.split["val"]) == 2
    assert sorted(plan.split["train"] + plan.split["val"] + plan.split["test"]) == list(range(10, 20))
    # every variant of a job shares its seed's split
    for job in plan.jobs:
        assert len({plan.split_of_seed(job.seed)}) == 1


def test_traffic_axis_passes_through():
    plan = load_plan_text("presets: [town]\nseeds: [1]\ntraffic: [0, 60]\nweather: [clear, {kind: fog, density: 5}]\n")
    assert [(j.traffic, v.sequence) for j, v in plan.variants] == [(0.0, "00"), (0.0, "01"), (60.0, "02"),
                                                                    (60.0, "03")]
    job, v = plan.variants[2]
    assert job.render_kwargs(v)["traffic"] == 60.0
    assert "traffic" not in load_plan_text("presets: [town]\nseeds: [1]\n").jobs[0].render_kwargs(v)


def test_explicit_sequence_numbers():
    plan = load_plan_text("presets: [town]\nseeds: [3, 4]\nsequences: [7, '08']\n")
    assert [v.sequence for _, v in plan.variants] == ["07", "08"]


# ----------------------------------------------------------------------------- bad input

def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


BAD = [
    ("presets: [town]\nseeds: [1]\ncolour: red\n", "unknown key 'colour'"),
    ("presets: [town]\nseeds: [1]\nweather: [{kind: fog, densty: 5}]\n", "unknown key 'densty'"),
    ("presets: [town]\nseeds: []\n", "seeds: empty list"),
    ("presets: [town]\nseeds: {from: 5, to: 2}\n", "empty range"),
    ("presets: [town]\nseeds: [1]\nweather: []\n", "weather: empty list"),
    ("presets: [town]\nseeds: [1, 1]\n", "listed twice"),
    ("presets: [town]\nseeds: [1, 2]\nsequences: [3, '03']\n", "duplicate sequence number 03"),
    ("presets: [town]\nseeds: {from: 0, to: 5000}\nweather: [clear, {kind: fog, density: 9}]\n",
     "at most 10000"),
    ("presets: [town]\nseeds: [1]\nfirst_sequence: 9999\nweather: [clear, {kind: fog, density: 9}]\n",
     "beyond 9999"),
    ("presets: [castle]\nseeds: [1]\n", "unknown preset name"),
    ("presets: [town]\nseeds: [1]\nweather: [{kind: hail, density: 5}]\n", "hail"),
    ("presets: [town\nseeds: [1]\n", "not valid YAML at line"),
    ("presets: [town]\nseeds: [1]\nframes: 0\n", "frames: 0 is not an integer >= 1"),
    ("presets: [town]\nseeds: [1]\nwidth: wide\n", "width: 'wide'"),
    ("presets: [town]\nseeds: [1]\nseed: 3\n", "use the axis 'seeds'"),
    ("- town\n", "a plan is a mapping"),
]


@pytest.mark.parametrize("text,needle", BAD, ids=[b[1][:24] for b in BAD])
def test_bad_plan_one_line_exit_2_nothing_written(tmp_path, text, needle):
    p = tmp_path / "plan.yaml"
    p.write_text(text)
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["batch", str(p), "--out", str(out)])
    assert r.exit_code == 2, r.output
    assert len(r.output.strip().splitlines()) == 1 and needle in r.output, r.output
    assert not out.exists()


def test_unreachable_ray_address(tmp_path):
    pytest.importorskip("ray")
    p = tmp_path / "plan.yaml"
    p.write_text("presets: [town]\nseeds: [1]\nframes: 2\n")
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["batch", str(p), "--out", str(out), "--engine", "ray",
                                  "--ray-address", f"127.0.0.1:{_free_port()}"])
    assert r.exit_code == 2 and "cannot reach a Ray cluster" in r.output
    assert len(r.output.strip().splitlines()) == 1
    assert not out.exists()


def test_another_plan_in_the_same_out_is_refused(reference, plan_dir, tmp_path):
    out, before = reference
    p = tmp_path / "other.yaml"
    p.write_text((plan_dir / "plan.yaml").read_text().replace("frames: 3", "frames: 4")
                 .replace("tiny.yaml", str(plan_dir / "tiny.yaml")))
    r = CliRunner().invoke(main, ["batch", str(p), "--out", str(out)])
    assert r.exit_code == 2 and "holds another batch" in r.output
    assert same_tree(tree_hashes(out), before)


# ----------------------------------------------------------------------------- running

def test_local_output_index_and_splits(reference, plan_dir):
    from generator.check import check_sequence

    out, hashes = reference
    plan = load_plan_text((plan_dir / "plan.yaml").read_text(), base=plan_dir)
    seqs = [v.sequence for _, v in plan.variants]
    assert sorted(p.name for p in (out / "sequences").iterdir()) == seqs
    for s in seqs:
        assert check_sequence(out / "sequences" / s) == []
    rows = (out / "index.csv").read_text().splitlines()
    assert rows[0] == "sequence,job,preset,seed,frames,traffic,weather,density,split"
    assert [r.split(",")[0] for r in rows[1:]] == seqs
    splits = yaml.safe_load((out / "splits.yaml").read_text())
    assert sorted(splits["train"]["sequences"] + splits["val"]["sequences"] + splits["test"]["sequences"]) == seqs
    assert splits["train"]["arg"] == ",".join(splits["train"]["sequences"])
    assert not any(k.startswith(".") or "/." in k for k in hashes)  # no lock, staging or scratch left


def test_ray_gives_identical_output(reference, plan_dir, tmp_path):
    ray = pytest.importorskip("ray")
    from generator.batch.run import run_batch

    out = tmp_path / "data"
    t0 = time.perf_counter()
    # The first task to render a frame is SIGKILLed (the marker records it): Ray's retry must redo it
    # cleanly. The fault is armed in every Ray worker process when it starts.
    marker = tmp_path / "crash-marker"
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, runtime_env=ray_runtime_env(marker))
    try:
        result = run_batch(str(plan_dir / "plan.yaml"), str(out), engine="ray")
    finally:
        ray.shutdown()
    assert marker.is_file()  # a worker was killed mid-job
    assert result.failures == [] and result.todo_jobs == len(result.job_seconds) == 2
    assert time.perf_counter() - t0 < 120
    assert same_tree(tree_hashes(out), reference[1])


def test_library_resume_reports_progress(reference, plan_dir, tmp_path):
    """run_batch without the CLI: a folder missing one sequence gets exactly that job redone, with
    frame-by-frame progress from the worker's render (render_sequence's on_frame) and a BatchResult."""
    import shutil

    from generator.batch.run import run_batch

    out = tmp_path / "data"
    shutil.copytree(reference[0], out)
    shutil.rmtree(out / "sequences" / "00")
    (out / "poses" / "00.txt").unlink()
    events = []
    result = run_batch(plan_dir / "plan.yaml", out, workers=1, on_progress=events.append)
    assert same_tree(tree_hashes(out), reference[1])
    frames = load_plan_text((plan_dir / "plan.yaml").read_text(), base=plan_dir).jobs[0].frames
    assert result.todo_jobs == 1 and result.failures == [] and result.frames == frames  # clear: re-rendered
    kinds = [e.event for e in events]
    assert kinds[0] == "start" and kinds[-1] == "end" and kinds.count("job_done") == 2
    live = [e for e in events if e.event == "frames"]
    assert len(live) == frames and all(e.job.index == 0 and e.frames == 1 for e in live)
    assert events[0].frames_done == events[0].frames_total - frames
    assert events[-1].frames_done == events[-1].frames_total and events[-1].jobs_done == 2


def _wait_for_partial(out: Path, proc, timeout=90.0) -> int:
    """PID of the worker writing a staging folder `.NN.partial-PID` (a job in the middle of rendering)."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        for p in (out / "sequences").glob(".*.partial-*") if (out / "sequences").is_dir() else []:
            if any(p.rglob("*.png")):
                return int(p.name.rsplit("-", 1)[1])
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    raise AssertionError("no job started rendering")


def test_killed_worker_then_rerun_completes_identically(reference, plan_dir, tmp_path):
    out = tmp_path / "data"
    plan = tmp_path / "plan.yaml"  # the same jobs, but no retries: the killed job stays undone
    plan.write_text((plan_dir / "plan.yaml").read_text().replace("tiny.yaml", str(plan_dir / "tiny.yaml"))
                    + "retries: 0\n")
    proc = subprocess.Popen(VOGEN + ["batch", str(plan), "--out", str(out), "--workers", "2", "--no-progress"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    pid = _wait_for_partial(out, proc)
    os.kill(pid, signal.SIGKILL)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    assert "died (signal 9)" in err and "rerun the same command" in err
    # nothing half-written is left: only complete sequences, no staging, no orphan poses
    assert not list((out / "sequences").glob(".*"))
    done = {p.name for p in (out / "sequences").iterdir()}
    assert {p.stem for p in (out / "poses").iterdir()} == done
    assert len(done) < 2 * WEATHER.count("kind")

    # The rerun (same jobs; retries allowed) redoes the killed job; its worker is killed once more at
    # its first frame (fault injection) and the job is retried within the run.
    plan1 = tmp_path / "plan1.yaml"
    plan1.write_text(plan.read_text().replace("retries: 0", "retries: 1"))
    marker = tmp_path / "crash-marker"
    r = run_cli("batch", str(plan1), "--out", str(out), "--workers", "2", "--no-progress",
                crash_marker=marker)
    assert r.returncode == 0, r.stderr
    assert marker.is_file() and "died (signal 9); retrying" in r.stderr, r.stderr
    assert same_tree(tree_hashes(out), reference[1])
    # a third run finds everything complete and changes nothing
    r = run_cli("batch", str(plan), "--out", str(out), "--workers", "1", "--no-progress")
    assert r.returncode == 0 and "0 of 2 jobs run" in r.stdout, r.stdout + r.stderr
    assert same_tree(tree_hashes(out), reference[1])


def test_help_does_not_import_ray_or_numpy():
    code = ("import sys, generator.cli; from click.testing import CliRunner; "
            "CliRunner().invoke(generator.cli.main, ['batch', '--help']); "
            "print([m for m in ('numpy', 'cv2', 'torch', 'ray', 'pyrender') if m in sys.modules])")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.stdout.strip() == "[]", r.stdout + r.stderr
