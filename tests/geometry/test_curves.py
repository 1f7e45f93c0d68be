"""Tests of curvefold.geometry.curves against circle closed forms and arc-length parametrisation."""

import numpy as np
import pytest

from curvefold.geometry.curves import SplineCurve, circular_arc, periodic_arcs

R, S0 = 55.0, 30.0


def central_difference(curve, s, h=1e-4):
    return (curve.point(s + h) - curve.point(s - h)) / (2 * h)


def test_circular_arc_lies_on_its_circle():
    """Points of circular_arc are at distance R from the origin, apex (0, R) at s = 0, length 2·s0."""
    arc = circular_arc(R, S0)
    s = np.linspace(arc.s_min, arc.s_max, 201)
    assert np.abs(np.linalg.norm(arc.point(s), axis=1) - R).max() < 1e-12 * R
    np.testing.assert_allclose(arc.point(np.array([0.0]))[0], [0.0, R], atol=1e-12)
    assert arc.s_min == -S0 and arc.length == pytest.approx(2 * S0, rel=1e-14)
    # the end points subtend the angle s0/R on each side of the apex
    end = [R * np.sin(S0 / R), R * np.cos(S0 / R)]
    np.testing.assert_allclose(arc.point(np.array([S0]))[0], end, atol=1e-12)


def test_circular_arc_curvature_and_tangent():
    """|κ| = 1/R (clockwise: κ < 0) and the tangent is the central-difference derivative of the point."""
    arc = circular_arc(R, S0)
    s = np.linspace(arc.s_min + 1e-3, arc.s_max - 1e-3, 101)
    np.testing.assert_allclose(arc.curvature(s), -1.0 / R, rtol=1e-14)
    np.testing.assert_allclose(central_difference(arc, s), arc.tangent(s), atol=1e-8)
    # dT/ds = κ N with N the left normal
    h = 1e-4
    dT = (arc.tangent(s + h) - arc.tangent(s - h)) / (2 * h)
    np.testing.assert_allclose(dT, arc.curvature(s)[:, None] * arc.normal(s), atol=1e-9)


def test_periodic_arcs_joints_and_alternating_curvature():
    """periodic_arcs: tangent continuous at joints, curvature alternating ∓1/R, each piece on a circle."""
    n = 4
    curve = periodic_arcs(R, 20.0, n)
    assert curve.length == pytest.approx(n * 40.0, rel=1e-14)
    joints = curve.s_min + 40.0 * np.arange(1, n)
    eps = 1e-9
    np.testing.assert_allclose(curve.tangent(joints - eps), curve.tangent(joints + eps), atol=1e-9)
    np.testing.assert_allclose(curve.point(joints - eps), curve.point(joints + eps), atol=1e-8)
    mids = curve.s_min + 40.0 * np.arange(n) + 20.0
    np.testing.assert_allclose(curve.curvature(mids), [-1 / R, 1 / R, -1 / R, 1 / R], rtol=1e-14)
    # tangent = derivative of the point everywhere, including across joints (C¹)
    s = np.linspace(curve.s_min + 1e-3, curve.s_max - 1e-3, 400)
    np.testing.assert_allclose(central_difference(curve, s), curve.tangent(s), atol=1e-8)
    # each piece's points are at distance R from that piece's centre p − N/κ
    for i in range(n):
        s_piece = curve.s_min + 40.0 * i + np.linspace(1.0, 39.0, 20)
        k = curve.curvature(s_piece)
        centre = curve.point(s_piece) + curve.normal(s_piece) / k[:, None]
        assert np.ptp(centre, axis=0).max() < 1e-10
    # the first piece is circular_arc itself
    s = np.linspace(-20.0, 20.0, 41)
    np.testing.assert_allclose(curve.point(s), circular_arc(R, 20.0).point(s), atol=1e-12)


def circle_points(n, radius=40.0, half_angle=np.pi / 3):
    a = np.linspace(-half_angle, half_angle, n)
    return radius * np.column_stack([np.sin(a), np.cos(a)])


def test_spline_on_circle_length_and_curvature():
    """SplineCurve through circle points: length = R·angle (rel 1e-6), κ → −1/R away from the ends."""
    radius = 40.0
    errors = []
    for n in (41, 81):
        curve = SplineCurve(circle_points(n, radius))
        assert curve.length == pytest.approx(radius * 2 * np.pi / 3, rel=1e-6)
        s = np.linspace(curve.s_min, curve.s_max, 2001)
        inner = (s > curve.s_min + 0.15 * curve.length) & (s < curve.s_max - 0.15 * curve.length)
        errors.append(np.abs(curve.curvature(s[inner]) * radius + 1).max())
        assert np.abs(np.linalg.norm(curve.point(s), axis=1) - radius).max() < 1e-4
    assert errors[0] < 1e-3
    assert errors[0] / errors[1] > 3.0  # the interpolation error falls ~ h²


def test_spline_is_parametrised_by_arc_length():
    """Chord between s and s + ds equals the circle-chord 2 sin(κ ds/2)/κ of an arc ds (rel 1e-8)."""
    curve = SplineCurve(circle_points(41))
    ds = 0.01
    s = np.arange(curve.s_min, curve.s_max - ds, 7 * ds)
    chord = np.linalg.norm(curve.point(s + ds) - curve.point(s), axis=1)
    k = curve.curvature(s + 0.5 * ds)
    expected = 2 * np.sin(0.5 * k * ds) / k
    assert np.abs(chord / expected - 1).max() < 1e-8
    # the same for the exact arcs
    arc = periodic_arcs(R, 20.0, 3)
    s = np.arange(arc.s_min, arc.s_max - ds, 7 * ds)
    chord = np.linalg.norm(arc.point(s + ds) - arc.point(s), axis=1)
    straddles = np.floor((s - arc.s_min) / 40.0) != np.floor((s + ds - arc.s_min) / 40.0)
    expected = 2 * R * np.sin(0.5 * ds / R)
    assert np.abs(chord[~straddles] / expected - 1).max() < 1e-10


@pytest.mark.parametrize(
    "build",
    [
        lambda: circular_arc(0.0, 1.0),
        lambda: circular_arc(-5.0, 1.0),
        lambda: circular_arc(R, np.pi * R),
        lambda: circular_arc(R, 4 * R),
        lambda: circular_arc(R, 0.0),
        lambda: periodic_arcs(R, 20.0, 0),
        lambda: SplineCurve(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 1.0]])),
        lambda: SplineCurve(np.array([[0.0, 0.0], [1.0, 0.0]])),
    ],
    ids=["R=0", "R<0", "s0=piR", "s0>piR", "s0=0", "n_arcs=0", "duplicate-points", "two-points"],
)
def test_bad_curve_inputs_raise(build):
    """Invalid radius, half length, arc count or spline points raise ValueError."""
    with pytest.raises(ValueError):
        build()


def test_outside_arc_length_raises():
    """Evaluating beyond [s_min, s_max] raises instead of extrapolating."""
    arc = circular_arc(R, S0)
    with pytest.raises(ValueError, match="outside the curve"):
        arc.point(np.array([S0 + 1.0]))
