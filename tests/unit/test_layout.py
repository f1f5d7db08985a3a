"""The layout's rules, read from the source (AST): small modules, an explicit public API, no
private name used across packages, and a command line that calls the library, not the solvers.

A *package* here is ``upsidedown.<first part>``: ``upsidedown.statics`` with its modules, or a
top-level module such as ``upsidedown.conditions`` on its own.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
PACKAGE = SRC / "upsidedown"

#: Longest module, in lines ("modules small enough to read in one sitting").
MAX_LINES = 500

#: Modules that solve the physics; the command line reaches them only through the library's
#: analyses (``upsidedown.analysis``, ``route``, ``studies``, ...), never directly.
SOLVER_MODULES = (
    "upsidedown.statics",
    "upsidedown.magnetics.dipole",
    "upsidedown.spatial.balances",
    "upsidedown.spatial.search",
    "upsidedown.spatial.solve",
    "upsidedown.spatial.system",
    "upsidedown.spatial.planar",
    "upsidedown.route.solve",
)
#: The solvers' entry points, wherever they are re-exported from.
SOLVER_FUNCTIONS = {
    "solve_flat",
    "solve_cylinder",
    "solve_parked",
    "solve_heading",
    "dipole_force",
    "dipole_torque",
    "dipole_field",
    "virtual_force",
}


def _name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _is_package(name: str) -> bool:
    return MODULES.get(name, Path()).name == "__init__.py"


def _package_of(name: str) -> str:
    return ".".join(name.split(".")[:2])


def _private(part: str) -> bool:
    return part.startswith("_") and not (part.startswith("__") and part.endswith("__"))


def _imports(name: str, tree: ast.Module):
    """``(line, module, imported name or None)`` for every import of the package's code."""
    base = name if _is_package(name) else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = base.split(".")
                anchor = anchor[: len(anchor) - node.level + 1]
                module = ".".join([*anchor, *([node.module] if node.module else [])])
            else:
                module = node.module or ""
            if module.split(".")[0] != "upsidedown":
                continue
            for alias in node.names:
                sub = f"{module}.{alias.name}"
                if sub in MODULES:  # ``from . import statics``: a module
                    yield node.lineno, sub, None
                else:
                    yield node.lineno, module, alias.name
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "upsidedown":
                    yield node.lineno, alias.name, None


def _sources():
    for name, path in MODULES.items():
        yield name, path, ast.parse(path.read_text(encoding="utf-8"))


def test_the_rules_see_the_package():
    """The checks below read every module (a wrong path would make them pass vacuously)."""
    assert len(MODULES) > 100
    assert {"upsidedown.design", "upsidedown.statics.solve", "upsidedown.cli.route"} <= set(MODULES)
    imports = list(
        _imports("upsidedown.cli.route", ast.parse(MODULES["upsidedown.cli.route"].read_text()))
    )
    assert (imports[0][0], "upsidedown.route") in {(line, m) for line, m, _ in imports}


@pytest.mark.parametrize("name", sorted(MODULES))
def test_modules_are_small(name):
    lines = MODULES[name].read_text(encoding="utf-8").count("\n")
    assert lines <= MAX_LINES, f"{name}: {lines} lines; split it along a seam"


def test_every_public_module_lists_its_api():
    missing = []
    for name, _, tree in _sources():
        if any(_private(part) for part in name.split(".")) or name.endswith("__main__"):
            continue
        names = {
            target.id
            for node in tree.body
            if isinstance(node, (ast.Assign, ast.AnnAssign))
            for target in (node.targets if isinstance(node, ast.Assign) else [node.target])
            if isinstance(target, ast.Name)
        }
        if "__all__" not in names:
            missing.append(name)
    assert not missing, f"public modules without __all__: {missing}"


def test_no_private_name_is_imported_across_packages():
    crossing = []
    for name, path, tree in _sources():
        own = _package_of(name)
        for line, module, imported in _imports(name, tree):
            if _package_of(module) == own:
                continue
            private = [p for p in module.split(".") if _private(p)]
            if imported is not None and _private(imported):
                private.append(imported)
            if private:
                where = f"{path.relative_to(SRC)}:{line}"
                crossing.append(f"{where} imports {module} {imported or ''}".rstrip())
    assert not crossing, "\n".join(crossing)


def test_the_command_line_imports_no_solver():
    found = []
    for name, path, tree in _sources():
        if not name.startswith("upsidedown.cli"):
            continue
        for line, module, imported in _imports(name, tree):
            solver = any(module == s or module.startswith(s + ".") for s in SOLVER_MODULES)
            if solver or imported in SOLVER_FUNCTIONS:
                found.append(f"{path.relative_to(SRC)}:{line} imports {module} {imported or ''}")
    assert not found, "\n".join(found)


def test_the_checks_catch_what_they_forbid(tmp_path):
    """The import reader resolves relative imports and sees private names."""
    tree = ast.parse(
        "from ..statics.solve import _Solver\nfrom ..design._models import Robot\n"
        "from . import route\nimport upsidedown.statics\n"
    )
    got = list(_imports("upsidedown.cli.check", tree))
    assert got == [
        (1, "upsidedown.statics.solve", "_Solver"),
        (2, "upsidedown.design._models", "Robot"),
        (3, "upsidedown.cli.route", None),
        (4, "upsidedown.statics", None),
    ]
