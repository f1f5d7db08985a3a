"""The reference pages, generated from the code (reStructuredText text, no Sphinx needed).

Every function here reads one of the code's own tables and returns the page's text, so the
reference follows the code: the command line from the Typer app, the design file from the
Pydantic models (with :data:`upsidedown.design.ASSUMPTIONS`), the route file from its
schema, the failure names from :mod:`upsidedown.conditions`, the registry of quantities, the
measurement files from :data:`upsidedown.calibration.measurements.KINDS` and the API from
each public module's ``__all__``. ``tests/unit/test_docs_reference.py`` checks them against
the same tables without building the documentation.
"""

from __future__ import annotations

import importlib
import inspect
import math
import pkgutil
import re
import typing
from collections.abc import Iterable, Iterator

__all__ = [
    "escape",
    "inline",
    "table",
    "cli_commands",
    "cli_reference",
    "design_fields",
    "design_reference",
    "route_reference",
    "failure_reference",
    "assumption_reference",
    "quantity_reference",
    "measurement_reference",
    "public_modules",
    "api_page",
    "api_pages",
]

_SPECIAL = re.compile(r"([\\*`|_\[\]<>:])")
_LITERAL = re.compile(r"(``.+?``)")


def escape(text: str) -> str:
    """``text`` as plain reStructuredText (no markup character acts)."""
    return _SPECIAL.sub(r"\\\1", str(text))


def inline(text: str) -> str:
    """``text`` with its ````literal```` spans kept and everything else escaped."""
    return "".join(
        part if _LITERAL.fullmatch(part) else escape(part) for part in _LITERAL.split(str(text))
    )


def literal(text: object) -> str:
    """``text`` as an inline literal (empty text stays empty)."""
    text = str(text)
    if not text:
        return ""
    return f"``{text}``" if "`" not in text else escape(text)


def table(header: list[str], rows: Iterable[list[str]], widths: str = "auto") -> str:
    """A ``list-table`` of already formatted cells."""
    lines = [".. list-table::", "   :header-rows: 1", f"   :widths: {widths}", ""]
    for row in [header, *rows]:
        for i, cell in enumerate(row):
            mark = "* -" if i == 0 else "  -"
            lines.append(f"   {mark} {cell}" if cell else f"   {mark}")
    return "\n".join(lines) + "\n"


def heading(text: str, char: str) -> str:
    return f"{text}\n{char * len(text)}\n"


def _paragraphs(text: str) -> str:
    """Help text (Rich markup, hard-wrapped lines) as escaped paragraphs."""
    from rich.text import Text

    plain = Text.from_markup(text or "").plain
    return "\n\n".join(
        inline(" ".join(block.split())) for block in re.split(r"\n\s*\n", plain) if block.strip()
    )


# --- the command line -------------------------------------------------------------------


def cli_commands() -> list[tuple[str, object, object]]:
    """Every command of the Typer app: (full name, click command, its context), in the
    order ``upsidedown --help`` lists them, groups expanded."""
    import typer.main

    from upsidedown.cli import app

    root = typer.main.get_command(app)
    context_class = type(root).context_class
    out = []

    def walk(command, ctx, path):
        if hasattr(command, "list_commands"):
            for name in command.list_commands(ctx):
                sub = command.get_command(ctx, name)
                walk(sub, context_class(sub, info_name=name, parent=ctx), [*path, name])
        else:
            out.append((" ".join(path), command, ctx))

    walk(root, context_class(root, info_name="upsidedown"), [])
    return out


def _option_rows(command, ctx) -> Iterator[list[str]]:
    for param in command.get_params(ctx):
        if getattr(param, "hidden", False):
            continue
        record = param.get_help_record(ctx)
        tokens = (record[0] if record else param.name).split()
        opts = [*param.opts, *getattr(param, "secondary_opts", [])]
        metavar = " ".join(w for w in tokens if w.rstrip(",") not in opts and w != param.name)
        names = " / ".join(literal(o) for o in opts)
        if param.param_type_name == "argument":
            names = literal(param.name if param.required else f"[{param.name}]")
        default = param.default
        flag = bool(getattr(param, "is_flag", False))
        if param.required:
            shown = "required"
        elif default is None or (flag and default is False) or param.name == "help":
            shown = ""
        elif isinstance(default, (list, tuple)):
            shown = literal(" ".join(map(str, default))) if default else ""
        else:
            shown = literal(default)
        if getattr(param, "multiple", False):
            metavar += " (repeatable)"
        yield [
            names,
            escape(metavar.strip()),
            shown,
            inline(" ".join((getattr(param, "help", None) or "").split())),
        ]


