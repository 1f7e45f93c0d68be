"""Creases on a developable surface: planar (surface ∩ plane) or drawn in the flat pattern.

A crease is stored as a dense polyline twice, in the flat pattern (n, 2) and on the designed surface
(n, 3), with the ruling parameter u (n,) of each sample. Every crease must cross the sheet from its
first end ruling (u = u_min) to its last (u = u_max), crossing each ruling once, so that the region
between two creases is a well-defined panel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import make_interp_spline

from curvefold.geometry.rigid import Plane
from curvefold.geometry.surfaces import DevelopableSurface

__all__ = ["Crease", "InvalidCreaseError", "check_creases_apart", "crease_from_flat_curve", "planar_crease"]


class InvalidCreaseError(ValueError):
    """A crease that does not cross the panel properly (misses it, doubles back, crosses another)."""


@dataclass(frozen=True)
class Crease:
    """A crease curve.

    Attributes:
        name: label used for mesh tags, files and reports.
        flat: samples in the flat pattern (n, 2) [mm], ordered by increasing u.
        xyz: the same samples on the designed surface (n, 3) [mm].
        u: ruling parameter of each sample (n,) [mm].
        plane: the crease plane for planar creases, None for creases drawn in the flat pattern.
    """

    name: str
    flat: np.ndarray
    xyz: np.ndarray
    u: np.ndarray
    plane: Plane | None = None

    @property
    def is_planar(self) -> bool:
        return self.plane is not None

    @property
    def length(self) -> float:
        """Arc length [mm] (the same in the flat pattern and in 3D)."""
        return float(np.linalg.norm(np.diff(self.flat, axis=0), axis=1).sum())

    def v_at(self, surface: DevelopableSurface, u: np.ndarray) -> np.ndarray:
        """Ruling parameter v (n,) of the crease where it crosses rulings u (n,)."""
        _, v = surface.ruling_coordinates(self.flat)
        return np.interp(u, self.u, v)


def planar_crease(surface: DevelopableSurface, plane: Plane, name: str, samples: int = 801) -> Crease:
    """The crease where `plane` cuts `surface`, found ruling by ruling.

    Along each ruling B + v·D the plane n·(x − p) = 0 is met at v = n·(p − B)/(n·D): exact, and robust as
    long as no ruling is parallel to the plane, which is reported as an error.
    """
    u = np.linspace(surface.u_min, surface.u_max, samples)
    base, direction = surface.ruling(u)
    across = direction @ plane.normal
    if np.any(np.abs(across) < 1e-9):
        bad = u[np.argmin(np.abs(across))]
        raise InvalidCreaseError(
            f"crease '{name}': its plane is parallel to the ruling at u = {bad:.4g} mm, so it does not "
            "cut across the sheet there; tilt the plane"
        )
    v = ((plane.point - base) @ plane.normal) / across
    if not np.all(surface.valid_ruling_parameter(v)):
        raise InvalidCreaseError(
            f"crease '{name}': its plane meets some rulings beyond the end of the surface (behind a cone's "
            "apex); move the plane"
        )
    flat_base, flat_dir = surface.ruling_flat(u)
    return Crease(name, flat_base + v[:, None] * flat_dir, base + v[:, None] * direction, u, plane)


def crease_from_flat_curve(
    surface: DevelopableSurface, points: np.ndarray, name: str, samples: int = 801
) -> Crease:
    """A (generally non-planar) crease drawn as a curve in the flat pattern.

    Args:
        points: flat-pattern points (k, 2) [mm] the crease passes through, in order; a smooth quintic
            spline through them (in chord length; lower degree for fewer than 6 points) is sampled.
            The first point must lie on the end ruling u = u_min and the last on u = u_max (within
            1e-6 of the sheet's size).
    """
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
        raise InvalidCreaseError(f"crease '{name}': needs at least 2 flat points of shape (k, 2)")
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    # a quintic spline (C⁴): the ruling angles of eq. 2 take the crease's third derivatives
    spline = make_interp_spline(chord, pts, k=min(5, len(pts) - 1))
    flat = spline(np.linspace(0.0, chord[-1], samples))
    u, _ = surface.ruling_coordinates(flat)
    size = surface.u_max - surface.u_min
    if u[0] > u[-1]:
        flat, u = flat[::-1], u[::-1]
    if abs(u[0] - surface.u_min) > 1e-6 * size or abs(u[-1] - surface.u_max) > 1e-6 * size:
        raise InvalidCreaseError(
            f"crease '{name}' does not span the panel: it runs from u = {u[0]:.4g} to u = {u[-1]:.4g} mm "
            f"but must run from the sheet's edge u = {surface.u_min:.4g} to u = {surface.u_max:.4g} mm"
        )
    if np.any(np.diff(u) <= 0):
        bad = u[1:][np.diff(u) <= 0][0]
        raise InvalidCreaseError(
            f"crease '{name}' doubles back across the rulings near u = {bad:.4g} mm; a crease must cross "
            "each ruling of the sheet once"
        )
    return Crease(name, flat, surface.to_3d(flat), u, None)


def check_creases_apart(surface: DevelopableSurface, lower: Crease, upper: Crease) -> None:
    """Raise if `upper` is not strictly above `lower` (larger v on every ruling): they would cross."""
    u = np.linspace(surface.u_min, surface.u_max, 801)
    gap = upper.v_at(surface, u) - lower.v_at(surface, u)
    if np.any(gap <= 0):
        bad = u[np.argmin(gap)]
        raise InvalidCreaseError(
            f"creases '{lower.name}' and '{upper.name}' cross or touch near u = {bad:.4g} mm; the panel "
            "between them would be empty there"
        )
