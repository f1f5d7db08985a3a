"""Commands: figures (issue 4)."""

from __future__ import annotations
