"""The shape-targeted strip (Fig. 5D): exact recovery of hinge angles, honest errors, its crease pattern."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from curvefold.designs.presets import reference
from curvefold.designs.strip import StripTarget, design_strip, heart, polyline_target, write_strip
from curvefold.io.pattern import read_pattern_dxf


def turtle(length: float, positions, thetas, signs, g: float) -> StripTarget:
    """A polygon walked by hand: straight, then at each hinge two corners 2g apart, each turning by
    σ·(180° − 2θ) (the reflection of the apex line through a crease plane tilted by θ)."""
    corners = [(0.0, 0.0)]
    heading, at = 0.0, 0.0
    for z, theta, sign in zip(positions, thetas, signs, strict=True):
        for c in (z - g, z + g):
            x, y = corners[-1]
            corners.append((x + (c - at) * math.cos(heading), y + (c - at) * math.sin(heading)))
            at = c
            heading += sign * math.radians(180.0 - 2 * theta)
    x, y = corners[-1]
    corners.append((x + (length - at) * math.cos(heading), y + (length - at) * math.sin(heading)))
    # turned and moved, so that the placement has something to find
    rot = np.array([[math.cos(0.7), -math.sin(0.7)], [math.sin(0.7), math.cos(0.7)]])
    return polyline_target("polygon", np.asarray(corners) @ rot.T + [40.0, -15.0], step=0.25)


@pytest.mark.parametrize(
    ("thetas", "signs"),
    [((70.0,) * 5, (1,) * 5), ((60.0, 72.5, 81.0, 66.0), (1, -1, 1, 1))],
    ids=["regular polygon arc", "mixed angles and signs"],
)
def test_a_polygon_walked_by_the_hinges_own_turns_is_matched_exactly(thetas, signs):
    """Equal turns give equal θ; any buildable turns are recovered, sign included, with zero error."""
    n, g, spacing = len(thetas), 6.0, 80.0
    length = n * spacing
    positions = (np.arange(n) + 0.5) * spacing
    target = turtle(length, positions, thetas, signs, g)
    strip = design_strip(target, n, snapped=np.ones(n, bool), g=g)
    assert strip.converged and strip.at_bounds == []
    assert np.allclose(strip.theta, thetas, atol=1e-6)
    assert np.array_equal(strip.signs, signs)
    assert strip.max_error < 1e-5 and strip.rms_error < 1e-6


def test_a_straight_target_with_every_hinge_snapped_has_no_solution_and_says_so():
    """A snapped hinge turns by at least 2·(180° − 2θ_max) = 20°: the error is reported, θ at its bound."""
    target = polyline_target("line", [(0.0, 0.0), (400.0, 0.0)])
    strip = design_strip(target, 4, snapped=np.ones(4, bool))
    assert strip.max_error > 10.0 and strip.rms_error > 1.0
    assert strip.at_bounds == [0, 1, 2, 3] and np.allclose(strip.theta, 85.0)
    record = strip.record()
    assert record["hinges_at_theta_bounds"] == [1, 2, 3, 4] and record["max_error_mm"] == strip.max_error


def test_unsnapped_hinges_on_straight_parts_and_the_error_shrinks_with_more_hinges():
    """The heart: with more hinges the polygon follows the lobes better (the error is measured, not
    assumed); the straight flanks get no snapped hinge."""
    coarse, fine = design_strip(heart(300.0), 9), design_strip(heart(300.0), 17)
    assert fine.max_error < coarse.max_error
    assert 0 < fine.snapped.sum() < len(fine.snapped)


def test_the_crease_pattern_is_the_reference_hinge_at_each_position(tmp_path):
    strip = design_strip(heart(300.0), 9)
    _, creases, labels = strip.crease_pattern()
    assert len(creases) == 2 * 9 and len(labels) == 9
    k = 4
    hinge = reference(theta=float(strip.theta[k]), s0=15.0)
    assert np.allclose(creases[2 * k + 1], hinge.upper.flat + [0.0, strip.positions[k]])
    record = write_strip(strip, tmp_path / "heart")
    layers = read_pattern_dxf(tmp_path / "heart" / "pattern.dxf")
    assert len(layers["CREASE"]) == 18 and len(layers["CUT"]) == 1
    assert (
        json.loads((tmp_path / "heart" / "strip.json").read_text())["max_error_mm"] == record["max_error_mm"]
    )
    assert np.all(strip.segment_gaps() > 0)


def test_hinges_too_close_for_their_creases_are_reported():
    """Steep hinges reach far along the strip at its edges: the gaps between their creases go negative."""
    target = polyline_target("line", [(0.0, 0.0), (300.0, 0.0)])
    strip = design_strip(target, 10, snapped=np.ones(10, bool))
    assert np.any(strip.segment_gaps() < 0)


def test_bad_strip_input_names_the_argument():
    target = heart(300.0)
    with pytest.raises(ValueError, match="n_hinges"):
        design_strip(target, 0)
    with pytest.raises(ValueError, match="n_hinges"):
        design_strip(target, 200)
    with pytest.raises(ValueError, match="theta_range"):
        design_strip(target, 5, theta_range=(80.0, 60.0))
    with pytest.raises(ValueError, match="positions"):
        design_strip(target, positions=[100.0, 105.0])
    with pytest.raises(ValueError, match="snapped"):
        design_strip(target, 5, snapped=[True, False])
    with pytest.raises(ValueError, match="target points"):
        StripTarget("bad", np.zeros((1, 2)))
