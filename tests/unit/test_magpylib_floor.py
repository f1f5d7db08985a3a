"""The Magpylib floor: the finite model needs ``getFT(..., meshing=...)`` (Magpylib 6).

Run once by hand with Magpylib 6.0.0 (the floor; the finite-magnet tests pass) and 5.2.3
(``getFT`` without ``meshing``: "unexpected keyword argument 'meshing'"). Here: an older
Magpylib found at run time is named with the version needed, library and command line.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import magpylib
import pytest

from upsidedown.cli import main
from upsidedown.errors import OptionalDependencyError
from upsidedown.magnetics.finite import MagnetBody
from upsidedown.magnetics.finite.requirement import MAGPYLIB_FLOOR
from upsidedown.magnetics.finite.requirement import magpylib as required_magpylib

ROOT = Path(__file__).resolve().parents[2]


def test_pyproject_floor_is_the_one_the_code_checks():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    floors = [
        spec
        for extra in ("finite", "test", "docs")
        for spec in project["optional-dependencies"][extra]
        if spec.startswith("magpylib")
    ]
    assert floors == ["magpylib>=6.0"] * 3  # the docs draw finite-magnet figures too
    assert MAGPYLIB_FLOOR == (6, 0)
    installed = tuple(int(p) for p in re.findall(r"\d+", magpylib.__version__)[:2])
    assert installed >= MAGPYLIB_FLOOR


def test_an_older_magpylib_is_named_with_the_version_needed(monkeypatch):
    monkeypatch.setattr(magpylib, "__version__", "5.2.3")
    with pytest.raises(OptionalDependencyError, match=r"Magpylib >= 6\.0.*5\.2\.3 is installed"):
        required_magpylib()
    body = MagnetBody.cylinder(0.0135, 0.0067, 0.995)
    with pytest.raises(OptionalDependencyError):
        body.magpylib_object()


def test_the_command_line_says_so(monkeypatch, capsys, tmp_path):
    from upsidedown.magnetics.finite import CACHE_VARIABLE

    monkeypatch.setenv(CACHE_VARIABLE, str(tmp_path))  # an empty cache: the table is needed
    monkeypatch.setattr(magpylib, "__version__", "5.1.0")
    status = main(["point", "--magnet-model", "finite"])
    err = capsys.readouterr().err
    assert status == 2
    assert "needs Magpylib >= 6.0" in err and "5.1.0 is installed" in err
    assert "internal error" not in err
