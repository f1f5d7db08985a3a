"""Quasistatic balances of slave and master, batched (paper Eq. 8-18).

The pure, vectorised core of the project. Every function takes NumPy arrays that broadcast
against each other (a batch of designs and operating points) and returns arrays.

How a configuration is solved:

1. Contact geometry of each cart in its own frame (:mod:`upsidedown.geometry`). It does not
   move with the slave, so the slave's 5x5 balance matrix ``A_f`` (Eq. 16) and the master's
   4x4 matrix ``A_r`` (Eq. 11) are built and inverted once per design.
2. The slave's virtual force ``F_eps_f(q)`` (Eq. 10 / Eq. 15-18) along its track, as a function
   of its position ``q`` (``s`` in metres on flat sheets, ``alpha`` in radians on a cylinder),
   is then a linear map of the magnetic force, torque and gravity at that pose.
3. The stable equilibrium ``q_eq`` (``F_eps_f = 0`` with ``dF_eps_f/dq < 0``, the root nearest
   the aligned pose) is bracketed on a grid and refined with a vectorised Illinois
   (regula falsi) iteration, every point to the same tolerance.
4. The master's contact forces follow from ``A_r X_r = B_r`` (Eq. 11-13), and the traction
   margin and operating conditions from Eq. 19-20.

Departures from the paper's printed text (docs/model.md, "Departures from the printed
paper"): the flat slave balance uses the full 5x5 system of Eq. 15-18 (the 2x2 system of Eq. 8
leaves out the moment of the friction forces about ``Q_f``); signs and frames are those of
docs/model.md, "Frames and signs".

Modules: :mod:`.params` (the inputs), :mod:`.tracks` (poses along the track),
:mod:`.balances` (the linear maps), :mod:`.evaluators` and :mod:`.roots` (the equilibrium
search), :mod:`.result` (the :class:`Equilibrium`), :mod:`.solve` (the public solvers).
"""

from .balances import Balances
from .params import CART_FIELDS, OVERRIDES, CartParams, Params
from .result import Equilibrium
from .roots import RootResult, illinois
from .solve import solve_cylinder, solve_flat, solve_master_alone, solve_parked, virtual_force
from .tracks import Track, cylinder_track, flat_track

__all__ = [
    "Params",
    "CartParams",
    "Equilibrium",
    "solve_flat",
    "solve_cylinder",
    "solve_parked",
    "solve_master_alone",
    "virtual_force",
    "Track",
    "flat_track",
    "cylinder_track",
    "Balances",
    "illinois",
    "RootResult",
    "OVERRIDES",
    "CART_FIELDS",
]