def cli_reference() -> str:
    """Every command with its usage, help, options (type, default) and exit statuses."""
    import typer.main

    from upsidedown.cli import EXIT_CODES, RESULT_EXITS, ExitCode, app

    root = typer.main.get_command(app)
    root_ctx = type(root).context_class(root, info_name="upsidedown")
    out = [
        _paragraphs(app.info.help or ""),
        "",
        "Every command takes ``--help``. Exit statuses, the same for every command:",
        "",
        table(["status", "meaning"], [[literal(c), escape(m)] for c, m in EXIT_CODES.items()]),
        heading("upsidedown", "-"),
        "The options of ``upsidedown`` itself, given before a command.\n",
        table(["option", "value", "default", "meaning"], _option_rows(root, root_ctx)),
    ]
    for name, command, ctx in cli_commands():
        out.append(f".. _cli-{name.replace(' ', '-')}:\n")
        out.append(heading(f"upsidedown {name}", "-"))
        out.append(_paragraphs(command.help or ""))
        usage = command.get_usage(ctx).removeprefix("Usage:").strip()
        out.append(f"\n.. code-block:: text\n\n   {usage}\n")
        out.append(table(["option", "value", "default", "meaning"], _option_rows(command, ctx)))
        results = RESULT_EXITS.get(name, {})
        statuses = "; ".join(
            ["0 done", *(f"{int(code)} {when}" for code, when in results.items())]
            + [f"{int(ExitCode.BAD_INPUT)} bad input", f"{int(ExitCode.INTERRUPTED)} interrupted"]
        )
        statuses += "."
        out.append(f"Exit status: {escape(statuses)}\n")
    return "\n".join(out)


# --- the design file --------------------------------------------------------------------


def _choices(annotation) -> tuple[str, ...]:
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) is typing.Literal:
        return tuple(map(str, args))
    return tuple(c for a in args for c in _choices(a))


def _range_text(info) -> str:
    low = high = ""
    for rule in info.metadata:
        for attr, op in (("gt", ">"), ("ge", ">=")):
            if getattr(rule, attr, None) is not None:
                low = f"{op} {getattr(rule, attr):g}"
        for attr, op in (("lt", "<"), ("le", "<=")):
            if getattr(rule, attr, None) is not None:
                high = f"{op} {getattr(rule, attr):g}"
    choices = _choices(info.annotation)
    if choices:
        return "one of " + ", ".join(f'"{c}"' for c in choices)
    words = " and ".join(w for w in (low, high) if w)
    if type(None) in typing.get_args(info.annotation):
        words += ' or "none" (not set)' if words else '"none" (not set)'
    return words


def design_fields() -> list[tuple[str, str, object]]:
    """Every key of a design file: (dotted path, TOML table, field info), file order."""
    from pydantic import BaseModel

    from upsidedown.design import Robot

    out = []

    def walk(model, prefix):
        nested = []
        for name, info in model.model_fields.items():
            path = f"{prefix}.{name}" if prefix else name
            if isinstance(info.annotation, type) and issubclass(info.annotation, BaseModel):
                nested.append((info.annotation, path))
            else:
                out.append((path, prefix, info))
        for sub, path in nested:
            walk(sub, path)

    walk(Robot, "")
    return out


def _prototype_value(path: str) -> object:
    from upsidedown.design import prototype

    node: object = prototype()
    for key in path.split("."):
        node = getattr(node, key)
    return node


def _toml(value: object) -> str:
    if value is None:
        return '"none"'
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float):
        return repr(value)
    return str(value)


def design_reference() -> str:
    """A table per TOML table: key, unit, accepted values, the prototype's value, meaning,
    and the assumption where the paper does not give the value."""
    from upsidedown.design import ASSUMPTIONS
    from upsidedown.quantities import field_unit

    tables: dict[str, list[list[str]]] = {}
    for path, table_name, info in design_fields():
        key = path.rsplit(".", 1)[-1]
        assumed = ASSUMPTIONS.get(path)
        source = "" if path == "name" else "the paper"
        tables.setdefault(table_name, []).append(
            [
                literal(key),
                escape(field_unit(path)),
                escape(_range_text(info)),
                literal(_toml(_prototype_value(path))),
                escape(info.description or ""),
                f"**assumed**: {escape(assumed)}" if assumed else source,
            ]
        )
    out = []
    for name, rows in tables.items():
        out.append(heading(f"[{name}]" if name else "Top level (no table)", "-"))
        out.append(
            table(
                ["key", "unit", "accepted", "prototype", "meaning", "source of the value"],
                rows,
                "14 6 16 10 30 24",
            )
        )
    return "\n".join(out)


