"""Every public function and class documents itself; the physics says its units and equation.

The public API is every name in ``__all__`` of a public module (the modules the API reference
documents), counted once where it is defined. The rules, each checkable:

* every one has a docstring of its own (a dataclass's generated signature does not count);
* in the physics core (:data:`CORE`), the docstring names a unit (an SI symbol, "SI",
  "dimensionless", or "in the units of" its inputs), except :data:`NO_QUANTITY`, which take and
  return no physical quantity;
* every public function of ``upsidedown.magnetics`` and ``upsidedown.statics`` cites its paper
  equation ("Eq. N") or its section of the model notes (``docs/model.md, "<heading>"``, whose
  heading ``test_model_notes`` checks), except the modules of :data:`NOT_PHYSICS` and the
  names of :data:`NO_QUANTITY`.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
import refgen  # noqa: E402  (the API reference's own list of public modules)

#: The physics core: its docstrings state units.
CORE = (
    "upsidedown.magnetics",
    "upsidedown.statics",
    "upsidedown.spatial",
    "upsidedown.geometry",
    "upsidedown.conditions",
)

#: Names of the core that take and return no physical quantity (flags, names, files).
NO_QUANTITY = {
    "upsidedown.conditions.Failure": "bit flags",
    "upsidedown.conditions.NamedFailures": "names of failures",
    "upsidedown.conditions.explain": "words for failure flags",
    "upsidedown.conditions.failure_names": "names of failure flags",
    "upsidedown.magnetics.finite.bodies.missing_dimensions": "names of design fields",
    "upsidedown.magnetics.finite.bodies.robot_missing_dimensions": "names of design fields",
    "upsidedown.magnetics.finite.bodies.magnet_dimensions_error": "an error naming fields",
    "upsidedown.magnetics.finite.cache.TableCache": "files",
    "upsidedown.magnetics.finite.cache.cache_dir": "a folder",
    "upsidedown.magnetics.finite.cache.shared_cache": "a cache object",
    "upsidedown.magnetics.finite.cache.save_table": "a file",
    "upsidedown.magnetics.finite.requirement.magpylib": "an optional dependency",
    "upsidedown.spatial.params.has_arrays": "whether a design has magnet arrays",
    "upsidedown.statics.compiled.numba_available": "whether a dependency is installed",
    "upsidedown.statics.compiled.use_compiled": "which code path a batch takes",
    "upsidedown.statics.compiled_flat.takes_compiled": "which code path a batch takes",
    "upsidedown.statics.compiled_points.advance": "the index of the next point",
    "upsidedown.statics.compiled_points.scratch_and_outputs": "Numba types",
    "upsidedown.statics.compiled_points.point_functions": "compiles functions",
    "upsidedown.statics.compiled_lanes.point_functions": "compiles functions",
    "upsidedown.statics.compiled_lanes.lane_scratch": "scratch arrays",
    "upsidedown.statics.compiled_lanes.pad_lanes": "copies numbers between lanes",
    "upsidedown.statics.compiled_finite.point_functions": "compiles functions",
    "upsidedown.statics.compiled_finite_lanes.point_functions": "compiles functions",
    "upsidedown.statics.compiled_table.point_functions": "compiles functions",
    "upsidedown.statics.compiled_trig.point_functions": "compiles functions",
}

#: Modules of magnetics/statics that implement no equation: the disk cache and a dependency.
NOT_PHYSICS = ("upsidedown.magnetics.finite.cache", "upsidedown.magnetics.finite.requirement")

UNIT = re.compile(
    r"\bSI\b|\b(?:m|mm|N|rad|kg|T|J|s|deg|degrees)\b|A·m²|N·m|N/A²|m/s²|metres|newtons|radians"
    r"|dimensionless|units? of|own units?"
)
EQUATION = re.compile(r"\bEq\.\s*\d|docs/model\.md")


def _own_doc(obj) -> str:
    doc = obj.__doc__ or ""
    if inspect.isclass(obj) and doc.startswith(f"{obj.__name__}("):  # a dataclass's signature
        return ""
    return doc.strip()


@cache
def public_api() -> dict[str, object]:
    """``{module.qualname: object}`` for every public function and class, where defined."""
    out: dict[str, object] = {}
    for name in refgen.public_modules():
        module = importlib.import_module(name)
        for member in module.__all__:
            obj = getattr(module, member)
            if not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            home = getattr(obj, "__module__", "") or ""
            if home.startswith("upsidedown"):
                out[f"{home}.{obj.__qualname__}"] = obj
    return out


def test_the_api_is_read_whole():
    api = public_api()
    assert len(api) > 300
    for name in ("upsidedown.statics.solve.solve_flat", "upsidedown.design._models.Robot"):
        assert name in api


def test_every_public_function_and_class_has_a_docstring():
    missing = sorted(name for name, obj in public_api().items() if not _own_doc(obj))
    assert not missing, "no docstring:\n" + "\n".join(missing)


def test_the_physics_core_states_its_units():
    missing = sorted(
        name
        for name, obj in public_api().items()
        if name.startswith(CORE) and name not in NO_QUANTITY and not UNIT.search(_own_doc(obj))
    )
    assert not missing, "no unit in the docstring:\n" + "\n".join(missing)


def test_physics_functions_cite_their_equation():
    missing = sorted(
        name
        for name, obj in public_api().items()
        if name.startswith(("upsidedown.magnetics", "upsidedown.statics"))
        and not name.startswith(NOT_PHYSICS)
        and inspect.isfunction(obj)
        and name not in NO_QUANTITY  # no physics in or out: no equation
        and not EQUATION.search(_own_doc(obj))
    )
    assert not missing, "no 'Eq. N' nor docs/model.md section:\n" + "\n".join(missing)


@pytest.mark.parametrize(
    ("doc", "unit", "equation"),
    [
        ("Force on the slave, N (Eq. 3).", True, True),
        ('The gap (m; docs/model.md, "Impossible geometry").', True, True),
        ("Solve the balances.", False, False),
        ("Margins, dimensionless.", True, False),
        ("A number of magnets.", False, False),
        ("See equation three.", False, False),
    ],
)
def test_the_rules_read_units_and_equations(doc, unit, equation):
    assert bool(UNIT.search(doc)) is unit
    assert bool(EQUATION.search(doc)) is equation


def test_the_exemptions_are_real_names():
    api = public_api()
    assert set(NO_QUANTITY) <= set(api)
    assert all(any(n.startswith(m) for n in api) for m in NOT_PHYSICS)
