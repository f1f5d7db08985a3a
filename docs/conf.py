"""Sphinx configuration of the upsidedown documentation.

Build (offline, warnings are errors), from the repository root::

    pip install -e ".[docs]" && sphinx-build -W --keep-going -b html docs docs/_build/html

Why Sphinx (and not MkDocs): ``docs/about-these-docs.md``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import upsidedown

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

project = "upsidedown"
author = "the upsidedown authors"
copyright = "the upsidedown authors, MIT licence"  # noqa: A001 - Sphinx's name
release = upsidedown.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "upsidedown_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_work", "_ext", "gallery/*.py", "**/.ipynb_checkpoints"]
templates_path: list[str] = []
nitpicky = False
smartquotes = False  # "--force" stays two hyphens, as typed

# Markdown: the model notes (docs/model.md) are read as they are, with $...$ and $$...$$ math.
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_dmath_double_inline = True
myst_heading_anchors = 3

# The API reference: the numpydoc-style docstrings through napoleon.
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_format = "short"
autodoc_default_options = {"undoc-members": False}
autodoc_mock_imports: list[str] = []
autosummary_generate = False
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_rtype = False
napoleon_use_ivar = True  # attributes as fields: dataclass fields are documented once
napoleon_attr_annotations = True
napoleon_custom_sections = ["Result"]
# The types of docstring fields become links word by word; a short word that names several
# attributes ("n", "path") would warn of an ambiguous link on every build.
suppress_warnings = ["ref.python"]

# HTML: the PyData theme, every asset from the build itself (no CDN, works offline).
html_theme = "pydata_sphinx_theme"
html_title = f"upsidedown {release}"
html_static_path = ["_static"]
html_css_files = ["upsidedown.css"]
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 6,
    # the gallery uses the right-hand column for its pictures
    "secondary_sidebar_items": {"**": ["page-toc"], "gallery/index": []},
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_show_sourcelink = False
html_last_updated_fmt = None
