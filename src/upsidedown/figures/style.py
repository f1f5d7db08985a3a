"""Shared drawing helpers for the paper's figures: one look, failure regions, saving.

Matplotlib is imported inside the functions (``import upsidedown`` stays light) with the Agg
backend, so figures render without a display (a session that already imported pyplot keeps
its own backend).

Conventions, the same on every figure:

- margins (``T_mu``) use a diverging map centred on 0 (``RdBu``, fixed range -1..1, values
  below -1 drawn in the darkest red), forces a perceptually uniform map (``viridis``);
- the zero line of a margin or a contact force is drawn in black and named in the legend;
- points where the model gives no value (no slave equilibrium, a lifted wheel) are hatched grey
  and the legend names the failure; values that are defined but fail (``T_mu <= 0``, a negative
  contact force) are cross-hatched over their colour, and points where the design fails for
  another reason (a lifted slave, wheel slip on a force panel) are dotted and named.
"""

from __future__ import annotations

import functools
import io
import sys
from pathlib import Path

import numpy as np

from ..conditions import Failure
from ..io import atomic_write

__all__ = [
    "MARGIN_CMAP",
    "MARGIN_FLOOR",
    "FORCE_CMAP",
    "new_figure",
    "styled",
    "surface_panel",
    "FIGURE_FORMATS",
    "PNG_DPI",
    "check_formats",
    "save_figure",
    "save_data",
    "render_figure",
    "render_data",
    "write_rendered",
    "failure_label",
    "model_label",
]

MARGIN_CMAP = "RdBu"
#: Traction margins are drawn clipped at this value (one deep slip must not squash the rest).
MARGIN_FLOOR = -1.0
FORCE_CMAP = "viridis"
UNDEFINED_COLOR = "#b0b0b0"
_HATCHES = ["//", "\\\\", "||", "--"]
_OTHER_HATCHES = ["..", "oo", "++", "**"]

#: Short words for the legend of an undefined region, by failure flag.
_SHORT = {
    Failure.NO_SLAVE_EQUILIBRIUM: "no slave equilibrium (slave left behind)",
    Failure.SLAVE_WHEEL_LIFTED: "slave wheel lifts off",
    Failure.SLAVE_SKID_LIFTED: "slave skid lifts off",
    Failure.MASTER_WHEEL_LIFTED: "master wheel lifts off (no traction)",
    Failure.MASTER_SKID_LIFTED: "master skid lifts off",
    Failure.WHEEL_SLIP: "wheel slips",
    Failure.MOTOR_TORQUE: "motor torque exceeded",
    Failure.CANNOT_DRIVE_AWAY: "cannot drive away",
    Failure.SLAVE_NOT_PULLED: "slave not pulled",
    Failure.NOT_CONVERGED: "solver did not converge",
    Failure.MAGNETS_TOUCH: "magnets touch",
    Failure.WHEEL_SIDE_SLIP: "wheels slip sideways",
    Failure.SLAVE_SIDE_SLIP: "slave slips sideways",
    Failure.MASTER_TIPS_SIDEWAYS: "master tips sideways",
    Failure.SLAVE_TIPS_SIDEWAYS: "slave tips sideways",
    Failure.SLAVE_YAW_UNSTABLE: "slave turns away (yaw unstable)",
    Failure.SHEETS_MEET: "the sheet's faces meet",
    Failure.MAGNET_IN_SHEET: "a magnet in the sheet",
}


def model_label(magnet_model: str) -> str:
    """``"model (point-dipole)"`` or ``"model (finite magnets)"`` for titles."""
    return "model (point-dipole)" if magnet_model == "dipole" else "model (finite magnets)"


def failure_label(flag: int) -> str:
    """Short legend words for the most fundamental failure in ``flag``."""
    for f in Failure:
        if int(flag) & f:
            return _SHORT[f]
    return "undefined"


def _pyplot():
    import matplotlib  # noqa: PLC0415 - plotting is optional and at the edge

    # Agg unless the caller already chose a backend by importing pyplot (e.g. a notebook)
    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    return plt


def new_figure(ncols: int = 1, nrows: int = 1, width: float = 6.4, height: float = 4.8):
    """A figure and its axes (a list when there are several), with readable fonts."""
    plt = _pyplot()
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(width, height), squeeze=False, layout="constrained"
    )
    axes = list(axes.ravel())
    return fig, axes if len(axes) > 1 else axes[0]


_RC = {
    "font.size": 11,
    "axes.titlesize": 11,
    "axes.labelsize": 11,
    "legend.fontsize": 9,
    "xtick.labelsize": 10,
    "ytick.labelsize": 10,
    "hatch.linewidth": 0.8,
    "svg.fonttype": "none",
}


