"""Tests of curvefold.geometry.creases: planar creases lie on plane and surface; crease validation."""

import numpy as np
import pytest

from curvefold.designs.presets import cone_hinge, reference
from curvefold.geometry.creases import (
    InvalidCreaseError,
    check_creases_apart,
    crease_from_flat_curve,
    planar_crease,
)
from curvefold.geometry.rigid import Plane

DESIGNS = {"reference": reference, "cone-hinge": cone_hinge}


def polyline_length(x):
    return float(np.linalg.norm(np.diff(x, axis=0), axis=1).sum())


@pytest.fixture(scope="module")
def ref():
    return reference()


@pytest.mark.parametrize("preset", DESIGNS)
def test_planar_crease_on_plane_and_surface(preset):
    """planar_crease samples satisfy n·(x − p) = 0 to 1e-12 and xyz = to_3d(flat)."""
    design = DESIGNS[preset]()
    for crease in (design.lower, design.upper):
        scale = np.abs(crease.xyz).max()
        assert np.abs(crease.plane.signed_distance(crease.xyz)).max() < 1e-12 * scale
        np.testing.assert_allclose(design.surface.to_3d(crease.flat), crease.xyz, atol=1e-9)
        u, _ = design.surface.ruling_coordinates(crease.flat)
        np.testing.assert_allclose(u, crease.u, atol=1e-8)
        assert np.all(np.diff(crease.u) > 0)
        assert crease.u[0] == design.surface.u_min and crease.u[-1] == design.surface.u_max


@pytest.mark.parametrize("preset", DESIGNS)
def test_crease_flat_and_space_lengths_agree(preset):
    """Isometry: the crease is as long in the flat pattern as on the surface (rel 1e-6)."""
    design = DESIGNS[preset]()
    for crease in (design.lower, design.upper):
        flat, space = polyline_length(crease.flat), polyline_length(crease.xyz)
        assert space == pytest.approx(flat, rel=1e-6)
        assert crease.length == pytest.approx(flat, rel=1e-15)


def test_reference_crease_closed_form(ref):
    """On the cylinder the crease is z = g + (R − y)·tan θ (top) and its mirror (bottom)."""
    R, g, th = 55.0, 6.0, np.radians(65.0)
    for crease, sign in ((ref.upper, 1), (ref.lower, -1)):
        x, y, z = crease.xyz.T
        np.testing.assert_allclose(np.hypot(x, y), R, atol=1e-12)
        np.testing.assert_allclose(z, sign * (g + (R - y) * np.tan(th)), atol=1e-10)
        # flat pattern (s, z): s = R·atan2(x, y)
        np.testing.assert_allclose(crease.flat[:, 0], R * np.arctan2(x, y), atol=1e-10)


def test_plane_containing_rulings_raises(ref):
    """The plane x = 0 contains the cylinder's z rulings: not a crease across the sheet."""
    with pytest.raises(InvalidCreaseError, match="parallel to the ruling"):
        planar_crease(ref.surface, Plane(np.zeros(3), np.array([1.0, 0.0, 0.0])), "bad")


def test_plane_behind_cone_apex_raises():
    """A plane meeting some cone rulings behind the apex (v ≤ 0) is rejected."""
    design = cone_hinge()
    # a plane through the apex tilted so that it meets rulings on both sides of the apex
    plane = Plane(np.array([0.0, 0.0, -150.0]), np.array([1.0, 0.0, 0.05]))
    with pytest.raises(InvalidCreaseError, match="beyond the end of the surface"):
        planar_crease(design.surface, plane, "bad")


def test_flat_crease_spanning_the_sheet(ref):
    """A straight flat crease across the sheet lies on the surface and keeps its length."""
    crease = crease_from_flat_curve(ref.surface, np.array([[-30.0, -2.0], [0.0, 1.0], [30.0, 3.0]]), "c")
    assert crease.plane is None and not crease.is_planar
    np.testing.assert_allclose(crease.xyz, ref.surface.to_3d(crease.flat), atol=1e-12)
    assert polyline_length(crease.xyz) == pytest.approx(polyline_length(crease.flat), rel=1e-6)
    assert crease.u[0] == pytest.approx(-30.0, abs=1e-9) and crease.u[-1] == pytest.approx(30.0, abs=1e-9)


def test_flat_crease_stopping_short_raises(ref):
    """A flat curve ending before the last ruling does not span the sheet."""
    with pytest.raises(InvalidCreaseError, match="does not span"):
        crease_from_flat_curve(ref.surface, np.array([[-30.0, 0.0], [0.0, 1.0], [20.0, 2.0]]), "short")


def test_flat_crease_doubling_back_raises(ref):
    """A flat curve that goes back across rulings is rejected."""
    pts = np.array([[-30.0, 0.0], [10.0, 2.0], [-5.0, 4.0], [30.0, 6.0]])
    with pytest.raises(InvalidCreaseError, match="doubles back"):
        crease_from_flat_curve(ref.surface, pts, "zigzag")


def test_crossing_creases_raise(ref):
    """check_creases_apart raises for creases that cross, and accepts the reference pair."""
    a = crease_from_flat_curve(ref.surface, np.array([[-30.0, -5.0], [30.0, 5.0]]), "a")
    b = crease_from_flat_curve(ref.surface, np.array([[-30.0, 5.0], [30.0, -5.0]]), "b")
    with pytest.raises(InvalidCreaseError, match="cross or touch"):
        check_creases_apart(ref.surface, a, b)
    check_creases_apart(ref.surface, ref.lower, ref.upper)
    with pytest.raises(InvalidCreaseError, match="cross or touch"):
        check_creases_apart(ref.surface, ref.upper, ref.lower)
