"""The registry of named quantities: every name a person or a program uses for an input or a
result, with its unit, paper symbol, bounds and the words people type for it.

Inputs (:data:`INPUTS`) are design fields (``master_mass`` sets ``master.mass_kg``;
``magnet_moment`` sets both magnets' ``moment_Am2``) or operating inputs that are no design
field (``theta``, ``gamma``, ``travel``, ``park_offset``). Their bounds are read from the
Pydantic fields of :class:`~upsidedown.design.Robot` (SI; a ``_deg`` field in radians) or
stated here once. Outputs (:data:`OUTPUTS`) are the fields of
:class:`~upsidedown.statics.Equilibrium` and the route profile's columns.

Every table of names in the package is derived from these two: the core's array overrides
(:data:`OVERRIDES`, :data:`CART_FIELDS`), the sweep's names (:data:`SWEEP_PARAMETERS`,
:data:`SWEEP_QUANTITIES`), the design variables of the design search and the Monte Carlo
(:data:`DESIGN_VARIABLES`), the keys of operating points and profiles (:data:`POINT_KEYS`,
:data:`CLIMB_PROFILE_KEYS`, :data:`ROUTE_PROFILE_KEYS`), the words people type
(:func:`aliases`), the command line's "did you mean 3mm?" limits (:data:`PLAUSIBLE_MAX_M`) and
the units of design fields (:func:`field_unit`).

The Python API is SI and radians throughout; ``kind`` says how a person types a value at the
command line (a length with a unit, an angle in degrees, a plain number), where it is
converted.

To add a quantity, add an entry to :data:`INPUTS` or :data:`OUTPUTS` and give it the roles of
the tables it belongs to (:data:`OVERRIDE`, :data:`VARY`, :data:`SWEEP`).

The code is in three files of this package, all importable from here: ``_inputs.py`` (the
inputs), ``_outputs.py`` (the results) and ``_tables.py`` (the tables derived from them).
"""

from . import _inputs, _outputs, _tables
from ._inputs import *  # noqa: F403
from ._outputs import *  # noqa: F403
from ._tables import *  # noqa: F403

__all__ = [*_inputs.__all__, *_outputs.__all__, *_tables.__all__]
