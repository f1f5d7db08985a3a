"""Commands: finite-magnet commands (issue 7)."""

from __future__ import annotations
