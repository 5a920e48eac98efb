"""Shared CLI plumbing of `vogen train`, `vogen predict` and `vogen vo-classic`: every expected
failure (bad option, missing data, bad checkpoint, no CUDA) is one line on stderr and exit status 2."""
from __future__ import annotations

import sys

import click


def fail(prog: str, message: str):
    click.echo(f"{prog}: error: {message}", err=True)
    sys.exit(2)


def one_line_command(prog: str):
    class _OneLine(click.Command):
        def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
            from vo.deepvo.errors import VOError

            try:
                rv = super().main(args=args, prog_name=prog_name or prog, complete_var=complete_var,
                                  standalone_mode=False, **extra)
            except click.exceptions.Exit as e:     # pragma: no cover
                sys.exit(e.exit_code)
            except click.ClickException as e:
                fail(prog, f"{e.format_message()} (see --help)")
            except click.Abort:
                fail(prog, "aborted")
            except VOError as e:
                fail(prog, str(e))
            except OSError as e:                   # a file system failure the code did not name itself
                where = f"{e.filename}: " if getattr(e, "filename", None) else ""
                fail(prog, f"{where}{e.strerror or e}")
            except KeyboardInterrupt:
                fail(prog, "interrupted")
            if standalone_mode:
                sys.exit(rv if isinstance(rv, int) else 0)
            return rv

    return _OneLine


def write_poses_atomic(out, poses) -> None:
    """Write a KITTI pose file as a whole or not at all: a temporary file in the same folder, then
    os.replace.  A failure (disk full, no permission) leaves an existing `out` exactly as it was,
    removes the temporary file and raises a one-line VOError."""
    import contextlib
    import os
    from pathlib import Path

    from vo import kitti
    from vo.deepvo.errors import VOError

    out = Path(out)
    tmp = out.with_name(f".{out.name}.tmp-{os.getpid()}")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        kitti.write_poses(tmp, poses)
        os.replace(tmp, out)
    except BaseException as e:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)
        if not isinstance(e, OSError):
            raise
        kept = f"; {out} is unchanged" if out.exists() else ""
        raise VOError(f"cannot write {out}: {e.strerror or e}{kept}") from None
