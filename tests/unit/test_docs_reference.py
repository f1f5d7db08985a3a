"""The generated reference pages hold everything the code has: every command and option of
the Typer app, every design key of the Pydantic models, every route key, failure name and
quantity, every figure in the gallery (docs/_ext/refgen.py, read without building the docs).
The documentation build (`.ci/run`) then renders these same texts."""

import re
import sys
import typing
from pathlib import Path

import pytest

from upsidedown import quantities
from upsidedown.conditions import EXPLANATIONS, Failure
from upsidedown.design import ASSUMPTIONS, Robot
from upsidedown.route import schema

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_ext"))

refgen = pytest.importorskip("refgen")


def _leaf_paths(model, prefix=""):
    from pydantic import BaseModel

    for name, info in model.model_fields.items():
        path = f"{prefix}.{name}" if prefix else name
        if isinstance(info.annotation, type) and issubclass(info.annotation, BaseModel):
            yield from _leaf_paths(info.annotation, path)
        else:
            yield path


def _rows(text: str) -> list[list[str]]:
    """The cells of every list-table row: ``* - a`` / ``  - b`` lines."""
    rows: list[list[str]] = []
    for line in text.splitlines():
        if line.startswith("   * -"):
            rows.append([line[6:].strip()])
        elif line.startswith("     -") and rows:
            rows[-1].append(line[6:].strip())
    return rows


@pytest.fixture(scope="module")
def cli_text():
    return refgen.cli_reference()


def test_every_command_has_its_section(cli_text):
    import typer.main

    from upsidedown.cli import app

    root = typer.main.get_command(app)
    names = []
    for name, command in root.commands.items():
        sub = getattr(command, "commands", None)
        names += [f"{name} {s}" for s in sub] if sub else [name]
    assert len(names) >= 18
    for name in names:
        assert re.search(rf"^upsidedown {name}\n-+$", cli_text, re.M), name
    assert {n for n, _, _ in refgen.cli_commands()} == set(names)


def test_every_option_of_every_command_is_listed(cli_text):
    for name, command, ctx in refgen.cli_commands():
        section = cli_text.split(f"\nupsidedown {name}\n", 1)[1].split("\nExit status:", 1)[0]
        for param in command.get_params(ctx):
            for opt in [*param.opts, *getattr(param, "secondary_opts", [])]:
                if param.param_type_name == "argument":
                    opt = param.name
                assert f"``{opt}" in section or f"[{opt}]" in section, (name, opt)
            if param.default not in (None, False, (), []) and param.name != "help":
                assert f"``{param.default}``" in section, (name, param.name, param.default)


def test_exit_statuses_are_listed(cli_text):
    from upsidedown.cli import EXIT_CODES, FAILS_WHEN

    first = _rows(cli_text.split("\nupsidedown\n", 1)[0])
    assert [row[0] for row in first[1:]] == [f"``{code}``" for code in EXIT_CODES]
    for name, when in FAILS_WHEN.items():
        section = cli_text.split(f"\nupsidedown {name}\n", 1)[1].split("\nupsidedown ", 1)[0]
        assert f"1 {when}" in section.replace("\\", "")


def test_the_commands_that_exit_1_are_the_ones_that_say_so():
    """FAILS_WHEN names exactly the commands whose code raises exit status 1."""
    import inspect

    from upsidedown.cli import FAILS_WHEN

    raising = set()
    for name, command, _ in refgen.cli_commands():
        source = inspect.getsource(inspect.getmodule(command.callback))
        body = source.split(f"def {command.callback.__name__}(", 1)[1].split("\n@", 1)[0]
        if re.search(r"Exit\((1|EXIT_FAILS|ExitCode\.FAILS)\)", body):
            raising.add(name)
    assert raising == set(FAILS_WHEN)


def test_every_design_key_is_in_the_design_file_reference():
    text = refgen.design_reference()
    paths = list(_leaf_paths(Robot))
    listed = [p for p, _, _ in refgen.design_fields()]
    assert sorted(listed) == sorted(paths) and len(set(listed)) == len(listed)
    for path in paths:
        table, _, key = path.rpartition(".")
        section = text.split(f"[{table}]\n" if table else "Top level (no table)\n", 1)[1]
        section = section.split("\n\n[", 1)[0]
        row = next(r for r in _rows(section) if r[0] == f"``{key}``")
        if path in ASSUMPTIONS:
            assert row[-1].startswith("**assumed**"), path
        assert row[3], f"{path}: no prototype value"


def test_every_route_key_and_kind_is_in_the_route_reference():
    text = refgen.route_reference()
    union = typing.get_args(schema.Segment)[0]
    for model in typing.get_args(union):
        kind = typing.get_args(model.model_fields["kind"].annotation)[0]
        section = text.split(f'kind = "{kind}"\n', 1)[1]
        for key in model.model_fields:
            if key != "kind":
                assert f"* - ``{key}``" in section.split('\nkind = "', 1)[0], (kind, key)
    for key in schema.Route.model_fields:
        assert f"* - ``{key}``" in text.split('kind = "', 1)[0], key


def test_every_failure_is_named_and_explained():
    rows = _rows(refgen.failure_reference())[1:]
    assert [r[0] for r in rows] == [f"``{f.name.lower()}``" for f in Failure]
    for row, flag in zip(rows, Failure, strict=True):
        assert row[1] == f"``{int(flag)}``"
        assert row[2].replace("\\", "") == EXPLANATIONS[flag]


def test_every_quantity_is_in_the_registry_page():
    text = refgen.quantity_reference()
    names = [r[0] for r in _rows(text)]
    for name in [*quantities.INPUTS, *quantities.OUTPUTS]:
        assert f"``{name}``" in names, name


def test_every_assumption_is_listed():
    rows = _rows(refgen.assumption_reference())[1:]
    assert [r[0] for r in rows] == [f"``{path}``" for path in ASSUMPTIONS]


def test_every_public_module_has_an_api_page():
    pages = refgen.api_pages()
    for module in refgen.public_modules():
        assert any(module == page or module.startswith(page + ".") for page in pages), module
    design = refgen.api_page("upsidedown.design")
    for name in ("Robot", "Cart", "Magnet", "Sheet", "prototype", "ASSUMPTIONS"):
        assert f":: upsidedown.design.{name}" in design, name


def test_the_gallery_has_every_figure_of_the_paper():
    sys.path.insert(0, str(DOCS / "_ext"))
    from upsidedown.figures import FIGURES

    text = (DOCS / "_ext" / "upsidedown_docs.py").read_text(encoding="utf-8")
    assert "for name, spec in FIGURES.items()" in text  # one script per registered figure
    paper = {"fig3", "fig5", "fig7", "fig9", "fig11", "fig12", "fig13", "fig14a", "fig14b",
             "fig16", "fig17"}  # fmt: skip
    assert paper <= set(FIGURES)
    extras = {p.stem for p in (DOCS / "gallery").glob("*.py")}
    assert {"dipole_error", "route"} <= extras


def test_the_readme_links_point_at_pages_that_exist():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    links = re.findall(r"\]\(((?:docs/|CHANGELOG)[^)#]*)\)", text)
    assert len(links) >= 8
    for link in links:
        assert (ROOT / link).is_file(), link
