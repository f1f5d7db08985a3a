"""Commands: climb, experiment slip (issue 3)."""

from __future__ import annotations
