"""Tests of curvefold.geometry.isometry: the rulings route (eqs. 1–3) agrees with the reflection route."""

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon

from curvefold.designs.presets import cone_hinge, long_hinge, reference
from curvefold.geometry.creases import planar_crease
from curvefold.geometry.isometry import (
    InfeasibleStateError,
    _check_rulings_do_not_cross,
    ruled_isometric_panel,
)
from curvefold.geometry.rigid import apply

PRESETS = {"reference": reference, "long-hinge": long_hinge, "cone-hinge": cone_hinge}


@pytest.fixture(scope="module")
def ref():
    return reference()


def panel_points(design, n=300, seed=0):
    """Random points inside the flat panel."""
    rng = np.random.default_rng(seed)
    poly = design.panel.polygon
    minx, miny, maxx, maxy = poly.bounds
    p = rng.uniform([minx, miny], [maxx, maxy], (20 * n, 2))
    return p[shapely.contains_xy(poly, p[:, 0], p[:, 1])][:n]


def test_two_routes_agree(ref):
    """folded_state('reflection') and folded_state('rulings'): points < 1e-6 mm, rotation < 1e-6 rad."""
    design, preset = ref, "reference"
    a, b = design.folded_state("reflection"), design.folded_state("rulings")
    err = np.abs(a.panel_points - b.panel_points).max()
    print(
        f"\n{preset}: route disagreement {err:.2e} mm, rotation "
        f"{math.degrees(a.handle_rotation):.12f}° vs {math.degrees(b.handle_rotation):.12f}°, "
        f"mismatch {b.crease_mismatch:.2e} mm"
    )
    assert err < 1e-6
    assert abs(a.handle_rotation - b.handle_rotation) < 1e-6
    assert b.crease_mismatch < 1e-6
    # the folded panel is a different shape from the designed one, and both are isometric to the flat
    assert np.abs(a.panel_points - design.designed_state().panel_points).max() > 1.0


def test_rulings_route_converges_to_reflection(ref):
    """Ruled panel from a planar crease of n = 13, 25, 51 samples → reflection, error ↓ > 8×/doubling."""
    surface, plane = ref.surface, ref.lower.plane
    flat = panel_points(ref)
    target = apply(plane.reflection(), surface.to_3d(flat))
    designed = surface.to_3d(flat)
    errors, other = [], []
    sign = -ref.designed_fold_sign()
    for n in (13, 25, 51):
        crease = planar_crease(surface, plane, "c", samples=n)
        folded = ruled_isometric_panel(crease.flat, crease.xyz, ref.panel.polygon, sign, parameter=crease.u)
        errors.append(np.abs(folded.map_points(flat) - target).max())
        same = ruled_isometric_panel(crease.flat, crease.xyz, ref.panel.polygon, -sign, parameter=crease.u)
        other.append(np.abs(same.map_points(flat) - designed).max())
    print(
        f"\nreflection vs rulings, n = 13, 25, 51: {[f'{e:.2e}' for e in errors]} mm; "
        f"other sign vs designed surface: {[f'{e:.2e}' for e in other]} mm"
    )
    assert errors[0] / errors[1] > 8 and errors[1] / errors[2] > 8
    assert other[0] / other[1] > 8 and other[1] / other[2] > 8
    assert errors[-1] < 1e-6 and other[-1] < 1e-6


@pytest.mark.parametrize("preset", ["reference"])
def test_other_sign_reproduces_designed_surface(preset):
    """ruled_panel(designed_fold_sign) maps the flat panel onto the designed surface (< 1e-6 mm)."""
    design = PRESETS[preset]()
    flat = panel_points(design)
    ruled = design.ruled_panel(design.designed_fold_sign())
    assert np.abs(ruled.map_points(flat) - design.surface.to_3d(flat)).max() < 1e-6
    # eq. 3: cos φ = k/K along the crease
    ratio = ruled.geodesic_curvature / ruled.curvature
    np.testing.assert_allclose(np.cos(ruled.fold_angle), ratio, atol=1e-9)


