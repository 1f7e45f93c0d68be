"""The strip simulated whole: each snapped hinge relaxes as the lone hinge does, the strip stays put."""

from __future__ import annotations

import dataclasses
import math

import pytest

from curvefold.designs.strip import design_strip, polyline_target, strip_sheet
from curvefold.studies.folded_state import folded_rest_state
from curvefold.studies.strip_whole import simulate_strip

MESH = 6.0  # g: coarse


def test_a_small_strip_relaxes_stably_with_each_hinge_at_its_own_rest_turn():
    """Three hinges, all snapped, the middle one turning the other way: the relaxed strip is stable and
    still as snapped; each snapped hinge turns by its lone hinge's rest angle φ* (a strip's hinges do
    not interact; the lone handle is planar, the segments free, hence 0.01°), signed as designed; the
    simulated shape stays in the fold plane and differs from the stretch-free one by less than the
    turn errors swing the far end (lever arm × Δψ, summed)."""
    target = polyline_target("s", [(0, 0), (90, 0), (150, 50), (210, 0), (300, 0)])
    strip = design_strip(target, 3)
    assert strip.snapped.all() and strip.signs.tolist() == [1, -1, 1]
    record, _, shapes = simulate_strip(strip, mesh_size=MESH, samples=200)
    assert record["converged"] and record["stable"] and record["same_configuration"], record
    assert record["relaxed_configuration"] == "FFF"
    sheet = strip_sheet(strip)
    swing = 0.0
    for h, mine in zip(sheet.hinges, record["hinges"], strict=True):
        lone = folded_rest_state(dataclasses.replace(h.design, mesh_size=MESH))
        sign = 1 if mine["designed_turn_deg"] > 0 else -1
        assert mine["relaxed_turn_deg"] == pytest.approx(sign * lone.phi_rest_deg, abs=0.01)
        lever = strip.target.length - mine["position_mm"]
        swing += lever * abs(mine["relaxed_turn_deg"] - mine["designed_turn_deg"]) * math.pi / 180
    assert record["out_of_plane_mm"] < 1e-3 * strip.target.length
    error = record["shape_error_vs_stretch_free"]["max_mm"]
    assert 0.0 < error < swing + strip.g  # + the hinges' relaxed slide, of the order of g at most
    assert shapes["simulated"].shape == shapes["target"].shape
