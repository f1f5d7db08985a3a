"""JSON output: plain JSON types, NaN and infinities as null, written atomically."""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import os
from typing import Any

from pydantic import BaseModel

from .atomic import atomic_write

__all__ = ["to_jsonable", "write_json"]


def to_jsonable(value: Any) -> Any:
    """Plain JSON types; NaN and infinities become None (never printed as numbers)."""
    import numpy as np

    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, BaseModel):
        return to_jsonable(value.model_dump())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return to_jsonable({f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    if isinstance(value, enum.Enum):  # integer flags stay numbers (flag sets are ints)
        return int(value) if isinstance(value, int) else str(value.name)
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, (set, frozenset)):
        return [to_jsonable(v) for v in sorted(value, key=str)]
    return value


def write_json(data: Any, path: str | os.PathLike) -> None:
    """Write ``data`` as indented JSON at ``path`` (SI values; no NaN), atomically."""
    with atomic_write(path) as fh:
        json.dump(to_jsonable(data), fh, indent=2, allow_nan=False)
        fh.write("\n")
