"""Reduced problem: supports, loads, rigid bodies — derivatives against finite differences, checks of
inputs."""

import numpy as np
import pytest
from conftest import central_difference_gradient, irregular_rectangle

from curvefold.mechanics import (
    AxisRigidBody,
    Material,
    Model,
    PlanarRigidBody,
    RigidBody,
    Shell,
    State,
    meshes,
)


def _strip(nx=6, ny=2, **kw):
    V, F = meshes.rectangle(3.0, 1.0, nx, ny, "alternate")
    V[:, 2] = 0.1 * np.sin(V[:, 0])  # curved
    return Shell(V, F, 0.1, Material(1000.0, 0.3), **kw), V


def _models():
    """Models exercising every support, load and rigid-body map."""
    shell, V = _strip()
    left = np.flatnonzero(np.isclose(V[:, 0], 0))
    right = np.flatnonzero(np.isclose(V[:, 0], 3))
    mid = np.flatnonzero(np.isclose(V[:, 0], 1.5))
    out = {}
    m = Model(shell).clamp(vertices=left).add_nodal_force(right, [0.1, 0.2, -0.3])
    m.add_edge_load([0.0, 0.5, 1.0], vertices=right).add_surface_load([0, 0, -0.2]).add_pressure(0.3)
    m.prescribe_displacement(mid[:1], [0.0, 0.0, 0.05], components="z")
    out["supports_loads"] = m
    m = Model(shell).clamp(vertices=left)
    b = m.attach(PlanarRigidBody([0, 1, 0], [3.0, 0.5, 0.0]), right, clamp=True)
    b.add_moment(0.7).add_force([0.1, 0, 0.4], point=[3.5, 0.5, 0.2])
    out["planar_clamped_moment"] = m
    m = Model(shell).fix(left)
    b = m.attach(PlanarRigidBody([0, 1, 1], [3.0, 0.5, 0.0]), right)
    b.prescribe_rotation(0.4)
    out["planar_pinned_prescribed"] = m
    m = Model(shell).clamp(vertices=left).add_pressure(-0.2, follower=False)
    b = m.attach(RigidBody([3.0, 0.5, 0.0]), right, clamp=True)
    b.add_force([0.0, 0.3, -0.5], point=[3.2, 1.0, 0.1]).add_force([0.2, 0, 0], point=[3.0, 0.0, 0.0])
    out["rigid6_clamped"] = m
    m = Model(shell).fix(left)
    b = m.attach(AxisRigidBody([0, 1, 0.3], [3.0, 0.5, 0.0]), right, clamp=True)
    b.prescribe_rotation(0.5).add_moment(0.2).add_force([0.1, -0.2, 0.3], point=[3.1, 0.2, 0.1])
    out["axis6_clamped_prescribed"] = m
    m = Model(shell).fix(left).add_crease_spring(left, stiffness=2.0, rest_angle=0.3)
    b = m.attach(AxisRigidBody([0, 1, 0], [3.0, 0.5, 0.0]), right)
    m.add_crease_spring(right, stiffness=0.5, rest_angle=-0.2)
    b.prescribe_rotation(0.4)
    out["crease_springs"] = m
    m = Model(shell).symmetry_plane((0, 0, 0), "y").fix(left[:1], "xz").fix(right[:1], "z")
    m.add_nodal_force(right, [0.3, 0.1, -0.2]).add_pressure(0.2)
    out["symmetry_plane"] = m
    return out


def _perturbed(model, rng, lam=0.8):
    st = model.initial_state()
    st.q = 0.03 * rng.standard_normal(model.n_unknowns)
    st.lam = lam
    return st


