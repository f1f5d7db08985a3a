"""The model's value at every measured point, for a batch of parameter sets at once.

:func:`predictor` builds, once per measurement file, a callable that maps values of the
fittable names (arrays over ``K`` parameter sets, see :mod:`.parameters`) to the model's value
at each of the file's ``n`` points, shape ``(K, n)``, SI (N, m, rad). Everything that does not
depend on the parameters is computed when the predictor is built:

* ``pair_force`` - the axial force between the design's two magnets, coaxial at a face gap
  ``g + gap_offset`` (and a lateral offset ``x``); the slave magnet's centre is at
  ``(x, -(a_r + g + a_f))`` in the master frame, ``a`` half a magnet's length along its axis.
  Uniformly magnetised magnets: the force at fixed geometry is the product of the two moments
  times the force of unit moments, and a flipped moment (``repel``) negates it, so the push of
  a repelling pair equals the pull of the attracting one. Point dipoles: the closed form
  (Eq. 3) through :func:`upsidedown.magnetics.dipole_force`; the magnets' faces are
  ``a = length_m / 2`` from their centres (estimated from the moment when no length is
  given, :func:`upsidedown.design.magnet_half_length_m`). Finite magnets: Magpylib, directly
  (once, at the measured geometry, when the geometry is not fitted; with the mesh of the
  force table) or through the
  finite-magnet force table (built once per magnet pair and cached; used when
  ``gap_offset`` is fitted, so that the gap can move smoothly).
* ``break_free`` - :func:`.solvers.break_free_gaps`.
* ``slip_bend`` - :func:`.solvers.first_failure_angles` on the bend (Eq. 14-20).
* ``slip_flat`` - the same on a straight sheet tilted to ``theta`` (Eq. 8-13, 19-20).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..analysis import MagnetModelName, make_params
from ..design import Robot, magnet_half_length_m
from ..magnetics import dipole_force
from ..statics import solve_cylinder, solve_flat
from .measurements import Measurements
from .parameters import resolve
from .solvers import NO_VALUE, OK, break_free_gaps, first_failure_angles

__all__ = ["Prediction", "predictor", "Predictor", "PairForceBackend"]

Array = NDArray[np.float64]
PairForceBackend = Literal["auto", "direct", "table"]


@dataclass(frozen=True)
class Prediction:
    """Model values at the points of one file for ``K`` parameter sets.

    Attributes
    ----------
    value : array (K, n) - SI (N, m, rad); clamped where ``status`` is not OK.
    status : int8 array (K, n) - :data:`upsidedown.calibration.solvers.OK` or why the model
        has no value there (:data:`~upsidedown.calibration.solvers.STATUS_TEXT`).
    """

    value: Array
    status: NDArray[np.int8]


Predictor = Callable[[Mapping[str, ArrayLike]], Prediction]


def _batch(values: Mapping[str, ArrayLike]) -> tuple[dict[str, Array], int]:
    """Values as column arrays (K, 1) and K (1 when every value is a scalar)."""
    arrays = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in values.items()}
    sizes = {a.size for a in arrays.values()} - {1}
    if len(sizes) > 1:
        raise ValueError(f"parameter arrays of different lengths {sorted(sizes)}")
    k = sizes.pop() if sizes else 1
    return {name: a.reshape(-1, 1) for name, a in arrays.items()}, k


def predictor(
    robot: Robot,
    data: Measurements,
    magnet_model: MagnetModelName,
    fitted: tuple[str, ...] = (),
    pair_force_backend: PairForceBackend = "auto",
    table_spec=None,
) -> Predictor:
    """The model's value at ``data``'s points as a function of the fittable names.

    Parameters
    ----------
    robot : Robot - the design; names not given to the predictor keep its values.
    data : Measurements
    magnet_model : "dipole" or "finite".
    fitted : names that will vary (only ``gap_offset`` matters: it moves the geometry).
    pair_force_backend : "auto", "direct" or "table" - finite magnets, pair forces: Magpylib
        directly or the force table; "auto" takes Magpylib directly unless ``gap_offset`` is
        fitted.
    table_spec : TableSpec, optional - grid (and Magpylib mesh) of the finite magnets' force
        table; default the full grid.
    """
    kind = data.kind.name
    if kind == "pair_force":
        return _pair_force(robot, data, magnet_model, fitted, pair_force_backend, table_spec)
    if kind == "break_free":
        return _break_free(robot, data, magnet_model, table_spec)
    if kind in ("slip_bend", "slip_flat"):
        return _slip(robot, data, magnet_model, kind == "slip_bend", table_spec)
    raise ValueError(f"unknown kind of measurement {kind!r}")


# --------------------------------------------------------------------------- pair force


def _pair_force(robot, data, magnet_model, fitted, backend, table_spec) -> Predictor:
    if backend not in ("auto", "direct", "table"):
        raise ValueError(f"pair_force_backend must be auto, direct or table, got {backend!r}")
    gap = data.inputs["face_gap_m"]
    lateral = data.inputs["lateral_offset_m"]
    m_r, m_f = robot.master.magnet.moment_Am2, robot.slave.magnet.moment_Am2
    mu0 = robot.mu0
    if magnet_model == "dipole":
        a_r = magnet_half_length_m(robot.master.magnet, mu0)[0]
        a_f = magnet_half_length_m(robot.slave.magnet, mu0)[0]

        def unit_force(centre_distance: Array, x: Array) -> Array:
            x, d = np.broadcast_arrays(x, centre_distance)
            r = np.stack([x, -d, np.zeros_like(x)], axis=-1)
            axis = np.array([0.0, -1.0, 0.0])  # both moments along -y: coaxial, attracting
            return dipole_force(axis, axis, r, mu0)[..., 1]  # the pull on the slave (+y)

        geometry_fixed = False  # the closed form costs nothing: always evaluated
    elif magnet_model == "finite":
        from ..magnetics.finite import (  # noqa: PLC0415 - optional, heavy dependency
            FiniteMagnetModel,
            MagnetBody,
            TableSpec,
            direct_slave_force,
            finite_model,
        )

        spec = TableSpec() if table_spec is None else table_spec

        master = MagnetBody.from_magnet(robot.master.magnet, 1.0, "master.magnet")
        slave = MagnetBody.from_magnet(robot.slave.magnet, 1.0, "slave.magnet")
        a_r, a_f = master.length_m / 2, slave.length_m / 2
        use_table = backend == "table" or (backend == "auto" and "gap_offset" in fitted)
        if use_table:
            # the table, built once per magnet pair (and cached), with unit moments
            table_model = FiniteMagnetModel(finite_model(robot, None, spec).table, 1.0, 1.0, mu0)

            def unit_force(centre_distance: Array, x: Array) -> Array:
                phi = np.full(np.broadcast_shapes(x.shape, centre_distance.shape), math.pi)
                return table_model.interaction(x, -centre_distance, phi)[1]
        else:

            def unit_force(centre_distance: Array, x: Array) -> Array:
                x, d = np.broadcast_arrays(x, centre_distance)
                phi = np.full(x.shape, math.pi)
                return direct_slave_force(
                    master, slave, x, -d, phi, spec.mesh_level, spec.eps_m, mu0
                )[1]

        geometry_fixed = not use_table
    else:
        raise ValueError(f"magnet_model must be 'dipole' or 'finite', got {magnet_model!r}")
    if geometry_fixed and "gap_offset" in fitted:
        raise ValueError("a fitted gap_offset needs the force table (pair_force_backend='table')")
    base_distance = a_r + gap + a_f
    fixed = unit_force(base_distance, lateral) if geometry_fixed else None

    def predict(values: Mapping[str, ArrayLike]) -> Prediction:
        cols, k = _batch(values)
        res = resolve(robot, {name: v[:, 0] for name, v in cols.items()})
        moments = [
            np.asarray(res.overrides.get(f"{cart}_moment", m), dtype=float).reshape(-1, 1)
            for cart, m in (("master", m_r), ("slave", m_f))
        ]
        offset = np.asarray(res.gap_offset, dtype=float).reshape(-1, 1)
        if fixed is not None:
            if np.any(offset != 0):
                raise ValueError("this predictor was built for a fixed geometry (no gap_offset)")
            unit = fixed[None, :]
        else:
            unit = unit_force(base_distance[None, :] + offset, lateral[None, :])
        value = moments[0] * moments[1] * unit
        value = np.broadcast_to(value, (k, data.n)).copy()
        status = np.where(np.isfinite(value), OK, NO_VALUE).astype(np.int8)
        return Prediction(value, status)

    return predict


# --------------------------------------------------------------------------- robot kinds


def _robot_batch(robot, data, values):
    """Overrides over the batch (K, n) and the gap offset (K, 1) for the robot kinds."""
    cols, k = _batch(values)
    res = resolve(robot, {name: v[:, 0] for name, v in cols.items()})
    overrides = {name: np.asarray(v, float).reshape(-1, 1) for name, v in res.overrides.items()}
    offset = np.asarray(res.gap_offset, dtype=float).reshape(-1, 1)
    return overrides, offset, k


def _break_free(robot, data, magnet_model, table_spec) -> Predictor:
    mass = data.inputs["master_mass_kg"]

    def predict(values: Mapping[str, ArrayLike]) -> Prediction:
        overrides, offset, k = _robot_batch(robot, data, values)
        t_min, status = break_free_gaps(
            robot,
            magnet_model,
            mass[None, :] + np.zeros((k, 1)),
            overrides,
            offset,
            table_spec=table_spec,
        )
        return Prediction(t_min, status)

    return predict


def _slip(robot, data, magnet_model, bend: bool, table_spec) -> Predictor:
    t = data.inputs["t_m"][None, :]
    mass = data.inputs.get("master_mass_kg")
    rho = data.inputs["rho_m"][None, :] if bend else None
    concave = robot.sheet.face == "concave"

    def predict(values: Mapping[str, ArrayLike]) -> Prediction:
        overrides, offset, k = _robot_batch(robot, data, values)
        shape = (k, data.n)
        if mass is not None:
            overrides = {**overrides, "master_mass": mass[None, :]}
        # every batch array gets a trailing axis that broadcasts against the angles
        params = make_params(
            robot,
            magnet_model,
            table_spec,
            **{name: (v + np.zeros(shape))[..., None] for name, v in overrides.items()},
        )
        thickness = (t + offset)[..., None]
        radius = None if rho is None else rho[..., None]

        def solve(theta: Array):
            if bend:
                return solve_cylinder(params, thickness, theta, radius, concave=concave)
            return solve_flat(params, thickness, theta)

        theta, _, status = first_failure_angles(solve, shape)
        return Prediction(theta, status)

    return predict
