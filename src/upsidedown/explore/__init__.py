"""The interactive explorer: a page in the browser to change a design and its operating point
and see the verdicts, the traction margin map and the forces move (``upsidedown explore``).

- :mod:`.state`: the page's state (its URL query) read as the command line reads its input;
- :mod:`.controls`: the controls the page draws (design fields, operating point);
- :mod:`.views`: what the page shows, from the library's own functions;
- :mod:`.scene`: the robot at the point, to scale, with its forces;
- :mod:`.server`: the web server (Starlette; the ``explore`` extra).

Importing this package does not import the web server.
"""

__all__ = ["controls", "scene", "server", "state", "views"]
