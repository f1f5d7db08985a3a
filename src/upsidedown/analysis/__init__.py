"""Analyses a designer asks for, on top of the batched core.

Operating points (:mod:`.point`), parking and the break-free thickness (:mod:`.parking`), the
ramp (:mod:`.ramp`), the first failure along a path, root-found (:mod:`.first_failure`),
climbing a bend (:mod:`.climb`), the paper's two experiments (:mod:`.experiments`), verdicts
by phase (:mod:`.phases`) and the design check (:mod:`.check`); the magnet model and the core's
parameters (:mod:`.models`).

Inputs are SI (angles in radians); results are dataclasses that keep the solver's arrays
and say in words which operating condition fails.
"""

from .check import CONDITIONS, DEFAULT_MIN_MARGIN, Condition, check_design, condition_rows
from .climb import DEFAULT_POINTS, PROFILE_KEYS, ClimbProfile, climb_profile
from .experiments import (
    EXPERIMENT1_MASSES_KG,
    EXPERIMENT2_MASSES_KG,
    EXPERIMENT2_RHO_M,
    EXPERIMENT2_THICKNESSES_M,
    ParkExperiment,
    SlipExperiment,
    experiment_park,
    experiment_slip,
)
from .first_failure import FirstFailure, bisect_first_failure, first_failure_on_grid
from .limits import Configuration, GeometryLimit, configuration, geometry_limit
from .models import MAGNET_MODELS, MagnetModelName, check_magnet_model, make_params
from .parking import (
    APPROACH_LABEL,
    DRIVE_FLAGS,
    PARK_SEARCH_DISTANCES,
    PARK_SEARCH_POINTS,
    SLAVE_FLAGS,
    BreakFreeThickness,
    ParkingResult,
    approach_failures,
    break_free_thickness,
    drive_away_failures,
    drive_away_offsets,
    parking_profile,
)
from .phases import (
    INCLINATIONS_DEG,
    PhaseVerdict,
    bend_phases,
    flat_phases,
    parking_verdict,
    ramp_verdict,
    straight_sheet,
)
from .point import (
    PARKED_CONTACT_NOTE,
    POINT_KEYS,
    SLAVE_CONTACT_KEYS,
    OperatingPoint,
    finite_or_none,
    operating_point,
    point_dict,
)
from .ramp import (
    RAMP_POINTS,
    RAMP_XTOL_M,
    RampResult,
    ramp_first_failure,
    ramp_length_m,
    ramp_profile,
    ramp_travel_to_park,
)

__all__ = [
    "MagnetModelName",
    "MAGNET_MODELS",
    "check_magnet_model",
    "make_params",
    "Configuration",
    "configuration",
    "GeometryLimit",
    "geometry_limit",
    "OperatingPoint",
    "operating_point",
    "point_dict",
    "finite_or_none",
    "POINT_KEYS",
    "PARKED_CONTACT_NOTE",
    "SLAVE_CONTACT_KEYS",
    "ParkingResult",
    "parking_profile",
    "approach_failures",
    "drive_away_failures",
    "SLAVE_FLAGS",
    "DRIVE_FLAGS",
    "APPROACH_LABEL",
    "drive_away_offsets",
    "break_free_thickness",
    "BreakFreeThickness",
    "PARK_SEARCH_DISTANCES",
    "PARK_SEARCH_POINTS",
    "RampResult",
    "ramp_profile",
    "ramp_length_m",
    "ramp_travel_to_park",
    "ramp_first_failure",
    "RAMP_POINTS",
    "RAMP_XTOL_M",
    "FirstFailure",
    "bisect_first_failure",
    "first_failure_on_grid",
    "ClimbProfile",
    "climb_profile",
    "PROFILE_KEYS",
    "DEFAULT_POINTS",
    "experiment_park",
    "experiment_slip",
    "ParkExperiment",
    "SlipExperiment",
    "EXPERIMENT1_MASSES_KG",
    "EXPERIMENT2_RHO_M",
    "EXPERIMENT2_MASSES_KG",
    "EXPERIMENT2_THICKNESSES_M",
    "PhaseVerdict",
    "flat_phases",
    "ramp_verdict",
    "parking_verdict",
    "bend_phases",
    "INCLINATIONS_DEG",
    "straight_sheet",
    "check_design",
    "condition_rows",
    "Condition",
    "CONDITIONS",
    "DEFAULT_MIN_MARGIN",
]
