"""The ``upsidedown`` command line. Each command group lives in its own module; no physics here."""

from __future__ import annotations

import typer

app = typer.Typer(
    name="upsidedown",
    help="Design and check magnetic-adhesion sandwich robots (master + slave carts on a sheet).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
experiment_app = typer.Typer(help="The model side of the paper's two experiments.")
app.add_typer(experiment_app, name="experiment")

# Command modules register themselves on ``app`` / ``experiment_app`` when imported.
from . import basic, check, curved, figures, finite, route, sweep  # noqa: E402,F401


def main() -> None:
    app()


__all__ = ["app", "experiment_app", "main"]
