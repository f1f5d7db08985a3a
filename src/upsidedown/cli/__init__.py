"""The ``upsidedown`` command line. Each command group lives in its own module; no physics here."""

from __future__ import annotations

import errno
import os
import sys
from collections.abc import Sequence
from typing import Any

import typer

app = typer.Typer(
    name="upsidedown",
    help="Design and check magnetic-adhesion sandwich robots (master + slave carts on a sheet).",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
)
experiment_app = typer.Typer(help="The model side of the paper's two experiments.")
app.add_typer(experiment_app, name="experiment")


def _print_version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"upsidedown {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: bool = typer.Option(
        False, "--version", callback=_print_version, is_eager=True, help="print the version"
    ),
) -> None:
    # the options of ``upsidedown`` itself, before the command (no docstring: the app's help)
    del version


# Command modules register themselves on ``app`` / ``experiment_app`` when imported.
from ..errors import OptionalDependencyError  # noqa: E402
from . import (  # noqa: E402,F401
    basic,
    calibrate,
    check,
    curved,
    explore,
    figures,
    finite,
    route,
    schema,
    sweep,
)
from .common import Settings  # noqa: E402

#: Exit statuses of the command line.
EXIT_OK, EXIT_FAILS, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

#: What each exit status means, for every command (the reference pages list this table).
EXIT_CODES: dict[int, str] = {
    EXIT_OK: "done (check: every phase works with the margin; design: a feasible design found; "
    "calibrate: the fit converged)",
    EXIT_FAILS: "a design condition fails (check: some phase fails; design: no feasible design "
    "in the ranges) or calibrate's fit does not converge; an internal error (a bug) too",
    EXIT_USAGE: "bad input: an unknown option or design key, a value out of range, a file that "
    "cannot be read, an existing output without --force, a missing optional package; a "
    "configuration that cannot exist asked for with point or climb (the option and its "
    "largest or smallest possible value are named)",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C); nothing half-written is left behind",
}

#: The commands that exit 1 for a result, and when; every other command reports a failing
#: condition in its output and exits 0 (a failing phase is a result, not an error).
FAILS_WHEN: dict[str, str] = {
    "check": "some phase fails (or holds with less than --min-margin)",
    "design": "no design in the ranges is feasible",
    "calibrate": "the fit does not converge",
}

#: Set this environment variable to see the traceback of an internal error.
DEBUG_VARIABLE = "UPSIDEDOWN_DEBUG"


def _show_click_error(err: Any) -> None:
    """Show a click/Typer usage error the way Typer does (rich panel), help for no args."""
    if type(err).__name__ != "NoArgsIsHelpError":
        try:
            from typer import rich_utils

            rich_utils.rich_format_error(err)
            return
        except Exception:  # noqa: BLE001 - fall back to click's plain message
            pass
    err.show()


def _interrupted() -> int:
    typer.echo("interrupted: nothing half-written was left behind", err=True)
    return EXIT_INTERRUPTED


#: OSError numbers that say the machine refused (full disk, read-only, permissions), not a bug.
_ENVIRONMENT_ERRNOS = frozenset(
    getattr(errno, name)
    for name in ("ENOSPC", "EDQUOT", "EROFS", "EACCES", "EPERM", "EFBIG")
    if hasattr(errno, name)
)


#: Optional packages (module -> extra that installs it, what needs it).
_OPTIONAL_PACKAGES = {
    "magpylib": ("finite", "the finite-magnet model (--magnet-model finite, dipole-error)"),
    "dask": ("dask", "--dask"),
    "distributed": ("dask", "--dask"),
}


def _internal_error(err: Exception) -> int:
    """A short message for a bug (or the traceback, with ``UPSIDEDOWN_DEBUG=1``)."""
    if os.environ.get(DEBUG_VARIABLE):
        raise err
    typer.echo(
        f"internal error: {type(err).__name__}: {err}\n"
        f"This is a bug in upsidedown, not in your input; rerun with {DEBUG_VARIABLE}=1 "
        "to see the traceback and please report it.",
        err=True,
    )
    return EXIT_FAILS


def main(argv: Sequence[str] | None = None, *, settings: Settings | None = None) -> int:
    """Run the command line; returns the exit status (0 works, 1 fails, 2 bad input, 130 ^C).

    Typer runs in non-standalone mode so that every way out is mapped here: a
    :class:`~upsidedown.cli.common.UserError` or usage error prints one clear message and
    exits 2, Ctrl-C exits 130, ``--help`` exits 0; an unexpected internal error prints a
    short message instead of a traceback (set ``UPSIDEDOWN_DEBUG=1`` to see it).
    ``settings`` (:class:`~upsidedown.cli.common.Settings`) reach every command.
    """
    from ..io import DesignError
    from .common import (
        ClickException,  # the class Typer itself raises
        UserError,
    )

    args = list(sys.argv[1:] if argv is None else argv)
    try:
        rv = app(args=args, prog_name="upsidedown", standalone_mode=False, obj=settings)
    except UserError as err:
        err.show()
        return EXIT_USAGE
    except DesignError as err:  # a design the analyses cannot use is bad input too
        typer.echo(f"error: {err}", err=True)
        return EXIT_USAGE
    except ClickException as err:
        _show_click_error(err)
        return err.exit_code
    except (KeyboardInterrupt, typer.Abort):
        return _interrupted()
    except typer.Exit as err:
        return err.exit_code
    except BrokenPipeError:
        return EXIT_FAILS
    except OptionalDependencyError as err:  # installed, but too old
        typer.echo(f"error: {err}", err=True)
        return EXIT_USAGE
    except ModuleNotFoundError as err:
        top = (err.name or "").split(".")[0]
        if top not in _OPTIONAL_PACKAGES or os.environ.get(DEBUG_VARIABLE):
            return _internal_error(err)
        extra, needed_by = _OPTIONAL_PACKAGES[top]
        typer.echo(
            f"error: {needed_by} needs the optional package {top!r}, which is not installed: "
            f"pip install 'upsidedown[{extra}]'",
            err=True,
        )
        return EXIT_USAGE
    except MemoryError as err:  # almost always a request too large (--points, --samples, ...)
        detail = f" ({err})" if str(err) else ""
        typer.echo(
            f"error: not enough memory for this request{detail}; ask for fewer points "
            "(--points, --samples, a smaller --over COUNT) or split the work",
            err=True,
        )
        return EXIT_USAGE
    except OSError as err:
        if err.errno not in _ENVIRONMENT_ERRNOS or os.environ.get(DEBUG_VARIABLE):
            return _internal_error(err)
        where = f"{err.filename}: " if err.filename else ""
        typer.echo(
            f"error: {where}{err.strerror or err}; check the path, the free disk space and "
            "the permissions",
            err=True,
        )
        return EXIT_USAGE
    except Exception as err:  # noqa: BLE001 - never a traceback for the user
        return _internal_error(err)
    if rv == EXIT_INTERRUPTED:  # Typer turns KeyboardInterrupt into Exit(130)
        return _interrupted()
    return rv if isinstance(rv, int) else EXIT_OK


__all__ = [
    "app",
    "experiment_app",
    "main",
    "EXIT_OK",
    "EXIT_FAILS",
    "EXIT_USAGE",
    "EXIT_INTERRUPTED",
    "EXIT_CODES",
    "FAILS_WHEN",
]
