"""Executed blocks: shell commands and Python code run at build time, their real output shown.

Two directives, usable in Markdown (MyST) and reStructuredText pages:

``command``
    One shell command (``\\`` continues a line), run with ``bash`` in the page's working
    folder. Shown as a console block (``$ command`` and everything it printed, stdout and
    stderr interleaved as in a terminal). Options: ``:returncode:`` (expected exit status,
    default 0), ``:expect:`` (a regular expression the output must contain, whitespace
    folded), ``:image:`` (a PNG the command wrote, shown below the output), ``:max-lines:``
    (show at most that many lines of output; the rest is named, not hidden),
    ``:hide-output:``.

``python``
    Python code run in the page's namespace (one per page, in page order, like a notebook)
    with the working folder as current directory. Shown with what it printed and the value
    of a last bare expression; every Matplotlib figure it leaves open is shown and closed.
    Options: ``:expect:``, ``:hide-code:``, ``:hide-output:``.

Every page has its own working folder, ``<build>/_work/<page>``, emptied when the page is
read, so the blocks of a page see only each other's files, in order. A block that fails (an
unexpected exit status, an exception, an ``:expect:`` not met) is a build warning, so
``sphinx-build -W`` fails: the pages are tests of what they show.
"""

from __future__ import annotations

import ast
import contextlib
import io
import os
import re
import shutil
import subprocess
import sys
import time
import traceback
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive, directives
from sphinx.util import logging

logger = logging.getLogger(__name__)

#: Terminal width the commands see (Rich tables wrap to it).
COLUMNS = 88
#: Longest a block may run, s.
TIMEOUT_S = 900
#: Generated images, below the source folder (Sphinx copies images from there).
IMAGE_DIR = "_generated/exec"

_sessions: dict[str, dict] = {}


def _session(env) -> dict:
    """The page's namespace and working folder, made fresh when the page is read."""
    docname = env.docname
    if docname not in _sessions:
        work = Path(env.app.outdir).parent / "_work" / docname
        shutil.rmtree(work, ignore_errors=True)
        work.mkdir(parents=True)
        images = Path(env.srcdir) / IMAGE_DIR / docname
        shutil.rmtree(images, ignore_errors=True)
        images.mkdir(parents=True)
        _sessions[docname] = {
            "work": work,
            "images": images,
            "namespace": {"__name__": "__main__"},
            "count": 0,
            "seconds": 0.0,
        }
    return _sessions[docname]


def _forget(app, docname, source) -> None:
    _sessions.pop(docname, None)


def _report(app, env) -> None:
    """Log how long each page's blocks took (the build's time is mostly theirs)."""
    for docname, session in sorted(_sessions.items()):
        if session["count"]:
            logger.info(
                f"execblocks: {docname}: {session['count']} blocks, {session['seconds']:.1f} s"
            )


def _folded(text: str) -> str:
    return " ".join(text.split())


def _image_node(env, session: dict, source: Path) -> nodes.image:
    """Copy ``source`` below the source folder and return an image node for it."""
    target = session["images"] / f"{len(list(session['images'].iterdir())):02d}-{source.name}"
    shutil.copyfile(source, target)
    uri = "/" + target.relative_to(env.srcdir).as_posix()
    return nodes.image(uri=uri, alt=source.name, classes=["exec-image"])


def command_environment() -> dict[str, str]:
    """What the commands run with: this Python's scripts first on PATH, a fixed width, no
    colour, Matplotlib without a display."""
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.update(COLUMNS=str(COLUMNS), LINES="50", NO_COLOR="1", TERM="dumb", MPLBACKEND="Agg")
    env.pop("FORCE_COLOR", None)
    return env


class _Executed(Directive):
    has_content = True
    final_argument_whitespace = True
    optional_arguments = 1

    def fail(self, message: str) -> None:
        logger.warning(message, location=(self.state.document.settings.env.docname, self.lineno))

    def check_expect(self, output: str) -> None:
        pattern = self.options.get("expect")
        if pattern and not re.search(pattern, _folded(output)):
            self.fail(f"{self.name}: the output does not contain {pattern!r}:\n{output[-3000:]}")


