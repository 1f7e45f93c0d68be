"""Triangle-mesh topology for the shell: edges, face–edge incidence, neighbours, and input checks.

Conventions (used by the bending stencil):

* face ``f = (v0, v1, v2)``; its edge ``i`` is the edge *opposite* vertex ``v_i``, running from ``v_{i+1}`` to
  ``v_{i+2}`` (indices mod 3) in the face's orientation;
* every edge has a canonical direction, from its smaller to its larger vertex index; ``face_edge_sign[f, i]``
  is +1 when face ``f`` runs along edge ``i`` in that direction and −1 otherwise. On a consistently oriented
  mesh the two faces of an interior edge have opposite signs, which is what makes one director angle per edge
  well defined;
* ``opposite_vertex[f, i]`` is the vertex of the neighbouring face across edge ``i`` that is not on the edge,
  or −1 on a boundary edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


@dataclass(frozen=True)
class Topology:
    """Connectivity of an oriented, manifold triangle mesh.

    Attributes
    ----------
    faces: (m, 3) int
    edges: (ne, 2) int, canonical direction (smaller index first)
    face_edges: (m, 3) int, edge index of edge i (opposite vertex i) of each face
    face_edge_sign: (m, 3) float, ±1 (see module docstring)
    opposite_vertex: (m, 3) int, vertex across edge i, −1 on the boundary
    edge_faces: (ne, 2) int, the faces of each edge (second is −1 on the boundary)
    """

    n_vertices: int
    faces: NDArray[np.int64]
    edges: NDArray[np.int64]
    face_edges: NDArray[np.int64]
    face_edge_sign: NDArray[np.float64]
    opposite_vertex: NDArray[np.int64]
    edge_faces: NDArray[np.int64]

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def n_edges(self) -> int:
        return len(self.edges)

    @property
    def boundary_edges(self) -> NDArray[np.int64]:
        """Indices of the edges with one face."""
        return np.flatnonzero(self.edge_faces[:, 1] < 0)

    @property
    def boundary_vertices(self) -> NDArray[np.int64]:
        return np.unique(self.edges[self.boundary_edges])

    def find_edges(self, pairs: ArrayLike) -> NDArray[np.int64]:
        """Edge indices of vertex pairs (k, 2); raises ValueError for a pair that is not an edge."""
        pairs = np.sort(np.atleast_2d(np.asarray(pairs, dtype=np.int64)), axis=1)
        key = self.edges[:, 0] * self.n_vertices + self.edges[:, 1]
        order = np.argsort(key)
        q = pairs[:, 0] * self.n_vertices + pairs[:, 1]
        pos = np.clip(np.searchsorted(key[order], q), 0, len(key) - 1)
        found = key[order][pos] == q
        if not np.all(found):
            raise ValueError(f"vertex pairs {pairs[~found][:5].tolist()} are not edges of the mesh")
        return order[pos]

    def edges_within(self, vertices: ArrayLike, boundary_only: bool = True) -> NDArray[np.int64]:
        """Edges whose two vertices are both in ``vertices`` (boundary edges only by default)."""
        mask = np.zeros(self.n_vertices, dtype=bool)
        mask[np.asarray(vertices, dtype=np.int64)] = True
        sel = mask[self.edges[:, 0]] & mask[self.edges[:, 1]]
        if boundary_only:
            sel &= self.edge_faces[:, 1] < 0
        return np.flatnonzero(sel)


def build_topology(faces: ArrayLike, n_vertices: int) -> Topology:
    """Build and check the topology of a triangle mesh.

    Raises ValueError for faces referring to missing vertices, repeated vertices in a face, edges shared by
    more than two faces, inconsistently oriented neighbours, and non-manifold vertices (a vertex whose faces
    do not form one fan).
    """
    faces = np.asarray(faces)
    if faces.ndim != 2 or faces.shape[1] != 3 or len(faces) == 0:
        raise ValueError(f"faces must be a non-empty (m, 3) integer array, got shape {faces.shape}")
    if not np.issubdtype(faces.dtype, np.integer):
        raise ValueError("faces must be integers (vertex indices)")
    faces = faces.astype(np.int64)
    bad = np.flatnonzero(np.any((faces < 0) | (faces >= n_vertices), axis=1))
    if len(bad):
        raise ValueError(
            f"faces {bad[:5].tolist()} refer to vertices that do not exist (there are {n_vertices} vertices)"
        )
    rep = np.flatnonzero(
        (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    )
    if len(rep):
        raise ValueError(f"faces {rep[:5].tolist()} repeat a vertex (degenerate triangles)")

    m = len(faces)
    start = faces[:, [1, 2, 0]]  # edge i runs v_{i+1} -> v_{i+2}
    end = faces[:, [2, 0, 1]]
    lo, hi = np.minimum(start, end).ravel(), np.maximum(start, end).ravel()
    key = lo * n_vertices + hi
    uniq, inverse, counts = np.unique(key, return_inverse=True, return_counts=True)
    if np.any(counts > 2):
        k = uniq[np.flatnonzero(counts > 2)[0]]
        raise ValueError(
            f"non-manifold edge ({k // n_vertices}, {k % n_vertices}) is shared by more than two faces"
        )
    edges = np.stack([uniq // n_vertices, uniq % n_vertices], axis=1)
    face_edges = inverse.reshape(m, 3)
    sign = np.where(start < end, 1.0, -1.0)

    # faces of each edge, in order of appearance
    ne = len(edges)
    slots = np.arange(3 * m)
    order = np.argsort(inverse, kind="stable")
    first = np.full(ne, -1, dtype=np.int64)
    second = np.full(ne, -1, dtype=np.int64)
    sorted_edges = inverse[order]
    is_first = np.r_[True, sorted_edges[1:] != sorted_edges[:-1]]
    first[sorted_edges[is_first]] = slots[order][is_first]
    second[sorted_edges[~is_first]] = slots[order][~is_first]
    interior = second >= 0
    sf, ss = first[interior], second[interior]
    if np.any(sign.ravel()[sf] == sign.ravel()[ss]):
        e = np.flatnonzero(interior)[np.flatnonzero(sign.ravel()[sf] == sign.ravel()[ss])[0]]
        raise ValueError(
            f"faces {first[e] // 3} and {second[e] // 3} sharing edge {edges[e].tolist()} are oriented "
            "inconsistently; orient all faces the same way"
        )
    edge_faces = np.stack([first // 3, np.where(interior, second // 3, -1)], axis=1)

    opposite = np.full(3 * m, -1, dtype=np.int64)
    own = faces.ravel()  # vertex opposite edge slot (f, i) is faces[f, i]
    opposite[sf] = own[ss]
    opposite[ss] = own[sf]
    _check_vertex_fans(faces, n_vertices, edges, edge_faces)
    return Topology(
        n_vertices=n_vertices,
        faces=faces,
        edges=edges,
        face_edges=face_edges,
        face_edge_sign=sign,
        opposite_vertex=opposite.reshape(m, 3),
        edge_faces=edge_faces,
    )


def _check_vertex_fans(faces, n_vertices, edges, edge_faces) -> None:
    """Each vertex's faces must be connected through edges at that vertex (one fan, open or closed)."""
    m = len(faces)
    interior = np.flatnonzero(edge_faces[:, 1] >= 0)
    f, g = edge_faces[interior, 0], edge_faces[interior, 1]
    a_list, b_list = [], []
    for end in (0, 1):  # join the corners of f and g at each endpoint of their shared edge
        v = edges[interior, end]
        kf = np.argmax(faces[f] == v[:, None], axis=1)
        kg = np.argmax(faces[g] == v[:, None], axis=1)
        a_list.append(3 * f + kf)
        b_list.append(3 * g + kg)
    a, b = np.concatenate(a_list), np.concatenate(b_list)
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(3 * m, 3 * m))
    _, label = connected_components(graph, directed=False)
    pairs = np.unique(np.stack([faces.ravel(), label], axis=1), axis=0)
    n_fans = np.bincount(pairs[:, 0], minlength=n_vertices)
    bad = np.flatnonzero(n_fans > 1)
    if len(bad):
        raise ValueError(f"non-manifold vertices {bad[:5].tolist()}: their faces form more than one fan")
