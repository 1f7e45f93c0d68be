"""Planar directrix curves parametrised by arc length.

Every curve lives in a plane with coordinates (x, y) [mm] and is parametrised by its arc length
s ∈ [s_min, s_max] [mm]. The signed curvature κ(s) [1/mm] is positive when the curve turns
counter-clockwise (towards its left normal), so that dT/ds = κ N with N the left normal.

Three kinds are provided:

* :class:`ArcSpline`: tangent-continuous chains of circular arcs (constant curvature pieces). A single
  circular arc and periodically joined arcs of alternating curvature are both arc splines; their points,
  tangents and curvatures are exact.
* :class:`SplineCurve`: a smooth cubic spline through user points, re-parametrised by arc length
  numerically (Gauss–Legendre quadrature and a monotone inverse).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from scipy.interpolate import CubicHermiteSpline, CubicSpline

__all__ = ["ArcSpline", "PlanarCurve", "SplineCurve", "circular_arc", "periodic_arcs"]


class PlanarCurve(ABC):
    """A planar curve parametrised by arc length s ∈ [s_min, s_max] (mm)."""

    s_min: float
    s_max: float

    @property
    def length(self) -> float:
        """Arc length [mm]."""
        return self.s_max - self.s_min

    @abstractmethod
    def point(self, s: np.ndarray) -> np.ndarray:
        """Points (n, 2) [mm] at arc lengths s (n,)."""

    @abstractmethod
    def tangent_angle(self, s: np.ndarray) -> np.ndarray:
        """Angle (n,) [rad] of the unit tangent from the +x axis."""

    @abstractmethod
    def curvature(self, s: np.ndarray) -> np.ndarray:
        """Signed curvature (n,) [1/mm]; positive when turning counter-clockwise."""

    def tangent(self, s: np.ndarray) -> np.ndarray:
        """Unit tangents (n, 2)."""
        a = self.tangent_angle(s)
        return np.stack([np.cos(a), np.sin(a)], axis=-1)

    def normal(self, s: np.ndarray) -> np.ndarray:
        """Unit left normals (n, 2): the tangent turned by +90°."""
        a = self.tangent_angle(s)
        return np.stack([-np.sin(a), np.cos(a)], axis=-1)

    def samples(self, n: int) -> np.ndarray:
        """n arc lengths evenly spaced over the whole curve (n,)."""
        return np.linspace(self.s_min, self.s_max, n)

    def _check_range(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        tol = 1e-9 * max(1.0, self.length)
        if np.any(s < self.s_min - tol) or np.any(s > self.s_max + tol):
            raise ValueError(
                f"arc length outside the curve: s must lie in [{self.s_min:g}, {self.s_max:g}] mm, "
                f"got values in [{s.min():g}, {s.max():g}]"
            )
        return np.clip(s, self.s_min, self.s_max)


@dataclass(frozen=True)
class ArcSpline(PlanarCurve):
    """Tangent-continuous chain of circular arcs (exact geometry).

    Attributes:
        lengths: arc length of each piece (p,) [mm], all > 0.
        curvatures: signed curvature of each piece (p,) [1/mm] (0 for a straight piece).
        start_point: point at s = s_min (2,) [mm].
        start_angle: tangent angle at s = s_min [rad].
        s_min: arc length at the start [mm] (lets a symmetric curve be centred on s = 0).
    """

    lengths: tuple[float, ...]
    curvatures: tuple[float, ...]
    start_point: tuple[float, float] = (0.0, 0.0)
    start_angle: float = 0.0
    s_min: float = 0.0

    def __post_init__(self) -> None:
        if len(self.lengths) == 0 or len(self.lengths) != len(self.curvatures):
            raise ValueError("ArcSpline needs one curvature per piece and at least one piece")
        if min(self.lengths) <= 0:
            raise ValueError(f"every arc piece needs a positive length, got {self.lengths}")
        object.__setattr__(self, "s_max", self.s_min + float(sum(self.lengths)))

    def _piece_starts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Arc length, point and tangent angle at the start of each piece."""
        n = len(self.lengths)
        s0 = self.s_min + np.concatenate([[0.0], np.cumsum(self.lengths)[:-1]])
        p0 = np.zeros((n, 2))
        a0 = np.zeros(n)
        p, a = np.asarray(self.start_point, float), float(self.start_angle)
        for i, (L, k) in enumerate(zip(self.lengths, self.curvatures, strict=True)):
            p0[i], a0[i] = p, a
            p = p + _arc_chord(L, k, a)
            a = a + k * L
        return s0, p0, a0

    def _locate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = self._check_range(s)
        s0, _, _ = self._piece_starts()
        piece = np.clip(np.searchsorted(s0, s, side="right") - 1, 0, len(s0) - 1)
        return piece, s - s0[piece]

    def point(self, s: np.ndarray) -> np.ndarray:
        piece, ds = self._locate(s)
        _, p0, a0 = self._piece_starts()
        k = np.asarray(self.curvatures)[piece]
        return p0[piece] + _arc_chord(ds, k, a0[piece])

    def tangent_angle(self, s: np.ndarray) -> np.ndarray:
        piece, ds = self._locate(s)
        _, _, a0 = self._piece_starts()
        return a0[piece] + np.asarray(self.curvatures)[piece] * ds

    def curvature(self, s: np.ndarray) -> np.ndarray:
        piece, _ = self._locate(s)
        return np.asarray(self.curvatures, float)[piece]


