"""`vogen bench`: the robustness grid, the Robust DeepVO recipe and frozen-seed regression. The only
module outside benchmarks/ that imports benchmarks/."""
from __future__ import annotations

import sys

import click

from generator.cli.group import main
from generator.cli.produce import QUIET_HELP

@main.group()
def bench():
    """Benchmarks: the robustness grid and frozen-seed regression."""


@bench.command()
@click.option("--config", type=click.Path(dir_okay=False), default=None,
              help="Grid YAML (default: benchmarks/robustness.yaml).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="robustness", show_default=True,
              help="Report folder; its cache/ keeps every step, so a rerun resumes.")
@click.option("--quiet", is_flag=True, help=QUIET_HELP)
def robustness(config, out_dir, quiet):
    """Run the robustness grid: systems x conditions -> robustness.csv/.md and plots."""
    from pathlib import Path

    from benchmarks.robustness import DEFAULT_CONFIG, run_grid

    run_grid(Path(config) if config else DEFAULT_CONFIG, Path(out_dir), echo=click.echo, progress=not quiet)


@bench.command("train-robust")
@click.option("--config", type=click.Path(dir_okay=False), default=None,
              help="YAML with the batch plan, inpainting and training options "
                   "(default: benchmarks/train_robust.yaml).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="runs/robust-deepvo",
              show_default=True, help="Run directory: data/ (the augmentation set), best.pt, losses.csv.")
@click.option("--quiet", is_flag=True, help="No progress bar or per-epoch lines from the training step.")
def train_robust(config, out_dir, quiet):
    """Build the weather-augmentation set, inpaint it and train the Robust DeepVO the grid evaluates."""
    from pathlib import Path

    from benchmarks.train_robust import DEFAULT_CONFIG, train_robust as run

    run(Path(config) if config else DEFAULT_CONFIG, Path(out_dir), echo=click.echo, quiet=quiet)


@bench.command()
@click.option("--cases", "cases_path", type=click.Path(dir_okay=False), default=None,
              help="Frozen cases YAML (default: benchmarks/frozen/cases.yaml).")
@click.option("--case", "only", multiple=True, help="Run only this case (repeatable).")
@click.option("--update", is_flag=True, help="Re-freeze the cases on purpose and say what moved.")
@click.option("--exact", is_flag=True, help="Demand identical bytes (no tolerance class).")
def regress(cases_path, only, update, exact):
    """Re-render frozen cases and compare every file: identical, within tolerance, or changed (exit 1)."""
    from pathlib import Path

    from benchmarks.regress import FROZEN_DIR, run_regress

    changed = run_regress(Path(cases_path) if cases_path else FROZEN_DIR / "cases.yaml", update=update,
                          only=list(only) or None, echo=click.echo, exact=exact)
    sys.exit(1 if changed else 0)


