"""`curvefold run` from the command line: a short run from a config file, and clear errors."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from curvefold.cli import app

runner = CliRunner()


def test_run_from_a_config_file(tmp_path):
    """A TOML config drives a short coarse run; the results folder and its config come back."""
    config = tmp_path / "short.toml"
    config.write_text(
        'preset = "reference"\nphi_max_deg = 4.0\nmax_step_deg = 2.0\n\n[design]\nmesh_size = 6.0\n'
    )
    out = tmp_path / "results"
    result = runner.invoke(app, ["run", "--config", str(config), "--out", str(out)])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["options"]["phi_max_deg"] == 4.0 and summary["design"]["mesh_size"] == 6.0
    assert (out / "config.toml").is_file() and "peak moment" in result.output


def test_run_rejects_bad_options(tmp_path):
    """Unknown rest shapes, options of other presets, unknown config keys and bad supports are refused
    with a message."""
    result = runner.invoke(app, ["run", "reference", "--rest", "wobbly", "--out", str(tmp_path / "a")])
    assert result.exit_code == 2 and "rest must be 'designed' or 'flat'" in result.output
    result = runner.invoke(app, ["run", "reference", "--n-arcs", "3", "--out", str(tmp_path / "b")])
    assert result.exit_code == 2 and "does not apply" in result.output
    bad = tmp_path / "bad.toml"
    bad.write_text("phi_maximum = 3\n")
    result = runner.invoke(app, ["run", "--config", str(bad), "--out", str(tmp_path / "c")])
    assert result.exit_code == 2 and "unknown options" in result.output
    for args, message in (
        (["--handle", "loose"], "handle must be 'planar' or 'free'"),
        (["--crease-stiffness", "-1"], "crease_stiffness must be ≥ 0"),
        (["--attachment", "clamped", "--crease-stiffness", "1"], "crease springs need pinned creases"),
    ):
        folder = tmp_path / args[1]
        result = runner.invoke(app, ["run", "reference", *args, "--out", str(folder)])
        assert result.exit_code == 2 and message in result.output, result.output
        assert not folder.exists()  # a bad option writes nothing
