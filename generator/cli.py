"""The `vogen` command line. Thin: parse, then call into the library.

Heavy modules (numpy, mujoco, pyrender, torch) are imported inside commands, so `vogen --help`
answers at once.
"""
from __future__ import annotations

import sys

import click

from generator import __version__
from generator.errors import UserError


def _fail(message: str) -> None:
    click.echo(f"vogen: error: {message}", err=True)
    sys.exit(2)


class _Group(click.Group):
    """Turns UserError (and the other expected failures) into one line and exit status 2."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except UserError as e:
            _fail(str(e))
        except OSError as e:
            # A full disk, a folder that vanished, no permission: what the system said, and where.
            # Writers have already removed what they staged (nothing half-written is left behind).
            where = f"{e.filename}: " if e.filename else ""
            _fail(f"{where}{e.strerror or e}")
        except KeyboardInterrupt:
            _fail("interrupted")


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="vogen")
def main():
    """vogen: procedural driving sequences in the KITTI odometry format, and the VO kit that uses them."""


_QUIET_HELP = "No progress bar (the environment variable TQDM_DISABLE=1 does the same)."

_WEATHER_EXTRA = ("visibility_m", "rain_mm_h", "exposure_ms", "airlight", "fog_height_falloff", "wind_mps",
                  "weather_seed")


def _weather_options(f):
    """The weather options shared by `render` and `weather`."""
    opts = [
        click.option("--weather", default="clear", show_default=True,
                     help="Kind(s): clear, fog, rain, night, motion-blur; combine with + (sharing --density) "
                          "or give each its density: fog:30,rain:60."),
        click.option("--density", type=float, default=0.0, show_default=True,
                     help="Weather density 0..100 (log scale in physical units; 0 = off)."),
        click.option("--visibility-m", type=float, default=None,
                     help="Fog: meteorological optical range in metres (overrides the density)."),
        click.option("--rain-mm-h", type=float, default=None, help="Rain rate in mm/h (overrides the density)."),
        click.option("--exposure-ms", type=float, default=None,
                     help="Exposure time (default 5 ms; motion-blur: from its density)."),
        click.option("--airlight", default=None, help="Fog colour as sRGB R,G,B 0..255 (default: the sky's "
                                                      "luminance, neutral)."),
        click.option("--fog-height-falloff", type=float, default=None,
                     help="Height fog: density falls as exp(-k h) with height h above the road (1/m, default 0)."),
        click.option("--wind-mps", default=None, help="Wind as X,Z m/s in frame 0's camera axes (default 0,0)."),
        click.option("--weather-seed", type=int, default=None,
                     help="Seed of the weather streams (default: the render seed)."),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


@main.command()
@click.option("--preset", default="town", show_default=True,
              help="A preset name (town, suburb, highway) or a path to your own preset YAML.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the whole world (0..4294967295).")
@click.option("--frames", type=int, default=100, show_default=True, help="Number of frames (1..1000000).")
@click.option("--fps", type=float, default=10.0, show_default=True,
              help="Frame rate (Hz, 0.1..1000). The physics may take at most 1e8 MuJoCo steps a run "
                   "(settling + frames x steps per frame; the default 2 ms step at 10 fps is 50 a frame).")
@click.option("--width", type=int, default=1241, show_default=True, help="Image width (32..8192 pixels).")
@click.option("--height", type=int, default=376, show_default=True, help="Image height (32..8192 pixels).")
@click.option("--fx", type=float, default=None,
              help="Focal length x in pixels, 1..1e6 (default: KITTI 00 P2).")
@click.option("--fy", type=float, default=None, help="Focal length y in pixels, 1..1e6 (default: = fx).")
@click.option("--cx", type=float, default=None,
              help="Principal point x, -width..2 x width (default: KITTI 00, scaled).")
@click.option("--cy", type=float, default=None,
              help="Principal point y, -height..2 x height (default: KITTI 00, scaled).")
@click.option("--sequence", default="00", show_default=True, help="Sequence number NN (2 to 4 digits 0-9).")
@click.option("--out", "out_dir", default="out", show_default=True, type=click.Path(file_okay=False),
              help="Dataset root; the sequence goes to OUT/sequences/NN.")
@click.option("--overwrite", is_flag=True, help="Replace an existing sequence NN in OUT.")
@click.option("--gl", type=click.Choice(["osmesa", "egl"]), default="osmesa", show_default=True,
              help="OpenGL platform for headless rendering.")
@click.option("--stereo/--no-stereo", default=True, show_default=True, help="Also render the right camera.")
@_weather_options
@click.option("--preview/--no-preview", default=True, show_default=True,
              help="Write OUT/sequences/NN/preview.png, a mosaic of frames and label passes.")
@click.option("--traffic", default=None,
              help="Traffic density 0..100 (cars, vans, trucks, pedestrians; 0 = empty streets, parked cars "
                   "stay). Default: the preset's (its traffic.default: town 40, suburb 25, highway 30).")
@click.option("--road-roughness", default="0", show_default=True,
              help="Road surface roughness 0..100 (bumps, potholes -> suspension vibration; 0 = smooth).")
@click.option("--mask-parked", is_flag=True, help="Also put parked cars into mask_2 (they stay in background_2).")
@click.option("--quiet", is_flag=True, help=_QUIET_HELP)
def render(**kwargs):
    """Render a KITTI odometry sequence of a procedural town."""
    from generator.pipeline import render_sequence_cli

    kwargs["weather_options"] = {k: kwargs.pop(k) for k in _WEATHER_EXTRA}
    kwargs["progress"] = not kwargs.pop("quiet")
    render_sequence_cli(**kwargs)


@main.command()
@click.argument("src", type=click.Path())
@click.option("--sequence", default="00", show_default=True, help="Sequence NN of SRC.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False),
              help="Dataset root to write; the sequence goes to OUT/sequences/NN.")
@click.option("--overwrite", is_flag=True, help="Replace an existing sequence NN in OUT.")
@_weather_options
@click.option("--quiet", is_flag=True, help=_QUIET_HELP)
def weather(src, sequence, out_dir, overwrite, quiet, **opts):
    """Apply weather to an already rendered sequence (byte-identical to rendering it with that weather)."""
    from generator.weather.composite import weather_cli

    weather_cli(src, sequence, out_dir, overwrite, quiet=quiet, **opts)


@main.command()
@click.argument("root", type=click.Path())
@click.option("--sequence", default="00", show_default=True, help="Sequence NN.")
@click.option("--frames", "count", type=int, default=6, show_default=True, help="Frames in the mosaic.")
@click.option("--out", "out_path", default=None, type=click.Path(dir_okay=False),
              help="Mosaic PNG to write (default: ROOT/sequences/NN/mosaic.png).")
@click.option("--video/--no-video", default=True, show_default=True, help="Also write an MP4 next to it.")
def preview(root, sequence, count, out_path, video):
    """Write a mosaic PNG (and an MP4) of a sequence: colour (weathered and clean) and depth."""
    from generator.sequence_preview import preview_cli

    preview_cli(root, sequence, count, out_path, video)


@main.command()
@click.argument("root", type=click.Path())
@click.option("--sequence", default=None, help="Check only sequence NN (default: all).")
@click.option("--repair", is_flag=True,
              help="Undo or finish what a killed render left (staging folders, a half-done overwrite).")
def check(root, sequence, repair):
    """Verify a rendered dataset: layout, counts, encodings and sha256 of every file."""
    from generator.check import check_dataset_cli

    check_dataset_cli(root, sequence, repair)


@main.command()
@click.argument("plan", type=click.Path(dir_okay=False))
@click.option("--out", "out_dir", default=None, type=click.Path(file_okay=False),
              help="Dataset root: sequences/NN, poses/, index.csv, splits.yaml, batch.yaml.")
@click.option("--engine", type=click.Choice(["local", "ray"]), default="local", show_default=True,
              help="local: a process pool on this machine; ray: Ray tasks (pip install 'vogen[ray]').")
@click.option("--workers", type=int, default=None, help="Parallel jobs (default: all cores).")
@click.option("--ray-address", default=None, help="Ray cluster (HOST:PORT, ray://HOST:PORT or auto); "
                                                  "default: start a local Ray.")
@click.option("--dry-run", is_flag=True, help="Print the expanded jobs and the estimated cost; run nothing.")
@click.option("--progress/--no-progress", default=True, show_default=True, help="Progress bar on stderr.")
@click.option("--quiet", is_flag=True, help="Same as --no-progress (TQDM_DISABLE=1 too).")
def batch(plan, out_dir, engine, workers, ray_address, dry_run, progress, quiet):
    """Render an augmentation set from a plan YAML (seeds x presets x weather x traffic x frames)."""
    from generator.batch.run import batch_cli

    batch_cli(plan, out_dir, engine, workers, ray_address, dry_run, progress and not quiet)


@main.group()
def bench():
    """Benchmarks: the robustness grid and frozen-seed regression."""


@bench.command()
@click.option("--config", type=click.Path(dir_okay=False), default=None,
              help="Grid YAML (default: benchmarks/robustness.yaml).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="robustness", show_default=True,
              help="Report folder; its cache/ keeps every step, so a rerun resumes.")
@click.option("--quiet", is_flag=True, help=_QUIET_HELP)
def robustness(config, out_dir, quiet):
    """Run the robustness grid: systems x conditions -> robustness.csv/.md and plots."""
    from pathlib import Path

    from benchmarks.robustness import DEFAULT_CONFIG, GridError, run_grid

    try:
        run_grid(Path(config) if config else DEFAULT_CONFIG, Path(out_dir), echo=click.echo, progress=not quiet)
    except GridError as e:
        raise UserError(str(e)) from None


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

    from benchmarks.train_robust import DEFAULT_CONFIG, TrainRobustError, train_robust as run

    try:
        run(Path(config) if config else DEFAULT_CONFIG, Path(out_dir), echo=click.echo, quiet=quiet)
    except TrainRobustError as e:
        raise UserError(str(e)) from None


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


def _register_optional():
    """Commands whose modules live elsewhere (vo/); registered lazily by name."""
    from click import Command

    class LazyCommand(Command):
        def __init__(self, name, import_path, help_text):
            super().__init__(name, help=help_text, context_settings={"ignore_unknown_options": True,
                                                                     "allow_extra_args": True,
                                                                     "help_option_names": []},
                             add_help_option=False)
            self.import_path = import_path

        def invoke(self, ctx):
            import importlib

            mod_name, attr = self.import_path.split(":")
            cmd = getattr(importlib.import_module(mod_name), attr)
            return cmd.main(args=ctx.args, prog_name=f"vogen {self.name}", standalone_mode=True)

    main.add_command(LazyCommand("eval", "vo.tools.eval_cli:eval_command",
                                 "Evaluate trajectories: ATE, RPE and KITTI drift (matches evo and the devkit)."))
    main.add_command(LazyCommand("train", "vo.tools.train_cli:train_command",
                                 "Train DeepVO on KITTI-layout sequences (checkpoints, losses CSV, --resume)."))
    main.add_command(LazyCommand("predict", "vo.tools.predict_cli:predict_command",
                                 "Predict a KITTI pose file with a DeepVO checkpoint."))
    main.add_command(LazyCommand("vo-classic", "vo.tools.classic_cli:classic_command",
                                 "Classical monocular VO (OpenCV KLT/ORB + essential matrix), metric scale."))
    main.add_command(LazyCommand("inpaint", "vo.tools.inpaint_cli:inpaint_command",
                                 "Inpaint dynamic actors (telea, ns, reproject, ffc, reproject+ffc) into inpainted_2/."))
    main.add_command(LazyCommand("train-inpaint", "vo.tools.inpaint_cli:train_inpaint_command",
                                 "Train the FFC inpainter or the dynamic-class segmentation net (seeded, resumable)."))


_register_optional()

if __name__ == "__main__":
    main()
