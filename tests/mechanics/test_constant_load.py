"""Dead loads that do not scale with the load factor (a weight kept on while λ ramps another load):
their potential and residual against finite differences, and the same equilibrium as the λ-scaled load at
λ = 1."""

import numpy as np
import pytest

from curvefold.mechanics import Material, Model, PlanarRigidBody, Shell, State, meshes, solve


def _strip():
    V, F = meshes.rectangle(3.0, 1.0, 6, 2, "alternate")
    V[:, 2] = 0.1 * np.sin(V[:, 0])
    return Shell(V, F, 0.1, Material(1000.0, 0.3)), V


def _model(constant: bool) -> Model:
    shell, V = _strip()
    left = np.flatnonzero(np.isclose(V[:, 0], 0))
    right = np.flatnonzero(np.isclose(V[:, 0], 3))
    mid = np.flatnonzero(np.isclose(V[:, 0], 1.5))
    m = Model(shell).clamp(vertices=left)
    body = m.attach(PlanarRigidBody([0, 1, 0], [3.0, 0.5, 0.0]), right, clamp=True)
    body.add_moment(0.02)  # a λ-scaled load beside the constant one
    add = m.add_constant_nodal_force if constant else m.add_nodal_force
    add(mid, [0.0, 0.0, -0.01])
    add(right, [0.0, 0.0, -0.005])  # on the body's vertices: works through the body
    return m


def test_constant_force_residual_is_the_energy_gradient_at_any_lambda():
    model = _model(constant=True)
    rng = np.random.default_rng(1)
    for lam in (0.0, 0.7):
        q = 1e-3 * rng.normal(size=model.n_unknowns)
        state = State(q, lam, tuple(b.initial_ref() for b in model.bodies))
        ev = model.evaluate(state, hessian=False)
        assert ev.energy == pytest.approx(model.energy(state), rel=1e-12, abs=1e-15)
        h = 1e-7
        for k in rng.choice(len(q), 6, replace=False):
            e = np.zeros_like(q)
            e[k] = h
            fd = (
                model.energy(State(q + e, lam, state.refs)) - model.energy(State(q - e, lam, state.refs))
            ) / (2 * h)
            assert ev.residual[k] == pytest.approx(fd, rel=1e-5, abs=1e-9)


def test_constant_force_acts_at_lambda_zero_and_does_not_enter_dr_dlam():
    """At λ = 0 the constant load alone deforms the strip exactly as the same λ-scaled load does at λ = 1
    (without the λ-scaled moment), and ∂r/∂λ does not see it."""
    const = _model(constant=True)
    scaled = _model(constant=False)
    for m in (const, scaled):
        m.bodies[0].moment = 0.0
    at0 = solve(const, lam=0.0, n_steps=1).state
    at1 = solve(scaled, lam=1.0, n_steps=1).state
    assert np.abs(const.displacements(at0)).max() > 1e-4  # it did deform the strip
    np.testing.assert_allclose(const.displacements(at0), scaled.displacements(at1), atol=1e-10)
    ev = const.evaluate(const.initial_state(), hessian=False, dr_dlam=True)
    np.testing.assert_allclose(ev.dr_dlam, 0.0, atol=1e-12)


def test_constant_force_rejects_bad_input():
    model = _model(constant=True)
    with pytest.raises(ValueError, match="add_constant_nodal_force"):
        model.add_constant_nodal_force([10_000], [0, 0, 1.0])
    with pytest.raises(ValueError, match="finite"):
        model.add_constant_nodal_force([0], [0, 0, np.nan])
