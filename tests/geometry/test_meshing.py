"""Tests of curvefold.geometry.meshing: areas, tags, quality, sizes, refinement and input errors."""

import numpy as np
import pytest
from shapely.geometry import Polygon

from curvefold.geometry.meshing import FlatMesh, mesh_flat_region

LENGTH, WIDTH = 100.0, 40.0
R_INNER, R_OUTER, SWEEP = 100.0, 140.0, np.pi / 3


def rectangle() -> list[tuple[str, np.ndarray]]:
    """A 100 × 40 mm rectangle with one tag per side, counter-clockwise."""
    corners = np.array([[0, 0], [LENGTH, 0], [LENGTH, WIDTH], [0, WIDTH]], dtype=float)
    names = ["bottom", "right", "top", "left"]
    return [(name, np.array([corners[i], corners[(i + 1) % 4]])) for i, name in enumerate(names)]


def annular_sector() -> list[tuple[str, np.ndarray]]:
    """A region between two finely sampled arcs (the creases) and two straight ends."""
    theta = np.linspace(0.0, SWEEP, 400)
    inner = R_INNER * np.column_stack([np.cos(theta), np.sin(theta)])
    outer = (R_OUTER * np.column_stack([np.cos(theta), np.sin(theta)]))[::-1]
    return [
        ("crease_inner", inner),
        ("end_far", np.array([inner[-1], outer[0]])),
        ("crease_outer", outer),
        ("end_near", np.array([outer[-1], inner[0]])),
    ]


def min_angles_deg(mesh: FlatMesh) -> np.ndarray:
    corners = mesh.vertices[mesh.faces]
    angles = []
    for i in range(3):
        u = corners[:, (i + 1) % 3] - corners[:, i]
        w = corners[:, (i + 2) % 3] - corners[:, i]
        cos = np.einsum("ij,ij->i", u, w) / np.linalg.norm(u, axis=1) / np.linalg.norm(w, axis=1)
        angles.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return np.min(angles, axis=0)


def signed_area_from_edges(mesh: FlatMesh) -> float:
    edges = np.vstack(list(mesh.boundary_edges.values()))
    a, b = mesh.vertices[edges[:, 0]], mesh.vertices[edges[:, 1]]
    return 0.5 * float(np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]))


def assert_valid_mesh(mesh: FlatMesh) -> None:
    """Faces counter-clockwise, every boundary edge tagged once, no unused vertex."""
    a, b, c = (mesh.vertices[mesh.faces[:, i]] for i in range(3))
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    assert np.all(cross > 0)
    assert np.array_equal(np.unique(mesh.faces), np.arange(len(mesh.vertices)))
    directed = mesh.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    edges, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    boundary = {tuple(e) for e in edges[counts == 1].tolist()}
    tagged = [tuple(sorted(e)) for edges in mesh.boundary_edges.values() for e in edges.tolist()]
    assert len(tagged) == len(set(tagged)) == len(boundary)
    assert set(tagged) == boundary
    # Tagged edges are oriented like the faces, i.e. with the region on their left.
    face_edges = {tuple(e) for e in directed.tolist()}
    assert all(tuple(e) in face_edges for edges in mesh.boundary_edges.values() for e in edges.tolist())


def test_rectangle_area_tags_and_quality():
    mesh = mesh_flat_region(rectangle(), target_edge=5.0)
    assert_valid_mesh(mesh)
    assert mesh.area() == pytest.approx(LENGTH * WIDTH, rel=1e-12)
    assert signed_area_from_edges(mesh) == pytest.approx(LENGTH * WIDTH, rel=1e-12)
    assert set(mesh.boundary_edges) == {"bottom", "right", "top", "left"}
    v = mesh.vertices
    for tag, axis, value in [("bottom", 1, 0.0), ("right", 0, LENGTH), ("top", 1, WIDTH), ("left", 0, 0.0)]:
        assert np.allclose(v[mesh.boundary_edges[tag].ravel(), axis], value, atol=1e-12)
    assert min_angles_deg(mesh).min() >= 20.0
    assert mesh.edge_lengths().mean() == pytest.approx(5.0, rel=0.3)


def test_boundary_vertices_run_along_the_piece():
    mesh = mesh_flat_region(rectangle(), target_edge=4.0)
    left = mesh.boundary_vertices("left")
    y = mesh.vertices[left, 1]
    assert np.allclose(mesh.vertices[left, 0], 0.0)
    assert y[0] == pytest.approx(WIDTH) and y[-1] == pytest.approx(0.0)
    assert np.all(np.diff(y) < 0)
    assert len(left) == len(mesh.boundary_edges["left"]) + 1
    with pytest.raises(KeyError):
        mesh.boundary_vertices("nowhere")


def test_curved_region_keeps_the_curves_and_tags():
    pieces = annular_sector()
    mesh = mesh_flat_region(pieces, target_edge=4.0)
    assert_valid_mesh(mesh)
    polygon = Polygon(np.vstack([line[:-1] for _, line in pieces]))
    # The resampled boundary follows chords of the given polylines, sagitta h²/(8R) ≈ 0.02 mm.
    assert mesh.area() == pytest.approx(polygon.area, rel=2e-4)
    radius = np.linalg.norm(mesh.vertices, axis=1)
    assert np.allclose(radius[mesh.boundary_edges["crease_inner"].ravel()], R_INNER, atol=1e-3)
    assert np.allclose(radius[mesh.boundary_edges["crease_outer"].ravel()], R_OUTER, atol=1e-3)
    near = mesh.boundary_edges["end_near"].ravel()
    assert np.allclose(mesh.vertices[near, 1], 0.0, atol=1e-9)
    # Joints between pieces are mesh vertices.
    for _, line in pieces:
        assert np.min(np.linalg.norm(mesh.vertices - line[0], axis=1)) < 1e-9
    assert min_angles_deg(mesh).min() >= 20.0
    assert mesh.edge_lengths().mean() == pytest.approx(4.0, rel=0.3)
    inner_edges = mesh.boundary_edges["crease_inner"]
    lengths = np.linalg.norm(np.diff(mesh.vertices[inner_edges], axis=1)[:, 0], axis=1)
    assert lengths.mean() == pytest.approx(4.0, rel=0.15)


