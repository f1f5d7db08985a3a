"""Which magnet model the analyses use, and the array parameters of a design for the core.

The magnet model is named by one literal, ``"dipole"`` (the paper's point dipoles) or
``"finite"`` (cylinders and blocks through Magpylib), checked by :func:`check_magnet_model`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from numpy.typing import ArrayLike

from ..design import Robot
from ..statics import Params

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["MagnetModelName", "MAGNET_MODELS", "check_magnet_model", "make_params"]

MagnetModelName = Literal["dipole", "finite"]

#: The magnet models, by name.
MAGNET_MODELS: tuple[MagnetModelName, ...] = ("dipole", "finite")


def check_magnet_model(name: object, what: str = "magnet_model") -> MagnetModelName:
    """``name`` if it names a magnet model (:data:`MAGNET_MODELS`), else a ``ValueError``
    naming ``what`` (the argument or option) and the value."""
    if name not in MAGNET_MODELS:
        raise ValueError(f"{what}: expected 'dipole' or 'finite', got {name!r}")
    return name  # type: ignore[return-value]


def make_params(
    robot: Robot,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
    **overrides: ArrayLike,
) -> Params:
    """Array parameters of ``robot`` for the batched core, with the chosen magnet model.

    A robot whose carts carry magnet arrays gets their in-plane loads
    (:class:`upsidedown.spatial.planar.ArrayPlanarModel`, point dipoles).
    ``magnet_model="finite"`` uses real cylinder/block magnets through Magpylib
    (:mod:`upsidedown.magnetics.finite`, the ``upsidedown[finite]`` extra), with the force
    table on the grid ``table_spec`` (default: the full grid).
    """
    check_magnet_model(magnet_model)
    params = Params.from_robot(robot, **overrides)
    from ..spatial.params import has_arrays  # noqa: PLC0415

    if has_arrays(robot):  # several magnets a cart: their in-plane loads, point dipoles
        if magnet_model != "dipole":
            raise ValueError(
                "magnet arrays ([[cart.magnets]] or a magnet_row of more than one) use point "
                "dipoles; the finite-magnet model covers one magnet a cart"
            )
        from ..spatial.planar import planar_array_model  # noqa: PLC0415

        return params.with_magnetic_model(planar_array_model(robot, params))
    if magnet_model == "dipole":
        return params
    from ..magnetics.finite import finite_model  # noqa: PLC0415 - optional, heavy

    return params.with_magnetic_model(finite_model(robot, params, table_spec))
