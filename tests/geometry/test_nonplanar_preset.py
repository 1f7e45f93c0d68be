"""The bump-crease preset (Fig. 5E): a non-planar fixed crease, its second stretch-free state by eqs. 2–3,
checked against the reflection route, the isometry of the flat panel, and honest verdicts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curvefold.designs.presets import DesignParameterError, bump_crease, reference
from curvefold.geometry.creases import InvalidCreaseError


def _edge_lengths(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    edges = np.vstack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    return np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=1)


def test_without_a_bump_the_rulings_route_gives_the_reflected_reference():
    """a = 0: eqs. 2–3 along the resampled crease agree with the reference's reflection (another route)."""
    d = bump_crease(bump_amplitude=0.0, mesh_size=3.0)
    assert d.route() == "rulings"
    folded = d.folded_state("rulings")
    ref = reference(mesh_size=3.0)
    flat = d.panel_mesh.vertices
    reflected = ref.panel_map("folded", "reflection")(flat)
    assert np.abs(folded.panel_points - reflected).max() < 1e-5
    assert math.degrees(folded.handle_rotation) == pytest.approx(100.0, abs=1e-4)


def test_a_feasible_bump_is_isometric_and_keeps_the_fixed_crease():
    """The folded panel of a 0.5 mm bump: mesh edges as long as in the designed state (to the chords'
    O((κh)²) error), the fixed crease where it was, and a shape the bump has really changed."""
    d = bump_crease(bump_amplitude=0.5, bump_width=20.0, mesh_size=3.0)
    verdict = d.verdicts()[0]
    assert verdict["check"] == "second stretch-free state exists" and verdict["ok"]
    folded = d.states[1]
    faces = d.panel_mesh.faces
    designed = d.surface.to_3d(d.panel_mesh.vertices)
    strain = _edge_lengths(folded.panel_points, faces) / _edge_lengths(designed, faces) - 1
    assert np.abs(strain).max() < 2e-3
    bottom = d.panel_mesh.boundary_vertices(d.lower.name)
    # the mesh's crease vertices lie on the crease polyline, within its chord error (~1e-5 mm) of the spline
    assert np.abs(folded.panel_points[bottom] - designed[bottom]).max() < 1e-4
    planar = bump_crease(bump_amplitude=0.0, mesh_size=3.0).states[1]
    assert abs(math.degrees(folded.handle_rotation - planar.handle_rotation)) > 1.0


def test_the_top_handle_cannot_stay_rigid_and_the_verdict_says_so():
    """The folded panel carries the planar top crease off its shape: the rigid-handle check fails."""
    d = bump_crease(bump_amplitude=0.5, bump_width=20.0, mesh_size=3.0)
    rigid = d.verdicts()[1]
    assert rigid["check"] == "both handles stay rigid in the folded state"
    assert rigid["ok"] is False and d.states[1].crease_mismatch > 1e-3 * d.upper.length


@pytest.mark.parametrize(("amplitude", "width"), [(2.0, 20.0), (0.2, 12.0), (-1.0, 20.0)])
def test_bumps_whose_rulings_cross_are_reported_infeasible(amplitude, width):
    """Beyond a narrow window the folded state's rulings cross: a failed verdict naming where, never ok."""
    verdict = bump_crease(bump_amplitude=amplitude, bump_width=width, mesh_size=3.0).verdicts()[0]
    assert verdict["ok"] is False and "cross inside the panel" in verdict["detail"]


def test_a_spline_through_points_of_the_planar_crease_is_the_planar_crease():
    """crease_points on the reference's bottom crease: the spline follows it and the folded state agrees
    with the reflection to the spline's interpolation error."""
    ref = reference(mesh_size=3.0)
    u = np.linspace(-30.0, 30.0, 31)
    points = np.column_stack([u, np.interp(u, ref.lower.u, ref.lower.flat[:, 1])])
    d = bump_crease(crease_points=points, mesh_size=3.0)
    assert "bump_amplitude" not in d.parameters and len(d.parameters["crease_points"]) == 31
    folded = d.folded_state("rulings")
    reflected = ref.panel_map("folded", "reflection")(d.panel_mesh.vertices)
    assert np.abs(folded.panel_points - reflected).max() < 0.05


def test_bad_bump_input_names_the_parameter():
    with pytest.raises(DesignParameterError, match="bump_width"):
        bump_crease(bump_width=0.0)
    with pytest.raises(DesignParameterError, match="bump_amplitude"):
        bump_crease(bump_amplitude=7.0)
    with pytest.raises(ValueError, match="crease_points"):
        bump_crease(crease_points=[(0.0, 1.0)])
    with pytest.raises(InvalidCreaseError, match="does not span"):
        bump_crease(crease_points=[(-20.0, -15.0), (0.0, -6.0), (20.0, -15.0)])
