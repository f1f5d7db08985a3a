"""An independent one-point-at-a-time solver of the three-dimensional model, for tests.

It shares no code with the batched core beyond the design's numbers: the dipole force is
Eq. 3 in its printed cross-product form, the torque ``m x B`` with Eq. 2 written out, the
contact equations are assembled per point as residuals, the slave's equilibrium is one
``scipy.optimize.root`` over its three normal forces, side force and in-plane position, and
the master's most favourable split is a ``scipy.optimize.linprog`` over all its contact forces
that minimises the worst wheel's cone usage, the cones refined by tangent planes until the
usage is exact to 1e-10 (docs/model.md, "Heading and the lateral direction
(three-dimensional model)").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog, root

from .params import SpatialParams

__all__ = ["ReferencePoint", "reference_point"]

#: HiGHS's tolerances, tightened from 1e-7 so that the cutting planes can close to 1e-10.
_HIGHS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def _field(m, r, mu0):
    """Eq. 2."""
    d = math.sqrt(r @ r)
    return mu0 / (4 * math.pi) * (3 * r * (m @ r) / d**5 - m / d**3)


def _force(ms, mt, r, mu0):
    """Eq. 3 as printed (with the bracket restored): force on ``mt``."""
    d = math.sqrt(r @ r)
    u = r / d
    bracket = (
        np.cross(np.cross(u, ms), mt)
        + np.cross(np.cross(u, mt), ms)
        - 2 * u * (ms @ mt)
        + 5 * u * (np.cross(u, ms) @ np.cross(u, mt))
    )
    return 3 * mu0 / (4 * math.pi * d**4) * bracket


@dataclass(frozen=True)
class ReferencePoint:
    """One configuration solved by the reference (SI; see :class:`~.result.SpatialEquilibrium`)."""

    sx: float
    sz: float
    slave_normals: tuple[float, float, float]
    slave_side_force: float
    master_normals: tuple[float, float, float]
    master_tractions: tuple[float, float]
    master_side_force: float
    margin: float
    converged: bool


def _cart(p: SpatialParams, name: str, i: tuple[int, ...]):
    c = getattr(p, name)
    pl = c.planar

    def val(a):
        return float(
            np.broadcast_to(
                np.asarray(a, dtype=float),
                np.broadcast_shapes(np.shape(a), (1,) * len(i) if i else ()),
            )[i]
            if np.ndim(a)
            else a
        )

    pos = np.asarray(c.magnets.positions, dtype=float)
    mom = np.asarray(c.magnets.moments, dtype=float)
    pos = pos[i] if pos.ndim > 2 else pos
    mom = mom[i] if mom.ndim > 2 else mom
    return {
        "mass": val(pl.mass),
        "h": val(pl.height),
        "xw": val(pl.wheel_x),
        "xs": val(pl.skid_x),
        "R": val(pl.wheel_radius),
        "com": np.array([val(pl.com_x), val(pl.com_y), val(c.com_z)]),
        "mu0": val(pl.wheel_friction),
        "mu1": val(pl.skid_friction),
        "w": val(c.track_width),
        "zs": val(c.skid_z),
        "side": val(c.side_friction),
        "pos": pos,
        "mom": mom,
    }


def _moment_about(points, forces):
    return sum(np.cross(p, f) for p, f in zip(points, forces, strict=True))


def reference_point(
    p: SpatialParams, thickness: float, theta: float, heading: float, index: tuple[int, ...] = ()
) -> ReferencePoint:
    """Solve one configuration (design ``index`` of a batch of designs) independently (SI)."""
    mr, sl = _cart(p, "master", index), _cart(p, "slave", index)
    mu0 = p.mu0
    g = float(np.asarray(p.gravity).ravel()[0]) if np.ndim(p.gravity) else float(p.gravity)
    down = np.array(
        [
            -math.cos(theta) * math.cos(heading),
            math.sin(theta),
            -math.cos(theta) * math.sin(heading),
        ]
    )
    flip = np.diag([-1.0, -1.0, 1.0])  # slave frame -> master frame (and back)
    y_f = -(mr["h"] + thickness + sl["h"])
    distance = -y_f

    def magnetic(sx, sz):
        qf = np.array([sx, y_f, sz])
        force = np.zeros(3)
        torque = np.zeros(3)  # on the slave about Q_f, master frame
        torque_r = np.zeros(3)  # on the master about Q_r
        for pk, mk in zip(mr["pos"], mr["mom"], strict=True):
            for pj, mj in zip(sl["pos"], sl["mom"], strict=True):
                centre = qf + flip @ pj
                mj_m = flip @ mj
                r = centre - pk
                f = _force(mk, mj_m, r, mu0)
                force += f
                torque += np.cross(mj_m, _field(mk, r, mu0)) + np.cross(flip @ pj, f)
                torque_r += np.cross(mk, _field(mj_m, -r, mu0)) + np.cross(pk, -f)
        return force, torque, torque_r

    def slave_equations(x):
        n0, n1, ns, lat, sx, sz = x
        force, torque, _ = magnetic(sx, sz)
        h, w = sl["h"], sl["w"]
        contacts = [
            np.array([sl["xw"], -h, w / 2]),
            np.array([sl["xw"], -h, -w / 2]),
            np.array([sl["xs"], -h, sl["zs"]]),
        ]
        normals = [n0, n1, ns]
        mus = [sl["mu0"], sl["mu0"], sl["mu1"]]
        forces = [np.array([mu * n, n, 0.0]) for mu, n in zip(mus, normals, strict=True)]
        axle = np.array([sl["xw"], -h, 0.0])
        side = np.array([0.0, 0.0, lat])
        weight = flip @ (sl["mass"] * g * down)
        total_f = sum(forces) + side + flip @ force + weight
        total_m = (
            _moment_about(contacts, forces)
            + np.cross(axle, side)
            + flip @ torque
            + np.cross(sl["com"], weight)
        )
        scale = distance
        return np.concatenate([total_f, total_m / scale])

    weight_f = sl["mass"] * g
    guess = np.array([weight_f, weight_f, weight_f, 0.0, 0.0, 0.0])
    sol = root(slave_equations, guess, method="hybr", options={"xtol": 1e-13})
    n0, n1, ns, lat, sx, sz = sol.x
    slave_converged = bool(np.max(np.abs(slave_equations(sol.x))) < 1e-10)
    force, _, torque_r = magnetic(sx, sz)

    # the master: one LP over (N0, N1, Ns, T0, T1, L0, L1, u), minimising the usage u
    h, w, xw, xs, zs, mu1 = mr["h"], mr["w"], mr["xw"], mr["xs"], mr["zs"], mr["mu1"]
    weight = mr["mass"] * g * down
    load_f = weight - force
    load_m = torque_r + np.cross(mr["com"], weight)
    p0 = np.array([xw, -h, w / 2])
    p1 = np.array([xw, -h, -w / 2])
    ps = np.array([xs, -h, zs])
    ex, ey, ez = np.eye(3)
    # each unknown's force and its moment about Q_r (per unit value)
    columns = [
        (ey, np.cross(p0, ey)),
        (ey, np.cross(p1, ey)),
        (ey - mu1 * ex, np.cross(ps, ey - mu1 * ex)),
        (ex, np.cross(p0, ex)),
        (ex, np.cross(p1, ex)),
        (ez, np.cross(p0, ez)),
        (ez, np.cross(p1, ez)),
    ]
    a_eq = np.zeros((6, 8))
    for j, (f, mom) in enumerate(columns):
        a_eq[:3, j], a_eq[3:, j] = f, mom
    b_eq = -np.concatenate([load_f, load_m])
    mu, mus = mr["mu0"], mr["side"]
    directions = [2 * math.pi * k / 8 for k in range(8)]
    cuts: list[tuple[int, float]] = [(i, a) for i in (0, 1) for a in directions]
    margin, converged = math.nan, False
    bounds = [(None, None)] * 8
    x = np.full(8, math.nan)  # no split inside the cones (a wheel off its surface)
    for _ in range(100):
        a_ub = np.zeros((len(cuts), 8))
        for row, (i, a) in enumerate(cuts):
            a_ub[row, 3 + i] = math.cos(a) / mu
            a_ub[row, 5 + i] = math.sin(a) / mus
            a_ub[row, i] = 0.0
            a_ub[row, 7] = 0.0
        # cos(a) T/mu + sin(a) L/mu_s <= u N  ->  ... - u N <= 0 is bilinear; N is fixed by
        # the equalities, so solve for N first and write the cut with the known N
        x_n = np.linalg.lstsq(a_eq[:, :7], b_eq, rcond=None)[0]  # only to read N0, N1
        for row, (i, _a) in enumerate(cuts):
            a_ub[row, 7] = -x_n[i]
        res = linprog(
            np.eye(8)[7], A_ub=a_ub, b_ub=np.zeros(len(cuts)), A_eq=a_eq, b_eq=b_eq,
            bounds=bounds, method="highs", options=_HIGHS,
        )  # fmt: skip
        if res.status != 0:
            break
        x = res.x
        usages = [math.hypot(x[3 + i] / mu, x[5 + i] / mus) / x[i] for i in (0, 1)]
        if max(usages) - x[7] <= 1e-10 * max(1.0, x[7]):  # HiGHS's feasibility tolerance
            margin, converged = 1.0 - max(usages), slave_converged
            break
        for i in (0, 1):
            cuts.append((i, math.atan2(x[5 + i] / mus, x[3 + i] / mu)))
    else:  # pragma: no cover - the cutting planes converge in a few rounds
        x = np.full(8, math.nan)
    if not converged:  # the forces without the split: the equalities, least squares
        x[:7] = np.linalg.lstsq(a_eq[:, :7], b_eq, rcond=None)[0]
    return ReferencePoint(
        sx=float(sx),
        sz=float(sz),
        slave_normals=(float(n0), float(n1), float(ns)),
        slave_side_force=float(lat),
        master_normals=(float(x[0]), float(x[1]), float(x[2])),
        master_tractions=(float(x[3]), float(x[4])),
        master_side_force=float(x[5] + x[6]),
        margin=margin,
        converged=converged,
    )
