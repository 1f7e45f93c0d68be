"""Crease springs: derivatives, invariance, and closed forms of a strip hinged to a support by a spring."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from curvefold.mechanics import Material, Model, PlanarRigidBody, Shell, solve
from curvefold.mechanics import crease_spring as cs
from curvefold.mechanics.meshes import rectangle
from curvefold.mechanics.minimize import minimize


def _random_inputs(rng, k=5):
    """Spring inputs near a flat edge: the corner, the edge, a ghost above it, a director angle."""
    base = np.array([[0.3, -1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 1.0]])
    v = np.tile(base.ravel(), (k, 1)) + 0.2 * rng.standard_normal((k, 12))
    return np.column_stack([v, 0.3 * rng.standard_normal(k)])


def test_gradient_and_hessian_match_finite_differences(rng):
    v = _random_inputs(rng)
    sign, kl, rest = np.array([1.0, -1.0, 1.0, -1.0, 1.0]), rng.uniform(0.5, 2.0, 5), rng.uniform(-1, 1, 5)
    _, g, h = cs.evaluate("grad_hess", v, sign, kl, rest)
    eps = 1e-6
    for j in range(13):
        dv = np.zeros(13)
        dv[j] = eps
        e_plus = cs.evaluate("energy", v + dv, sign, kl, rest)
        e_minus = cs.evaluate("energy", v - dv, sign, kl, rest)
        np.testing.assert_allclose((e_plus - e_minus) / (2 * eps), g[:, j], rtol=1e-6, atol=1e-8)
        g_plus = cs.evaluate("grad_hess", v + dv, sign, kl, rest)[1]
        g_minus = cs.evaluate("grad_hess", v - dv, sign, kl, rest)[1]
        np.testing.assert_allclose((g_plus - g_minus) / (2 * eps), h[:, :, j], rtol=1e-5, atol=1e-7)


def test_fold_angle_is_invariant_under_rigid_motions(rng):
    v = _random_inputs(rng)
    sign = np.ones(len(v))
    R = Rotation.random(random_state=3).as_matrix()
    moved = v.copy()
    points = v[:, :12].reshape(-1, 4, 3) @ R.T + np.array([1.0, -2.0, 0.5])
    moved[:, :12] = points.reshape(-1, 12)
    np.testing.assert_allclose(cs.evaluate("fold_angle", moved, sign), cs.evaluate("fold_angle", v, sign))


def _strip(length=20.0, width=4.0, nx=20, ny=4, nu=0.0):
    V, F = rectangle(length, width, nx, ny, pattern="alternate")
    shell = Shell(V, F, thickness=0.5, material=Material(1000.0, nu))
    root = np.flatnonzero(np.isclose(V[:, 0], 0.0))
    tip = np.flatnonzero(np.isclose(V[:, 0], length))
    return shell, root, tip


@pytest.mark.parametrize("end", ["root", "tip"])
@pytest.mark.parametrize("rest_angle", [0.4, -0.7])
def test_rest_angle_folds_the_free_strip_rigidly(rest_angle, end):
    """With no load, a strip on a spring with rest angle α₀ at either end turns rigidly by α₀ about that
    end, towards its normal (+z) for α₀ > 0, and stores no energy."""
    length = 20.0
    shell, root, tip = _strip(length)
    support = root if end == "root" else tip
    model = Model(shell).fix(support).add_crease_spring(support, stiffness=50.0, rest_angle=rest_angle)
    state = minimize(model, model.initial_state()).state
    X = shell.rest_positions
    arm = X[:, 0] if end == "root" else length - X[:, 0]  # distance from the hinge line
    x = X[:, 0] + arm * (np.cos(rest_angle) - 1.0) * (1 if end == "root" else -1)
    expected = np.column_stack([x, X[:, 1], arm * np.sin(rest_angle)])
    np.testing.assert_allclose(model.positions(state), expected, atol=1e-6 * 20.0)
    assert model.energy(state) == pytest.approx(0.0, abs=1e-9)
    assert model.crease_energy(state) == pytest.approx(0.0, abs=1e-9)


def test_tip_rotation_under_end_moment_adds_spring_and_beam_compliance():
    """A strip (ν = 0) on a root spring k, its tip clamped to a body loaded by a small moment M: the tip
    turns by M/(k b) at the spring plus M L/(E I) in the strip, I = b t³/12 (Euler–Bernoulli)."""
    length, width, k, moment = 20.0, 4.0, 30.0, 0.05
    shell, root, tip = _strip(length, width, nx=40, ny=4)
    E, t = shell.material.E, shell.thickness
    handle = PlanarRigidBody([0.0, 1.0, 0.0], [length, 0.0, 0.0]).add_moment(moment)
    model = Model(shell).fix(root).add_crease_spring(root, stiffness=k)
    model.attach(handle, tip, clamp=True)
    state = solve(model, lam=1.0, n_steps=1).state
    psi = model.body_dofs(state, handle)[2]
    spring, beam = moment / (k * width), moment * length / (E * width * t**3 / 12)
    assert psi == pytest.approx(spring + beam, rel=1e-3)
    # the spring alone: the rotation of the first face row, read from the energy it stores
    assert model.crease_energy(state) == pytest.approx(0.5 * k * width * spring**2, rel=1e-3)


def test_stiff_spring_is_the_clamped_edge_and_zero_stiffness_the_free_hinge(rng):
    length, width, moment = 20.0, 4.0, 0.05

    def model_with(root_support):
        shell, root, tip = _strip(length, width, nx=20, ny=4)
        handle = PlanarRigidBody([0.0, 1.0, 0.0], [length, 0.0, 0.0]).add_moment(moment)
        model = root_support(Model(shell), root)
        model.attach(handle, tip, clamp=True)
        return model, handle

    tips = {}
    for name, support in (
        ("stiff", lambda m, root: m.fix(root).add_crease_spring(root, stiffness=1e6)),
        ("clamped", lambda m, root: m.clamp(vertices=root)),
    ):
        model, handle = model_with(support)
        tips[name] = model.body_dofs(solve(model, lam=1.0, n_steps=1).state, handle)[2]
    assert tips["stiff"] == pytest.approx(tips["clamped"], rel=1e-4)

    free, _ = model_with(lambda m, root: m.fix(root).add_crease_spring(root, stiffness=0.0))
    pinned, _ = model_with(lambda m, root: m.fix(root))
    state = free.initial_state()
    state.q += 1e-2 * rng.standard_normal(len(state.q))
    a, b = free.evaluate(state), pinned.evaluate(state)
    assert a.energy == pytest.approx(b.energy, rel=1e-12)
    np.testing.assert_allclose(a.residual, b.residual, rtol=1e-10, atol=1e-12 * a.force_scale)
    assert abs(a.hessian - b.hessian).max() <= 1e-10 * abs(b.hessian).max()


def test_bad_crease_springs_are_refused():
    shell, root, _ = _strip()
    with pytest.raises(ValueError, match="stiffness"):
        Model(shell).add_crease_spring(root, stiffness=-1.0)
    with pytest.raises(ValueError, match="rest angle"):
        Model(shell).add_crease_spring(root, stiffness=1.0, rest_angle=4.0)
    with pytest.raises(ValueError, match="neither fixed nor attached"):
        _ = Model(shell).add_crease_spring(root, stiffness=1.0).n_unknowns
    with pytest.raises(ValueError, match="clamped and carry a crease spring"):
        _ = Model(shell).clamp(vertices=root).add_crease_spring(root, stiffness=1.0).n_unknowns
