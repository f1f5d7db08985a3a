"""Files in and out: design files (TOML), atomic writes, JSON, and messages about bad input.

Modules: :mod:`.designs` (design files), :mod:`.atomic` (the rule of every output: never
replace a user's file silently, appear complete or not at all; :func:`claim_output`),
:mod:`.targets` (its checks, lock and stale temporaries), :mod:`.inputs` (reading input files:
size cap, regular files only), :mod:`.jsonout` (JSON with NaN as null), :mod:`.messages` (one
line per problem and the one "did you mean" helper).
"""

from ..errors import DesignError, FolderExistsError, OutputRefusedError
from .atomic import (
    FOLDER_MARKER,
    STALE_AFTER_S,
    Claim,
    atomic_folder,
    atomic_path,
    atomic_write,
    check_output,
    claim_output,
)
from .designs import (
    MAX_DESIGN_BYTES,
    NOT_SET,
    design_from_dict,
    design_to_toml,
    load_design,
    write_design,
)
from .jsonout import to_jsonable, write_json
from .messages import did_you_mean, format_validation, known_keys, suggestion

__all__ = [
    "DesignError",
    "load_design",
    "design_from_dict",
    "design_to_toml",
    "write_design",
    "MAX_DESIGN_BYTES",
    "NOT_SET",
    "atomic_write",
    "atomic_path",
    "atomic_folder",
    "claim_output",
    "check_output",
    "Claim",
    "OutputRefusedError",
    "FolderExistsError",
    "FOLDER_MARKER",
    "STALE_AFTER_S",
    "write_json",
    "to_jsonable",
    "did_you_mean",
    "suggestion",
    "format_validation",
    "known_keys",
]
