"""Every figure of the paper, from the model: compute the data, draw it, save both.

Each figure is a pair of library functions, python-control style: ``compute(robot, ...)``
returns an :class:`xarray.Dataset` (SI units in ``attrs``), and ``plot(ds, ax=None)`` draws
it (on new axes, or the ones given) and returns the axes. :data:`FIGURES` registers them by
name (``"fig3"`` ... ``"fig17"``); :func:`make_figures` runs any subset and writes, per
figure, ``NAME.png`` and (unless told PNG only) ``NAME.svg`` with its data beside them
(``NAME.nc``, ``NAME.csv``), in worker processes when the machine has several cores.

Every figure shows the model (point dipoles unless ``magnet_model="finite"``) and says so in
its title; none shows measured points (the paper publishes them only as plots).
Matplotlib is imported only when drawing, with the Agg backend.

Modules: :mod:`.magnetic` (Fig. 3), :mod:`.slave` (Fig. 5, 7, 9), :mod:`.surfaces`
(Fig. 11-14), :mod:`.experiments` (Fig. 16, 17), :mod:`.heading` (the heading map of the
three-dimensional model).

To add a figure (it then appears in ``upsidedown figures --only`` and in the report), put a
:class:`FigureSpec` in :data:`FIGURES`; ``compute`` must accept ``points``, ``magnet_model`` and
``table_spec`` keywords and return a Dataset with a ``title`` attribute; a long one reports its
progress with :func:`upsidedown.progress.task` (it never prints)::


    FIGURES["route"] = FigureSpec("route", "Route margins", "caption", compute, plot)
"""

from __future__ import annotations

import contextlib
import functools
import logging
import multiprocessing as mp
import os
import threading
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..design import Robot
from ..progress import ProgressCallback, task, using
from . import experiments, heading, magnetic, slave, surfaces
from .server import served

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "FigureSpec",
    "FigureOutput",
    "FIGURES",
    "make_figures",
    "figures_started",
    "figure_workers",
    "figure_names",
    "draw",
]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FigureSpec:
    """One figure of the paper: what it shows and the functions that make it."""

    name: str
    title: str
    caption: str
    compute: Callable
    plot: Callable
    #: Roughly how long it takes to make, relative to the others (workers start the heaviest
    #: first, so that no long one is left for the end).
    weight: float = 1.0


@dataclass
class FigureOutput:
    """What :func:`make_figures` wrote for one figure."""

    name: str
    title: str
    caption: str
    data: object  # xarray.Dataset
    files: dict[str, Path] = field(default_factory=dict)


_SURFACE_NOTE = (
    "Filled contours; the black line is the zero level (T_μ = 0: the wheel starts to slip; "
    "a contact force = 0: the contact is lost). Cross-hatched: beyond that line; dotted or "
    "circled: the design fails there for another reason the legend names (e.g. the slave's "
    "skid lifts off); hatched grey: the model has no value there, the legend names why."
)

