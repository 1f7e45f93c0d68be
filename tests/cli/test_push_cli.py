"""`curvefold push-switch` from the command line: a coarse run writes its table, summary and figure and
prints the forces to switch; bad options exit 2 naming the option."""

from __future__ import annotations

import csv
import json

import pytest
from typer.testing import CliRunner

from curvefold.cli import push  # registers the command on the app
from curvefold.cli._common import app

runner = CliRunner()


@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    out = tmp_path_factory.mktemp("push") / "results"
    args = ["push-switch", "--mesh-size", "2", "--step", "0.25", "--load", "all", "--out", str(out)]
    return out, runner.invoke(app, args)


def test_push_switch_writes_its_folder_and_prints_the_forces(coarse):
    out, result = coarse
    assert result.exit_code == 0, result.output
    summary = json.loads((out / push.SUMMARY_JSON).read_text())
    loads = summary["loads"]
    assert set(loads) == {"on", "off", "one-handle"}
    text = " ".join(result.output.split())
    assert f"force to switch on (indenter) {loads['on']['push_N']:.4g} N" in text
    assert f"force to switch off (per hand, two hands) {loads['off']['push_N']:.4g} N" in text
    assert loads["on"]["rest"]["branch"] == "2" and loads["off"]["rest"]["branch"] == "0"
    assert loads["on"]["switched"] and loads["off"]["switched"] and not loads["one-handle"]["switched"]
    with open(out / push.TABLE_CSV, newline="") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == push.CSV_COLUMNS
    assert {r["load"] for r in rows} == {"on", "off", "one-handle"}
    # the table's largest push on is the summary's force to switch on
    peak = max(float(r["push_N"]) for r in rows if r["load"] == "on" and r["visited"] == "True")
    assert peak == pytest.approx(loads["on"]["push_N"], rel=1e-12)
    assert (out / push.FIGURE_PNG).stat().st_size > 10_000


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["--load", "sideways"], "--load"),
        (["--indenter-radius", "0"], "--indenter-radius"),
        (["--step", "nan"], "--step"),
        (["--step", "-1"], "--step"),
        (["--step", "50"], "--step"),
        (["--mesh-size", "inf"], "--mesh-size"),
        (["--n-arcs", "3"], "No such option"),  # not an option of this command
    ],
)
def test_bad_options_exit_2_naming_the_option(args, option, tmp_path):
    result = runner.invoke(app, ["push-switch", "--mesh-size", "3", *args, "--out", str(tmp_path / "o")])
    assert result.exit_code == 2, result.output
    assert option in " ".join(result.output.split())
    assert not (tmp_path / "o").exists()
