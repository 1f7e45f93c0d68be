"""Shared helpers for the mechanics tests: irregular meshes, finite differences, a snapping arch."""

from __future__ import annotations

import numpy as np
import pytest
import triangle

from curvefold.mechanics import Material, Model, Shell, meshes


def irregular_rectangle(length: float, width: float, max_area: float, seed: int = 0):
    """Unstructured Delaunay mesh of a rectangle (``triangle``, quality 30°), interior points jittered."""
    box = {
        "vertices": np.array([[0, 0], [length, 0], [length, width], [0, width]], float),
        "segments": np.array([[0, 1], [1, 2], [2, 3], [3, 0]]),
    }
    out = triangle.triangulate(box, f"pq30a{max_area:.10f}")
    V, F = out["vertices"], out["triangles"]
    rng = np.random.default_rng(seed)
    interior = (V[:, 0] > 1e-9) & (V[:, 0] < length - 1e-9) & (V[:, 1] > 1e-9) & (V[:, 1] < width - 1e-9)
    h = np.sqrt(max_area)
    V = V.copy()
    V[interior] += 0.15 * h * rng.uniform(-1, 1, (interior.sum(), 2))
    e1, e2 = V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    cr = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    F = np.where((cr < 0)[:, None], F[:, ::-1], F)
    return np.column_stack([V, np.zeros(len(V))]), F


def central_difference_gradient(f, x, h):
    g = np.zeros_like(x)
    for i in range(len(x)):
        e = np.zeros_like(x)
        e[i] = h
        g[i] = (f(x + e) - f(x - e)) / (2 * h)
    return g


@pytest.fixture
def rng():
    return np.random.default_rng(1234)


def shallow_arch(n=20):
    """Pinned shallow cylindrical arch (R = 10, opening 0.4 rad, t = 0.05) under a crest line load."""
    V, F = meshes.cylinder_patch(10.0, 1.0, 0.4, n, 1)
    model = Model(Shell(V, F, 0.05, Material(1000.0, 0.0)))
    phi = np.arctan2(V[:, 0], V[:, 2])
    model.fix(np.flatnonzero(np.isclose(np.abs(phi), 0.2))).fix(np.arange(len(V)), "y")
    crest = np.flatnonzero(np.isclose(phi, 0.0))
    model.add_nodal_force(crest, [0.0, 0.0, -0.002])
    return model, crest