@pytest.mark.parametrize("name", list(_models()))
def test_reduced_gradient_hessian_and_load_derivative_match_fd(name, rng):
    model = _models()[name]
    st = _perturbed(model, rng)
    if name == "rigid6_clamped":  # a non-trivial reference rotation
        st = model.commit(st)
        st.q = st.q + 0.02 * rng.standard_normal(len(st.q))
    ev = model.evaluate(st, hessian=True, dr_dlam=True)

    def energy(q):
        return model.energy(State(q, st.lam, st.refs))

    h = 1e-6
    g_fd = central_difference_gradient(energy, st.q, h)
    np.testing.assert_allclose(ev.residual, g_fd, rtol=1e-5, atol=1e-7 * np.abs(g_fd).max())
    assert ev.energy == pytest.approx(energy(st.q), rel=1e-12)

    def grad(q, lam=st.lam):
        return model.evaluate(State(q, lam, st.refs), hessian=False).residual

    H_fd = np.column_stack([(grad(st.q + h * e) - grad(st.q - h * e)) / (2 * h) for e in np.eye(len(st.q))])
    H = ev.hessian.toarray()
    np.testing.assert_allclose(H, H_fd, rtol=1e-5, atol=1e-6 * np.abs(H_fd).max())
    np.testing.assert_allclose(H, H.T, atol=1e-10 * np.abs(H).max())
    d_fd = (grad(st.q, st.lam + h) - grad(st.q, st.lam - h)) / (2 * h)
    np.testing.assert_allclose(ev.dr_dlam, d_fd, rtol=1e-5, atol=1e-6 * np.abs(d_fd).max())


def test_commit_keeps_positions_and_energy(rng):
    model = _models()["rigid6_clamped"]
    st = _perturbed(model, rng)
    st.q[-3:] = [0.5, -1.0, 2.0]  # a large incremental rotation of the body
    new = model.commit(st)
    np.testing.assert_allclose(model.reduction.full(new), model.reduction.full(st), atol=1e-12)
    assert np.all(new.q[-3:] == 0.0)
    body = model.bodies[0]
    R = model.body_rotation(new, body)
    np.testing.assert_allclose(R, model.body_rotation(st, body), atol=1e-12)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert model.energy(new) == pytest.approx(model.energy(st), rel=1e-12)


def test_rigid_body_modes_are_reported():
    shell, V = _strip()
    n, _ = Model(shell).rigid_body_modes()
    assert n == 6
    left = np.flatnonzero(np.isclose(V[:, 0], 0))
    model = Model(shell).fix(left, "z")
    n, names = model.rigid_body_modes()
    assert n == 4 and "translation along x" in names and "rotation about z" in names
    assert Model(shell).clamp(vertices=left).rigid_body_modes()[0] == 0
    from curvefold.mechanics import solve

    with pytest.raises(ValueError, match="the supports leave 4 rigid-body modes"):
        solve(model)


def test_bad_inputs_raise_clear_errors():
    shell, V = _strip()
    F = shell.faces
    with pytest.raises(ValueError, match="do not exist"):
        Model(shell).add_nodal_force([0, 10_000], [0, 0, 1])
    with pytest.raises(ValueError, match="do not exist"):
        Model(shell).fix([-1])
    with pytest.raises(ValueError, match="interior"):
        Model(shell).clamp(edges=[[F[0, 0], F[0, 1]], [F[0, 1], F[0, 2]]])
    with pytest.raises(ValueError, match="thickness must be positive"):
        Shell(V, F, -0.1)
    with pytest.raises(ValueError, match="Young's modulus"):
        Material(-1.0, 0.3)
    with pytest.raises(ValueError, match="Poisson"):
        Material(1.0, 0.5)
    with pytest.raises(ValueError, match="Poisson"):
        Material(1.0, -1.0)
    with pytest.raises(ValueError, match="refer to vertices that do not exist"):
        Shell(V, np.vstack([F, [0, 1, len(V)]]), 0.1)
    with pytest.raises(ValueError, match="zero area"):
        Vd = V.copy()
        Vd[F[0, 2]] = 0.5 * (Vd[F[0, 0]] + Vd[F[0, 1]])
        Shell(Vd, F, 0.1)
    with pytest.raises(ValueError, match="oriented inconsistently"):
        Shell(V, np.vstack([F[:1, ::-1], F[1:]]), 0.1)
    with pytest.raises(ValueError, match="non-manifold edge"):
        e = shell.topology.edges[shell.topology.edge_faces[:, 1] >= 0][
            0
        ]  # an interior edge: add a third face
        Shell(np.vstack([V, [1.0, 1.0, 1.0]]), np.vstack([F, [e[0], e[1], len(V)]]), 0.1)
    with pytest.raises(ValueError, match="non-manifold vertices"):  # two triangles touching at one vertex
        Shell([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], [[0, 1, 2], [0, 3, 4]], 0.1)
    with pytest.raises(ValueError, match="fold back"):
        Vf = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.3, 0.3, 0.0]])
        Shell(Vf, [[0, 1, 2], [2, 1, 3]], 0.1)  # consistent indices, but the second triangle is inverted
    body = PlanarRigidBody([0, 0, 1], [0, 0, 0])
    m = Model(shell).fix([0])
    with pytest.raises(ValueError, match="both fixed and attached"):
        m.attach(body, [0, 1])
        m.n_unknowns  # noqa: B018
    with pytest.raises(ValueError, match="has DOFs"):
        body.fix("w")