FIGURES: dict[str, FigureSpec] = {
    spec.name: spec
    for spec in (
        FigureSpec(
            "fig3",
            "Fig. 3 - magnetic force around the master magnet",
            "Force on a second dipole parallel to the master's, at each point of the plane of "
            "motion: arrows give its direction, colour its vertical component F_y; hatched: "
            "F_y pushes the dipole away from the master's plane (the paper's repulsive region). "
            "The dashed line is the slave magnet's track at the design thickness.",
            magnetic.dipole_force_map,
            magnetic.plot_dipole_force_map,
            2.0,
        ),
        FigureSpec(
            "fig5",
            "Fig. 5 - slave virtual force F_εf(s) on a flat sheet",
            "Net force on the slave along its track vs its position s relative to the master, "
            "on the floor, a wall and the ceiling; dots: the stable equilibrium s_eq followed "
            "by the solver (F_εf crosses zero downwards, nearest the aligned pose).",
            slave.virtual_force_flat,
            slave.plot_virtual_force_flat,
        ),
        FigureSpec(
            "fig7",
            "Fig. 7 - slave virtual force F_εf(α) on the bent sheet",
            "As Fig. 5 on the design's bend, vs the misalignment angle α; dots: α_eq.",
            slave.virtual_force_cylinder,
            slave.plot_virtual_force_cylinder,
        ),
        FigureSpec(
            "fig9",
            "Fig. 9 - forces while the master leaves the parked slave",
            "Master contact forces, traction needed vs available and the bumper force as the "
            "master drives away from the slave held at the bumper (t = t_park, on the floor). "
            "Dashed: the lower limit (0 N) of the curves. Hatched: stretches where a condition "
            "fails. Parked, the slot holds the slave: where its contact forces are negative the "
            "slot's far wall presses it (no condition, Section 3.4) and it rubs with μ|N|; a "
            "negative bumper force means that friction alone holds it in the slot.",
            slave.parking_forces,
            slave.plot_parking_forces,
        ),
        FigureSpec(
            "fig11",
            "Fig. 11 - bent sheet: T_μ, R⊥0r, R⊥1r vs t and ϑ",
            "Climbing the design's bend from the floor (ϑ = −90°) to the ceiling (+90°). "
            + _SURFACE_NOTE,
            surfaces.curved_thickness_surface,
            surfaces.plot_response_surface,
            3.0,
        ),
        FigureSpec(
            "fig12",
            "Fig. 12 - bent sheet: T_μ, R⊥0r, R⊥1r vs ρ and ϑ",
            "The bend radius's effect at the design's thickness. " + _SURFACE_NOTE,
            surfaces.curved_radius_surface,
            surfaces.plot_response_surface,
            3.0,
        ),
        FigureSpec(
            "fig13",
            "Fig. 13 - ceiling: T_μ, R⊥0r, R⊥1r vs master mass and t",
            "Upside down under a flat horizontal sheet (ϑ = +90°). " + _SURFACE_NOTE,
            surfaces.ceiling_mass_surface,
            surfaces.plot_response_surface,
            3.0,
        ),
        FigureSpec(
            "fig14a",
            "Fig. 14a - parking: T_μ vs offset s and gap t",
            "The master drives away from the slave held at the bumper. " + _SURFACE_NOTE,
            surfaces.parking_surface,
            surfaces.plot_response_surface,
        ),
        FigureSpec(
            "fig14b",
            "Fig. 14b - ramp: T_μ vs travel L and ramp angle γ",
            "Driving up the ramp from the design's thickness; dashed: the travel "
            "L = (t_park − t)/sin γ at which the ramp reaches the parking gap, up to which the "
            "margin must hold. " + _SURFACE_NOTE,
            surfaces.ramp_surface,
            surfaces.plot_response_surface,
        ),
        FigureSpec(
            "fig16",
            "Fig. 16 - Experiment 1 (model side): break-free thickness index vs master mass",
            "Smallest parking gap at which the master breaks free of the parked slave, "
            "normalised by the wheel friction (t_min/μ0r), for the experiment's masses. "
            + experiments.MEASURED_NOTE
            + ".",
            experiments.experiment1,
            experiments.plot_experiment1,
        ),
        FigureSpec(
            "fig17",
            "Fig. 17 - Experiment 2 (model side): slip angle on the 0.3 m bend",
            "Angle ϑ at which the master first fails (slips) climbing the bend from the floor, "
            "for the experiment's 16 (mass, thickness) points. " + experiments.MEASURED_NOTE + ".",
            experiments.experiment2,
            experiments.plot_experiment2,
        ),
        FigureSpec(
            "heading",
            "Heading map - traction margin over heading and inclination",
            "The three-dimensional model (point dipoles) driving straight at every heading ψ "
            "on a flat sheet from the floor to the ceiling, at the design's thickness: colour "
            "is the traction margin of the worst driven wheel (most favourable split of the "
            "side force); cross-hatched: a wheel slips (straight or sideways); dotted or "
            "circled: another condition fails, named in the legend; dashed: the wall; star: "
            "the worst heading. The title gives the verdict on a wall.",
            heading.heading_surface,
            heading.plot_heading_surface,
            1.5,
        ),
    )
}


def figure_names() -> list[str]:
    """Names accepted by :func:`make_figures` (``only=``) and ``upsidedown figures --only``."""
    return list(FIGURES)


def draw(spec: FigureSpec, data):
    """Draw ``data`` with ``spec.plot`` on a new figure; returns the Matplotlib figure."""
    drawn = spec.plot(data)
    first = drawn[0] if isinstance(drawn, (list, tuple)) else drawn
    return first.figure


def make_figures(
    robot: Robot,
    out_dir: str | os.PathLike,
    only: Iterable[str] | None = None,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    points: int | None = None,
    table_spec: TableSpec | None = None,
    workers: int | None = None,
    formats: Iterable[str] = ("png", "svg"),
) -> list[FigureOutput]:
    """Compute, draw and save the figures ``only`` (default: all of :data:`FIGURES`).

    Parameters
    ----------
    robot : Robot — the design.
    out_dir : path — folder for ``NAME.png``, ``NAME.svg``, ``NAME.nc``, ``NAME.csv``.
    only : names from :data:`FIGURES`, or None for all. An unknown name raises ``KeyError``
        listing the valid ones.
    magnet_model : ``"dipole"`` (the paper's) or ``"finite"`` (Magpylib).
    progress : callable or None — receives the progress, one unit per figure (and, when the
        figures are made in this process, the sweeps' own; :mod:`upsidedown.progress`; None:
        the callback installed, if any).
    points : int or None — grid points per axis of every figure (None: each figure's
        default; small values make quick previews).
    table_spec : TableSpec, optional — the finite magnets' force-table grid.
    workers : int or None — processes that compute, draw and render the figures at once
        (None: :func:`figure_workers`; 1: all in this process). Every file is written by
        this process, in registry order, and is the same whatever the number of workers.
    formats : the figure's formats, ``"png"`` and optionally ``"svg"``
        (:data:`~upsidedown.figures.style.FIGURE_FORMATS`; the SVG costs about as much again).

    Returns one :class:`FigureOutput` per figure, in registry order.
    """
    with figures_started(
        robot, out_dir, only, magnet_model, progress, points, table_spec, workers, formats
    ) as finish:
        return finish()


