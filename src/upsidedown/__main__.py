"""``python -m upsidedown``: the command line (Ctrl-C while it imports exits 130 quietly)."""

import sys

try:
    from .cli import main
except KeyboardInterrupt:
    sys.stderr.write("interrupted while starting up: nothing was done\n")
    raise SystemExit(130) from None

raise SystemExit(main())
