"""Commands: route, design, robust (issue 8)."""

from __future__ import annotations