# --- the route file ---------------------------------------------------------------------


def _model_rows(model) -> Iterator[list[str]]:
    from pydantic_core import PydanticUndefined

    from upsidedown.quantities import field_unit

    for name, info in model.model_fields.items():
        if info.is_required():
            default = "required"
        elif info.default is PydanticUndefined or info.default is None:
            default = ""
        else:
            default = literal(_toml(info.default))
        yield [
            literal(name),
            escape(field_unit(name)),
            escape(_range_text(info)),
            default,
            escape(info.description or ""),
        ]


def route_reference() -> str:
    """The route file: its top-level keys and a table per segment kind."""
    from upsidedown.route import schema

    header = ["key", "unit", "accepted", "default", "meaning"]
    out = [heading("Top level", "-"), table(header, _model_rows(schema.Route))]
    union = typing.get_args(schema.Segment)[0]  # Annotated[A | B | ..., discriminator]
    for model in typing.get_args(union):
        kind = typing.get_args(model.model_fields["kind"].annotation)[0]
        out.append(heading(f'kind = "{kind}"', "-"))
        out.append(_paragraphs(inspect.getdoc(model) or ""))
        out.append("")
        rows = [r for r in _model_rows(model) if r[0] != literal("kind")]
        out.append(table(header, rows, "16 6 18 12 48"))
    return "\n".join(out)


def assumption_reference() -> str:
    """Every assumed value of the prototype: the design key, the value and the assumption."""
    from upsidedown.design import ASSUMPTIONS
    from upsidedown.quantities import field_unit

    rows = [
        [
            literal(path),
            f"{literal(_toml(_prototype_value(path)))} {escape(field_unit(path))}".strip(),
            escape(words),
        ]
        for path, words in ASSUMPTIONS.items()
    ]
    return table(["design key", "prototype", "assumed"], rows, "30 15 55")


# --- failures and quantities ------------------------------------------------------------


def failure_reference() -> str:
    """Every failure name, its bit and its explanation in plain words."""
    from upsidedown.conditions import EXPLANATIONS, Failure, failure_names

    rows = [
        [literal(failure_names(f)[0]), literal(int(f)), escape(EXPLANATIONS[f])] for f in Failure
    ]
    return table(["name", "bit", "what it means"], rows, "22 8 70")


def _bounds(q) -> str:
    if q.low is None and q.high is None:
        return ""
    scale = 180 / math.pi if q.kind == "angle" else 1.0
    unit = "deg" if q.kind == "angle" else ("" if q.unit == "1" else q.unit)
    return f"{q.range_text(scale)} {unit}".strip()


def quantity_reference() -> str:
    """The registry: every named input (unit, range, roles, design field) and output."""
    from upsidedown import quantities

    inputs = [
        [
            literal(q.name),
            escape(q.long_name),
            escape(q.symbol),
            escape(q.unit),
            escape(_bounds(q)),
            ", ".join(literal(p) for p in q.paths),
            escape(", ".join(sorted(q.roles))),
            ", ".join(literal(a) for a in q.aliases),
        ]
        for q in quantities.INPUTS.values()
    ]
    outputs = [
        [literal(o.name), escape(o.long_name), escape(o.symbol), escape(o.unit)]
        for o in quantities.OUTPUTS.values()
    ]
    roles = [
        [literal(role), escape(words)]
        for role, words in (
            (quantities.OVERRIDE, "an array override of the batched core (Params.from_robot)"),
            (quantities.VARY, "design --vary and robust --tol"),
            (quantities.SWEEP, "a coordinate or fixed value of a sweep (--over, --fixed)"),
            (quantities.FIT, "fittable by calibrate --fit"),
        )
    ]
    return "\n".join(
        [
            heading("Roles", "-"),
            table(["role", "where the name is accepted"], roles, "15 85"),
            heading("Inputs", "-"),
            "Units in the Python API and in files are SI (angles in radians); on the command "
            "line angles are typed in degrees and lengths may carry a unit (``3mm``).\n",
            table(
                ["name", "what", "symbol", "unit", "accepted", "design field", "roles", "aliases"],
                inputs,
                "14 26 6 6 14 16 10 8",
            ),
            heading("Outputs", "-"),
            table(["name", "what", "symbol", "unit"], outputs, "25 55 10 10"),
        ]
    )


