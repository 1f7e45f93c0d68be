"""Element energy: derivatives against finite differences, the structured Hessian against jax.hessian."""

import numpy as np
import pytest
from conftest import central_difference_gradient

from curvefold.mechanics import element
from curvefold.mechanics.forms import CLAMPED, FREE, INTERIOR


def _stencil(rng, kinds):
    """A random, slightly curved face stencil with rest data from a perturbed copy."""
    x = np.array([[0, 0, 0], [1, 0, 0], [0.3, 0.9, 0], [0.9, 0.8, 0.1], [-0.5, 0.6, -0.1], [0.6, -0.7, 0.05]])
    for i, k in enumerate(kinds):
        if k == CLAMPED:  # ghost point above the midpoint of edge i
            a, b = x[(i + 1) % 3], x[(i + 2) % 3]
            x[3 + i] = 0.5 * (a + b) + [0, 0, 1.0]
    x = x + 0.05 * rng.standard_normal(x.shape)
    theta = 0.1 * rng.standard_normal(3)
    abar = np.array([[1.1, 0.2], [0.2, 0.9]])
    bbar = np.array([[0.05, -0.02], [-0.02, 0.1]])
    P = np.concatenate([[1, -1, 1], kinds, abar.ravel(), np.linalg.inv(abar).ravel(), bbar.ravel(), [0.47]])
    return np.concatenate([x.ravel(), theta]), P


@pytest.mark.parametrize("director", ["sin", "tan"])
@pytest.mark.parametrize("kinds", [(INTERIOR,) * 3, (FREE, INTERIOR, CLAMPED), (CLAMPED, FREE, FREE)])
def test_element_gradient_hessian_match_finite_differences(rng, director, kinds):
    u, P = _stencil(rng, kinds)
    t, lam, mu = 0.2, 0.7, 0.45

    def total(v):
        es, eb = element.evaluate("energies", v[None], P[None], t, lam, mu, director)
        return float(es[0] + eb[0])

    es, eb, g, H = element.evaluate("grad_hess", u[None], P[None], t, lam, mu, director)
    assert es[0] + eb[0] == pytest.approx(total(u), rel=1e-13)
    g_fd = central_difference_gradient(total, u, 1e-6)
    np.testing.assert_allclose(g[0], g_fd, rtol=1e-6, atol=1e-8 * np.abs(g_fd).max())

    def grad(v):
        return element.evaluate("grad", v[None], P[None], t, lam, mu, director)[2][0]

    H_fd = np.column_stack([(grad(u + 1e-6 * e) - grad(u - 1e-6 * e)) / 2e-6 for e in np.eye(len(u))])
    np.testing.assert_allclose(H[0], H_fd, rtol=1e-5, atol=1e-7 * np.abs(H_fd).max())
    H_ad = element.evaluate("hessian_ad", u[None], P[None], t, lam, mu, director)
    np.testing.assert_allclose(H[0], H_ad[0], rtol=1e-10, atol=1e-12 * np.abs(H_ad).max())
    np.testing.assert_allclose(H[0], H[0].T, atol=1e-12 * np.abs(H).max())


def test_padding_and_chunks_do_not_change_results(rng):
    """More faces than one chunk: results equal face-by-face evaluation."""
    m = element.CHUNK_SIZES[0] + 7
    U, Ps = zip(*[_stencil(rng, (INTERIOR, FREE, INTERIOR)) for _ in range(m)], strict=True)
    U, Ps = np.array(U), np.array(Ps)
    es, eb = element.evaluate("energies", U, Ps, 0.1, 1.0, 0.5)
    es1, eb1 = element.evaluate("energies", U[-1:], Ps[-1:], 0.1, 1.0, 0.5)
    assert es.shape == (m,)
    np.testing.assert_allclose([es[-1], eb[-1]], [es1[0], eb1[0]], rtol=1e-13)
