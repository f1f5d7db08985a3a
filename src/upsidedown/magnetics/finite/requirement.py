"""The Magpylib this package needs, checked where it is imported.

The finite-magnet model calls ``magpylib.getFT(..., meshing=...)``, which Magpylib has from
version 6.0 (5.2 added ``getFT`` without the ``meshing`` argument). An older Magpylib is named
with the version needed instead of failing deep inside a force computation.
"""

from __future__ import annotations

import re

from ...errors import OptionalDependencyError

__all__ = ["MAGPYLIB_FLOOR", "magpylib"]

#: The oldest Magpylib the finite-magnet model works with (major, minor).
MAGPYLIB_FLOOR = (6, 0)


def magpylib():
    """The ``magpylib`` module, or :class:`~upsidedown.errors.OptionalDependencyError` naming
    the version needed when the one installed is older than :data:`MAGPYLIB_FLOOR`."""
    import magpylib as magpy  # noqa: PLC0415 - optional, heavy dependency

    found = magpy.__version__
    version = tuple(int(part) for part in re.findall(r"\d+", found)[:2])
    if version < MAGPYLIB_FLOOR:
        need = ".".join(map(str, MAGPYLIB_FLOOR))
        raise OptionalDependencyError(
            f"the finite-magnet model needs Magpylib >= {need} (it calls getFT with "
            f"meshing=...), but Magpylib {found} is installed: pip install 'magpylib>={need}'"
        )
    return magpy
