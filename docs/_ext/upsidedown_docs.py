"""Sphinx glue for the upsidedown documentation: generated reference pages and the gallery.

* ``.. generated:: NAME`` inserts the text of :func:`refgen.NAME` (a reference table made from
  the code's own tables).
* The API pages (``_generated/api/*.rst``) are written from each public module's ``__all__``
  when the build starts (only files whose text changed are rewritten).
* ``.. gallery::`` runs a short script per figure and shows it beside its picture: one per
  entry of :data:`upsidedown.figures.FIGURES` (the script is the template below with the
  figure's name, so a figure added to the registry appears here by itself), then every
  ``gallery/*.py`` file (figures outside the registry: the dipole-error map, the route).
* MathJax is served from the build (``_static/mathjax``), so the pages work offline.
"""

from __future__ import annotations

import inspect
import re
import shutil
from pathlib import Path

import execblocks
import refgen
from docutils import nodes
from docutils.parsers.rst import Directive, directives
from sphinx.util import logging
from sphinx.util.nodes import nested_parse_with_titles

logger = logging.getLogger(__name__)

#: Grid points per axis of the gallery's figures: coarse, so that the build stays fast
#: (``upsidedown figures`` uses each figure's finer default).
GALLERY_POINTS = 15

#: The script each registered figure is drawn by (shown as it runs).
FIGURE_SCRIPT = """\
import upsidedown as ud
from upsidedown.figures import FIGURES, draw

spec = FIGURES["{name}"]
data = spec.compute(ud.prototype(), points={points})  # coarse: a quick build
figure = draw(spec, data)
"""


