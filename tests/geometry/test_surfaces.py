"""Tests of curvefold.geometry.surfaces: the flat development is an isometry (JᵀJ = I, chord errors)."""

import numpy as np
import pytest

from curvefold.geometry.curves import circular_arc, periodic_arcs
from curvefold.geometry.intersections import edges_of
from curvefold.geometry.meshing import mesh_flat_region
from curvefold.geometry.surfaces import GeneralizedCone, GeneralizedCylinder

R = 55.0
APEX_DEPTH = 150.0
CONE_HALF_ANGLE = np.arctan(R / APEX_DEPTH)  # the cone over the centred arc is a right circular cone
CONE_R = (140.0, 180.0)  # distances from the apex covered in the tests


def cylinder_arc():
    return GeneralizedCylinder(circular_arc(R, 30.0))


def cylinder_periodic():
    return GeneralizedCylinder(periodic_arcs(R, 20.0, 4))


def cone_arc():
    return GeneralizedCone(circular_arc(R, 30.0), (0.0, 0.0, -APEX_DEPTH))


SURFACES = {"cylinder-arc": cylinder_arc, "cylinder-periodic": cylinder_periodic, "cone-arc": cone_arc}


def random_flat_points(surface, n=200, seed=0):
    """Flat points b(u) + v·d(u) for random u (away from the end rulings) and v."""
    rng = np.random.default_rng(seed)
    margin = 0.01 * (surface.u_max - surface.u_min)
    u = rng.uniform(surface.u_min + margin, surface.u_max - margin, n)
    v = rng.uniform(*CONE_R, n) if isinstance(surface, GeneralizedCone) else rng.uniform(-25.0, 25.0, n)
    base, d = surface.ruling_flat(u)
    return base + v[:, None] * d


def jacobian(surface, flat, h=1e-4):
    """Central-difference Jacobian (n, 3, 2) of to_3d."""
    cols = []
    for e in (np.array([h, 0.0]), np.array([0.0, h])):
        cols.append((surface.to_3d(flat + e) - surface.to_3d(flat - e)) / (2 * h))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("name", SURFACES)
def test_to_3d_is_isometric(name):
    """JᵀJ = I (to 1e-7) for the central-difference Jacobian of to_3d at random flat points."""
    surface = SURFACES[name]()
    flat = random_flat_points(surface)
    J = jacobian(surface, flat)
    JtJ = np.einsum("nki,nkj->nij", J, J)
    err = np.abs(JtJ - np.eye(2)).max()
    print(f"\n{name}: max |JᵀJ − I| = {err:.2e}")
    assert err < 1e-7


@pytest.mark.parametrize("name", SURFACES)
def test_ruling_flat_maps_to_ruling(name):
    """to_3d(b + v·d) = B + v·D and ruling_coordinates inverts the development."""
    surface = SURFACES[name]()
    rng = np.random.default_rng(1)
    u = rng.uniform(surface.u_min, surface.u_max, 50)
    v = rng.uniform(*CONE_R, 50) if name == "cone-arc" else rng.uniform(-25, 25, 50)
    b, d = surface.ruling_flat(u)
    B, D = surface.ruling(u)
    np.testing.assert_allclose(np.linalg.norm(D, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(surface.to_3d(b + v[:, None] * d), B + v[:, None] * D, atol=1e-9)
    uu, vv = surface.ruling_coordinates(b + v[:, None] * d)
    np.testing.assert_allclose(uu, u, atol=1e-8)
    np.testing.assert_allclose(vv, v, atol=1e-9)


@pytest.mark.parametrize("name", SURFACES)
def test_normal_is_unit_and_orthogonal(name):
    """normal() is a unit vector orthogonal to both Jacobian columns and equals ∂S/∂x × ∂S/∂y normalised."""
    surface = SURFACES[name]()
    flat = random_flat_points(surface, seed=2)
    n = surface.normal(flat)
    J = jacobian(surface, flat)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    assert np.abs(np.einsum("nk,nki->ni", n, J)).max() < 1e-7
    cross = np.cross(J[:, :, 0], J[:, :, 1])
    cross /= np.linalg.norm(cross, axis=1, keepdims=True)
    np.testing.assert_allclose(n, cross, atol=1e-7)


def test_cylinder_normal_points_to_axis_at_apex():
    """On the arc cylinder the normal at the apex ruling is −y (towards the arc's centre)."""
    n = cylinder_arc().normal(np.array([[0.0, 3.0]]))
    np.testing.assert_allclose(n[0], [0.0, -1.0, 0.0], atol=1e-14)


def rectangle(u0, u1, v0, v1):
    c = np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]])
    return [(f"side{i}", np.array([c[i], c[(i + 1) % 4]])) for i in range(4)]


