"""The strip as a sheet of hinges: two independent computations of the snapped shape agree."""

from __future__ import annotations

import numpy as np
import pytest

from curvefold.designs.strip import (
    design_strip,
    letter_u,
    polyline_target,
    strip_apex,
    strip_polygon,
    strip_sheet,
    to_fold_plane,
)


@pytest.mark.parametrize(
    ("strip", "signs"),
    [
        (design_strip(letter_u(200.0), 5), {1}),
        # turns of both signs: hinges 2 (−1) and 4 (+1) snap, a segment joins arcs bulging either way
        (design_strip(polyline_target("zig", [(0, 0), (100, 0), (150, 60), (250, 0), (320, 0)]), 4), {-1, 1}),
    ],
    ids=["U", "both-signs"],
)
def test_the_sheet_folded_as_the_strip_snaps_has_the_strips_shape(strip, signs):
    """The sheet's stretch-free configuration (region poses composed hinge by hinge from each design's
    folded handle pose) puts the apex line, segments and panels, where the strip's closed-form polygon
    (corners ±g from each hinge, turning by ψ_i/2 at each) puts it, in the fold plane, to round-off;
    the last segment included."""
    sheet = strip_sheet(strip)
    folded = tuple(bool(f) for f in strip.snapped)
    assert set(strip.signs[strip.snapped].tolist()) == signs
    configuration = sheet.configuration(folded)
    assert configuration.poses, configuration.reasons
    s = np.linspace(0.0, strip.target.length, 501)
    points = strip_apex(strip, sheet, configuration.poses, folded, s)
    corners, turns = strip.corners()
    polygon, _ = strip_polygon(strip.target.length, corners, turns, s)
    assert np.abs(points[:, 0]).max() < 1e-9  # in the fold plane
    assert np.abs(to_fold_plane(strip, points) - polygon).max() < 1e-9
    placed = to_fold_plane(strip, points) @ strip.placement[0].T + strip.placement[1]
    last = s > strip.positions[-1] + strip.g
    assert np.abs(placed[last] - strip.shape(s[last])).max() < 1e-9


def test_a_strip_whose_creases_meet_is_refused_as_a_sheet():
    strip = design_strip(letter_u(200.0), 5)
    strip.positions = strip.positions.copy()
    strip.positions[1] = strip.positions[0] + 10.0
    with pytest.raises(ValueError, match="positions"):
        strip_sheet(strip)