def _arc_chord(length: np.ndarray, curvature: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Chord vector (…, 2) of an arc of given length, curvature and start tangent angle."""
    length, curvature, angle = np.broadcast_arrays(
        np.asarray(length, float), np.asarray(curvature, float), np.asarray(angle, float)
    )
    half = 0.5 * curvature * length
    # sin(x)/x written with np.sinc so straight pieces (κ = 0) need no special case
    chord = length * np.sinc(half / np.pi)
    direction = angle + half
    return np.stack([chord * np.cos(direction), chord * np.sin(direction)], axis=-1)


def circular_arc(radius: float, half_length: float) -> ArcSpline:
    """Circular arc of radius R with its apex on +y and centre at the origin.

    s ∈ [−s0, s0] is measured from the apex (0, R); the arc bulges towards +y, so it turns clockwise
    (κ = −1/R) as s increases in +x.

    Args:
        radius: R [mm] > 0.
        half_length: s0 [mm], half the arc length, 0 < s0 < πR.
    """
    if radius <= 0:
        raise ValueError(f"radius R must be > 0 mm, got {radius:g}")
    if not 0 < half_length < np.pi * radius:
        raise ValueError(
            f"half arc length s0 must lie in (0, πR) = (0, {np.pi * radius:.4g}) mm, got {half_length:g}"
        )
    a = half_length / radius
    start = (-radius * np.sin(a), radius * np.cos(a))
    return ArcSpline((2 * half_length,), (-1.0 / radius,), start, a, -half_length)


def periodic_arcs(radius: float, half_length: float, n_arcs: int) -> ArcSpline:
    """n circular arcs of radius R and length 2·s0 joined tangentially with alternating curvature.

    The first arc is :func:`circular_arc` (apex on +y, bulging up); the next bulges down, and so on:
    the cross-section of a corrugated "long hinge". s starts at −s0.
    """
    if n_arcs < 1:
        raise ValueError(f"n_arcs must be ≥ 1, got {n_arcs}")
    first = circular_arc(radius, half_length)
    curvatures = tuple(-1.0 / radius if i % 2 == 0 else 1.0 / radius for i in range(n_arcs))
    return ArcSpline(
        (2 * half_length,) * n_arcs, curvatures, first.start_point, first.start_angle, first.s_min
    )


class SplineCurve(PlanarCurve):
    """Smooth (C²) cubic spline through given points, parametrised by arc length.

    The spline is built in a chord-length parameter t; the arc length s(t) is integrated with
    Gauss–Legendre quadrature on each knot interval and inverted with a monotone cubic Hermite
    interpolant whose derivative ds/dt is exact, so points are accurate to ~1e-10 relative.
    """

    def __init__(self, points: np.ndarray, s_min: float = 0.0, samples_per_knot: int = 64):
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise ValueError(f"SplineCurve needs at least 3 points of shape (n, 2), got {pts.shape}")
        chord = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(chord <= 1e-12 * chord.max()):
            raise ValueError("SplineCurve points must be distinct (two consecutive points coincide)")
        t = np.concatenate([[0.0], np.cumsum(chord)])
        self._xy = CubicSpline(t, pts, bc_type="not-a-knot")
        dense_t = np.unique(np.concatenate([np.linspace(a, b, samples_per_knot + 1) for a, b in pairwise(t)]))
        nodes, weights = np.polynomial.legendre.leggauss(8)
        mid, half = 0.5 * (dense_t[1:] + dense_t[:-1]), 0.5 * np.diff(dense_t)
        tq = mid[:, None] + half[:, None] * nodes[None, :]
        speed_q = np.linalg.norm(self._xy(tq, 1), axis=-1)
        ds = (speed_q * weights[None, :]).sum(axis=1) * half
        s_dense = np.concatenate([[0.0], np.cumsum(ds)])
        speed = np.linalg.norm(self._xy(dense_t, 1), axis=-1)
        self._t_of_s = CubicHermiteSpline(s_dense, dense_t, 1.0 / speed)
        self.s_min = float(s_min)
        self.s_max = float(s_min + s_dense[-1])

    def _t(self, s: np.ndarray) -> np.ndarray:
        return self._t_of_s(self._check_range(s) - self.s_min)

    def point(self, s: np.ndarray) -> np.ndarray:
        return self._xy(self._t(s))

    def tangent_angle(self, s: np.ndarray) -> np.ndarray:
        d1 = self._xy(self._t(s), 1)
        angle = np.arctan2(d1[..., 1], d1[..., 0])
        return np.unwrap(angle) if angle.ndim == 1 and angle.size > 1 else angle

    def curvature(self, s: np.ndarray) -> np.ndarray:
        t = self._t(s)
        d1, d2 = self._xy(t, 1), self._xy(t, 2)
        cross = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
        return cross / np.linalg.norm(d1, axis=-1) ** 3
