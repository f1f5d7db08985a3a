"""Entry point of the ``upsidedown`` console script: Ctrl-C while starting up exits quietly.

A module outside the ``upsidedown`` package on purpose: the console script imports this
module before anything else, so that importing the package itself (NumPy, pydantic, the
command line: most of the first second) happens inside :func:`main`, where Ctrl-C is caught.
Importing ``upsidedown.cli`` directly would run the package's imports before any ``try``.
"""

from __future__ import annotations

import sys

#: Exit status for Ctrl-C (128 + SIGINT), as :func:`upsidedown.cli.main` returns it.
EXIT_INTERRUPTED = 130


def main() -> int:
    """Import and run :func:`upsidedown.cli.main`; Ctrl-C during the import exits 130."""
    try:
        from upsidedown.cli import main as run
    except KeyboardInterrupt:
        sys.stderr.write("interrupted while starting up: nothing was done\n")
        return EXIT_INTERRUPTED
    return run()


if __name__ == "__main__":  # pragma: no cover - the console script calls main()
    raise SystemExit(main())
