"""Non-planar creases drawn in the flat pattern: eq. 2 with torsion, and honest infeasibility."""

from __future__ import annotations

import numpy as np
import pytest

from curvefold.designs.design import Design
from curvefold.designs.presets import reference
from curvefold.geometry.creases import crease_from_flat_curve
from curvefold.geometry.isometry import InfeasibleStateError


def nonplanar_reference(amplitude: float) -> Design:
    """The reference sample with its bottom crease pushed by an antisymmetric bump (mm) in the pattern."""
    d = reference()
    s = np.linspace(-30.0, 30.0, 25)
    z = np.interp(s, d.lower.u, d.lower.flat[:, 1]) + amplitude * np.sin(np.pi * s / 30) ** 2 * (s / 30)
    lower = crease_from_flat_curve(d.surface, np.column_stack([s, z]), "bottom_crease")
    return Design("nonplanar", d.surface, lower, d.upper, d.handle_width, d.thickness, d.hinge_axis)


@pytest.mark.parametrize(("amplitude", "tolerance"), [(0.3, 2e-5), (1.0, 3e-4)])
def test_designed_sign_rebuilds_the_cylinder_through_a_twisted_crease(amplitude, tolerance):
    """With τ ≠ 0, the designed sign of eq. 3 and the rulings of eq. 2 give back the cylinder itself."""
    d = nonplanar_reference(amplitude)
    assert d.route() == "rulings"
    ruled = d.ruled_panel(d.designed_fold_sign())
    assert np.abs(ruled.torsion).max() > 0.01 * amplitude  # the crease really is twisted
    points = d.panel_mesh.vertices
    assert np.abs(ruled.map_points(points) - d.surface.to_3d(points)).max() < tolerance


def test_folded_state_of_a_strong_bump_is_reported_infeasible():
    """A bump of 1 mm makes the folded state's rulings cross: an error naming where, not a shape."""
    d = nonplanar_reference(1.0)
    with pytest.raises(InfeasibleStateError, match=r"rulings from s = .* cross inside the panel"):
        d.folded_state("rulings")
    verdict = d.verdicts()[0]
    assert verdict["ok"] is False and "cross" in verdict["detail"]
