"""``upsidedown explore``: its options, its messages, and the real server it starts."""

from __future__ import annotations

import json
import socket
import sys
from pathlib import Path

import pytest
from explore_support import run_cli, start_server, stop_server


def test_without_the_extra_it_names_the_extra(capsys, monkeypatch):
    for name in ("uvicorn", "starlette"):
        monkeypatch.setitem(sys.modules, name, None)  # as if not installed
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name in ("uvicorn", "starlette") else real(name, *a),
    )
    code, _, err = run_cli(capsys, "explore", "--no-browser")
    assert code == 2
    assert "pip install 'upsidedown[explore]'" in err
    assert "'starlette', 'uvicorn'" in err
    assert "Traceback" not in err


def test_bad_options(capsys, tmp_path):
    code, _, err = run_cli(capsys, "explore", "--port", "70000", "--no-browser")
    assert code == 2 and "--port" in err
    code, _, err = run_cli(capsys, "explore", "--host", "no-such-host.invalid", "--no-browser")
    assert code == 2 and "--host no-such-host.invalid" in err
    bad = tmp_path / "bad.toml"
    bad.write_text("[master]\nmass_kg = -1\n")
    code, _, err = run_cli(capsys, "explore", "--design", str(bad), "--no-browser")
    assert code == 2 and "master.mass_kg = -1: expected a number > 0.0 (kg)" in err


def test_a_port_in_use_is_refused(capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        code, _, err = run_cli(capsys, "explore", "--port", str(port), "--no-browser")
    assert code == 2
    assert f"--port {port}: already in use" in err


def test_help_names_the_extra_and_the_defaults(capsys):
    code, out, _ = run_cli(capsys, "explore", "--help")
    assert code == 0
    for text in ("--host", "127.0.0.1", "--port", "8050", "--no-browser", "upsidedown[explore]"):
        assert text in out


@pytest.fixture(scope="module")
def design_server(tmp_path_factory):
    pytest.importorskip("uvicorn", reason="the explorer needs the explore extra")
    path = tmp_path_factory.mktemp("d") / "my-robot.toml"
    path.write_text('name = "my robot"\n[master]\nmass_kg = 0.3\n')
    server = start_server("--design", str(path))
    yield server
    stop_server(server)


def test_serves_this_machine_only_and_says_so(design_server):
    assert design_server.url.startswith("http://127.0.0.1:")
    assert "serving this machine only (127.0.0.1)" in design_server.banner
    assert "--host 0.0.0.0 serves the network" in design_server.banner
    port = int(design_server.url.rsplit(":", 1)[1].strip("/"))
    # the listening socket, as the kernel lists it: bound to 127.0.0.1, not to every address
    table = Path("/proc/net/tcp")
    if not table.exists():
        pytest.skip("no /proc/net/tcp to see where the server listens")
    listening = [
        line.split()[1]
        for line in table.read_text().splitlines()[1:]
        if line.split()[3] == "0A" and int(line.split()[1].split(":")[1], 16) == port
    ]
    assert listening == [f"0100007F:{port:04X}"]


def test_starts_with_the_design_file(design_server):
    controls = json.loads(design_server.get("/api/controls"))
    assert controls["start"] == "name=my+robot&master.mass_kg=0.3"
    point = json.loads(design_server.get("/api/point?" + controls["start"]))
    assert point["design_query"] == controls["start"]


def test_start_up_time(design_server):
    """From the command to the first page, measured (docs/howto/explorer.md gives the number)."""
    assert design_server.started_s < 30
    print(f"explorer answered {design_server.started_s:.2f} s after the command")


def test_another_host_is_announced(capsys):
    pytest.importorskip("uvicorn", reason="the explorer needs the explore extra")
    server = start_server("--host", "0.0.0.0")
    try:
        assert "anyone who can reach this machine" in server.banner
        assert json.loads(server.get("/api/controls"))["start"] == ""
    finally:
        stop_server(server)


def test_the_guide_says_what_the_explorer_does():
    from explore_support import ROOT

    from upsidedown.cli.explore import DEFAULT_PORT
    from upsidedown.explore.server import Explorer

    section = (ROOT / "docs" / "howto" / "explorer.md").read_text(encoding="utf-8")
    assert f"http://127.0.0.1:{DEFAULT_PORT}" in section
    assert "pip install 'upsidedown[explore]'" in section and "exits 2" in section
    assert "runs at most two at once" in section and Explorer().workers == 2
    assert "`--port 0` takes any free port" in section
    assert '`data-quantity="traction_margin"`' in section


def test_ctrl_c_stops_it_cleanly():
    pytest.importorskip("uvicorn", reason="the explorer needs the explore extra")
    import signal

    server = start_server()
    server.proc.send_signal(signal.SIGINT)
    assert server.proc.wait(timeout=20) == 130
    server.drainer.join(5)
    server.proc.stderr.close()
    assert "Traceback" not in "".join(server.log)
