"""Intersection tests between triangle meshes (self-intersection of a state, panel against handles)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["edges_of", "point_triangle_distances", "segments_hit_triangles"]


def edges_of(faces: np.ndarray) -> np.ndarray:
    """Unique undirected edges (e, 2) of a triangle mesh's faces (m, 3)."""
    e = np.sort(np.vstack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0)


def segments_hit_triangles(
    seg_points: np.ndarray,
    segments: np.ndarray,
    tri_points: np.ndarray,
    triangles: np.ndarray,
    same_mesh: bool = False,
    margin: float = 1e-9,
) -> np.ndarray:
    """Pairs (k, 2) of (segment index, triangle index) where a segment crosses a triangle's interior.

    Args:
        seg_points: vertices (n, 3) [mm] the segments (e, 2) index; tri_points (p, 3) and triangles (m, 3)
            likewise. With `same_mesh`, pairs sharing a vertex are skipped (neighbours always touch).
        margin: relative tolerance that keeps touching at edges and vertices from counting as a hit.
    """
    a, b = seg_points[segments[:, 0]], seg_points[segments[:, 1]]
    mid, half = 0.5 * (a + b), 0.5 * np.linalg.norm(b - a, axis=1)
    t0, t1, t2 = (tri_points[triangles[:, i]] for i in range(3))
    centre = (t0 + t1 + t2) / 3.0
    radius = np.max([np.linalg.norm(t - centre, axis=1) for t in (t0, t1, t2)], axis=0)
    tree = cKDTree(mid)
    reach = float(radius.max() + half.max())
    candidates = tree.query_ball_point(centre, reach)
    tri_idx = np.repeat(np.arange(len(triangles)), [len(c) for c in candidates])
    seg_idx = np.fromiter((i for c in candidates for i in c), dtype=int, count=len(tri_idx))
    if same_mesh and len(seg_idx):
        shared = (segments[seg_idx][:, :, None] == triangles[tri_idx][:, None, :]).any(axis=(1, 2))
        seg_idx, tri_idx = seg_idx[~shared], tri_idx[~shared]
    if len(seg_idx) == 0:
        return np.zeros((0, 2), dtype=int)
    # Möller–Trumbore, vectorised over candidate pairs
    p, d = a[seg_idx], b[seg_idx] - a[seg_idx]
    v0, e1, e2 = t0[tri_idx], t1[tri_idx] - t0[tri_idx], t2[tri_idx] - t0[tri_idx]
    h = np.cross(d, e2)
    det = np.sum(e1 * h, axis=1)
    ok = np.abs(det) > 1e-14 * np.linalg.norm(d, axis=1) * np.linalg.norm(e1, axis=1) ** 2
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = p - v0
    u = np.sum(s * h, axis=1) * inv
    q = np.cross(s, e1)
    v = np.sum(d * q, axis=1) * inv
    t = np.sum(e2 * q, axis=1) * inv
    hit = ok & (u > margin) & (v > margin) & (u + v < 1 - margin) & (t > margin) & (t < 1 - margin)
    return np.column_stack([seg_idx[hit], tri_idx[hit]])


def point_triangle_distances(
    points: np.ndarray, tri_points: np.ndarray, triangles: np.ndarray, neighbours: int = 8
) -> np.ndarray:
    """Distance (n,) [mm] from each point (n, 3) to the nearest of a mesh's triangles.

    Exact for the `neighbours` triangles whose centroids are nearest; enough on meshes of even size.
    """
    if len(triangles) == 0:
        return np.full(len(points), np.inf)
    t0, t1, t2 = (tri_points[triangles[:, i]] for i in range(3))
    tree = cKDTree((t0 + t1 + t2) / 3.0)
    _, idx = tree.query(points, k=min(neighbours, len(triangles)))
    idx = idx.reshape(len(points), -1)
    p = np.repeat(points[:, None, :], idx.shape[1], axis=1)
    a, b, c = t0[idx], t1[idx], t2[idx]
    n = np.cross(b - a, c - a)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    height = np.sum((p - a) * n, axis=-1)
    foot = p - height[..., None] * n
    inside = np.ones(height.shape, dtype=bool)
    for e0, e1 in ((a, b), (b, c), (c, a)):
        inside &= np.sum(np.cross(e1 - e0, foot - e0) * n, axis=-1) >= 0
    best = np.where(inside, np.abs(height), np.inf)
    for e0, e1 in ((a, b), (b, c), (c, a)):
        d = e1 - e0
        s = np.clip(np.sum((p - e0) * d, axis=-1) / np.sum(d * d, axis=-1), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(p - (e0 + s[..., None] * d), axis=-1))
    return best.min(axis=1)