class GeneratedDirective(Directive):
    """The text of one :mod:`refgen` function, parsed as reStructuredText."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        name = self.arguments[0]
        if name not in refgen.__all__:
            raise self.error(f"generated: no refgen function {name!r}")
        text = getattr(refgen, name)()
        node = nodes.container(classes=["generated"])
        self.state.document.settings.record_dependencies.add(refgen.__file__)
        nested_parse_with_titles(self.state, _lines(text, self.state.document.current_source), node)
        return node.children


def _lines(text: str, source: str):
    from docutils.statemachine import StringList

    return StringList(text.splitlines(), source=source)


def gallery_scripts(srcdir: Path) -> list[tuple[str, str, str, str]]:
    """(name, title, caption, script) of every gallery entry, registry first."""
    from upsidedown.figures import FIGURES

    out = [
        (name, spec.title, spec.caption, FIGURE_SCRIPT.format(name=name, points=GALLERY_POINTS))
        for name, spec in FIGURES.items()
    ]
    for path in sorted((srcdir / "gallery").glob("*.py")):
        text = path.read_text(encoding="utf-8")
        doc = inspect.cleandoc(text.split('"""')[1]) if text.startswith('"""') else path.stem
        title, _, caption = doc.partition("\n\n")
        script = text.split('"""', 2)[2].lstrip("\n") if text.startswith('"""') else text
        out.append((path.stem, " ".join(title.split()), " ".join(caption.split()), script))
    return out


class GalleryDirective(Directive):
    """Every figure: its title, caption, the script that draws it and the picture."""

    option_spec = {"only": directives.unchanged}

    def run(self) -> list[nodes.Node]:
        env = self.state.document.settings.env
        only = self.options.get("only")
        entries = gallery_scripts(Path(env.srcdir))
        if only:
            entries = [e for e in entries if e[0] in only.split(",")]
        out: list[nodes.Node] = []
        for name, title, caption, script in entries:
            output, error, images = execblocks.run_python_block(env, script, f"<gallery {name}>")
            if error:
                logger.warning(
                    f"gallery {name}: the script failed:\n{error}",
                    location=(env.docname, self.lineno),
                )
            section = nodes.section(ids=[f"gallery-{name}"], names=[f"gallery-{name}"])
            section += nodes.title(title, title)
            section += nodes.paragraph(caption, caption)
            item = nodes.container(classes=["gallery-item"])
            code = nodes.container(classes=["gallery-code"])
            code += nodes.literal_block(script, script, language="python")
            if output.strip():
                code += nodes.literal_block(output, output, language="none")
            picture = nodes.container(classes=["gallery-picture"])
            for image in images:
                picture += image
            item += [code, picture]
            section += item
            out.append(section)
            self.state.document.note_explicit_target(section)
        return out


#: Docstring sections whose lines are ``name : type`` fields.
FIELD_SECTIONS = {"Parameters", "Other Parameters", "Attributes", "Returns", "Yields", "Raises"}
_ONE_LINE_FIELD = re.compile(r"^(\S[^:]*?) : (.+?) — (.+)$")


def normalise_docstring(lines: list[str]) -> list[str]:
    """The project's one-line fields in numpydoc's own layout, for napoleon.

    ``name : type — description`` becomes ``name : type`` with the description indented
    below it, and a closing ``Returns ...`` sentence inside a field section becomes its own
    ``Result`` section (instead of a malformed field).
    """
    out: list[str] = []
    section = None
    for i, line in enumerate(lines):
        following = lines[i + 1].strip() if i + 1 < len(lines) else ""
        if line.strip() and len(following) >= 3 and set(following) == {"-"}:
            section = line.strip()
        elif section in FIELD_SECTIONS and line[:1].strip():
            field = _ONE_LINE_FIELD.match(line)
            if field:
                out += [f"{field[1]} : {field[2]}", f"    {field[3]}"]
                continue
            if section != "Returns" and re.match(r"Returns? [a-z]", line):
                out += ["", "Result", "------"]
                section = "Result"
        out.append(line)
    return out


def process_docstring(app, what, name, obj, options, lines) -> None:
    """Drop the docstring a constant inherits from its type (``dict``'s, Typer's); normalise
    the rest (:func:`normalise_docstring`)."""
    inherited = inspect.getdoc(type(obj)) or ""
    if what in ("data", "attribute") and "\n".join(lines).strip() == inherited.strip():
        lines[:] = []
        return
    lines[:] = normalise_docstring(lines)


def write_api_pages(app) -> None:
    """``_generated/api/NAME.rst`` for every public subpackage and module; stale ones go."""
    folder = Path(app.srcdir) / "_generated" / "api"
    folder.mkdir(parents=True, exist_ok=True)
    wanted = {}
    for top in refgen.api_pages():
        wanted[f"{top}.rst"] = refgen.api_page(top)
    for path in folder.glob("*.rst"):
        if path.name not in wanted:
            path.unlink()
    for filename, text in wanted.items():
        path = folder / filename
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")


def copy_mathjax(app, exception) -> None:
    """MathJax (CHTML with every TeX extension: the notes use ``\\boldsymbol``) and its fonts,
    from the ``sphinx-mathjax-offline`` wheel."""
    if exception is not None or app.builder.format != "html":
        return
    import importlib.util

    spec = importlib.util.find_spec("sphinx-mathjax-offline")
    source = Path(spec.origin).parent / "static" / "mathjax"
    target = Path(app.outdir) / "_static" / "mathjax"
    target.mkdir(parents=True, exist_ok=True)
    shutil.copy2(source / "tex-chtml-full.js", target / "tex-chtml-full.js")
    fonts = Path("output") / "chtml" / "fonts" / "woff-v2"
    shutil.copytree(source / fonts, target / fonts, dirs_exist_ok=True)


def setup(app):
    app.setup_extension("execblocks")
    app.add_directive("generated", GeneratedDirective)
    app.add_directive("gallery", GalleryDirective)
    app.connect("builder-inited", write_api_pages)
    app.connect("autodoc-process-docstring", process_docstring, priority=400)
    app.connect("build-finished", copy_mathjax)
    app.config.mathjax_path = "mathjax/tex-chtml-full.js"
    return {"version": "1", "parallel_read_safe": False, "parallel_write_safe": True}
