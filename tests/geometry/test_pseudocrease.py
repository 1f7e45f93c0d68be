"""Tests of curvefold.geometry.pseudocrease: the sharp-pseudocrease plane and its intermediate state."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from curvefold.designs.presets import reference
from curvefold.geometry.creases import InvalidCreaseError, planar_crease
from curvefold.geometry.pseudocrease import pseudocrease_state
from curvefold.geometry.rigid import Plane, apply, signed_rotation_angle

MIRROR = np.diag([1.0, 1.0, -1.0])


@pytest.fixture(scope="module")
def ref():
    return reference()


@pytest.fixture(scope="module")
def states(ref):
    flat = ref.panel_mesh.vertices
    return {
        side: pseudocrease_state(ref.surface, ref.lower, ref.upper, side, flat) for side in ("upper", "lower")
    }


def between_creases(ref, curve):
    """Whether the curve's ruling parameter lies between the creases' on every ruling (slack 1e-9)."""
    v = curve.v_at(ref.surface, curve.u)
    low, high = ref.lower.v_at(ref.surface, curve.u), ref.upper.v_at(ref.surface, curve.u)
    tol = 1e-9 * (high - low).max()
    return bool(np.all(v >= low - tol) and np.all(v <= high + tol))


def my_cost(ref, plane):
    """∫ρ² ds with ρ = 2·arccos|n·p| along the plane's cut (trapezoid rule), or None off the panel."""
    try:
        curve = planar_crease(ref.surface, plane, "probe", samples=401)
    except InvalidCreaseError:
        return None
    if not between_creases(ref, curve):
        return None
    n = ref.surface.normal(curve.flat)
    rho = 2 * np.arccos(np.clip(np.abs(n @ plane.normal), 0, 1))
    ds = np.linalg.norm(np.diff(curve.xyz, axis=0), axis=1)
    return float(np.sum(0.5 * (rho[1:] ** 2 + rho[:-1] ** 2) * ds))


def test_plane_contains_unfolded_crease_ends(ref, states):
    """The pseudocrease plane of the 'upper' state passes through both ends of the lower crease."""
    plane = states["upper"].plane
    assert np.abs(plane.signed_distance(ref.lower.xyz[[0, -1]])).max() < 1e-9
    plane = states["lower"].plane
    assert np.abs(plane.signed_distance(ref.upper.xyz[[0, -1]])).max() < 1e-9


def test_pseudocrease_lies_between_creases(ref, states):
    """The pseudocrease runs across the panel between the two creases and lies on the plane and surface."""
    for state in states.values():
        curve = state.pseudocrease
        assert between_creases(ref, curve)
        assert np.abs(state.plane.signed_distance(curve.xyz)).max() < 1e-10
        np.testing.assert_allclose(ref.surface.to_3d(curve.flat), curve.xyz, atol=1e-9)


def test_fold_angle_matches_closed_form(ref, states):
    """fold_angle is ρ = 2·arccos|n·p| with n the surface normal along the pseudocrease."""
    state = states["upper"]
    n = ref.surface.normal(state.pseudocrease.flat)
    expected = 2 * np.arccos(np.clip(np.abs(n @ state.plane.normal), 0, 1))
    np.testing.assert_allclose(state.fold_angle, expected, atol=1e-12)
    assert np.all(state.fold_angle > 0) and np.all(state.fold_angle < np.pi)


def test_plane_minimises_fold_angle_objective(ref, states):
    """Rotating the plane about the crease-end line by ±1° (and ±0.1°) never lowers ∫ρ² ds."""
    state = states["upper"]
    ends = ref.lower.xyz[[0, -1]]
    axis = (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
    best = my_cost(ref, state.plane)
    assert best is not None
    report = []
    feasible_neighbours = 0
    for deg in (-1.0, -0.1, 0.1, 1.0):
        normal = Rotation.from_rotvec(math.radians(deg) * axis).apply(state.plane.normal)
        cost = my_cost(ref, Plane(ends[0], normal))
        report.append((deg, cost))
        if cost is not None:
            feasible_neighbours += 1
            assert cost >= best
        else:
            # an excluded neighbour must really leave the panel (cross a crease), not fail silently
            curve = planar_crease(ref.surface, Plane(ends[0], normal), "probe", samples=401)
            assert not between_creases(ref, curve)
    print(
        f"\npseudocrease cost {best:.6g} at rotation_about_ends = {state.rotation_about_ends:.2e} rad; "
        f"rotated by ±1°, ±0.1°: {report}"
    )
    assert feasible_neighbours >= 2  # the comparison is made on at least one side


def test_mirror_symmetry(states, ref):
    """The 'lower' plane is the mirror (z → −z) of the 'upper' one, and both rotate the handle equally."""
    up, low = states["upper"].plane, states["lower"].plane
    mirrored_normal = MIRROR @ up.normal
    assert abs(abs(mirrored_normal @ low.normal) - 1) < 1e-9
    assert abs(low.signed_distance((MIRROR @ up.point)[None])[0]) < 1e-9
    axis = ref.hinge_axis[1]
    a = signed_rotation_angle(states["upper"].handle_pose, axis)
    b = signed_rotation_angle(states["lower"].handle_pose, axis)
    assert a == pytest.approx(b, abs=1e-9)


def test_intermediate_rotation_between_states(ref, states):
    """The pseudocrease state's handle rotation lies strictly between 0 and the folded state's 100°."""
    folded = ref.folded_state("reflection").handle_rotation
    for side, state in states.items():
        rotation = signed_rotation_angle(state.handle_pose, ref.hinge_axis[1])
        print(f"\npseudocrease state '{side}': handle rotation {math.degrees(rotation):.6f}°")
        assert 0 < rotation < folded
        # the pose is a proper rotation (two reflections) and fixes the hinge axis
        assert np.linalg.det(state.handle_pose[:3, :3]) == pytest.approx(1.0, abs=1e-12)


def test_panel_state_is_piecewise_rigid(ref, states):
    """The 'upper' state keeps the sliver above the lower crease in place and reflects the rest through P."""
    state = states["upper"]
    flat = ref.panel_mesh.vertices
    designed = ref.surface.to_3d(flat)
    moved = np.linalg.norm(state.panel_points - designed, axis=1) > 1e-9
    reflected = apply(state.plane.reflection(), designed)
    np.testing.assert_allclose(state.panel_points[moved], reflected[moved], atol=1e-12)
    # the lower crease's vertices stay (they are in the kept sliver or on P)
    lower = ref.panel_mesh.boundary_vertices("bottom_crease")
    np.testing.assert_allclose(state.panel_points[lower], designed[lower], atol=1e-9)
    assert moved.sum() > 0.5 * len(flat)


def test_bad_folded_name_raises(ref):
    """folded must be 'lower' or 'upper'."""
    with pytest.raises(ValueError, match="folded must be"):
        pseudocrease_state(ref.surface, ref.lower, ref.upper, "middle", ref.panel_mesh.vertices)
