"""The analyses behind the report of ``upsidedown run``, as plain data."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..design import Robot
from ..progress import task

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["compute_analyses", "compares_magnet_models"]


def compute_analyses(
    robot: Robot, magnet_model: str = "dipole", table_spec: TableSpec | None = None
) -> dict:
    """The analyses of ``upsidedown run`` (phases, both experiments, the headings) as plain data;
    ``table_spec`` is the finite magnets' force-table grid (default: the full grid)."""
    from .. import analysis  # noqa: PLC0415

    compare = compares_magnet_models(robot, magnet_model)
    with task("analyses: phases and experiments", total=6 if compare else 4) as advance:

        def phases(model: str) -> list[dict]:
            advance(0, description=f"analyses: phases ({model})")
            verdicts = analysis.flat_phases(robot, magnet_model=model, table_spec=table_spec)
            verdicts += analysis.bend_phases(robot, magnet_model=model, table_spec=table_spec)
            advance()
            return [v.to_dict() for v in verdicts]

        def park(model: str) -> list[dict]:
            advance(0, description=f"analyses: Experiment 1 ({model})")
            found = analysis.experiment_park(robot, magnet_model=model, table_spec=table_spec)
            advance()
            return found.points()

        def slip(model: str) -> dict:
            advance(0, description=f"analyses: Experiment 2 ({model})")
            found = analysis.experiment_slip(robot, magnet_model=model, table_spec=table_spec)
            advance()
            return found.to_dict()

        result = {
            "phases": phases(magnet_model),
            "experiment_park": park(magnet_model),
            "experiment_slip": slip(magnet_model),
        }
        from .headings import compute_headings  # noqa: PLC0415

        advance(0, description="analyses: headings (three-dimensional model)")
        result["headings"] = compute_headings(robot)  # the three-dimensional model (dipoles)
        advance()
        if compare:
            other = "dipole" if magnet_model == "finite" else "finite"
            result["magnet_model_comparison"] = {
                magnet_model: result["phases"],
                other: phases(other),
                "experiment_park": {
                    magnet_model: result["experiment_park"],
                    other: park(other),
                },
            }
    return result


def compares_magnet_models(robot: Robot, magnet_model: str) -> bool:
    """Whether the report shows dipole and finite magnets side by side: when the
    finite model is in use, or the design describes its magnets as cylinders or blocks."""
    finite_shapes = {robot.master.magnet.shape, robot.slave.magnet.shape} - {"dipole"}
    return magnet_model == "finite" or bool(finite_shapes)
