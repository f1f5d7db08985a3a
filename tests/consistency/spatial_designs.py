"""Random but valid designs for the three-dimensional model's tests (seeded)."""

from __future__ import annotations

import numpy as np

from upsidedown.design import prototype


def trailing_slave(robot=None):
    """The prototype with the slave's wheel behind its magnet (the paper's front skid)."""
    robot = robot or prototype()
    return robot.replace(**{"slave.wheel_x_m": 0.02, "slave.skid_x_m": -0.02})


def random_design(rng: np.random.Generator, symmetric: bool = True):
    """A design drawn around the prototype: masses, geometry, frictions, and (unless
    ``symmetric``) skids and centres of mass off the centre line."""
    changes = {
        "master.mass_kg": rng.uniform(0.1, 0.4),
        "slave.mass_kg": rng.uniform(0.02, 0.08),
        "master.magnet.height_m": rng.uniform(0.006, 0.012),
        "slave.magnet.height_m": rng.uniform(0.005, 0.009),
        "master.wheel_x_m": rng.uniform(-0.05, -0.03),
        "master.skid_x_m": rng.uniform(0.03, 0.05),
        "slave.wheel_x_m": rng.choice([-1.0, 1.0]) * rng.uniform(0.015, 0.025),
        "master.com_x_m": rng.uniform(-0.015, 0.005),
        "master.com_y_m": rng.uniform(0.005, 0.02),
        "slave.com_y_m": rng.uniform(0.0, 0.006),
        "master.wheel_friction": rng.uniform(0.5, 0.9),
        "master.skid_friction": rng.uniform(0.02, 0.1),
        "slave.skid_friction": rng.uniform(0.02, 0.1),
        "master.track_width_m": rng.uniform(0.04, 0.08),
        "slave.track_width_m": rng.uniform(0.02, 0.04),
    }
    changes["slave.skid_x_m"] = -changes["slave.wheel_x_m"]
    if not symmetric:
        changes.update(
            {
                "master.skid_z_m": rng.uniform(-0.01, 0.01),
                "slave.skid_z_m": rng.uniform(-0.005, 0.005),
                "master.com_z_m": rng.uniform(-0.01, 0.01),
                "slave.com_z_m": rng.uniform(-0.004, 0.004),
            }
        )
    return prototype().replace(**changes)
