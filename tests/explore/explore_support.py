"""Helpers of the explorer's tests: the command line in-process, a real explorer server
(``upsidedown explore`` in a subprocess) and how Chromium is started (where it is:
``tests/conftest.py``)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
import tomllib
import urllib.request
from pathlib import Path
from urllib.parse import parse_qsl

from upsidedown.cli import main
from upsidedown.explore.state import POINT_OPTIONS, toml_value

ROOT = Path(__file__).resolve().parents[2]

#: How the tests start the system's Chromium (never a downloaded browser).
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
]


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    """``upsidedown ARGS`` in this process: (exit status, stdout, stderr)."""
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def design_file(pairs, path: Path) -> Path:
    """A design file holding the state's design pairs (TOML values, as the page types them)."""
    tables: dict[str, list[str]] = {}
    for key, value in pairs:
        table, _, leaf = key.rpartition(".")
        text = value if not isinstance(toml_value(value), str) or value[:1] == '"' else None
        tables.setdefault(table, []).append(f"{leaf} = {text or json.dumps(value)}")
    lines = list(tables.pop("", []))
    for table, rows in tables.items():
        lines += ["", f"[{table}]", *rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    tomllib.loads(path.read_text(encoding="utf-8"))  # the test's own file must be TOML
    return path


def point_args(query: str, tmp_path: Path) -> list[str]:
    """The ``upsidedown point`` command line of a state (a URL query)."""
    pairs = parse_qsl(query, keep_blank_values=True)
    args = ["point"]
    design = []
    for key, value in pairs:
        if key in POINT_OPTIONS:
            args += [f"{POINT_OPTIONS[key]}={value}"]
        elif key != "pin":
            design.append((key, value))
    if design:
        args += ["--design", str(design_file(design, tmp_path / "state.toml"))]
    return args


def cli_point(capsys, query: str, tmp_path: Path) -> dict:
    """``upsidedown point --json`` for the state ``query``."""
    code, out, err = run_cli(capsys, *point_args(query, tmp_path), "--json")
    assert code == 0, err
    return json.loads(out)


# --------------------------------------------------------------------------- the server


#: Requests to the local server never go through a proxy a machine may have configured.
_LOCAL = urllib.request.build_opener(urllib.request.ProxyHandler({}))


class Server:
    """A running ``upsidedown explore`` and what it printed."""

    def __init__(self, proc: subprocess.Popen, url: str, banner: str, started_s: float):
        self.proc, self.url, self.banner, self.started_s = proc, url, banner, started_s
        self.log: list[str] = []

    def get(self, path: str) -> bytes:
        with _LOCAL.open(self.url + path.lstrip("/"), timeout=30) as response:
            return response.read()

    def stats(self) -> dict:
        return json.loads(self.get("/api/stats"))


def start_server(*args: str, timeout_s: float = 60.0) -> Server:
    """Start ``upsidedown explore --no-browser --port 0 ARGS``; wait until it answers."""
    started = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "upsidedown", "explore", "--no-browser", "--port", "0", *args],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        text=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    lines: list[str] = []
    got_url = threading.Event()

    def drain() -> None:
        for line in proc.stderr:
            lines.append(line)
            if "http://" in line:
                got_url.set()

    drainer = threading.Thread(target=drain, daemon=True)
    drainer.start()
    if not got_url.wait(timeout_s):
        proc.kill()
        proc.wait()
        raise AssertionError(f"the explorer did not start: {''.join(lines)}")
    url = next(line for line in lines if "http://" in line).split()[-1]
    server = Server(proc, url, "".join(lines), 0.0)
    server.log = lines
    server.drainer = drainer
    deadline = time.perf_counter() + timeout_s
    while True:
        try:
            server.get("/")
            break
        except OSError:
            if time.perf_counter() > deadline or proc.poll() is not None:
                proc.kill()
                raise AssertionError(f"the explorer does not answer: {''.join(lines)}") from None
            time.sleep(0.05)
    server.started_s = time.perf_counter() - started
    server.banner = "".join(lines)
    return server


def stop_server(server: Server) -> None:
    server.proc.terminate()
    try:
        server.proc.wait(timeout=20)
    except subprocess.TimeoutExpired:  # pragma: no cover - uvicorn stops on SIGTERM
        server.proc.kill()
        server.proc.wait()
    server.drainer.join(5)
    server.proc.stderr.close()


#: Page script: ``steps`` slider steps on the slider of ``key`` at once, from ``start`` (of its
#: 0-1000 range), 3 apart, as fast as the page takes them.
SLIDER_BURST = """([key, start, steps]) => {
    const s = document.querySelector(`[data-slider="${key}"]`);
    for (let i = 0; i < steps; i++) {
        s.value = String(start + 3 * i);
        s.dispatchEvent(new Event('input', {bubbles: true}));
    }
}"""
