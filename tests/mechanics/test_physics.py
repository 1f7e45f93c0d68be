"""Closed-form energies of the shell model: rigid motions, uniform stretching, bending to a cylinder."""

import numpy as np
import pytest
from conftest import irregular_rectangle
from scipy.spatial.transform import Rotation

from curvefold.mechanics import Material, Model, Shell, solve


def curved_irregular_shell(rest="as_given"):
    V, F = irregular_rectangle(2.0, 1.0, 0.02, seed=3)
    x, y = V[:, 0] - 1.0, V[:, 1] - 0.5
    V[:, 2] = 0.3 * x**2 - 0.2 * x * y + 0.15 * y**2  # doubly curved
    return Shell(V, F, 0.05, Material(1000.0, 0.3), rest=rest)


def test_rigid_motions_store_no_energy_and_have_zero_gradient(rng):
    shell = curved_irregular_shell()
    model = Model(shell)
    X = shell.rest_positions
    R = Rotation.random(random_state=7).as_matrix()
    x = X @ R.T + np.array([0.3, -1.2, 2.0])
    fe = shell.face_energies(x)
    scale = shell.material.E * shell.thickness * shell.rest_area.sum()
    assert fe.total <= 1e-13 * scale
    # the same motion through the reduced unknowns (no supports: every vertex component is free)
    st = model.initial_state()
    st.q[: 3 * shell.n_vertices] = (x - X).ravel()
    ev = model.evaluate(st, hessian=False)
    assert np.linalg.norm(ev.residual) <= 1e-10 * ev.force_scale + 1e-12 * scale


@pytest.mark.parametrize("nu", [0.0, 0.3])
@pytest.mark.parametrize("stretch", [(0.02, 0.0), (0.03, -0.01), (0.05, 0.05)])
def test_uniform_stretch_matches_svk_closed_form(nu, stretch):
    V, F = irregular_rectangle(2.0, 1.0, 0.05, seed=1)
    mat = Material(2000.0, nu)
    t = 0.1
    shell = Shell(V, F, t, mat)
    Fdef = np.diag([1 + stretch[0], 1 + stretch[1], 1.0])
    Us, Ub = shell.energy(V @ Fdef.T)
    eps = 0.5 * np.diag(Fdef.T @ Fdef - np.eye(3))[:2]  # Green strains
    w = 0.5 * t * (mat.lam * eps.sum() ** 2 + 2 * mat.mu * np.sum(eps**2))
    if nu == 0.0 and stretch[1] == 0.0:
        assert w == pytest.approx(mat.E * t * eps[0] ** 2 / 2, rel=1e-14)  # the textbook E t ε²/2
    assert Us == pytest.approx(w * 2.0, rel=1e-12)
    assert Ub == pytest.approx(0.0, abs=1e-20)


def _cylinder_bending_errors(max_area, radius, mat, t, seed):
    """Bend a flat irregular sheet onto a cylinder, minimise over the director angles, compare U_B with D
    κ²/2.

    Returns the relative errors of the total bending energy and of the mean density over the faces that do not
    touch the boundary (free boundary edges relax their directors: an O(h) boundary layer in the total).
    """
    V, F = irregular_rectangle(1.0, 1.0, max_area, seed=seed)
    shell = Shell(V, F, t, mat, rest="flat")
    x = np.column_stack([radius * np.sin(V[:, 0] / radius), V[:, 1], radius * (1 - np.cos(V[:, 0] / radius))])
    model = Model(shell, positions=x).fix(np.arange(shell.n_vertices))  # every vertex held on the cylinder
    res = solve(model, lam=0.0)
    fe = model.face_energies(res.state)
    exact = 0.5 * mat.bending_stiffness(t) / radius**2
    inner = ~np.isin(F, shell.topology.boundary_vertices).any(axis=1)
    total = abs(fe.bending.sum() / fe.rest_area.sum() - exact) / exact
    interior = abs(fe.bending[inner].sum() / fe.rest_area[inner].sum() - exact) / exact
    return total, interior


def test_bending_to_cylinder_converges_on_irregular_meshes():
    """Second curvature held at zero by the geometry: U_B → D κ²/2 per unit area, D = E t³/(12(1−ν²))."""
    mat, t, radius = Material(1000.0, 0.3), 0.01, 2.0
    errors = np.array([_cylinder_bending_errors(a, radius, mat, t, seed=5) for a in (0.01, 0.0025, 0.000625)])
    print("cylinder bending relative errors (total, interior) for h, h/2, h/4:\n", errors)
    ratios = errors[1:] / errors[:-1]
    assert np.all(ratios < 0.75), ratios


def test_free_second_curvature_gives_beam_energy():
    """Uniaxial bending with the second curvature free (κ2 = −ν κ1) stores E t³ κ²/24 per area, less than D
    κ²/2.

    A small-amplitude anticlastic quadratic surface z = (κ1 x² + κ2 y²)/2 on a fine irregular mesh, as
    rest-flat.
    """
    mat, t = Material(1000.0, 0.3), 0.01
    V, F = irregular_rectangle(1.0, 1.0, 0.0005, seed=2)
    k1 = 0.02
    k2 = -mat.nu * k1
    x, y = V[:, 0] - 0.5, V[:, 1] - 0.5
    Vd = V.copy()
    Vd[:, 2] = 0.5 * (k1 * x**2 + k2 * y**2)
    shell = Shell(V, F, t, mat, rest="flat")
    model = Model(shell, positions=Vd).fix(np.arange(shell.n_vertices))
    res = solve(model, lam=0.0)
    Ub = model.face_energies(res.state).bending.sum()
    beam = mat.E * t**3 * k1**2 / 24.0
    assert Ub == pytest.approx(beam, rel=0.03)
    assert beam < 0.5 * mat.bending_stiffness(t) * k1**2


def test_rest_states():
    """Given rest forms equal to the mesh's: stress-free; 'flat' rest on a curved mesh: prestressed in
    bending."""
    from curvefold.mechanics import RestForms

    shell = curved_irregular_shell()
    X = shell.rest_positions
    given = Shell(X, shell.faces, shell.thickness, shell.material, rest=RestForms(shell.abar, shell.bbar))
    assert given.face_energies(X).total == pytest.approx(0.0, abs=1e-20)
    flat = curved_irregular_shell(rest="flat")
    fe = flat.face_energies(X)
    assert fe.stretching.sum() == pytest.approx(0.0, abs=1e-20) and fe.bending.sum() > 0.0
    assert np.all(fe.bending_density >= 0.0)


@pytest.mark.parametrize("fold_deg", [0.0, 30.0, 90.0, 150.0, 179.0])
def test_dihedral_angle_of_two_triangles_folded_about_their_edge(fold_deg, rng):
    """Two triangles sharing the edge along x, the second turned about it by α: the angle between their
    normals is α on the shared edge and 0 on the four boundary edges; a rigid motion changes nothing."""
    a = np.radians(fold_deg)
    flat = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.4, 0.8, 0.0], [0.6, -0.7, 0.0]])
    shell = Shell(flat, [[0, 1, 2], [1, 0, 3]], 0.1)
    turned = flat.copy()
    turned[3] = Rotation.from_rotvec([a, 0.0, 0.0]).apply(flat[3])
    moved = Rotation.from_rotvec(rng.standard_normal(3)).apply(turned) + rng.standard_normal(3)
    shared = shell.topology.find_edges([[0, 1]])[0]
    for x in (turned, moved):
        angles = shell.dihedral_angles(x)
        assert angles[shared] == pytest.approx(a, abs=1e-9)
        assert np.all(np.delete(angles, shared) == 0.0)
