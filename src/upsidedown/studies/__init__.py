"""Studies over many designs or operating points, on top of the batched core.

* :mod:`.sweep`: the outer product of parameter ranges as a labelled :class:`xarray.Dataset`
  (:func:`upsidedown.studies.sweep.sweep`, in chunks, locally or on Dask); :mod:`.sweep_files`
  writes and reads it (NetCDF, CSV);
* :mod:`.optimize`: the design that maximises the worst traction margin along a route
  (:func:`search_design`);
* :mod:`.robust`: Monte Carlo over manufacturing tolerances along a route
  (:func:`monte_carlo`).
"""

from .optimize import DERIVED_LIMITS, DesignSearch, Limit, Window, search_design
from .robust import TOLERANCE_GROUPS, RobustResult, Tolerance, check_tolerances, monte_carlo

__all__ = [
    "Limit",
    "DERIVED_LIMITS",
    "Window",
    "DesignSearch",
    "search_design",
    "Tolerance",
    "TOLERANCE_GROUPS",
    "RobustResult",
    "monte_carlo",
    "check_tolerances",
]