def test_either_orientation_of_the_loop_gives_the_same_mesh_area_and_tags():
    reversed_pieces = [(tag, line[::-1]) for tag, line in reversed(annular_sector())]
    mesh = mesh_flat_region(reversed_pieces, target_edge=6.0)
    assert_valid_mesh(mesh)
    assert signed_area_from_edges(mesh) > 0
    assert set(mesh.boundary_edges) == {"crease_inner", "crease_outer", "end_far", "end_near"}


def test_sharp_corners_within_one_piece_are_kept():
    corners = np.array([[0, 0], [LENGTH, 0], [LENGTH, WIDTH], [0, WIDTH], [0, 0]], dtype=float)
    mesh = mesh_flat_region([("outline", corners)], target_edge=7.0)
    assert mesh.area() == pytest.approx(LENGTH * WIDTH, rel=1e-12)
    assert set(mesh.boundary_edges) == {"outline"}


def test_joints_within_tolerance_are_accepted():
    pieces = rectangle()
    pieces[1] = ("right", pieces[1][1] + np.array([1e-9, -1e-9]) * 1e-1)
    mesh = mesh_flat_region(pieces, target_edge=10.0)
    assert mesh.area() == pytest.approx(LENGTH * WIDTH, rel=1e-9)


def test_refinement_near_a_tag_makes_smaller_elements_there():
    coarse = mesh_flat_region(rectangle(), target_edge=5.0)
    fine = mesh_flat_region(rectangle(), target_edge=5.0, refine_near=["left"], refine_factor=0.25)
    assert_valid_mesh(fine)
    assert min_angles_deg(fine).min() >= 20.0
    assert fine.area() == pytest.approx(LENGTH * WIDTH, rel=1e-12)

    def mean_edge_in(mesh: FlatMesh, x0: float, x1: float) -> float:
        centroid_x = mesh.vertices[mesh.faces].mean(axis=1)[:, 0]
        faces = mesh.faces[(centroid_x >= x0) & (centroid_x < x1)]
        return float(np.linalg.norm(mesh.vertices[faces[:, 0]] - mesh.vertices[faces[:, 1]], axis=1).mean())

    assert mean_edge_in(fine, 0.0, 5.0) == pytest.approx(1.25, rel=0.3)
    assert mean_edge_in(fine, 50.0, 100.0) == pytest.approx(5.0, rel=0.3)
    assert len(fine.boundary_edges["left"]) >= 3 * len(coarse.boundary_edges["left"])
    assert len(fine.boundary_edges["right"]) == len(coarse.boundary_edges["right"])


def test_holes_are_cut_out_and_tagged():
    theta = np.linspace(0.0, 2 * np.pi, 13)
    square_hole = [("hole", np.array([[40, 10], [40, 30], [60, 30], [60, 10], [40, 10]], dtype=float))]
    mesh = mesh_flat_region(rectangle(), target_edge=4.0, holes=[square_hole])
    assert_valid_mesh(mesh)
    assert mesh.area() == pytest.approx(LENGTH * WIDTH - 400.0, rel=1e-12)
    assert signed_area_from_edges(mesh) == pytest.approx(LENGTH * WIDTH - 400.0, rel=1e-12)
    hole_vertices = mesh.vertices[mesh.boundary_edges["hole"].ravel()]
    assert np.all((hole_vertices[:, 0] >= 40 - 1e-9) & (hole_vertices[:, 0] <= 60 + 1e-9))

    outside = [("hole", np.column_stack([150 + np.cos(theta), 20 + np.sin(theta)]))]
    with pytest.raises(ValueError, match="holes must lie inside"):
        mesh_flat_region(rectangle(), target_edge=4.0, holes=[outside])


def test_pieces_that_do_not_chain_are_rejected():
    pieces = rectangle()
    pieces[2] = ("top", pieces[2][1][::-1])
    with pytest.raises(ValueError, match="chain head to tail"):
        mesh_flat_region(pieces, target_edge=5.0)
    gap = rectangle()
    gap[1] = ("right", gap[1][1] + np.array([0.0, 0.1]))
    with pytest.raises(ValueError, match=r"piece 0 \('bottom'\)"):
        mesh_flat_region(gap, target_edge=5.0)


def test_self_intersecting_loop_is_rejected():
    bow_tie = np.array([[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]], dtype=float)
    with pytest.raises(ValueError, match="intersects itself"):
        mesh_flat_region([("edge", bow_tie)], target_edge=1.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"target_edge": 0.0}, "target_edge"),
        ({"target_edge": 5.0, "refine_factor": 1.5}, "refine_factor"),
        ({"target_edge": 5.0, "refine_near": ["nowhere"]}, "refine_near"),
        ({"target_edge": 5.0, "refine_near": ["left"], "refine_band": -1.0}, "refine_band"),
    ],
)
def test_bad_parameters_are_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        mesh_flat_region(rectangle(), **kwargs)


def test_bad_polylines_are_rejected():
    with pytest.raises(ValueError, match=r"\(k, 2\) polyline"):
        mesh_flat_region([("edge", np.zeros((1, 2)))], target_edge=1.0)
    with pytest.raises(ValueError, match="zero length"):
        mesh_flat_region([*rectangle(), ("dot", np.zeros((2, 2)))], target_edge=1.0)
