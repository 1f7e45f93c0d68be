"""Bending energy of one face, St. Venant–Kirchhoff, plane stress.

    W_B = (t³/24) [λ (tr κ)² + 2μ tr(κ²)],   κ = ā⁻¹ (b − b̄)

times the rest area. With the plane-stress λ, μ a plate bent to a cylinder of curvature k with the second
curvature held at zero stores ``D k²/2`` per unit area, ``D = E t³/(12(1 − ν²))``.
"""

from __future__ import annotations

from .energy_stretching import svk_density


def bending_energy(b, bbar, abar_inv, rest_area, thickness, lam, mu):
    """Bending energy [N·mm] of one face with current and rest second forms ``b``, ``b̄`` (2×2, per-face
    basis)."""
    curvature = abar_inv @ (b - bbar)
    return thickness**3 / 24.0 * svk_density(curvature, lam, mu) * rest_area