def measurement_reference() -> str:
    """The measurement files' kinds: the columns that tell each kind, and how it is scored."""
    from upsidedown.calibration.measurements import KINDS

    rows = [
        [
            literal(k.name),
            escape(k.description),
            ", ".join(literal(c) for c in k.required),
            ", ".join(
                literal(c) + ("" if v is None else f" (default {literal(v)})")
                for c, v in k.optional.items()
            ),
            escape(k.error_unit),
        ]
        for k in KINDS.values()
    ]
    return table(
        ["kind", "what", "required columns", "optional columns", "error"],
        rows,
        "12 24 26 26 12",
    )


# --- the Python API ---------------------------------------------------------------------


def public_modules(package: str = "upsidedown") -> list[str]:
    """Every public module of the package that declares ``__all__``, sorted."""
    root = importlib.import_module(package)
    names = [package]
    for info in pkgutil.walk_packages(root.__path__, prefix=f"{package}."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        names.append(info.name)
    out = []
    for name in sorted(names):
        try:
            module = importlib.import_module(name)
        except ImportError:  # an optional extra that is not installed
            continue
        if hasattr(module, "__all__"):
            out.append(name)
    return out


def api_pages() -> list[str]:
    """The API pages: the package itself, then each subpackage and top-level module."""
    return ["upsidedown", *(m for m in public_modules() if m.count(".") == 1)]


def _kind_of(obj) -> str:
    if inspect.isclass(obj) and issubclass(obj, BaseException):
        return "autoexception"
    if inspect.isclass(obj):
        return "autoclass"
    if inspect.isfunction(obj) or inspect.isbuiltin(obj):
        return "autofunction"
    return "autodata"


def _data_home(obj, member: str, module: str, documented: set[str]) -> str:
    """A constant's page: the deepest documented module below ``module`` that lists the same
    object (the same value, for numbers and text) under the same name."""
    scalar = isinstance(obj, (int, float, str, bytes, bool)) or obj is None
    for candidate in sorted(documented, key=lambda m: -m.count(".")):
        if candidate == module or not candidate.startswith(module + "."):
            continue
        mod = importlib.import_module(candidate)
        if member in getattr(mod, "__all__", ()):
            other = getattr(mod, member)
            if other is obj or (scalar and other == obj):
                return candidate
    return module


def _home(obj, member: str, module: str, documented: set[str]) -> str:
    """The module whose page documents ``obj``: where it is defined, when that module is
    public and lists it in ``__all__`` under the same name (for a private file, ``_models.py``,
    the package it belongs to); else ``module`` itself."""
    if _kind_of(obj) == "autodata":
        return _data_home(obj, member, module, documented)
    home = getattr(obj, "__module__", module)
    if home not in documented:  # defined in a private file: the package it belongs to
        parts = home.split(".")
        private = next((i for i, part in enumerate(parts) if part.startswith("_")), len(parts))
        home = ".".join(parts[:private])
    if home == module or home not in documented or getattr(obj, "__name__", None) != member:
        return module
    return home if member in getattr(importlib.import_module(home), "__all__", ()) else module


def _summaries(targets: list[str]) -> Iterator[list[str]]:
    for target in targets:
        home, _, member = target.rpartition(".")
        doc = inspect.getdoc(getattr(importlib.import_module(home), member)) or ""
        yield [f":py:obj:`~{target}`", inline(doc.split("\n\n")[0].replace("\n", " "))]


def api_page(top: str) -> str:
    """The page of ``top`` (a subpackage, or a module of the package): each of its public
    modules with what it defines; names it re-exports link to where they are defined."""
    documented = set(public_modules())
    modules = sorted(m for m in documented if m == top or m.startswith(top + "."))
    if top == "upsidedown":
        modules = ["upsidedown"]
    out = [heading(f"``{top}``", "=")]
    for name in modules:
        module = importlib.import_module(name)
        if name != top:
            out.append(heading(f"``{name}``", "-"))
        out.append(f".. automodule:: {name}\n   :no-members:\n")
        own, elsewhere = [], []
        for member in module.__all__:
            obj = getattr(module, member)
            if inspect.ismodule(obj):  # a submodule: its own section
                continue
            home = _home(obj, member, name, documented)
            if home == name:
                own.append((member, obj))
            else:
                elsewhere.append(f"{home}.{member}")
        if elsewhere:
            out.append("Also available here (documented where they are defined):\n")
            out.append(table(["name", "what"], _summaries(elsewhere), "35 65"))
        for member, obj in own:
            directive = _kind_of(obj)
            options = "   :members:\n   :show-inheritance:\n" if directive == "autoclass" else ""
            if directive == "autodata":
                options = "   :no-value:\n"
            out.append(f".. {directive}:: {name}.{member}\n{options}")
    return "\n".join(out)
