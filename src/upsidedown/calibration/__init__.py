"""Measurements in, calibrated model out: validate the model against bench data and fit it.

Modules, from the file to the fit:

* :mod:`.measurements` - read and check the measurement files (CSV, one kind per file);
* :mod:`.parameters` - the fittable names and the design fields they set (one table);
* :mod:`.solvers` - the model's break-free gaps and slip angles, batched, solved tightly;
* :mod:`.predict` - the model's value at every measured point for a batch of parameter sets;
* :mod:`.validate` - errors per point and per file, with the paper's own metrics;
* :mod:`.fit` - bounded least squares, standard errors, intervals, correlations, warnings;
* :mod:`.result` - the fitted parameters and the errors before and after (the JSON);
* :mod:`.design_file`, :mod:`.output` - the calibrated design file and the output folder;
* :mod:`.examples` - the shipped WarmT pull data and the synthetic prototype examples.
"""

from .fit import calibrate
from .measurements import (
    KINDS,
    MeasurementError,
    Measurements,
    check_fits_design,
    read_measurements,
)
from .parameters import FITTABLE, UnknownParameterError
from .predict import Prediction, predictor
from .result import Calibration, ParameterEstimate
from .validate import DatasetErrors, Validation, validate

__all__ = [
    "Calibration",
    "ParameterEstimate",
    "calibrate",
    "KINDS",
    "MeasurementError",
    "Measurements",
    "read_measurements",
    "check_fits_design",
    "FITTABLE",
    "UnknownParameterError",
    "Prediction",
    "predictor",
    "DatasetErrors",
    "Validation",
    "validate",
]
