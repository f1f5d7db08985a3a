"""How well a design's force table reproduces Magpylib (``upsidedown finite-table``)."""

from __future__ import annotations

import time

import numpy as np

from .bodies import MagnetBody
from .cache import TableCache, shared_cache
from .direct import direct_interaction, direct_slave_force
from .model import finite_model
from .table import TableSpec

__all__ = ["table_accuracy"]


def table_accuracy(
    robot,
    samples: int = 40,
    seed: int = 0,
    spec: TableSpec | None = None,
    cache: TableCache | None = None,
) -> dict:
    """Build (or load) ``robot``'s force table and check it against direct Magpylib calls
    (docs/model.md, "Finite magnets").

    ``samples`` random poses the statics visit (sheets from 0.1 mm to 25 mm, lateral offsets up
    to 0.1 m, tilts up to 0.2 rad; ``seed`` of the draw) give the table's relative force error;
    the pull at the design's gap at half, the table's and twice its Magpylib mesh level shows
    the mesh's convergence.

    Returns a JSON-ready dict: ``cache_file``, ``seconds`` (to get the table ready),
    ``poses_checked``, ``force_error_max``, ``force_error_median`` (relative to the force),
    ``mesh_levels`` and ``pull_at_design_gap_N`` (N, one per level).
    """
    cache = shared_cache() if cache is None else cache
    start = time.perf_counter()
    model = finite_model(robot, spec=spec, cache=cache)
    seconds = time.perf_counter() - start
    master = MagnetBody.from_magnet(robot.master.magnet, where="master.magnet")
    slave = MagnetBody.from_magnet(robot.slave.magnet, where="slave.magnet")
    spec = model.table.spec
    rng = np.random.default_rng(seed)
    distance = robot.master.magnet.height_m + robot.slave.magnet.height_m
    ry = -(distance + rng.uniform(1e-4, 0.025, samples))
    rx = rng.uniform(-0.1, 0.1, samples)
    phi = np.pi + rng.uniform(-0.2, 0.2, samples)
    got = model.interaction(rx, ry, phi)
    want = direct_interaction(master, slave, rx, ry, phi, spec.mesh_level, spec.eps_m, robot.mu0)
    size = np.hypot(want[0], want[1])
    err = np.hypot(got[0] - want[0], got[1] - want[1]) / size
    ry0 = -(distance + robot.sheet.thickness_m)
    levels = (spec.mesh_level // 2, spec.mesh_level, 2 * spec.mesh_level)
    pulls = [
        float(direct_slave_force(master, slave, 0.0, ry0, np.pi, lvl, mu0=robot.mu0)[1])
        for lvl in levels
    ]
    return {
        "cache_file": str(cache.path(model.master_geometry, model.slave_geometry, spec)),
        "seconds": seconds,
        "poses_checked": samples,
        "force_error_max": float(np.max(err)),
        "force_error_median": float(np.median(err)),
        "mesh_levels": list(levels),
        "pull_at_design_gap_N": pulls,
    }