def styled(func):
    """Run a drawing function inside the house style (fonts, hatch width, SVG text)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        plt = _pyplot()
        with plt.rc_context(_RC):
            return func(*args, **kwargs)

    return wrapper


def _mask_region(ax, x, y, mask, *, face, hatch, zorder=3):
    """Hatch the cells where ``mask`` is true (a contourf of the 0/1 mask)."""
    if not np.any(mask):
        return False
    ax.contourf(
        x,
        y,
        mask.astype(float),
        levels=[0.5, 1.5],
        colors=[face] if face != "none" else "none",
        hatches=[hatch],
        zorder=zorder,
        extend="neither",
    )
    return True


def surface_panel(
    ax,
    x: np.ndarray,
    y: np.ndarray,
    z: np.ndarray,
    flags: np.ndarray,
    *,
    kind: str,
    xlabel: str,
    ylabel: str,
    zlabel: str,
    title: str,
    legend: bool = True,
    own_flags: int | None = None,
):
    """Filled-contour response surface with its zero line and failure regions.

    Parameters
    ----------
    ax : matplotlib Axes
    x, y : arrays (nx,), (ny,) — coordinates in display units (already scaled).
    z : array (ny, nx) — the quantity (NaN where undefined).
    flags : array (ny, nx) of int — :class:`~upsidedown.conditions.Failure` bits.
    kind : ``"margin"`` (diverging, fixed -1..1, ``T_mu <= 0`` hatched as slip) or
        ``"force"`` (viridis, negative values hatched as contact lost).
    xlabel, ylabel, zlabel, title : str — labels with units.
    legend : bool — draw the legend below the axes.
    own_flags : int — the failure this panel's zero line shows (default: ``WHEEL_SLIP`` for a
        margin, the master's lifted contacts for a force); points failing for any other
        reason are hatched over their colour and named ("fails: ...").

    Returns the list of legend handles (so a caller can merge them).
    """
    from matplotlib.colors import TwoSlopeNorm  # noqa: PLC0415
    from matplotlib.lines import Line2D  # noqa: PLC0415
    from matplotlib.patches import Patch  # noqa: PLC0415

    if kind not in ("margin", "force"):
        raise ValueError(f"kind must be 'margin' or 'force', got {kind!r}")
    z = np.asarray(z, dtype=float)
    flags = np.asarray(flags, dtype=np.int64)
    if own_flags is None:
        own_flags = (
            Failure.WHEEL_SLIP
            if kind == "margin"
            else Failure.MASTER_WHEEL_LIFTED | Failure.MASTER_SKID_LIFTED
        )
    finite = np.isfinite(z)
    handles = []
    fig = ax.figure
    if np.any(finite):
        if kind == "margin":
            levels = np.linspace(MARGIN_FLOOR, 1.0, 21)
            cs = ax.contourf(
                x,
                y,
                np.clip(z, MARGIN_FLOOR, 1.0),
                levels=levels,
                cmap=MARGIN_CMAP,
                norm=TwoSlopeNorm(vmin=MARGIN_FLOOR, vcenter=0.0, vmax=1.0),
            )
            cbar = fig.colorbar(cs, ax=ax, ticks=np.linspace(MARGIN_FLOOR, 1, 9))
            cbar.set_label(zlabel + f" (clipped at {MARGIN_FLOOR:g})")
        else:
            from matplotlib.ticker import MaxNLocator  # noqa: PLC0415

            lo, hi = float(np.nanmin(z)), float(np.nanmax(z))
            if hi - lo < 1e-12:
                hi = lo + 1e-9
            levels = MaxNLocator(nbins=20).tick_values(lo, hi)
            cs = ax.contourf(x, y, z, levels=levels, cmap=FORCE_CMAP)
            cbar = fig.colorbar(cs, ax=ax)
            cbar.set_label(zlabel)
        bad = finite & (z <= 0)
        if np.any(bad) and np.any(finite & (z > 0)):
            ax.contour(x, y, np.where(finite, z, np.nan), levels=[0.0], colors="k", linewidths=2)
            words = "T_μ = 0: slip limit" if kind == "margin" else "contact force = 0"
            handles.append(Line2D([], [], color="k", lw=2, label=words))
        if _mask_region(ax, x, y, bad, face="none", hatch="xx"):
            words = "wheel slips (T_μ ≤ 0)" if kind == "margin" else "contact lost (force ≤ 0)"
            handles.append(Patch(facecolor="white", edgecolor="k", hatch="xx", label=words))
    # most fundamental failure of each point
    primary = np.zeros_like(flags)
    for f in reversed(list(Failure)):
        primary = np.where(flags & int(f), int(f), primary)
    # defined points failing for a reason this panel's own zero line does not show
    other_flags = flags & ~int(own_flags)
    other_primary = np.zeros_like(flags)
    for f in reversed(list(Failure)):
        other_primary = np.where(other_flags & int(f), int(f), other_primary)
    # (not over the panel's own failing region, already hatched: one hatch per place)
    other = finite & (other_flags != 0) & ~(finite & (z <= 0))
    for i, flag in enumerate(sorted({int(v) for v in np.unique(other_primary[other])})):
        hatch = _OTHER_HATCHES[i % len(_OTHER_HATCHES)]
        _mask_region(ax, x, y, other & (other_primary == flag), face="none", hatch=hatch)
        handles.append(
            Patch(
                facecolor="white", edgecolor="k", hatch=hatch, label="fails: " + failure_label(flag)
            )
        )
    undefined = ~finite
    if np.any(undefined):
        # one hatch per most-fundamental failure among the undefined points
        kinds = sorted({int(v) for v in np.unique(primary[undefined])})
        for i, flag in enumerate(kinds):
            hatch = _HATCHES[i % len(_HATCHES)]
            region = undefined & (primary == flag)
            _mask_region(ax, x, y, region, face=UNDEFINED_COLOR, hatch=hatch)
            label = "undefined: " + (failure_label(flag) if flag else "no value")
            handles.append(
                Patch(facecolor=UNDEFINED_COLOR, edgecolor="k", hatch=hatch, label=label)
            )
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.set_xlim(float(np.min(x)), float(np.max(x)))
    ax.set_ylim(float(np.min(y)), float(np.max(y)))
    if legend and handles:
        ax.legend(
            handles=handles,
            loc="upper center",
            bbox_to_anchor=(0.5, -0.16),
            ncol=min(2, len(handles)),
            frameon=False,
        )
    return handles


#: The formats a figure can be rendered in: PNG (150 dpi; what the report shows) and SVG (text
#: kept as text, for editing). Rendering SVG costs about as much again as the PNG.
FIGURE_FORMATS = ("png", "svg")

#: The PNG's resolution (dots per inch).
PNG_DPI = 150

#: zlib level of the PNG (1 = fastest). With the opaque figures saved as RGB (no alpha channel)
#: the files are as small as Matplotlib's RGBA at its default level 6, in 60 % of the time.
PNG_COMPRESS_LEVEL = 1


def check_formats(formats) -> tuple[str, ...]:
    """``formats`` as a tuple in :data:`FIGURE_FORMATS` order; ``ValueError`` naming an unknown
    or missing one (PNG is always rendered: the report shows it)."""
    chosen = tuple(formats)
    unknown = [f for f in chosen if f not in FIGURE_FORMATS]
    if unknown or "png" not in chosen:
        raise ValueError(
            f"figure formats must include png and be among {', '.join(FIGURE_FORMATS)}, "
            f"got {', '.join(chosen) or 'none'}"
        )
    return tuple(f for f in FIGURE_FORMATS if f in chosen)


def render_figure(fig, formats=FIGURE_FORMATS) -> dict[str, bytes]:
    """``fig`` rendered in each of ``formats`` (default PNG at :data:`PNG_DPI` and SVG, see
    :data:`FIGURE_FORMATS`), in memory (``{"png": ..., "svg": ...}``); closes it.

    The PNG is drawn once: the figure's layout (constrained, from :func:`new_figure`) is
    computed at the PNG's resolution and then kept, instead of ``savefig`` drawing the figure a
    first time for the layout and a second time for the pixels (the same pixels either way)."""
    plt = _pyplot()
    out = {}
    chosen = check_formats(formats)
    with plt.rc_context(_RC):
        out["png"] = _png_bytes(fig)
        if "svg" in chosen:
            buffer = io.BytesIO()
            fig.savefig(buffer, format="svg", dpi=PNG_DPI)
            out["svg"] = buffer.getvalue()
    plt.close(fig)
    return out


def _png_bytes(fig) -> bytes:
    """The PNG of ``fig`` at :data:`PNG_DPI`: its layout run once at that resolution, one
    draw, RGB when every pixel is opaque (RGBA otherwise), zlib level
    :data:`PNG_COMPRESS_LEVEL`; the layout engine is left as it was (for an SVG after it)."""
    import matplotlib  # noqa: PLC0415
    from PIL import Image, PngImagePlugin  # noqa: PLC0415 - Matplotlib's own image library

    engine = fig.get_layout_engine()
    fig.set_dpi(PNG_DPI)
    if engine is not None:  # what savefig's first draw is for, done once here
        engine.execute(fig)
        fig.set_layout_engine(None)
    try:
        raw = io.BytesIO()
        fig.savefig(raw, format="rgba", dpi=PNG_DPI)
        width, height = fig.canvas.get_width_height(physical=True)
    finally:
        if engine is not None:
            fig.set_layout_engine(engine)
    if raw.getbuffer().nbytes != width * height * 4:  # cropped (rc savefig.bbox = "tight")
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=PNG_DPI)
        return buffer.getvalue()
    pixels = np.frombuffer(raw.getbuffer(), dtype=np.uint8).reshape(height, width, 4)
    image = Image.fromarray(pixels[..., :3] if pixels[..., 3].min() == 255 else pixels)
    info = PngImagePlugin.PngInfo()  # what Matplotlib's own PNGs say
    info.add_text(
        "Software", f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"
    )
    buffer = io.BytesIO()
    image.save(
        buffer,
        format="png",
        dpi=(PNG_DPI, PNG_DPI),
        pnginfo=info,
        compress_level=PNG_COMPRESS_LEVEL,
    )
    return buffer.getvalue()


def write_rendered(rendered: dict[str, bytes | str], base: Path) -> dict[str, Path]:
    """Write each ``rendered`` format as ``base.FORMAT`` (bytes as they are, text as UTF-8),
    atomically; returns the paths."""
    out = {}
    for fmt, data in rendered.items():
        path = base.with_suffix("." + fmt)
        with atomic_write(path, "w" if isinstance(data, str) else "wb") as fh:
            fh.write(data)
        out[fmt] = path
    return out


def save_figure(fig, base: Path, formats=FIGURE_FORMATS) -> dict[str, Path]:
    """Save ``fig`` as ``base.png`` (:data:`PNG_DPI`) and, in the default ``formats``, ``base.svg``,
    atomically; closes it."""
    return write_rendered(render_figure(fig, formats), base)


def _netcdf_ready(ds):
    """NetCDF-3 (scipy engine) takes neither bool, int64 nor None attributes."""
    ds = ds.copy()
    for name in list(ds.variables):
        var = ds[name]
        if var.dtype == bool:
            ds[name] = var.astype(np.int8)
        elif var.dtype == np.int64:
            ds[name] = var.astype(np.int32)

    def clean(value):
        if isinstance(value, bool):
            return int(value)
        if isinstance(value, (str, int, float, np.ndarray)):
            return value
        if isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) for v in value):
            return np.asarray(value)
        return str(value)

    for obj in [ds, *(ds[v] for v in ds.variables)]:
        obj.attrs = {_RESERVED.get(k, k): clean(v) for k, v in obj.attrs.items() if v is not None}
    return ds


#: scipy's NetCDF-3 writer keeps global attributes as its own attributes: these names would
#: overwrite its state (a sweep's ``mode`` attribute breaks the file), so they are renamed.
_RESERVED = {
    name: f"{name}_attr"
    for name in ("mode", "filename", "fp", "version_byte", "dimensions", "variables", "use_mmap")
}


def render_data(ds, title: str) -> dict[str, bytes | str]:
    """The figure's data as NetCDF (bytes) and as a long CSV table (text) headed by its
    ``title`` attribute (``title`` where it has none), in memory (``{"nc": ..., "csv": ...}``).
    """
    frame = ds.to_dataframe() if ds.sizes else ds.to_pandas()
    text = io.StringIO()
    text.write(f"# {ds.attrs.get('title', title)}; units in column names / NetCDF attrs\n")
    frame.to_csv(text)
    return {"nc": _netcdf3_bytes(_netcdf_ready(ds)), "csv": text.getvalue()}


def _netcdf3_bytes(ds) -> bytes:
    """``ds.to_netcdf(engine="scipy")``, the same bytes, without its look for a dask scheduler
    (with Dask installed it imports ``dask.distributed``: about 0.4 s per process)."""
    from xarray.backends import ScipyDataStore  # noqa: PLC0415

    buffer = io.BytesIO()
    store = ScipyDataStore(buffer, mode="w")
    try:
        ds.dump_to_store(store)
        store.sync()
        return buffer.getvalue()
    finally:
        store.close()


def save_data(ds, base: Path) -> dict[str, Path]:
    """The figure's data as ``base.nc`` (NetCDF) and ``base.csv`` (long table), atomically."""
    return write_rendered(render_data(ds, base.stem), base)
