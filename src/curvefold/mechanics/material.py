"""Isotropic St. Venant–Kirchhoff material in plane stress.

Units: E in MPa (N/mm²), ν dimensionless. The Lamé-like constants are the plane-stress ones, so that a plate
bent to curvature κ stores ``D κ²/2`` per unit area with ``D = E t³ / (12 (1 − ν²))``.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Polypropylene-like defaults (a user setting, not a measured value).
DEFAULT_E = 1500.0
DEFAULT_NU = 0.4


@dataclass(frozen=True)
class Material:
    """St. Venant–Kirchhoff material.

    Parameters
    ----------
    E:
        Young's modulus [MPa], > 0.
    nu:
        Poisson's ratio, in (−1, 0.5).
    """

    E: float = DEFAULT_E
    nu: float = DEFAULT_NU

    def __post_init__(self) -> None:
        if not self.E > 0.0:
            raise ValueError(f"Young's modulus must be positive, got E = {self.E} MPa")
        if not -1.0 < self.nu < 0.5:
            raise ValueError(f"Poisson's ratio must lie in (-1, 0.5), got nu = {self.nu}")

    @property
    def lam(self) -> float:
        """Plane-stress first Lamé constant λ = Eν/(1−ν²) [MPa]."""
        return self.E * self.nu / (1.0 - self.nu**2)

    @property
    def mu(self) -> float:
        """Shear modulus μ = E/(2(1+ν)) [MPa]."""
        return self.E / (2.0 * (1.0 + self.nu))

    def bending_stiffness(self, thickness: float) -> float:
        """Plate bending stiffness D = E t³/(12(1−ν²)) [N·mm] for thickness t [mm]."""
        return self.E * thickness**3 / (12.0 * (1.0 - self.nu**2))
