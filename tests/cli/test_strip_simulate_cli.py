"""`curvefold strip --simulate`: the strip relaxed whole, its numbers in strip.json."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from curvefold.cli import app

runner = CliRunner()


def test_strip_simulate_writes_the_simulated_shape(tmp_path):
    out = tmp_path / "u"
    args = [
        "strip",
        "U",
        "--size",
        "150",
        "--hinges",
        "3",
        "--simulate",
        "--mesh-size",
        "6",
        "--out",
        str(out),
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    record = json.loads((out / "strip.json").read_text())
    assert set(record["files"]) == {p.name for p in out.iterdir()}
    assert "strip_simulated.png" in record["files"]
    sim = record["simulation"]
    assert sim["converged"] and sim["stable"] and sim["same_configuration"]
    snapped = [h["snapped"] for h in record["hinges"]]
    assert sim["configuration"] == "".join("F" if s else "D" for s in snapped)
    assert [h["designed_turn_deg"] for h in sim["hinges"]] == [h["turn_deg"] for h in record["hinges"]]
    assert f"{sim['shape_error_vs_stretch_free']['max_mm']:.3g} mm" in result.output


def test_strip_simulate_refuses_a_bad_mesh_size(tmp_path):
    result = runner.invoke(
        app, ["strip", "U", "--simulate", "--mesh-size", "-1", "--out", str(tmp_path / "b")]
    )
    assert result.exit_code == 2 and "--mesh-size" in result.output and "Traceback" not in result.output


def test_snap_in_turn_needs_the_simulation(tmp_path):
    result = runner.invoke(app, ["strip", "U", "--snap-in-turn", "--out", str(tmp_path / "c")])
    assert result.exit_code == 2 and "--snap-in-turn needs --simulate" in result.output
    assert not (tmp_path / "c").exists()
