"""upsidedown: design toolkit for magnetic-adhesion sandwich robots.

A driven master cart and a passive slave (follower) cart on the two faces of a non-magnetic
sheet, held together by permanent magnets: the model of *Upside-Down Robots* (the paper),
restated with its frames, signs and equation numbers in docs/model.md.

Layers, from the bottom up:

* the physics core, pure and vectorised: :mod:`~upsidedown.magnetics` (point dipoles and finite
  magnets), :mod:`~upsidedown.geometry`, :mod:`~upsidedown.statics`,
  :mod:`~upsidedown.conditions`;
* the design and its names: :mod:`~upsidedown.design`, :mod:`~upsidedown.quantities` (every
  named quantity, its unit and bounds), :mod:`~upsidedown.errors`;
* analyses on top: :mod:`~upsidedown.analysis` (points, phases, experiments),
  :mod:`~upsidedown.route` (whole tracks), :mod:`~upsidedown.studies` (sweeps, design search,
  Monte Carlo);
* at the edge: :mod:`~upsidedown.io` (files), :mod:`~upsidedown.figures`,
  :mod:`~upsidedown.report`, :mod:`~upsidedown.cli`.

SI units and radians throughout the Python API. Importing the package does not import
Matplotlib.
"""

from importlib.metadata import PackageNotFoundError, version

from .conditions import Failure, explain, failure_names, traction_margin
from .design import ASSUMPTIONS, Cart, Magnet, Robot, Sheet, prototype
from .magnetics import MU0, dipole_field, dipole_force, dipole_torque
from .statics import Equilibrium, Params, solve_cylinder, solve_flat, solve_parked

try:
    __version__ = version("upsidedown")  # one source: pyproject.toml
except PackageNotFoundError:  # pragma: no cover - a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "ASSUMPTIONS",
    "Cart",
    "Equilibrium",
    "Failure",
    "MU0",
    "Magnet",
    "Params",
    "Robot",
    "Sheet",
    "__version__",
    "dipole_field",
    "dipole_force",
    "dipole_torque",
    "explain",
    "failure_names",
    "prototype",
    "solve_cylinder",
    "solve_flat",
    "solve_parked",
    "traction_margin",
]
