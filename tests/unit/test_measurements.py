"""Measurement files: the kind told by the columns, SI arrays, and bad input named by file,
line and column (upsidedown.calibration.measurements)."""

import math

import numpy as np
import pytest

from upsidedown.calibration.measurements import (
    KINDS,
    MeasurementError,
    kind_of_columns,
    read_measurements,
)


def write(tmp_path, text, name="m.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("columns", "kind"),
    [
        (["face_gap_m", "force_N"], "pair_force"),
        (["face_gap_m", "force_N", "lateral_offset_m", "interaction", "force_sd_N"], "pair_force"),
        (["master_mass_kg", "t_min_m"], "break_free"),
        (["master_mass_kg", "t_min_m", "t_min_sd_m"], "break_free"),
        (["master_mass_kg", "t_m", "rho_m", "theta_slip_deg"], "slip_bend"),
        (["t_m", "theta_slip_deg"], "slip_flat"),
        (["t_m", "theta_slip_deg", "master_mass_kg", "theta_sd_deg"], "slip_flat"),
    ],
)
def test_the_kind_is_told_by_the_columns(columns, kind):
    assert kind_of_columns(columns).name == kind
    assert kind_of_columns(list(reversed(columns))).name == kind


def test_no_two_kinds_accept_the_same_columns():
    for a in KINDS.values():
        for b in KINDS.values():
            if a is not b:
                assert not (set(a.required) <= set(b.columns) and set(b.required) <= set(a.columns))


def test_pair_force_file_with_comments_defaults_and_si(tmp_path):
    path = write(
        tmp_path,
        "\ufeff# a bench measurement\n#  second comment line\n\n"
        "face_gap_m, force_N, interaction\n0.005, 2.5, repel\n\n"
        "# a comment between\n0.01,1.0,attract\n",
    )
    data = read_measurements(path)
    assert data.kind.name == "pair_force"
    assert data.header == ["a bench measurement", "second comment line"]
    assert data.lines.tolist() == [5, 8]
    assert data.measured.tolist() == [2.5, 1.0]
    assert data.sd is None
    assert data.inputs["face_gap_m"].tolist() == [0.005, 0.01]
    assert data.inputs["lateral_offset_m"].tolist() == [0.0, 0.0]  # the default
    assert data.inputs["attract"].tolist() == [False, True]
    assert data.file == str(path)


def test_angles_are_radians_inside_and_sd_columns_are_read(tmp_path):
    path = write(tmp_path, "t_m,theta_slip_deg,theta_sd_deg\n0.003,-45,1.5\n")
    data = read_measurements(path)
    assert data.kind.name == "slip_flat"
    assert data.measured[0] == pytest.approx(-math.pi / 4, rel=1e-15)
    assert data.sd[0] == pytest.approx(math.radians(1.5), rel=1e-15)
    assert "master_mass_kg" not in data.inputs  # the design's mass applies


def test_columns_that_fit_no_kind_name_file_line_and_columns(tmp_path):
    path = write(tmp_path, "# header\nface_gap_m,force_kN\n0.01,2\n")
    with pytest.raises(MeasurementError) as err:
        read_measurements(path, name="pull.csv")
    text = str(err.value)
    assert text.startswith("pull.csv:2: the columns face_gap_m, force_kN fit no kind")
    assert "unknown column(s) force_kN" in text and "pair_force" in text
    assert err.value.line == 2


def test_columns_of_two_kinds_mixed_fit_none(tmp_path):
    path = write(tmp_path, "face_gap_m,force_N,t_m\n0.01,2,0.003\n")
    with pytest.raises(MeasurementError, match="fit no kind"):
        read_measurements(path)


