"""Command: explore. The interactive explorer in the browser (:mod:`upsidedown.explore`).

It needs the ``explore`` extra (Starlette, Uvicorn and plotly, whose plotly.js the page uses);
without it the command says which extra to install and exits 2. No physics here.
"""

from __future__ import annotations

import errno
import importlib.util
import ipaddress
import socket
import threading
import webbrowser
from pathlib import Path

import typer

from . import app
from .common import UserError, robot_from
from .options import DesignOption

__all__ = ["explore", "DEFAULT_PORT", "EXTRA_PACKAGES"]

DEFAULT_PORT = 8050
#: The packages of the ``explore`` extra (import names).
EXTRA_PACKAGES = ("starlette", "uvicorn", "plotly")


def _check_extra() -> None:
    missing = [name for name in EXTRA_PACKAGES if importlib.util.find_spec(name) is None]
    if missing:
        raise UserError(
            f"the explorer needs the optional package{'s' if len(missing) > 1 else ''} "
            f"{', '.join(repr(m) for m in missing)}, not installed: "
            "pip install 'upsidedown[explore]'"
        )


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def _bind(host: str, port: int) -> socket.socket:
    """A listening socket, or a clear error for a port in use or an unknown host."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as err:
        raise UserError(f"--host {host}: not an address of this machine ({err.strerror})") from None
    family, kind, proto, _, address = infos[0]
    sock = socket.socket(family, kind, proto)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(address)
    except OSError as err:
        sock.close()
        if err.errno == errno.EADDRINUSE:
            raise UserError(
                f"--port {port}: already in use on {host}; choose another with --port"
            ) from None
        raise UserError(f"--host {host} --port {port}: cannot listen ({err.strerror})") from None
    sock.listen(128)
    return sock


def _open_browser(url: str) -> None:
    """Open ``url`` in a graphical browser if this machine has one (never a text browser,
    which would take over the terminal); else say so."""
    import os
    import sys

    graphical = sys.platform in ("darwin", "win32") or bool(
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    )
    opened = False
    if graphical:
        try:
            opened = webbrowser.open(url)
        except webbrowser.Error:
            opened = False
    if not opened:
        typer.echo(
            f"no browser to open here: open {url} in yours (--no-browser skips this)", err=True
        )


@app.command()
def explore(
    design: Path = DesignOption,
    host: str = typer.Option(
        "127.0.0.1", "--host", help="address to serve on (default: this machine only)"
    ),
    port: int = typer.Option(DEFAULT_PORT, "--port", help="port to serve on (0: any free port)"),
    no_browser: bool = typer.Option(False, "--no-browser", help="do not open a browser"),
) -> None:
    """Open the interactive explorer: change the design and the operating point in the
    browser and see the verdicts, the margin map and the forces move (Ctrl-C stops it).

    Needs the explore extra: pip install "upsidedown\\[explore]".
    """
    _check_extra()
    if not 0 <= port < 65536:
        raise UserError(f"--port: expected a port number 1-65535 (or 0: any free port), got {port}")
    robot = robot_from(design)
    import uvicorn

    from ..explore.server import create_app
    from ..explore.state import design_pairs

    loopback = _is_loopback(host)
    sock = _bind(host, port)
    bound_port = sock.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{bound_port}/"
    app_ = create_app(design_pairs(robot), allowed_hosts=None if loopback else ["*"], warm_up=True)
    if loopback:
        where = f"this machine only ({host}); --host 0.0.0.0 serves the network"
    else:
        where = (
            f"{host}: anyone who can reach this machine on port {bound_port} can use it "
            "(there is no password)"
        )
    typer.echo(f"upsidedown explorer: {url}\nserving {where}. Ctrl-C stops it.", err=True)
    if not no_browser:
        threading.Thread(target=_open_browser, args=(url,), daemon=True).start()
    config = uvicorn.Config(app_, log_level="warning", access_log=False, lifespan="off")
    server = uvicorn.Server(config)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
