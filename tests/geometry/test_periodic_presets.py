"""Periodically joined cones (Fig. 5B): one period is the cone hinge; more periods keep φ* = 2·(180° − 2θ)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from curvefold.designs.presets import DesignParameterError, cone_hinge, periodic_cones


def test_one_period_is_the_cone_hinge():
    one = periodic_cones(n_arcs=1, s0=30.0, apex_depth=150.0, mesh_size=3.0)
    cone = cone_hinge(s0=30.0, apex_depth=150.0, mesh_size=3.0)
    assert np.allclose(one.lower.xyz, cone.lower.xyz) and np.allclose(one.upper.xyz, cone.upper.xyz)


@pytest.mark.parametrize("n_arcs", [2, 3])
def test_periodic_cones_fold_by_the_closed_form_and_are_developable(n_arcs):
    d = periodic_cones(n_arcs=n_arcs, mesh_size=3.0)
    folded = d.states[1]
    assert math.degrees(folded.handle_rotation) == pytest.approx(100.0, abs=1e-9)
    # the flat development is isometric: mesh edges keep their length on the cone (to the chords' error)
    mesh = d.panel_mesh
    edges = np.vstack([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]]])
    flat = np.linalg.norm(np.diff(mesh.vertices[edges], axis=1)[:, 0], axis=1)
    space = np.linalg.norm(np.diff(d.surface.to_3d(mesh.vertices)[edges], axis=1)[:, 0], axis=1)
    assert np.abs(space / flat - 1).max() < 2e-3
    assert all(v["ok"] for v in d.verdicts())


def test_periodic_cones_check_their_parameters():
    with pytest.raises(DesignParameterError, match="n_arcs"):
        periodic_cones(n_arcs=0)
    with pytest.raises(DesignParameterError, match="apex_depth"):
        periodic_cones(apex_depth=10.0)