def test_cone_hinge_routes_converge():
    """Cone hinge: the rulings route → the reflection route, error ↓ > 8× per doubling of n = 51, 101, 201."""
    design = cone_hinge()
    surface, plane = design.surface, design.lower.plane
    flat = panel_points(design)
    target = apply(plane.reflection(), surface.to_3d(flat))
    sign = -design.designed_fold_sign()
    errors = []
    for n in (51, 101, 201):
        crease = planar_crease(surface, plane, "c", samples=n)
        folded = ruled_isometric_panel(
            crease.flat, crease.xyz, design.panel.polygon, sign, parameter=crease.u
        )
        errors.append(np.abs(folded.map_points(flat) - target).max())
    a, b = design.folded_state("reflection"), design.folded_state("rulings")
    route_err = np.abs(a.panel_points - b.panel_points).max()
    print(
        f"\ncone-hinge: reflection vs rulings, n = 51, 101, 201: {[f'{e:.2e}' for e in errors]} mm; "
        f"design routes (101 samples) differ by {route_err:.2e} mm, rotation by "
        f"{abs(a.handle_rotation - b.handle_rotation):.2e} rad"
    )
    assert errors[0] / errors[1] > 8 and errors[1] / errors[2] > 8
    assert errors[-1] < 1e-7
    assert abs(a.handle_rotation - b.handle_rotation) < 1e-6


def test_long_hinge_rulings_route_meets_inflections():
    """Long hinge: the rigid crease inflects at the arc joints (K = 0), where eq. 3 is undefined."""
    design = long_hinge()
    assert design.route() == "reflection"
    with pytest.raises(InfeasibleStateError, match="K = 0"):
        design.folded_state("rulings")
    # the crease is an affine image of the directrix, so its curvature changes sign at each joint
    d1 = np.gradient(design.lower.xyz, design.lower.u, axis=0)
    d2 = np.gradient(d1, design.lower.u, axis=0)
    turning = np.cross(d1, d2) @ design.lower.plane.normal
    assert np.sum(np.diff(np.sign(turning[5:-5])) != 0) == 3


def test_ruled_panel_is_isometric(ref):
    """The folded ruled panel preserves distances between panel points (rel 1e-6)."""
    flat = panel_points(ref, 100, seed=3)
    folded = ref.ruled_panel(-ref.designed_fold_sign()).map_points(flat)
    i, j = np.triu_indices(len(flat), 1)
    d_flat = np.linalg.norm(flat[i] - flat[j], axis=1)
    d_3d = np.linalg.norm(folded[i] - folded[j], axis=1)
    # chord ≤ geodesic = flat distance, with equality for pairs on a common ruling or in a flat region
    assert np.all(d_3d <= d_flat * (1 + 1e-9))
    # and geodesic distances are recovered on nearby pairs (short chords: curvature error ≤ (κd)²/24)
    near = d_flat < 2.0
    assert np.abs(d_3d[near] / d_flat[near] - 1).max() < (2.0 / 55.0) ** 2 / 24 * 1.01


@pytest.mark.parametrize("theta", [30.0, 40.0, 50.0, 65.0, 75.0, 85.0])
def test_handle_rotation_formula(theta):
    """The folded state rotates the driven handle by φ* = 2·(180° − 2θ) about the hinge axis (1e-9°)."""
    design = reference(theta=theta)
    folded = design.folded_state("reflection")
    expected = (2 * (180.0 - 2 * theta)) % 360.0
    # for θ ∈ (0°, 90°) the formula already lies in (0°, 360°): no wrap-around happens
    assert expected == 2 * (180.0 - 2 * theta)
    assert math.degrees(folded.handle_rotation) == pytest.approx(expected, abs=1e-9)
    # the pose is a proper rotation about the hinge axis: axis points are fixed
    point, direction = design.hinge_axis
    pose = folded.handle_poses["top_handle"]
    line = point + np.outer([-50.0, 0.0, 50.0], direction)
    np.testing.assert_allclose(apply(pose, line), line, atol=1e-10)
    assert np.linalg.det(pose[:3, :3]) == pytest.approx(1.0, abs=1e-12)


def arc_points(radius, angles, plane="xy"):
    p = radius * np.column_stack([np.cos(angles), np.sin(angles)])
    return p if plane == "xy" else np.column_stack([p, np.zeros(len(p))])