@pytest.mark.parametrize(
    ("row", "column", "words"),
    [
        ("3mm,1.0", "face_gap_m", ["'3mm' is not a number", "write 0.003 for 3mm"]),
        ("0.003,250gf", "force_N", ["'250gf' is not a number", "write 2.45166 for 250gf"]),
        ("-0.002,1.0", "face_gap_m", ["'-0.002': a gap must be > 0"]),
        ("0,1.0", "face_gap_m", ["a gap must be > 0"]),
        (",1.0", "face_gap_m", ["missing value"]),
        ("0.003,", "force_N", ["missing value"]),
        ("0.003,nan", "force_N", ["not a finite number"]),
        ("0.003,1,5", None, ["3 values for 2 columns"]),
        ("0,003,1.5", None, ["3 values for 2 columns"]),
    ],
)
def test_bad_values_name_file_line_and_column(tmp_path, row, column, words):
    path = write(tmp_path, f"face_gap_m,force_N\n0.01,1.0\n{row}\n")
    with pytest.raises(MeasurementError) as err:
        read_measurements(path, name="pull.csv")
    text = str(err.value)
    prefix = f"pull.csv:3: column {column}: " if column else "pull.csv:3: "
    assert text.startswith(prefix), text
    for w in words:
        assert w in text
    assert err.value.line == 3


@pytest.mark.parametrize(
    ("header", "row", "words"),
    [
        ("face_gap_m,force_N,interaction", "0.01,1,pull", "column interaction: 'pull'; expected"),
        ("master_mass_kg,t_min_m", "-0.2,0.005", "column master_mass_kg: '-0.2': a mass must"),
        ("t_m,theta_slip_deg", "0.003,120", "outside [-90, 90] degrees"),
        ("t_m,theta_slip_deg,theta_sd_deg", "0.003,-40,0", "a standard deviation must be > 0"),
        ("master_mass_kg,t_m,rho_m,theta_slip_deg", "0.2,0.003,0,-40", "a radius must be > 0"),
        ("face_gap_m,force_N", "0.01,0", "a relative error needs a non-zero force"),
        ("t_m,theta_slip_deg", "0.003,-40°", "write -40 for -40°"),
    ],
)
def test_other_bad_values(tmp_path, header, row, words):
    path = write(tmp_path, f"{header}\n{row}\n")
    with pytest.raises(MeasurementError) as err:
        read_measurements(path, name="f.csv")
    assert str(err.value).startswith("f.csv:2: "), str(err.value)
    assert words in str(err.value)


def test_a_zero_force_is_fine_with_an_sd(tmp_path):
    path = write(tmp_path, "face_gap_m,force_N,force_sd_N\n0.05,0,0.01\n")
    assert read_measurements(path).measured.tolist() == [0.0]


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("", "no header line and no data"),
        ("# only a comment\n", "no header line and no data"),
        ("face_gap_m,force_N\n", "a header but no data lines"),
        ("face_gap_m,face_gap_m\n1,2\n", "column face_gap_m appears twice"),
        ("face_gap_m,,force_N\n1,2,3\n", "an empty column name"),
    ],
)
def test_empty_and_malformed_files(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(MeasurementError, match=words):
        read_measurements(path, name="x.csv")


def test_unreadable_files(tmp_path):
    with pytest.raises(MeasurementError, match="measurement file not found"):
        read_measurements(tmp_path / "missing.csv")
    with pytest.raises(MeasurementError, match="is a folder"):
        read_measurements(tmp_path)
    binary = tmp_path / "b.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(MeasurementError, match="not a UTF-8 text file"):
        read_measurements(binary)


def test_every_shipped_file_reads():
    from upsidedown.calibration.examples import data_path

    for name, kind, n in (
        ("warmt_pull.csv", "pair_force", 26),
        ("example_pull.csv", "pair_force", 15),
        ("example_exp1.csv", "break_free", 4),
        ("example_exp2.csv", "slip_bend", 16),
    ):
        data = read_measurements(data_path(name))
        assert data.kind.name == kind and data.n == n
        assert np.all(np.isfinite(data.measured))
