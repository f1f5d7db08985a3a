"""Command: schema (the JSON Schema of design files, for editors)."""

from __future__ import annotations

import json

import typer

from . import app

__all__ = ["schema"]


@app.command()
def schema() -> None:
    """Print the JSON Schema of design files: upsidedown schema > design.schema.json.

    Editors use it to complete and check TOML design files: put the line
    #:schema ./design.schema.json first in the file (Taplo, Even Better TOML).
    """
    from ..io.schema import design_json_schema

    typer.echo(json.dumps(design_json_schema(), indent=2, ensure_ascii=False))