class CommandDirective(_Executed):
    """A shell command run at build time; its output shown as in a terminal."""

    option_spec = {
        "returncode": int,
        "expect": directives.unchanged,
        "image": directives.unchanged,
        "max-lines": directives.positive_int,
        "hide-output": directives.flag,
    }

    def run(self) -> list[nodes.Node]:
        env = self.state.document.settings.env
        session = _session(env)
        text = "\n".join(self.content).strip() or (self.arguments[0] if self.arguments else "")
        start = time.perf_counter()
        try:
            done = subprocess.run(
                ["bash", "-c", text],
                cwd=session["work"],
                env=command_environment(),
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                text=True,
                timeout=TIMEOUT_S,
            )
            output, status = done.stdout, done.returncode
        except subprocess.TimeoutExpired as err:
            partial = err.stdout or ""
            output = partial.decode() if isinstance(partial, bytes) else partial
            status = None
        session["count"] += 1
        session["seconds"] += time.perf_counter() - start
        expected = self.options.get("returncode", 0)
        if status != expected:
            self.fail(f"command {text!r} exited {status}, expected {expected}:\n{output[-3000:]}")
        self.check_expect(output)
        shown = output.rstrip("\n")
        limit = self.options.get("max-lines")
        lines = shown.splitlines()
        if limit and len(lines) > limit:
            shown = "\n".join(lines[:limit]) + f"\n[... {len(lines) - limit} more lines]"
        prompt = "\n".join(
            ("$ " if i == 0 else "  ") + line for i, line in enumerate(text.splitlines())
        )
        body = prompt if "hide-output" in self.options or not shown else f"{prompt}\n{shown}"
        block = nodes.literal_block(body, body, language="text", classes=["exec-command"])
        out: list[nodes.Node] = [block]
        if status:
            out.append(
                nodes.paragraph(
                    "", "", nodes.Text(f"exit status {status}"), classes=["exec-status"]
                )
            )
        if "image" in self.options:
            path = session["work"] / self.options["image"]
            if path.is_file():
                out.append(_image_node(env, session, path))
            else:
                self.fail(f"command {text!r} wrote no {self.options['image']}")
        return out


def _run_python(code: str, namespace: dict, cwd: Path, filename: str) -> tuple[str, str | None]:
    """Run ``code`` in ``namespace`` from ``cwd``: (what it printed, the error or None).

    A last bare expression is shown as in a notebook (its ``repr``, unless None or a
    Matplotlib object, which shows as the figure).
    """
    tree = ast.parse(code, filename)
    last = None
    if tree.body and isinstance(tree.body[-1], ast.Expr):
        last = ast.Expression(tree.body.pop().value)
    buffer = io.StringIO()
    here = os.getcwd()
    error = None
    try:
        os.chdir(cwd)
        with contextlib.redirect_stdout(buffer), contextlib.redirect_stderr(buffer):
            exec(compile(tree, filename, "exec"), namespace)  # noqa: S102 - our own pages
            if last is not None:
                value = eval(compile(last, filename, "eval"), namespace)  # noqa: S307
                if value is not None and not type(value).__module__.startswith("matplotlib"):
                    print(repr(value))  # a figure or axes is shown as the picture below
    except Exception:  # noqa: BLE001 - shown as a build warning with its traceback
        error = traceback.format_exc()
    finally:
        os.chdir(here)
    return buffer.getvalue(), error


def open_figures() -> list:
    """The Matplotlib figures open now (none when pyplot was never imported)."""
    if "matplotlib.pyplot" not in sys.modules:
        return []
    plt = sys.modules["matplotlib.pyplot"]
    return [plt.figure(n) for n in plt.get_fignums()]


def figure_nodes(env, session: dict, stem: str) -> list[nodes.Node]:
    """Save every open figure as PNG below the source folder, close it, and return images."""
    out: list[nodes.Node] = []
    for i, fig in enumerate(open_figures()):
        path = session["work"] / f"{stem}-{i}.png"
        fig.savefig(path, dpi=110, bbox_inches="tight")
        sys.modules["matplotlib.pyplot"].close(fig)
        out.append(_image_node(env, session, path))
    return out


def run_python_block(env, code: str, filename: str) -> tuple[str, str | None, list[nodes.Node]]:
    """Run ``code`` in the page's session: (output, error or None, figure image nodes)."""
    import matplotlib

    matplotlib.use("Agg")
    session = _session(env)
    for fig in open_figures():
        sys.modules["matplotlib.pyplot"].close(fig)
    start = time.perf_counter()
    output, error = _run_python(code, session["namespace"], session["work"], filename)
    session["count"] += 1
    session["seconds"] += time.perf_counter() - start
    images = figure_nodes(env, session, f"figure-{session['count']:02d}")
    return output, error, images


class PythonDirective(_Executed):
    """Python code run at build time in the page's namespace; its output shown."""

    option_spec = {
        "expect": directives.unchanged,
        "hide-code": directives.flag,
        "hide-output": directives.flag,
    }

    def run(self) -> list[nodes.Node]:
        env = self.state.document.settings.env
        code = "\n".join(self.content)
        filename = f"<{env.docname}:{self.lineno}>"
        output, error, images = run_python_block(env, code, filename)
        if error:
            self.fail(f"python block failed:\n{code}\n{error}")
        self.check_expect(output)
        out: list[nodes.Node] = []
        if "hide-code" not in self.options:
            out.append(nodes.literal_block(code, code, language="python", classes=["exec-code"]))
        if output.strip() and "hide-output" not in self.options:
            text = output.rstrip("\n")
            out.append(nodes.literal_block(text, text, language="none", classes=["exec-output"]))
        return out + images


def setup(app):
    app.add_directive("command", CommandDirective)
    app.add_directive("python", PythonDirective)
    app.connect("source-read", _forget)
    app.connect("env-updated", _report)
    return {"version": "1", "parallel_read_safe": False, "parallel_write_safe": True}
