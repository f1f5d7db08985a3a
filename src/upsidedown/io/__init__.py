"""Files in and out: design files (TOML), atomic writes, JSON, and messages about bad input.

Modules: :mod:`.designs` (design files), :mod:`.atomic` (files and folders that appear
complete or not at all), :mod:`.jsonout` (JSON with NaN as null), :mod:`.messages` (one line
per problem and the one "did you mean" helper).
"""

from ..errors import DesignError, FolderExistsError
from .atomic import FOLDER_MARKER, atomic_folder, atomic_path, atomic_write, check_output_folder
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
    "check_output_folder",
    "FolderExistsError",
    "FOLDER_MARKER",
    "write_json",
    "to_jsonable",
    "did_you_mean",
    "suggestion",
    "format_validation",
    "known_keys",
]
