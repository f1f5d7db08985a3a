"""The solved configurations: :class:`Equilibrium`, built in one place.

:func:`build_equilibrium` is the constructor the solvers use.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Equilibrium", "FLOAT_FIELDS", "build_equilibrium"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Equilibrium:
    """Solved configurations: every field an array over the batch shape (SI units).

    ``failures`` holds :class:`~upsidedown.conditions.Failure` bit flags; a quantity that is
    undefined at a point (no slave equilibrium, a lifted wheel) is NaN there and the point's
    flags say why.
    """

    slave_position: Array  # s (m) on a flat sheet, alpha (rad) on a cylinder
    slave_offset_m: Array  # along the slave's track from the aligned pose; < 0 lags behind
    slave_angle_rad: Array  # alpha on a cylinder; NaN on a flat sheet
    slave_x_m: Array
    slave_y_m: Array
    slave_wheel_normal_N: Array
    slave_skid_normal_N: Array
    slave_wheel_friction_N: Array
    slave_skid_friction_N: Array
    slave_virtual_force_N: Array  # residual at equilibrium; the bumper force when parked
    magnetic_force_x_N: Array  # on the master, master frame
    magnetic_force_y_N: Array
    magnetic_torque_master_Nm: Array
    master_wheel_normal_N: Array
    master_skid_normal_N: Array
    master_skid_friction_N: Array
    wheel_traction_N: Array
    traction_margin: Array
    wheel_torque_Nm: Array
    # whether the configuration can exist (statics.clearance; <= 0: it cannot)
    magnet_clearance_m: Array  # free gap between the magnets' bodies
    sheet_clearance_m: Array  # smaller clearance of a magnet's body from its face of the sheet
    sheet_min_thickness_m: Array  # the sheet's thinnest point under the robot
    failures: NDArray[np.int64]
    converged: NDArray[np.bool_]
    iterations: NDArray[np.int64]

    @property
    def ok(self) -> NDArray[np.bool_]:
        return self.failures == 0

    @property
    def shape(self) -> tuple[int, ...]:
        return self.traction_margin.shape

    def as_dict(self) -> dict[str, Array]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def apply(self, function: Callable[[np.ndarray], np.ndarray]) -> Equilibrium:
        """The same configurations with ``function`` applied to every field (e.g. picking a
        sub-batch: ``eq.apply(lambda a: a[..., 0])``)."""
        return Equilibrium(**{name: function(value) for name, value in self.as_dict().items()})


#: The float fields of :class:`Equilibrium` (all but the flags and the solver's counters).
FLOAT_FIELDS = tuple(
    f.name
    for f in dataclasses.fields(Equilibrium)
    if f.name not in ("failures", "converged", "iterations")
)


def build_equilibrium(
    shape: tuple[int, ...],
    failures: NDArray[np.int64],
    converged: NDArray[np.bool_],
    iterations: NDArray[np.int64],
    **values: object,
) -> Equilibrium:
    """The one constructor the solvers use: every float field of ``shape`` (SI; an undefined
    value is NaN with its failure named, docs/model.md, "Failure names").

    ``values`` maps names of :data:`FLOAT_FIELDS` to arrays (SI, see :class:`Equilibrium`); an
    array of another shape is broadcast to ``shape``, a field not given is NaN (no slave: the
    master alone). ``failures`` (Failure bit flags), ``converged`` and ``iterations`` are
    arrays of ``shape``.
    """
    unknown = set(values) - set(FLOAT_FIELDS)
    if unknown:
        raise TypeError(f"not fields of Equilibrium: {sorted(unknown)}")
    fields = {}
    for name in FLOAT_FIELDS:
        if name not in values:
            fields[name] = np.full(shape, np.nan)
            continue
        value = np.asarray(values[name], dtype=float)
        fields[name] = value if value.shape == shape else np.broadcast_to(value, shape)
    return Equilibrium(**fields, failures=failures, converged=converged, iterations=iterations)
