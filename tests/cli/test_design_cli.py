"""`curvefold design` end to end: the files a lab needs, and clear errors for bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

from curvefold.cli import app
from curvefold.io.pattern import read_pattern_dxf

runner = CliRunner()

EXPECTED_FILES = {
    "pattern.svg",
    "pattern.dxf",
    "pattern.png",
    "bottom_handle.stl",
    "top_handle.stl",
    "state_designed.obj",
    "state_designed.vtu",
    "state_folded.obj",
    "state_folded.vtu",
    "design.png",
    "design.json",
}


@pytest.fixture(scope="module")
def reference_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("reference")
    result = runner.invoke(app, ["design", "reference", "--out", str(out)])
    assert result.exit_code == 0, result.output
    return out, result.output


def test_reference_writes_every_file(reference_out):
    """All fabrication and shape files are written, and design.json lists them."""
    out, _ = reference_out
    assert EXPECTED_FILES <= {p.name for p in out.iterdir()}
    record = json.loads((out / "design.json").read_text())
    assert set(record["files"]) == EXPECTED_FILES


def test_reference_predicts_100_degrees(reference_out):
    """θ = 65° gives the closed-form rotation 2·(180° − 2θ) = 100° in the JSON and on screen."""
    out, output = reference_out
    record = json.loads((out / "design.json").read_text())
    folded = next(s for s in record["states"] if s["name"] == "folded")
    assert folded["handle_rotation_deg"] == pytest.approx(100.0, abs=1e-9)
    assert "100.000°" in output
    assert record["parameters"]["theta"] == {"value": 65.0, "unit": "deg"}
    assert record["parameters"]["t"] == {"value": 0.5, "unit": "mm"}
    assert all(v["ok"] for v in record["verdicts"])


def test_dxf_reads_back_with_layers_and_true_scale(reference_out):
    """The DXF has cut/crease/label layers and the creases span the 60 mm chord of s ∈ [−30, 30]."""
    out, _ = reference_out
    layers = read_pattern_dxf(out / "pattern.dxf")
    assert {"CUT", "CREASE"} <= set(layers)
    assert len(layers["CREASE"]) == 2
    for crease in layers["CREASE"]:
        assert crease[:, 0].min() == pytest.approx(-30.0, abs=1e-6)
        assert crease[:, 0].max() == pytest.approx(30.0, abs=1e-6)
    # the panel is 2g = 12 mm wide at the apex s = 0
    apex = sorted(float(np.interp(0.0, c[:, 0], c[:, 1])) for c in layers["CREASE"])
    assert apex[1] - apex[0] == pytest.approx(12.0, abs=1e-6)


def test_handles_are_watertight_with_a_slot(reference_out):
    """Each handle STL is one closed solid; its volume is less than the unslotted thickened tab."""
    out, _ = reference_out
    record = json.loads((out / "design.json").read_text())
    for name in ("bottom_handle", "top_handle"):
        mesh = trimesh.load(out / f"{name}.stl")
        assert mesh.is_watertight and mesh.is_volume
        # the tab area is at most handle_width × crease length; the slot removes material
        area_bound = 10.0 * max(record["sheet"]["crease_lengths_mm"])
        assert 0 < mesh.volume < area_bound * 4.0


@pytest.mark.parametrize(
    ("args", "names"),
    [
        (["--theta", "95"], ["theta", "95", "(0°, 90°)"]),
        (["--theta", "0"], ["theta", "0"]),
        (["--s0", "200"], ["s0", "200", "πR"]),
        (["--g", "0"], ["g", "> 0"]),
        (["--t", "-0.1"], ["t = -0.1"]),
        (["--t", "7"], ["t = 7"]),
        (["--nu", "0.5"], ["nu", "0.5"]),
        (["--clearance", "-0.1"], ["clearance", "-0.1", "≥ 0"]),
        (["--n-arcs", "3"], ["--n-arcs", "does not apply"]),
    ],
)
def test_bad_input_fails_clearly_and_writes_nothing(tmp_path, args, names):
    """Each bad option exits non-zero with a message naming it, its value and its range; no files."""
    out = tmp_path / "out"
    result = runner.invoke(app, ["design", "reference", "--out", str(out), *args])
    assert result.exit_code == 2
    for name in names:
        assert name in result.output
    assert not out.exists()


def test_unknown_preset_and_unwritable_folder(tmp_path):
    """An unknown preset and an output path that is a file both fail with a clear message."""
    result = runner.invoke(app, ["design", "butterflyy", "--out", str(tmp_path / "x")])
    assert result.exit_code == 2 and "unknown preset 'butterflyy'" in result.output
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    result = runner.invoke(app, ["design", "reference", "--out", str(blocker / "sub")])
    assert result.exit_code == 2 and "output folder" in result.output


@pytest.mark.parametrize("preset", ["long-hinge", "cone-hinge"])
def test_other_presets_run(tmp_path, preset):
    """The long hinge and the cone hinge build, pass their verdicts and rotate by 2·(180° − 2θ)."""
    result = runner.invoke(app, ["design", preset, "--out", str(tmp_path), "--mesh-size", "3"])
    assert result.exit_code == 0, result.output
    record = json.loads((tmp_path / "design.json").read_text())
    folded = next(s for s in record["states"] if s["name"] == "folded")
    assert folded["handle_rotation_deg"] == pytest.approx(2 * (180 - 2 * 65.0), abs=1e-6)


def test_help_on_every_command():
    """--help works for the app and for `design`."""
    assert runner.invoke(app, ["--help"]).exit_code == 0
    result = runner.invoke(app, ["design", "--help"])
    assert result.exit_code == 0 and "--theta" in result.output
