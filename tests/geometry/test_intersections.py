"""Tests of curvefold.geometry.intersections: segment–triangle crossings on synthetic configurations."""

import numpy as np

from curvefold.geometry.intersections import edges_of, segments_hit_triangles

TRI_POINTS = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
TRI = np.array([[0, 1, 2]])


def hits(a, b, **kw):
    seg_points = np.array([a, b], dtype=float)
    return segments_hit_triangles(seg_points, np.array([[0, 1]]), TRI_POINTS, TRI, **kw)


def test_crossing_segment_hits():
    """A segment piercing the triangle's interior is reported as (segment 0, triangle 0)."""
    np.testing.assert_array_equal(hits([0.25, 0.25, -1.0], [0.25, 0.25, 1.0]), [[0, 0]])
    # oblique, and reversed direction
    np.testing.assert_array_equal(hits([0.6, 0.1, 0.5], [0.0, 0.2, -0.5]), [[0, 0]])


def test_miss_outside_triangle():
    """A segment crossing the triangle's plane outside the triangle, or stopping short of it, misses."""
    assert len(hits([0.8, 0.8, -1.0], [0.8, 0.8, 1.0])) == 0
    assert len(hits([0.25, 0.25, 0.5], [0.25, 0.25, 1.0])) == 0


def test_touching_does_not_hit():
    """Touching at an end point, through an edge or a vertex is not a crossing."""
    assert len(hits([0.25, 0.25, 0.0], [0.25, 0.25, 1.0])) == 0  # ends on the triangle
    assert len(hits([0.5, 0.0, -1.0], [0.5, 0.0, 1.0])) == 0  # through an edge
    assert len(hits([0.0, 0.0, -1.0], [0.0, 0.0, 1.0])) == 0  # through a vertex
    assert len(hits([0.2, 0.0, 0.0], [0.7, 0.0, 0.0])) == 0  # along an edge


def test_parallel_offset_does_not_hit():
    """A segment parallel to the triangle's plane (offset or in-plane) never crosses it."""
    assert len(hits([0.1, 0.1, 0.1], [0.5, 0.3, 0.1])) == 0
    assert len(hits([0.1, 0.1, 0.0], [0.3, 0.3, 0.0])) == 0


def test_adjacent_triangles_same_mesh():
    """In one flat mesh, edges of neighbouring triangles never count; a fold through the sheet does."""
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    edges = edges_of(faces)
    assert len(edges) == 5
    assert len(segments_hit_triangles(points, edges, points, faces, same_mesh=True)) == 0
    # a third triangle folded through the first: its edge (4, 5) pierces face 0 away from shared vertices
    points = np.vstack([points, [[0.7, 0.3, -0.5], [0.7, 0.3, 0.5], [2.0, 0.3, 0.0]]])
    faces = np.vstack([faces, [[4, 5, 6]]])
    found = segments_hit_triangles(points, edges_of(faces), points, faces, same_mesh=True)
    pierce = [tuple(edges_of(faces)[s]) for s, t in found if t == 0]
    assert (4, 5) in pierce
    # without same_mesh the shared-edge neighbours still do not cross (they only touch)
    flat_faces = faces[:2]
    assert len(segments_hit_triangles(points, edges_of(flat_faces), points, flat_faces)) == 0


def test_many_pairs_vectorised():
    """A grid of vertical segments over the triangle: exactly those strictly inside hit."""
    xs = np.linspace(0.05, 0.95, 10)
    x, y = np.meshgrid(xs, xs)
    x, y = x.ravel(), y.ravel()
    lows = np.column_stack([x, y, -np.ones_like(x)])
    highs = np.column_stack([x, y, np.ones_like(x)])
    seg_points = np.vstack([lows, highs])
    segments = np.column_stack([np.arange(len(x)), len(x) + np.arange(len(x))])
    found = segments_hit_triangles(seg_points, segments, TRI_POINTS, TRI)
    inside = np.flatnonzero(x + y < 1 - 1e-9)
    np.testing.assert_array_equal(np.sort(found[:, 0]), inside)
