"""The project's model notes, docs/model.md: present, complete, and cited correctly.

Code, report and README cite a section of the notes as ``docs/model.md, "<heading>"``. These
tests fail when a heading is renamed, removed or reordered, when an equation of the paper
(Eq. 1-21) is not written out, when a failure mode of :class:`upsidedown.conditions.Failure` is not
explained, and when a citation anywhere under src/ or in README.md names no heading.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from upsidedown.conditions import Failure

ROOT = Path(__file__).resolve().parents[2]
NOTES = ROOT / "docs" / "model.md"

#: The sections, in order. Other code cites them by these exact words.
HEADINGS = [
    "The system and its phases",
    "Frames and signs",
    "Heading and the lateral direction (three-dimensional model)",
    "Magnetic model (Eq. 1–3)",
    "Slave on a flat or ramped sheet (Eq. 4–10)",
    "Master balance (Eq. 11–13)",
    "Cylindrical sheet (Eq. 14–18)",
    "Parking and engaging (Section 3.4)",
    "Traction margin and operating conditions (Eq. 19–20)",
    "Impossible geometry",
    "Failure names",
    "Finite magnets",
    "Routes",
    "Experiments (Eq. 21)",
    "Departures from the printed paper",
    "Assumptions of the prototype",
    "Numerical method",
]

#: ``docs/model.md, "<heading>"``; the heading may wrap over lines (docstrings, comments).
CITATION = re.compile(r'docs/model\.md,\s*"([^"]*)"')


def notes_text() -> str:
    return NOTES.read_text(encoding="utf-8")


def sections(text: str) -> dict[str, str]:
    """Body of every ``## `` section by heading (the text up to the next ``## `` heading)."""
    parts = re.split(r"^## (.+?)[ \t]*$", text, flags=re.MULTILINE)
    return dict(zip(parts[1::2], parts[2::2], strict=True))


def cited_headings(text: str) -> list[str]:
    """Headings cited as ``docs/model.md, "<heading>"`` in ``text``, whitespace normalised
    (a citation wrapped onto a comment line loses the line's ``#``)."""
    out = []
    for match in CITATION.finditer(text):
        heading = re.sub(r"\s*\n\s*(?:#\s*)?", " ", match.group(1))
        out.append(re.sub(r"\s+", " ", heading).strip())
    return out


def test_notes_exist():
    assert NOTES.is_file(), f"{NOTES} is missing"
    assert notes_text().startswith("# ")


def test_headings_exactly_and_in_order():
    found = re.findall(r"^## (.+?)[ \t]*$", notes_text(), flags=re.MULTILINE)
    assert found == HEADINGS


@pytest.mark.parametrize("heading", HEADINGS)
def test_no_section_is_empty(heading):
    body = sections(notes_text())[heading]
    assert len(re.sub(r"\s+", " ", body).strip()) > 200, f"section {heading!r} is (nearly) empty"


def test_three_dimensional_conventions_lead_to_the_model():
    body = sections(notes_text())["Frames and signs"]
    sub = body.split("### Conventions for the three-dimensional model", 1)
    assert len(sub) == 2, "the 3-D conventions subsection is missing from 'Frames and signs'"
    assert "not yet implemented" not in sub[1].lower()
    assert "Heading and the lateral direction (three-dimensional model)" in sub[1].replace(
        "\n", " "
    )
    assert r"-\cos\vartheta\cos\psi" in sub[1] and r"-\cos\vartheta\sin\psi" in sub[1]


@pytest.mark.parametrize("number", range(1, 22))
def test_every_equation_is_written_out_with_its_number(number):
    """Each of the paper's Eq. 1-21 appears as a numbered display equation (``\\tag{n}``)."""
    assert len(re.findall(rf"\\tag\{{{number}\}}", notes_text())) == 1


@pytest.mark.parametrize("member", list(Failure), ids=lambda f: f.name)
def test_every_failure_is_explained_under_failure_names(member):
    body = sections(notes_text())["Failure names"]
    assert f"`{member.name.lower()}` ({int(member)})" in body


def _citing_files() -> list[Path]:
    files = sorted((ROOT / "src").rglob("*.py"))
    return [*files, ROOT / "README.md", NOTES]


def test_every_citation_names_a_heading():
    bad = []
    for path in _citing_files():
        for heading in cited_headings(path.read_text(encoding="utf-8")):
            if heading not in HEADINGS:
                bad.append(f"{path.relative_to(ROOT)}: {heading!r}")
    assert not bad, "citations of docs/model.md naming no heading:\n" + "\n".join(bad)


def test_citation_parser_reads_wrapped_and_commented_citations():
    """The citation check itself: one line, a docstring wrapped over lines, a wrapped comment."""
    text = (
        'See docs/model.md, "Finite magnets".\n'
        '    (docs/model.md, "Traction margin and operating\n'
        '    conditions (Eq. 19–20)")\n'
        '# docs/model.md, "Slave on a flat or\n'
        '#   ramped sheet (Eq. 4–10)"\n'
        'docs/model.md, "Frames and Signs"\n'
    )
    assert cited_headings(text) == [
        "Finite magnets",
        "Traction margin and operating conditions (Eq. 19–20)",
        "Slave on a flat or ramped sheet (Eq. 4–10)",
        "Frames and Signs",
    ]
    assert "Frames and Signs" not in HEADINGS  # a misspelt heading is caught
