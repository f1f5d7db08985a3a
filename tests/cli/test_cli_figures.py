"""``upsidedown figures`` and the report written by ``upsidedown run`` (in-process)."""

from __future__ import annotations

from typer.testing import CliRunner

from upsidedown.cli import app, main
from upsidedown.io import FOLDER_MARKER, write_design

runner = CliRunner()


def test_figures_only_writes_the_chosen_figures(tmp_path):
    out = tmp_path / "figs"
    result = runner.invoke(
        app,
        ["figures", "--out", str(out), "--only", "fig5,fig16", "--only", "fig9", "--points", "8"],
    )
    assert result.exit_code == 0, result.output
    names = sorted(p.name for p in out.iterdir() if p.name != FOLDER_MARKER)
    assert names == sorted(
        f"{n}.{k}" for n in ("fig5", "fig9", "fig16") for k in ("png", "svg", "nc", "csv")
    )
    assert all((out / n).stat().st_size > 0 for n in names)
    assert "3 figure(s) written" in result.output


def _main(capsys, *args):
    status = main(list(args))
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return status, out + err


def test_figures_unknown_name_is_a_user_error_listing_valid_ones(tmp_path, capsys):
    status, text = _main(capsys, "figures", "--out", str(tmp_path / "f"), "--only", "fig4")
    assert status == 2
    assert "unknown figure(s) fig4" in text
    assert "fig3, fig5, fig7, fig9, fig11, fig12, fig13, fig14a, fig14b, fig16, fig17" in text
    assert not (tmp_path / "f").exists()


def test_figures_bad_options_are_user_errors(tmp_path, capsys):
    for args, words in (
        (["--points", "2"], "--points: must be at least 6"),
        (["--magnet-model", "magic"], "--magnet-model"),
        (["--design", str(tmp_path / "missing.toml")], "design file not found"),
    ):
        status, text = _main(capsys, "figures", "--out", str(tmp_path / "f"), *args)
        assert status == 2, (args, text)
        assert words in text, (args, text)
    not_dir = tmp_path / "file"
    not_dir.write_text("x")
    status, text = _main(capsys, "figures", "--out", str(not_dir), "--only", "fig5")
    assert status == 2 and "not a folder" in text


def test_figures_use_the_design_file(tmp_path):
    from upsidedown import prototype

    design = tmp_path / "heavy.toml"
    write_design(prototype().replace(**{"sheet.thickness_m": 0.005}), design)
    out = tmp_path / "figs"
    result = runner.invoke(
        app, ["figures", "-o", str(out), "--only", "fig5", "--points", "8", "-d", str(design)]
    )
    assert result.exit_code == 0, result.output
    assert "t = 5 mm" in (out / "fig5.svg").read_text()


def test_run_writes_the_html_report_with_the_figures(tmp_path, monkeypatch):
    # every figure is drawn and checked in tests/unit/test_figures.py; two keep this fast
    import upsidedown.figures as figures

    subset = {name: figures.FIGURES[name] for name in ("fig5", "fig16")}
    monkeypatch.setattr(figures, "FIGURES", subset)
    out = tmp_path / "upsidedown-report"
    result = runner.invoke(app, ["run", "--out", str(out), "--points", "8"])
    assert result.exit_code == 0, result.output
    page = (out / "index.html").read_text(encoding="utf-8")
    for name in subset:
        assert f'src="figures/{name}.png"' in page
        assert (out / "figures" / f"{name}.png").stat().st_size > 0
    assert page.count("<img") == len(subset)
    assert 'href="summary.json"' in page and 'href="phases.csv"' in page
    assert "Verdict by phase" in page and "Experiment 2" in page
    assert "index.html" in result.output
    assert not list((out / "figures").glob("*.svg"))  # SVG only when asked for
    svg_out = tmp_path / "with-svg"
    result = runner.invoke(app, ["run", "--out", str(svg_out), "--points", "6", "--svg"])
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in (svg_out / "figures").glob("*.svg")) == ["fig16.svg", "fig5.svg"]
    assert 'href="figures/fig5.svg"' in (svg_out / "index.html").read_text(encoding="utf-8")


def test_a_long_output_path_is_printed_whole(tmp_path, monkeypatch):
    """Rich must not wrap a path at 80 columns (a user copies it from the terminal)."""
    import upsidedown.figures as figures

    monkeypatch.setattr(figures, "FIGURES", {"fig5": figures.FIGURES["fig5"]})
    out = tmp_path / ("a-rather-long-folder-name-" * 6) / "[report]" / "upsidedown-report"
    result = runner.invoke(app, ["run", "--out", str(out), "--points", "8"])
    assert result.exit_code == 0, result.output
    assert len(str(out)) > 200
    assert f"report written to {out / 'index.html'} (data and figures beside it)" in result.output


def test_tables_fold_long_cells_instead_of_cutting_them():
    """A cell too wide for the terminal goes on the next line; no digit is replaced by "…"."""
    from rich.console import Console

    from upsidedown.cli.common import new_table

    table = new_table(title="t")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_row("a quantity with a long name " * 3, "0.123456789012345678")
    console = Console(width=40, record=True, soft_wrap=True)
    console.print(table)
    text = console.export_text()
    assert "…" not in text
    assert "0.12345678901234" in text.replace("│", "").replace(" ", "").replace("\n", "")
