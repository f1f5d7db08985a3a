"""upsidedown: design toolkit for magnetic-adhesion sandwich robots.

A driven master cart and a passive slave (follower) cart on the two faces of a non-magnetic
sheet, held together by permanent magnets (Upside-Down Robots, the paper in MODEL.md).

The physics core (:mod:`~upsidedown.magnetics`, :mod:`~upsidedown.geometry`,
:mod:`~upsidedown.statics`, :mod:`~upsidedown.conditions`) is pure and vectorised; the
analysis layer (:mod:`~upsidedown.analysis`) and I/O sit on top; plots and the CLI at the edge.
Importing the package does not import Matplotlib.
"""

from .conditions import Failure, explain, failure_names, traction_margin
from .design import ASSUMPTIONS, Cart, Magnet, Robot, Sheet, prototype
from .magnetics import MU0, dipole_field, dipole_force, dipole_torque
from .statics import Equilibrium, Params, solve_cylinder, solve_flat, solve_parked

__version__ = "0.1.0"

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
