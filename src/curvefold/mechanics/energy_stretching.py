"""Membrane (stretching) energy of one face, St. Venant–Kirchhoff, plane stress.

    W_S = (t/2) [λ (tr ε)² + 2μ tr(ε²)],   ε = ½ ā⁻¹ (a − ā)   (Green–Lagrange strain, mixed form)

times the rest area ``Ā = ½ √det ā`` of the face. Units: t [mm], λ, μ [MPa], positions [mm] → energy [N·mm].
"""

from __future__ import annotations

import jax.numpy as jnp


def svk_density(strain, lam, mu):
    """λ (tr S)² + 2μ tr(S²) for a mixed 2×2 tensor S."""
    tr = jnp.trace(strain)
    return lam * tr**2 + 2.0 * mu * jnp.trace(strain @ strain)


def stretching_energy(a, abar, abar_inv, rest_area, thickness, lam, mu):
    """Stretching energy [N·mm] of one face with current and rest first forms ``a``, ``ā`` (2×2 each)."""
    strain = 0.5 * abar_inv @ (a - abar)
    return 0.5 * thickness * svk_density(strain, lam, mu) * rest_area
