"""``figures.style.render_figure``: its one-draw PNG (layout run once, RGB, fast zlib level)
has exactly the pixels of Matplotlib's own ``savefig`` (which draws the figure twice: once for
the layout, once for the pixels), and the SVG after it is Matplotlib's SVG, byte for byte."""

from __future__ import annotations

import io
import re

import matplotlib
import numpy as np
import pytest
from PIL import Image

from upsidedown import prototype
from upsidedown.figures import FIGURES, draw
from upsidedown.figures.style import PNG_DPI, new_figure, render_figure, styled

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

#: A line plot with a legend (fig5), response surfaces with colourbars and legends below
#: (fig14a; fig11: three panels), so that the constrained layout has work to do.
NAMES = ["fig5", "fig14a", "fig11"]


@pytest.fixture(scope="module")
def datasets():
    robot = prototype()
    return {n: FIGURES[n].compute(robot, points=12, magnet_model="dipole") for n in NAMES}


@styled
def matplotlib_saved(fig, fmt: str) -> bytes:
    """``fig`` saved by Matplotlib itself (in the house style), as the figures were saved
    before ``render_figure`` drew them once."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format=fmt, dpi=PNG_DPI)
    return buffer.getvalue()


def pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


def without_date(svg: bytes) -> bytes:
    return re.sub(rb"<dc:date>.*?</dc:date>", b"", svg)


@pytest.mark.parametrize("name", NAMES)
def test_png_and_svg_are_matplotlibs(name, datasets):
    with matplotlib.rc_context({"svg.hashsalt": "fixed ids"}):  # SVG ids are random otherwise
        ours = render_figure(draw(FIGURES[name], datasets[name]))
        fig = draw(FIGURES[name], datasets[name])
        png, svg = matplotlib_saved(fig, "png"), matplotlib_saved(fig, "svg")
        plt.close(fig)
    assert np.array_equal(pixels(ours["png"]), pixels(png))
    image = Image.open(io.BytesIO(ours["png"]))
    assert image.mode == "RGB"  # opaque: no alpha channel
    assert image.size == Image.open(io.BytesIO(png)).size
    assert round(image.info["dpi"][0]) == PNG_DPI
    assert without_date(ours["svg"]) == without_date(svg)


def test_transparent_pixels_keep_their_alpha():
    def transparent():
        fig, ax = new_figure(width=2.0, height=1.5)
        fig.patch.set_alpha(0.0)
        ax.plot([0, 1], [0, 1], label="a line")
        ax.legend()
        return fig

    ours = render_figure(transparent(), ("png",))
    fig = transparent()
    theirs = matplotlib_saved(fig, "png")
    plt.close(fig)
    assert Image.open(io.BytesIO(ours["png"])).mode == "RGBA"
    assert np.array_equal(pixels(ours["png"]), pixels(theirs))
    assert pixels(ours["png"])[0, 0, 3] == 0  # the corner is see-through


def test_a_figure_without_layout_engine_renders_the_same():
    def plain():
        fig = plt.figure(figsize=(2.0, 1.5))
        fig.add_subplot().plot([0, 1], [1, 0])
        return fig

    ours = render_figure(plain(), ("png",))
    fig = plain()
    theirs = matplotlib_saved(fig, "png")
    plt.close(fig)
    assert np.array_equal(pixels(ours["png"]), pixels(theirs))


def test_a_tight_bounding_box_asked_for_in_the_rc_is_honoured():
    def legend_outside():
        fig, ax = new_figure(width=4.0, height=3.0)
        ax.plot([0, 1], [0, 1], label="a line")
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0))
        return fig

    with matplotlib.rc_context({"savefig.bbox": "tight"}):  # the PNG is cropped to its content
        ours = render_figure(legend_outside(), ("png",))
        fig = legend_outside()
        theirs = matplotlib_saved(fig, "png")
        plt.close(fig)
    assert np.array_equal(pixels(ours["png"]), pixels(theirs))
