"""Developable surfaces as ruled surfaces with an exact flat development.

A developable surface here is a one-parameter family of straight rulings S(u, v) = B(u) + v·D(u),
u ∈ [u_min, u_max] the ruling parameter (arc length of the directrix [mm]) and v the signed distance
along the unit ruling direction D(u) [mm]. Each surface also knows the flat development of every
ruling, b(u) + v·d(u) in the plane of the crease pattern, so that

    to_3d(flat) : (n, 2) flat-pattern points [mm]  →  (n, 3) points on the surface [mm]

is an isometry: its Jacobian J satisfies JᵀJ = I. The orientation is fixed by the flat pattern: the
unit normal is ∂S/∂x × ∂S/∂y for flat coordinates (x, y), i.e. the normal points towards the viewer of
the crease pattern drawn counter-clockwise.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
from scipy.interpolate import make_interp_spline
from shapely.geometry import Polygon

from curvefold.geometry.curves import PlanarCurve

__all__ = ["DevelopableSurface", "GeneralizedCone", "GeneralizedCylinder"]


class DevelopableSurface(ABC):
    """A ruled developable surface with its flat development (see module docstring)."""

    u_min: float
    u_max: float

    @abstractmethod
    def ruling(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Base points B(u) (n, 3) [mm] and unit directions D(u) (n, 3) of the rulings."""

    @abstractmethod
    def ruling_flat(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Flat development of the rulings: base points b(u) (n, 2) [mm], unit directions d(u) (n, 2)."""

    @abstractmethod
    def ruling_coordinates(self, flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, v) (n,), (n,) of flat points (n, 2): which ruling they lie on and where along it."""

    def valid_ruling_parameter(self, v: np.ndarray) -> np.ndarray:
        """Whether ruling parameters v (n,) lie on the surface (a cone ends at its apex)."""
        return np.isfinite(v)

    def to_3d(self, flat: np.ndarray) -> np.ndarray:
        """Map flat-pattern points (n, 2) [mm] to the surface (n, 3) [mm]."""
        u, v = self.ruling_coordinates(np.atleast_2d(flat))
        base, direction = self.ruling(u)
        return base + v[:, None] * direction

    @abstractmethod
    def normal(self, flat: np.ndarray) -> np.ndarray:
        """Unit surface normals (n, 3) at flat points (n, 2), oriented as the module docstring says."""

    def flat_strip(self, v_low: np.ndarray | float, v_high: np.ndarray | float, n: int = 400) -> Polygon:
        """Flat region {u_min ≤ u ≤ u_max, v_low ≤ v ≤ v_high} as a polygon (n samples in u)."""
        u = np.linspace(self.u_min, self.u_max, n)
        base, d = self.ruling_flat(u)
        low = base + np.broadcast_to(v_low, u.shape)[:, None] * d
        high = base + np.broadcast_to(v_high, u.shape)[:, None] * d
        return Polygon(np.vstack([low, high[::-1]]))


class GeneralizedCylinder(DevelopableSurface):
    """A planar directrix X(u) in the plane z = 0 swept along +z.

    S(u, v) = (X(u), v); the flat development is simply (u, v): u the arc length along the directrix
    and v the height z [mm]. (An oblique sweep is the same surface as a right sweep of another
    cross-section, so only right cylinders are needed.)
    """

    def __init__(self, directrix: PlanarCurve):
        self.directrix = directrix
        self.u_min, self.u_max = directrix.s_min, directrix.s_max

    def ruling(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = np.asarray(u, float)
        xy = self.directrix.point(u)
        base = np.column_stack([xy, np.zeros(len(u))])
        return base, np.broadcast_to([0.0, 0.0, 1.0], base.shape).copy()

    def ruling_flat(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = np.asarray(u, float)
        base = np.column_stack([u, np.zeros(len(u))])
        return base, np.broadcast_to([0.0, 1.0], base.shape).copy()

    def ruling_coordinates(self, flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        flat = np.asarray(flat, float)
        return flat[:, 0], flat[:, 1]

    def normal(self, flat: np.ndarray) -> np.ndarray:
        t = self.directrix.tangent(np.atleast_2d(flat)[:, 0])
        # S_u × S_v = (T, 0) × e_z
        return np.column_stack([t[:, 1], -t[:, 0], np.zeros(len(t))])


class GeneralizedCone(DevelopableSurface):
    """The cone over a planar directrix X(u) (in z = 0) from an apex A off that plane.

    S(u, r) = A + r·e(u) with e(u) = (X(u) − A)/|X(u) − A| and r ≥ 0 the distance from the apex [mm].
    The flat development puts the apex at the origin and the ruling u at polar angle ψ(u) from +y
    (clockwise), ψ(u) = ∫|e′| du, the arc length of e(u) on the unit sphere: flat = r·(sin ψ, cos ψ).
    ψ(u) is integrated by Gauss–Legendre quadrature and interpolated by quintic splines, so the
    development is isometric to ~1e-12.
    """

    def __init__(self, directrix: PlanarCurve, apex: tuple[float, float, float], samples: int = 2048):
        self.directrix = directrix
        self.apex = np.asarray(apex, float)
        if self.apex.shape != (3,) or abs(self.apex[2]) < 1e-9:
            raise ValueError(
                f"the cone's apex must be a 3D point off the directrix plane z = 0, got {tuple(self.apex)}"
            )
        self.u_min, self.u_max = directrix.s_min, directrix.s_max
        u = np.linspace(self.u_min, self.u_max, samples)
        nodes, weights = np.polynomial.legendre.leggauss(6)
        mid, half = 0.5 * (u[1:] + u[:-1]), 0.5 * np.diff(u)
        uq = (mid[:, None] + half[:, None] * nodes[None, :]).ravel()
        speed_q = self._angular_speed(uq).reshape(len(mid), -1)
        psi = np.concatenate([[0.0], np.cumsum((speed_q * weights).sum(axis=1) * half)])
        psi -= np.interp(0.5 * (self.u_min + self.u_max), u, psi)
        # quintic interpolants keep the development smooth to high order: crease curvatures and the
        # ruling angles of eq. 2 take up to third derivatives of flat curves through ψ(u)
        self._psi_of_u = make_interp_spline(u, psi, k=5)
        self._u_of_psi = make_interp_spline(psi, u, k=5)
        self.psi_range = (float(psi[0]), float(psi[-1]))
        if self.psi_range[1] - self.psi_range[0] >= 2 * np.pi:
            raise ValueError("the cone's development wraps more than a full turn: it overlaps itself")

    def _unit_rulings(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        xy = self.directrix.point(u)
        x = np.column_stack([xy, np.zeros(len(u))]) - self.apex
        rho = np.linalg.norm(x, axis=1)
        return x / rho[:, None], rho, np.column_stack([self.directrix.tangent(u), np.zeros(len(u))])

    def _angular_speed(self, u: np.ndarray) -> np.ndarray:
        """|de/du| (n,) [rad/mm]: the component of the directrix tangent across the ruling, over ρ."""
        e, rho, t = self._unit_rulings(u)
        across = t - np.sum(t * e, axis=1, keepdims=True) * e
        return np.linalg.norm(across, axis=1) / rho

    def ruling(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        e, _, _ = self._unit_rulings(np.asarray(u, float))
        return np.broadcast_to(self.apex, e.shape).copy(), e

    def ruling_flat(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        psi = self._psi_of_u(np.asarray(u, float))
        d = np.column_stack([np.sin(psi), np.cos(psi)])
        return np.zeros_like(d), d

    def ruling_coordinates(self, flat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        flat = np.asarray(flat, float)
        psi = np.arctan2(flat[:, 0], flat[:, 1])
        tol = 1e-7
        if np.any(psi < self.psi_range[0] - tol) or np.any(psi > self.psi_range[1] + tol):
            raise ValueError("flat points outside the cone's development (beyond its end rulings)")
        return self._u_of_psi(np.clip(psi, *self.psi_range)), np.linalg.norm(flat, axis=1)

    def valid_ruling_parameter(self, v: np.ndarray) -> np.ndarray:
        return np.isfinite(v) & (v > 0)

    def normal(self, flat: np.ndarray) -> np.ndarray:
        u, _ = self.ruling_coordinates(np.atleast_2d(flat))
        e, _, t = self._unit_rulings(u)
        across = t - np.sum(t * e, axis=1, keepdims=True) * e
        # S_ψ × S_r with S_ψ along de/du and S_r = e
        n = np.cross(across, e)
        return n / np.linalg.norm(n, axis=1, keepdims=True)
