"""``tools/mutation_check.py`` stays in step with the code: each mutation's expression occurs
exactly once where it says (the check itself runs by hand: it takes minutes)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location(
    "mutation_check", ROOT / "tools" / "mutation_check.py"
)
mutation_check = importlib.util.module_from_spec(spec)
sys.modules[spec.name] = mutation_check  # its dataclasses look their module up
spec.loader.exec_module(mutation_check)


@pytest.mark.parametrize("mutation", mutation_check.MUTATIONS, ids=lambda m: m.name)
def test_each_mutation_finds_its_expression_once(mutation, tmp_path):
    source = (ROOT / "src" / "upsidedown" / mutation.path).read_text(encoding="utf-8")
    assert source.count(mutation.old) == 1
    assert all((ROOT / test).is_file() for test in mutation.tests)
    copy = tmp_path / "src" / "upsidedown" / mutation.path
    copy.parent.mkdir(parents=True)
    copy.write_text(source, encoding="utf-8")
    mutation_check.apply(mutation, tmp_path)
    changed = copy.read_text(encoding="utf-8")
    assert changed != source and changed.count(mutation.new) == 1


def test_the_four_kinds_of_mutation_are_there():
    names = {m.name for m in mutation_check.MUTATIONS}
    for kind in ("slave-pose", "traction-margin", "dipole-prefactor", "slave-wheel-friction"):
        assert any(name.startswith(kind) for name in names), kind
