"""The `vogen` group and the one error boundary (see the package docstring)."""
from __future__ import annotations

import os
import sys

import click

from generator import __version__
from vo.dataset.errors import KNOWN_EXCEPTIONS, describe
from vo.log import configure, get_logger


def fail(message: str) -> None:
    click.echo(f"vogen: error: {message}", err=True)
    sys.exit(2)


class VogenGroup(click.Group):
    """The one error boundary: known exceptions -> one line and exit status 2."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except KNOWN_EXCEPTIONS as e:
            # Writers have already removed what they staged: nothing half-written is left behind.
            fail(describe(e))
        except click.ClickException as e:    # a bad option or argument, of any command
            fail(f"{e.format_message()} (see {ctx.command_path} {ctx.invoked_subcommand or ''} --help)"
                 .replace("  ", " "))
        except click.Abort:
            fail("aborted")
        except KeyboardInterrupt:
            fail("interrupted")


@click.group(cls=VogenGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="vogen")
@click.option("-v", "--verbose", count=True, help="Also print debug messages (vogen: debug: ...).")
@click.option("-q", "--quiet", is_flag=True,
              help="Only warnings and errors: no notes, no progress bars (as TQDM_DISABLE=1).")
@click.pass_context
def main(ctx, verbose, quiet):
    """vogen: procedural driving sequences in the KITTI odometry format, and the VO kit that uses them.

    Messages go through Python logging (logger "vogen") as `vogen: note: ...` / `vogen: warning: ...`
    lines on stderr; results go to stdout."""
    configure(-1 if quiet else verbose)
    ctx.call_on_close(lambda: configure(0))          # the next command in this process starts afresh
    get_logger("cli").debug("vogen %s, Python %s, command %s", __version__, sys.version.split()[0],
                            ctx.invoked_subcommand)
    if quiet:
        # tqdm reads TQDM_DISABLE when it is imported, and the commands import it after this point;
        # worker processes (vogen batch) inherit it
        before = os.environ.get("TQDM_DISABLE")
        os.environ["TQDM_DISABLE"] = "1"
        ctx.call_on_close(lambda: os.environ.pop("TQDM_DISABLE") if before is None
                          else os.environ.__setitem__("TQDM_DISABLE", before))