@contextlib.contextmanager
def figures_started(
    robot: Robot,
    out_dir: str | os.PathLike,
    only: Iterable[str] | None = None,
    magnet_model: str = "dipole",
    progress: ProgressCallback | None = None,
    points: int | None = None,
    table_spec: TableSpec | None = None,
    workers: int | None = None,
    formats: Iterable[str] = ("png", "svg"),
) -> Iterator[Callable[[], list[FigureOutput]]]:
    """:func:`make_figures` in two steps: the worker processes start on the figures when the
    block is entered, and the block runs meanwhile (e.g. the report's analyses, in this
    process); calling the function it receives waits for the figures, writes them and returns
    what :func:`make_figures` returns. With one worker everything is done in that call.

    The parameters are those of :func:`make_figures`. Leaving the block without the call (an
    error, Ctrl-C) stops the workers; no figure file is written before the call::

        with figures_started(robot, "figs") as finish:
            other_work()
            outputs = finish()
    """
    from .style import check_formats  # noqa: PLC0415

    formats = check_formats(formats)
    names = figure_names() if only is None else list(dict.fromkeys(only))
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise KeyError(
            f"unknown figure(s) {', '.join(unknown)}; valid: {', '.join(figure_names())}"
        )
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    chosen = [name for name in FIGURES if name in names]
    job = functools.partial(
        _render_one,
        robot=robot,
        points=points,
        magnet_model=magnet_model,
        table_spec=table_spec,
        formats=formats,
    )
    default = workers is None
    if default:
        workers = _workers_wanted(len(chosen), magnet_model, progress is not None)
    order = sorted(chosen, key=lambda n: -FIGURES[n].weight)  # none long is left for the end
    with using(progress), served(chosen, order, job, min(workers, len(chosen)), default) as got:

        def finish() -> list[FigureOutput]:
            from .style import write_rendered  # noqa: PLC0415

            if got is not None:  # the figures' data: import it while the workers start
                import xarray  # noqa: F401, PLC0415

            results = []
            with task("figures", total=len(chosen)) as advance:
                for name in chosen:
                    data, files = got() if got is not None else job(name)
                    spec = FIGURES[name]
                    paths = write_rendered(files, out / name)
                    results.append(FigureOutput(name, spec.title, spec.caption, data, paths))
                    advance(description=f"figures: {name}")
            return results

        yield finish  # leaving without the call: served() stops the workers


def figure_workers(figures: int, magnet_model: str = "dipole", progress: bool = False) -> int:
    """How many processes :func:`make_figures` uses by default: one per core this process may
    run on (at most one per figure), where processes can be forked; 1 (this process) when the
    caller passes a ``progress`` callback (the sweeps report only from this process), for the
    finite-magnet model (each process would read or build its force table) and when this
    process runs other threads (forking them can deadlock; :func:`make_figures` checks again
    when it forks, after stopping the threads paused with
    :func:`upsidedown.progress.paused_while_forking`, e.g. the command line's progress bars)."""
    if threading.active_count() > 1:
        return 1
    return _workers_wanted(figures, magnet_model, progress)


def _workers_wanted(figures: int, magnet_model: str, progress: bool) -> int:
    # figure_workers() but for the threads: checked when forking (a caller's thread may stop
    # while the workers are forked, see progress.paused_while_forking)
    if progress or magnet_model != "dipole":
        return 1
    if "fork" not in mp.get_all_start_methods():  # pragma: no cover - not Linux/macOS
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, figures))


def _render_one(name: str, *, robot: Robot, formats: tuple[str, ...], **options):
    """Compute figure ``name`` and render it (in ``formats``) and its data in memory (in a
    worker process or here): ``(data, {format: bytes or text})``."""
    from .style import render_data, render_figure  # noqa: PLC0415

    spec = FIGURES[name]
    log.info("computing %s", name)
    data = spec.compute(robot, **options)
    files = render_figure(draw(spec, data), formats)
    files.update(render_data(data, name))
    return data, files