def test_flat_more_curved_than_rigid_is_infeasible():
    """Flat crease of radius 20 with a rigid crease of radius 40 of equal length: k > K, eq. 3 has no φ."""
    length = 20.0 * np.pi / 2
    flat = arc_points(20.0, np.linspace(-np.pi / 4, np.pi / 4, 101))
    space = arc_points(40.0, np.linspace(-length / 80, length / 80, 101), "xyz")
    panel = Polygon(np.vstack([flat, [[0.0, 0.0]]]))
    with pytest.raises(InfeasibleStateError, match=r"\|k\| > K"):
        ruled_isometric_panel(flat, space, panel, 1)


def test_different_lengths_are_infeasible():
    """A rigid crease longer than the flat one cannot be reached without stretching."""
    flat = arc_points(41.0, np.linspace(-0.5, 0.5, 101))
    space = arc_points(40.0, np.linspace(-0.6, 0.6, 101), "xyz")
    panel = Polygon(np.vstack([flat, [[0.0, 0.0]]]))
    with pytest.raises(InfeasibleStateError, match="no stretch-free configuration"):
        ruled_isometric_panel(flat, space, panel, 1)


def cone_case(far_x):
    """Flat arc of radius 41 (CCW, panel inside) on a rigid circle of radius 40: a cone, rulings radial."""
    a = np.linspace(-np.pi / 6, np.pi / 6, 101)
    flat = arc_points(41.0, a)
    space = arc_points(40.0, a * 41.0 / 40.0, "xyz")
    half = 41.0 * np.sin(np.pi / 6)
    panel = Polygon(np.vstack([flat, [[far_x, half], [far_x, -half]]]))
    return flat, space, panel


def test_rulings_meeting_at_cone_apex():
    """τ = 0 and constant φ give β = 90°: radial rulings that cross at the centre if the panel contains it."""
    flat, space, panel = cone_case(far_x=20.0)
    for sign in (1, -1):
        ruled = ruled_isometric_panel(flat, space, panel, sign, parameter=np.linspace(-1, 1, len(flat)))
        # interior samples (the quintic splines' end derivatives are less accurate, ~4e-6 rad at the ends)
        np.testing.assert_allclose(ruled.ruling_angle[5:-5], np.pi / 2, atol=1e-6)
        np.testing.assert_allclose(ruled.torsion, 0.0, atol=1e-12)
        np.testing.assert_allclose(np.abs(ruled.fold_angle), np.arccos(40.0 / 41.0), atol=1e-9)
        # the rigid crease's radius over the flat one's is the cone's sin of half-angle: points map onto
        # a cone with apex on the circle's axis at height ±sqrt(41² − 40²) = ±9
        probe = np.array([[30.0, 0.0], [25.0, 3.0]])
        mapped = ruled.map_points(probe)
        r_flat = np.linalg.norm(probe, axis=1)
        apex_z = np.sign(mapped[0, 2]) * 9.0
        np.testing.assert_allclose(np.linalg.norm(mapped - [0.0, 0.0, apex_z], axis=1), r_flat, atol=1e-6)
    flat, space, panel = cone_case(far_x=-20.0)
    with pytest.raises(InfeasibleStateError, match="cross inside the panel"):
        ruled_isometric_panel(flat, space, panel, 1)


def test_check_rulings_do_not_cross_directly():
    """Two crossing flat segments raise; parallel ones do not."""
    base = np.array([[0.0, 0.0], [1.0, 0.0]])
    s = np.array([0.0, 1.0])
    crossing = np.array([[1.0, 1.0], [-1.0, 1.0]]) / np.sqrt(2)
    with pytest.raises(InfeasibleStateError, match="cross"):
        _check_rulings_do_not_cross(base, crossing, np.array([2.0, 2.0]), s)
    parallel = np.array([[0.0, 1.0], [0.0, 1.0]])
    _check_rulings_do_not_cross(base, parallel, np.array([2.0, 2.0]), s)
    # rulings that would cross only beyond their lengths do not count
    _check_rulings_do_not_cross(base, crossing, np.array([0.5, 0.5]), s)


def test_bad_sign_raises(ref):
    """The fold sign must be ±1."""
    with pytest.raises(ValueError, match="sign"):
        ruled_isometric_panel(ref.lower.flat, ref.lower.xyz, ref.panel.polygon, 0)
