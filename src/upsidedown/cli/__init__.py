"""The ``upsidedown`` command line. Each command group lives in its own module; no physics here."""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from contextlib import suppress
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
    studies,
    sweep,
)
from .common import Settings  # noqa: E402
from .exits import (  # noqa: E402
    MEANINGS,
    SIGNAL_EXITS,
    ExitCode,
    Terminated,
    signals_as_exceptions,
    swallowed_signal,
)

#: Exit statuses of the command line (:class:`~upsidedown.cli.exits.ExitCode`).
EXIT_OK, EXIT_FAILS, EXIT_USAGE = ExitCode.OK, ExitCode.FAILS, ExitCode.BAD_INPUT
EXIT_INTERNAL, EXIT_INTERRUPTED = ExitCode.INTERNAL_ERROR, ExitCode.INTERRUPTED

#: The statuses of a command stopped by a signal.
_SIGNALLED = {EXIT_INTERRUPTED, *SIGNAL_EXITS.values()}

#: What each exit status means, for every command (the reference pages list this table).
EXIT_CODES: dict[int, str] = {int(code): text for code, text in MEANINGS.items()}

#: The commands that exit with a status of their own for a result (not an error), and when.
RESULT_EXITS: dict[str, dict[int, str]] = {
    "check": {EXIT_FAILS: "some phase fails (or holds with less than --min-margin)"},
    "design": {EXIT_FAILS: "no design in the ranges is feasible"},
    "calibrate": {EXIT_FAILS: "the fit does not converge"},
}

#: The commands that exit 1 (a design condition fails), and when; every other command reports
#: a failing condition in its output and exits 0 (a failing phase is a result, not an error).
FAILS_WHEN: dict[str, str] = {
    name: when[EXIT_FAILS] for name, when in RESULT_EXITS.items() if EXIT_FAILS in when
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


def _interrupted(what: str = "interrupted", code: int = EXIT_INTERRUPTED) -> int:
    typer.echo(f"{what}: nothing half-written was left behind", err=True)
    return code


def _broken_pipe() -> int:
    """stdout was closed by its reader (``| head``): exit quietly, as a killed pipe would."""
    import os as _os

    with suppress(OSError):  # no "Exception ignored" when Python flushes stdout at exit
        devnull = _os.open(_os.devnull, _os.O_WRONLY)
        _os.dup2(devnull, sys.stdout.fileno())
    return ExitCode.BROKEN_PIPE


#: Optional packages (module -> extra that installs it, what needs it).
_OPTIONAL_PACKAGES = {
    "magpylib": ("finite", "the finite-magnet model (--magnet-model finite, dipole-error)"),
    "dask": ("dask", "--dask"),
    "distributed": ("dask", "--dask"),
}


def _internal_error(err: BaseException) -> int:
    """A short message for a bug (or the traceback, with ``UPSIDEDOWN_DEBUG=1``): exit 70."""
    if os.environ.get(DEBUG_VARIABLE):
        raise err
    typer.echo(
        f"internal error: {type(err).__name__}: {err}\n"
        f"This is a bug in upsidedown, not in your input; rerun with {DEBUG_VARIABLE}=1 "
        "to see the traceback and please report it.",
        err=True,
    )
    return EXIT_INTERNAL


def main(argv: Sequence[str] | None = None, *, settings: Settings | None = None) -> int:
    """Run the command line; returns the exit status (:class:`~upsidedown.cli.exits.ExitCode`:
    0 works, 1 a design condition fails, 2 bad input or a refused output, 70 internal error,
    130 Ctrl-C, 143 SIGTERM, 129 SIGHUP, 141 a closed output pipe).

    Typer runs in non-standalone mode so that every way out is mapped here: a
    :class:`~upsidedown.cli.common.UserError` or usage error prints one clear message and
    exits 2, Ctrl-C, SIGTERM and SIGHUP clean up and exit 128 + the signal, ``--help`` exits 0;
    long steps show progress bars on a terminal (:mod:`upsidedown.cli.progress`);
    an unexpected internal error prints a short message instead of a traceback (set
    ``UPSIDEDOWN_DEBUG=1`` to see it). ``settings`` (:class:`~upsidedown.cli.common.Settings`)
    reach every command.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        with signals_as_exceptions():
            status = _run(args, settings)
            late = swallowed_signal()  # ran to its end although signalled (see exits)
            if late is None or status in _SIGNALLED:
                return status
            if late in SIGNAL_EXITS:
                raise Terminated(late)
            raise KeyboardInterrupt
    except Terminated as sig:  # while a message was being shown, or the handlers put back
        return _interrupted(f"terminated ({sig.name})", sig.exit_code)
    except KeyboardInterrupt:
        return _interrupted()


def _signal_inside(err: BaseException) -> BaseException | None:
    """The Ctrl-C or SIGTERM/SIGHUP that ``err`` wraps, if any: Python turns an exception
    raised while a class is being made (a signal during an import) into a RuntimeError."""
    seen = set()
    cause = err.__cause__ or err.__context__
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, Terminated | KeyboardInterrupt):
            return cause
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return None


def _run(args: list[str], settings: Settings | None) -> int:
    from ..io import DesignError, OutputRefusedError
    from .common import (
        ENVIRONMENT_ERRNOS,
        ClickException,  # the class Typer itself raises
        UserError,
    )
    from .progress import progress_bars, wanted

    try:
        with progress_bars(wanted(args)):  # stopped before any message below is shown
            rv = app(args=args, prog_name="upsidedown", standalone_mode=False, obj=settings)
    except UserError as err:
        err.show()
        return EXIT_USAGE
    except (DesignError, OutputRefusedError) as err:  # bad input, a refused output
        typer.echo(f"error: {err}", err=True)
        return EXIT_USAGE
    except ClickException as err:
        _show_click_error(err)
        # click's own base class says 1 (e.g. a file it cannot open): bad input here
        return EXIT_USAGE if err.exit_code == EXIT_FAILS else err.exit_code
    except Terminated as sig:
        return _interrupted(f"terminated ({sig.name})", sig.exit_code)
    except (KeyboardInterrupt, typer.Abort):
        return _interrupted()
    except typer.Exit as err:
        return err.exit_code
    except BrokenPipeError:
        return _broken_pipe()
    except SystemExit:  # Typer's own answer to a closed stdout: exit 1; not ours
        if type(sys.stdout).__name__ == "PacifyFlushWrapper":
            return _broken_pipe()
        raise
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
        if err.errno not in ENVIRONMENT_ERRNOS or os.environ.get(DEBUG_VARIABLE):
            return _internal_error(err)
        where = f"{err.filename}: " if err.filename else ""
        typer.echo(
            f"error: {where}{err.strerror or err}; check the path, the free disk space and "
            "the permissions",
            err=True,
        )
        return EXIT_USAGE
    except Exception as err:  # noqa: BLE001 - never a traceback for the user
        signalled = _signal_inside(err)
        if isinstance(signalled, Terminated):
            return _interrupted(f"terminated ({signalled.name})", signalled.exit_code)
        if signalled is not None:
            return _interrupted()
        return _internal_error(err)
    if rv == EXIT_INTERRUPTED:  # Typer turns KeyboardInterrupt into Exit(130)
        return _interrupted()
    return int(rv) if isinstance(rv, int) else EXIT_OK


__all__ = [
    "app",
    "experiment_app",
    "main",
    "ExitCode",
    "EXIT_OK",
    "EXIT_FAILS",
    "EXIT_USAGE",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_CODES",
    "RESULT_EXITS",
    "FAILS_WHEN",
]
