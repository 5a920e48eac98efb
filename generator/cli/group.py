"""The `vogen` group and the one error boundary (see the package docstring)."""
from __future__ import annotations

import sys

import click

from generator import __version__
from vo.dataset.errors import KNOWN_EXCEPTIONS, describe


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
def main():
    """vogen: procedural driving sequences in the KITTI odometry format, and the VO kit that uses them."""