def test_irregular_mesh_helper_is_valid():
    V, F = irregular_rectangle(1.0, 1.0, 0.01)
    shell = Shell(V, F, 0.1)
    assert shell.n_faces > 100 and len(shell.topology.boundary_edges) > 20


def test_axis_body_is_the_planar_body_when_its_extra_dofs_are_held(rng):
    """With u3, w1, w2 fixed the 6-DOF axis body moves its points as the planar body; its swing tilts the
    axis and leaves ψ the rotation about the tilted axis."""
    axis, centre = np.array([0.2, 1.0, 0.4]), np.array([1.0, 2.0, -0.5])
    planar, free = PlanarRigidBody(axis, centre), AxisRigidBody(axis, centre)
    X = rng.standard_normal((7, 3))
    u1, u2, psi = 0.3, -0.4, 1.1
    ref = free.initial_ref()
    np.testing.assert_allclose(
        free.positions([u1, u2, 0.0, psi, 0.0, 0.0], X, ref), planar.positions([u1, u2, psi], X, ref)
    )
    swing_only = np.array([0.0, 0.0, 0.0, 0.0, 0.2, -0.3])
    p = swing_only + np.array([0.0, 0.0, 0.0, psi, 0.0, 0.0])
    R, swing = free.total_rotation(p, ref), free.total_rotation(swing_only, ref)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    # R = (rotation by ψ about the swung axis) · swing
    twist = R @ swing.T
    tilted = swing @ free.axis
    np.testing.assert_allclose(twist @ tilted, tilted, atol=1e-14)
    assert np.arccos((np.trace(twist) - 1) / 2) == pytest.approx(psi, rel=1e-12)
    assert np.linalg.norm(tilted - free.axis) > 0.1


def test_a_planar_body_translates_along_the_plane_basis_it_is_given(rng):
    """With plane_basis (e1, e2) the planar body's u1, u2 move its points along e1 and e2 exactly; the
    rotation is unchanged; a basis not orthonormal or not normal to the axis is refused."""
    axis, centre = np.array([0.0, 0.0, 2.0]), np.array([1.0, 2.0, -0.5])
    e1 = np.array([np.cos(0.3), np.sin(0.3), 0.0])
    e2 = np.array([-np.sin(0.3), np.cos(0.3), 0.0])
    default, based = PlanarRigidBody(axis, centre), PlanarRigidBody(axis, centre, plane_basis=(e1, e2))
    X = rng.standard_normal((5, 3))
    ref = based.initial_ref()
    moved = based.positions([0.7, -0.2, 0.9], X, ref) - based.positions([0.0, 0.0, 0.9], X, ref)
    np.testing.assert_allclose(moved, np.tile(0.7 * e1 - 0.2 * e2, (5, 1)), atol=1e-14)
    np.testing.assert_allclose(
        based.positions([0.0, 0.0, 0.9], X, ref), default.positions([0.0, 0.0, 0.9], X, ref), atol=1e-14
    )
    for bad in ((e1, e1), (2 * e1, e2), (e1, [0.0, 0.0, 1.0])):
        with pytest.raises(ValueError, match="plane_basis must be two orthonormal directions"):
            PlanarRigidBody(axis, centre, plane_basis=bad)
