"""The library's exception types, in one place.

Bad input is an exception whose message names the field and the value; every type here but
:class:`OptionalDependencyError` and the output refusals (:class:`OutputRefusedError`,
:class:`FolderExistsError`: an :class:`OSError` naming the path) derives from
:class:`ValueError`, so ``except ValueError`` catches them all. The command line turns each
into one line on stderr and exit status 2.
"""

from __future__ import annotations

__all__ = [
    "DesignError",
    "MagnetDimensionsError",
    "RouteError",
    "SweepError",
    "OutputRefusedError",
    "FolderExistsError",
    "OptionalDependencyError",
]


class DesignError(ValueError):
    """A design file or design dictionary that cannot be used; the message names the field."""


class MagnetDimensionsError(DesignError):
    """A design whose magnets have no dimensions, used with the finite-magnet model.

    A :class:`DesignError` (bad input, exit status 2 on the command line); the message names
    the missing fields, e.g. ``master.magnet.diameter_m``.
    """


class RouteError(ValueError):
    """A route file or route dictionary that cannot be used; the message names the field."""


class SweepError(ValueError):
    """A sweep that cannot be run as asked (unknown name, bad range, wrong surface)."""


class OutputRefusedError(OSError):
    """An output that will not be written: it exists and replacing it was not asked for, it is
    no regular file or folder this program wrote, another process is writing it, or it cannot
    be created there (see :mod:`upsidedown.io.atomic`). The message names the path;
    ``filename`` holds it."""

    def __init__(self, message: str, filename: str | None = None):
        super().__init__(message)
        self.filename = filename

    def __str__(self) -> str:
        return str(self.args[0])


class FolderExistsError(OutputRefusedError, FileExistsError):
    """The output folder exists and is not empty, and replacing it was not asked for (or it is
    not a folder upsidedown wrote)."""


class OptionalDependencyError(ImportError):
    """An optional package is installed in a version too old for what was asked; the message
    names the version needed and how to install it."""
