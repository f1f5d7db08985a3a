"""Design description: magnets, carts, sheet and the robot, with the paper's prototype.

All quantities are SI and carry their unit in the field name (``height_m``, ``mass_kg``).
Objects are immutable and validated; an unknown field is an error, never ignored.

Geometry is given in each cart's own frame (docs/model.md, "Frames and signs"): origin at the
cart's magnet centre ``Q``, ``y`` normal to the cart's surface pointing from the sheet into the
cart, so that the cart's surface is the line ``y = -h``. The master's ``+x`` is the direction
of travel. The slave's frame is the master's turned by ``pi`` (Eq. 6; ``pi - gamma`` on the
ramp), so the slave's own ``+x`` points AGAINST the direction of travel: the prototype's slave
wheel at ``x = -20 mm`` rides 20 mm ahead of the slave magnet in the world, its skid at
``x = +20 mm`` trails 20 mm behind.

The code is in four files of this package, all importable from here: ``_models.py``, the
validated parameter objects (:class:`Magnet`, :class:`Cart`, :class:`Sheet`, :class:`Robot`);
``_overlap.py``, the check that a cart's magnets do not share space;
``_checks.py``, what a valid design implies (the magnets' body sizes, the gap between them)
and the warnings for valid but suspicious values; ``_prototype.py``, the paper's prototype and
the assumptions it rests on.
"""

from . import _checks, _models, _overlap, _prototype
from ._checks import *  # noqa: F403
from ._models import *  # noqa: F403
from ._overlap import *  # noqa: F403
from ._prototype import *  # noqa: F403

__all__ = [*_models.__all__, *_prototype.__all__, *_checks.__all__, *_overlap.__all__]
