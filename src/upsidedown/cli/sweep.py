"""Commands: sweep (issues 4, 5)."""

from __future__ import annotations
