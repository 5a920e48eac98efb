"""The batch's output folder DIR: what it holds before a run, its lock, and the index files.

    DIR/index.csv     sequence -> job, preset, seed, frames, traffic, weather, density, split
    DIR/splits.yaml   train/val/test sequence numbers (by seed) for `vogen train`
    DIR/batch.yaml    the expanded plan and its fingerprint; a rerun must expand to the same jobs
    DIR/<BATCH_LOCK>  held (flock) while a batch writes into DIR; `vogen render` refuses such a folder

`inspect_out` refuses a folder that holds another batch or foreign sequences and returns the state of
every sequence of the plan (generator.batch.jobs.variant_state).
"""
from __future__ import annotations

import csv
import fcntl
import io
import os
from pathlib import Path

import yaml

from generator.batch.jobs import SCRATCH, variant_state
from generator.batch.plan import Plan
from generator.errors import UserError
from generator.writer import BATCH_LOCK


def index_csv(plan: Plan) -> str:
    buf = io.StringIO()
    wr = csv.writer(buf, lineterminator="\n")
    wr.writerow(["sequence", "job", "preset", "seed", "frames", "traffic", "weather", "density", "split"])
    for job, v in plan.variants:
        wr.writerow([v.sequence, job.index, job.preset, job.seed, job.frames,
                     "" if job.traffic is None else f"{job.traffic:g}", v.weather, f"{v.density:g}",
                     plan.split_of_seed(job.seed)])
    return buf.getvalue()


def splits_yaml(plan: Plan) -> str:
    by = {"train": [], "val": [], "test": []}
    for job, v in plan.variants:
        by[plan.split_of_seed(job.seed)].append(v.sequence)
    doc = {name: {"sequences": seqs, "seeds": plan.split[name], "arg": ",".join(seqs)}
           for name, seqs in by.items()}
    head = ("# vogen batch splits, by seed: every weather variant of a seed is in the seed's split.\n"
            "# DeepVO: vogen train --data DIR --sequences <train.arg> --val <val.arg>\n")
    return head + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)


def batch_yaml(plan: Plan) -> str:
    doc = {"vogen_batch": 1, "fingerprint": plan.fingerprint(), **plan.normalized()}
    return yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def write_index(plan: Plan, out: Path) -> None:
    """DIR/batch.yaml, index.csv and splits.yaml, each replaced atomically."""
    _write_atomic(out / "batch.yaml", batch_yaml(plan))
    _write_atomic(out / "index.csv", index_csv(plan))
    _write_atomic(out / "splits.yaml", splits_yaml(plan))


def inspect_out(plan: Plan, out: Path) -> dict[str, str]:
    """State of DIR before running (sequence -> variant_state without hashing): refuses a folder that
    holds another batch or foreign sequences."""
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


def remove_empty_scratch(out: Path) -> None:
    """DIR/.vogen-batch, once no job keeps a clean render there."""
    scratch = out / SCRATCH
    if scratch.is_dir() and not any(scratch.iterdir()):
        scratch.rmdir()


class OutputLock:
    """An exclusive lock on DIR (one batch per output folder at a time); the lock file goes on exit."""

    def __init__(self, out: Path):
        self.path = out / BATCH_LOCK
        self.fd = None

    def __enter__(self):
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise UserError(f"another vogen batch is writing to {self.path.parent}; wait for it "
                                f"or choose another --out") from None
            # The file we locked may have been unlinked by the batch that held it: lock the new one.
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