def sector(cone, r0, r1):
    p0, p1 = cone.psi_range
    m = 0.02 * (p1 - p0)
    psi = np.linspace(p0 + m, p1 - m, 400)
    d = np.column_stack([np.sin(psi), np.cos(psi)])
    return [
        ("inner", r0 * d),
        ("end", np.array([r0 * d[-1], r1 * d[-1]])),
        ("outer", (r1 * d)[::-1]),
        ("start", np.array([r1 * d[0], r0 * d[0]])),
    ]


def region(name, surface):
    if name == "cylinder-arc":
        return rectangle(-29.5, 29.5, -20.0, 20.0)
    if name == "cylinder-periodic":
        return rectangle(-19.5, 139.5, -20.0, 20.0)
    return sector(surface, *CONE_R)


def max_curvature(name, a, b):
    """Largest principal curvature of the surface on the edge ab (1/R, or cos α/(r sin α) on the cone)."""
    if name != "cone-arc":
        return np.full(len(a), 1.0 / R)
    r = np.minimum(np.linalg.norm(a, axis=1), np.linalg.norm(b, axis=1))
    return np.cos(CONE_HALF_ANGLE) / (r * np.sin(CONE_HALF_ANGLE))


def relative_chord_errors(surface, flat, edges):
    a, b = flat[edges[:, 0]], flat[edges[:, 1]]
    xyz = surface.to_3d(flat)
    L = np.linalg.norm(b - a, axis=1)
    C = np.linalg.norm(xyz[edges[:, 1]] - xyz[edges[:, 0]], axis=1)
    return 1.0 - C / L, L, a, b


@pytest.mark.parametrize("name", SURFACES)
def test_mesh_chords_bounded_by_curvature(name):
    """Each mapped mesh edge of flat length h is a chord of a surface curve: 0 ≤ 1 − c/h ≤ (κh)²/24."""
    surface = SURFACES[name]()
    worst, attained = [], []
    for h in (4.0, 2.0, 1.0):
        mesh = mesh_flat_region(region(name, surface), h)
        rel, L, a, b = relative_chord_errors(surface, mesh.vertices, edges_of(mesh.faces))
        bound = (max_curvature(name, a, b) * L) ** 2 / 24
        assert rel.min() > -1e-12  # a chord is never longer than the curve
        worst.append(rel.max())
        attained.append((rel / bound).max())
    print(
        f"\n{name}: max relative chord error at h = 4, 2, 1 mm: "
        + ", ".join(f"{e:.3e}" for e in worst)
        + "; max error/bound: "
        + ", ".join(f"{q:.7f}" for q in attained)
    )
    assert max(attained) <= 1.0 + 1e-4
    # edges along the curved direction attain the bound, so it is tight, not vacuous
    assert min(attained) > 0.99


def structured_grid(name, surface, n):
    """A triangulated (n+1) × (n+1) grid over the test region, with its edges."""
    i, j = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    i, j = i.ravel(), j.ravel()
    if name == "cone-arc":
        p0, p1 = surface.psi_range
        m = 0.02 * (p1 - p0)
        psi = p0 + m + (p1 - p0 - 2 * m) * i
        r = CONE_R[0] + (CONE_R[1] - CONE_R[0]) * j
        flat = r[:, None] * np.column_stack([np.sin(psi), np.cos(psi)])
    else:
        (u0, _), (u1, _) = region(name, surface)[0][1]
        flat = np.column_stack([u0 + (u1 - u0) * i, -20.0 + 40.0 * j])
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    faces = np.vstack([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    return flat, edges_of(faces)


@pytest.mark.parametrize("name", SURFACES)
def test_chord_error_is_second_order(name):
    """On a structured grid the max relative chord error falls by ≈ 4 (3.8–4.2) each time h halves."""
    surface = SURFACES[name]()
    worst = []
    for n in (10, 20, 40):
        flat, edges = structured_grid(name, surface, n)
        rel, *_ = relative_chord_errors(surface, flat, edges)
        worst.append(rel.max())
    ratios = [worst[0] / worst[1], worst[1] / worst[2]]
    print(f"\n{name}: structured-grid chord errors {[f'{e:.3e}' for e in worst]}, ratios {ratios}")
    assert all(3.8 < q < 4.2 for q in ratios)


def test_cone_apex_in_directrix_plane_raises():
    """A cone whose apex lies in the directrix plane z = 0 is rejected."""
    with pytest.raises(ValueError, match="off the directrix plane"):
        GeneralizedCone(circular_arc(R, 30.0), (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="off the directrix plane"):
        GeneralizedCone(circular_arc(R, 30.0), (10.0, -20.0, 1e-12))


def test_cone_development_of_right_cone():
    """A right circular cone develops to a sector of angle 2π·sin α · (arc angle)/(2π) = sin α · 2s0/R."""
    cone = cone_arc()
    sweep = cone.psi_range[1] - cone.psi_range[0]
    assert sweep == pytest.approx(np.sin(CONE_HALF_ANGLE) * 60.0 / R, rel=1e-10)
