"""`curvefold strip` and the bump-crease options of `curvefold design`, end to end."""

from __future__ import annotations

import json

import numpy as np
from typer.testing import CliRunner

from curvefold.cli import app

runner = CliRunner()


def test_strip_writes_the_pattern_and_reports_the_error(tmp_path):
    out = tmp_path / "heart"
    result = runner.invoke(app, ["strip", "heart", "--hinges", "9", "--out", str(out)])
    assert result.exit_code == 0, result.output
    record = json.loads((out / "strip.json").read_text())
    assert set(record["files"]) == {p.name for p in out.iterdir()}
    assert f"{record['max_error_mm']:.3g} mm" in result.output
    assert len(record["hinges"]) == 9


def test_strip_reads_a_csv_target_and_refuses_bad_input(tmp_path):
    csv = tmp_path / "arc.csv"
    a = np.linspace(0.0, np.pi, 200)
    np.savetxt(
        csv, np.column_stack([150 * np.cos(a), 150 * np.sin(a)]), delimiter=",", header="x,y", comments=""
    )
    result = runner.invoke(app, ["strip", str(csv), "--hinges", "5", "--out", str(tmp_path / "arc")])
    assert result.exit_code == 0, result.output
    for args, word in (
        (["strip", "heart", "--hinges", "0"], "n_hinges"),
        (["strip", "heart", "--positions", "10 x"], "--positions"),
        (["strip", "heart", "--positions", "100 300", "--hinges", "3"], "replaces"),
        (["strip", str(tmp_path / "missing.csv")], "neither"),
        (["strip", "heart", "--theta-min", "80", "--theta-max", "60"], "theta_range"),
    ):
        result = runner.invoke(app, [*args, "--out", str(tmp_path / "bad")])
        assert result.exit_code == 2 and word in result.output and "Traceback" not in result.output


def test_strip_with_overlapping_creases_exits_1(tmp_path):
    result = runner.invoke(app, ["strip", "U", "--hinges", "30", "--out", str(tmp_path / "u")])
    assert result.exit_code == 1 and "FAIL" in result.output


def test_design_bump_crease_says_the_top_handle_cannot_stay_rigid(tmp_path):
    args = [
        "design",
        "bump-crease",
        "--mesh-size",
        "3",
        "--bump-amplitude",
        "0.5",
        "--out",
        str(tmp_path / "b"),
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 1
    assert "FAIL  both handles stay rigid" in result.output and "bottom handle alone" in result.output
    record = json.loads((tmp_path / "b" / "design.json").read_text())
    assert record["parameters"]["bump_amplitude"] == {"value": 0.5, "unit": "mm"}


def test_design_bump_options_are_refused_where_they_do_not_apply(tmp_path):
    for args, word in (
        (["design", "reference", "--bump-width", "3"], "--bump-width"),
        (["design", "bump-crease", "--crease-points", "0,1"], "--crease-points"),
        (["design", "reference", "--crease-points", "-30,-20 0,-6 30,-20"], "--crease-points"),
        (
            ["design", "bump-crease", "--crease-points", "-30,-20 0,-6 30,-20", "--bump-width", "5"],
            "replaces",
        ),
    ):
        result = runner.invoke(app, [*args, "--out", str(tmp_path / "bad")])
        assert result.exit_code == 2 and word in result.output and "Traceback" not in result.output


def test_design_prints_handles_four_sheets_thick_for_thick_sheets(tmp_path):
    """The default printed handle is 4 mm, or 4t where the sheet is thicker than 1 mm (the bench's 10 mm
    sheet would not fit a 4 mm handle's slot)."""
    for t, expected in (("0.5", 4.0), ("2", 8.0)):
        out = tmp_path / t
        result = runner.invoke(app, ["design", "reference", "--t", t, "--mesh-size", "3", "--out", str(out)])
        assert result.exit_code in (0, 1), result.output
        record = json.loads((out / "design.json").read_text())
        assert record["fabrication"]["handle_thickness"]["value"] == expected
