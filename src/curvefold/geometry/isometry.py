"""Stretch-free (isometric) configurations of a panel bounded by a rigid crease.

Given a rigid space curve X(s) (the crease held by a handle) and the flat panel whose boundary contains
the same curve as a planar curve x(s) of equal arc length, the panel can be bent without stretching
into exactly two ruled surfaces (the paper's eqs. 1–3):

* the surface leaves the crease with inclination φ(s) between its tangent plane and the osculating
  plane of X, fixed by the flat (geodesic) curvature k(s) and the space curvature K(s):
  cos φ = k/K  (eq. 3), so φ = ±arccos(k/K);
* its rulings make the angle β(s) with the crease tangent given by developability (eq. 2),
  K sin φ cot β = τ + φ′  in our sign of φ (the paper's φ is minus ours, which gives its −τ + φ′),
  derived from det(T, R, R′) = 0 with R = cos β T + sin β m, m = cos φ N + sin φ B;
* each ruling runs straight from the crease across the flat panel to its boundary.

Conventions: the panel lies to the LEFT of the flat crease x(s) as s increases; m is the unit vector
in the surface, normal to the crease, pointing into the panel; the surface normal is T × m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy.interpolate import BSpline, make_interp_spline
from shapely.geometry import LineString, Polygon

__all__ = ["InfeasibleStateError", "RuledPanel", "ruled_isometric_panel"]


class InfeasibleStateError(ValueError):
    """No stretch-free configuration exists (|k| > K, crossing rulings, self-intersection, ...)."""


@dataclass(frozen=True)
class RuledPanel:
    """One stretch-free configuration of a panel, built from the rulings of a rigid crease.

    Attributes:
        s: the crease's sample parameter (n,) (its arc length [mm] unless another was given).
        fold_angle: inclination φ(s) (n,) [rad] of the tangent plane to the osculating plane.
        ruling_angle: β(s) (n,) [rad], angle between the ruling and the crease tangent.
        curvature, torsion, geodesic_curvature: K, τ, k (n,) [1/mm].
        ruling_length: length of each ruling inside the panel (n,) [mm].
    """

    s: np.ndarray
    fold_angle: np.ndarray
    ruling_angle: np.ndarray
    curvature: np.ndarray
    torsion: np.ndarray
    geodesic_curvature: np.ndarray
    ruling_length: np.ndarray
    _x: BSpline
    _X: BSpline
    _phi: BSpline
    _beta: BSpline

    def _frames(self, s: np.ndarray):
        """Flat tangent/left normal and space T, m at arc lengths s."""
        d1 = self._x(s, 1)
        t = d1 / np.linalg.norm(d1, axis=1, keepdims=True)
        nl = np.column_stack([-t[:, 1], t[:, 0]])
        D1, D2 = self._X(s, 1), self._X(s, 2)
        T = D1 / np.linalg.norm(D1, axis=1, keepdims=True)
        b = np.cross(D1, D2)
        B = b / np.linalg.norm(b, axis=1, keepdims=True)
        N = np.cross(B, T)
        phi = self._phi(s)[:, None]
        m = np.cos(phi) * N + np.sin(phi) * B
        return t, nl, T, m

    def map_points(self, flat: np.ndarray) -> np.ndarray:
        """Map flat panel points (p, 2) [mm] to this configuration (p, 3) [mm].

        Each point is located on its ruling by solving cross(r(s), p − x(s)) = 0 (a sign change on the
        sample grid refined by secant steps); points beyond the end rulings lie in the (planar) tangent
        plane of the nearest end ruling, which is where a developable surface continues flat.
        """
        flat = np.atleast_2d(np.asarray(flat, float))
        s_grid = self.s
        x = self._x(s_grid)
        t, nl, _, _ = self._frames(s_grid)
        beta = self._beta(s_grid)
        r = np.cos(beta)[:, None] * t + np.sin(beta)[:, None] * nl
        rel = flat[:, None, :] - x[None, :, :]
        g = r[None, :, 0] * rel[..., 1] - r[None, :, 1] * rel[..., 0]
        along = np.einsum("pnk,nk->pn", rel, r)
        change = np.sign(g[:, :-1]) != np.sign(g[:, 1:])
        ga, gb = g[:, :-1], g[:, 1:]
        w = np.where(change, ga / np.where(ga != gb, ga - gb, 1.0), 0.0)
        along_root = along[:, :-1] + w * (along[:, 1:] - along[:, :-1])
        # of several roots take the one nearest the crease (the ruling that reaches the point first);
        # points on the crease have along ≈ 0 only up to the linear interpolation's O(h²) error
        spacing = np.linalg.norm(np.diff(x, axis=0), axis=1).max()
        score = np.where(change & (along_root > -0.5 * spacing), np.abs(along_root), np.inf)
        i = np.argmin(score, axis=1)
        rows = np.arange(len(flat))
        found = np.isfinite(score[rows, i])
        sa, sb = s_grid[i], s_grid[i + 1]
        s_pt = np.where(found, sa + w[rows, i] * (sb - sa), s_grid[0])
        # the nearest end ruling for points not reached by any ruling
        end = np.where(np.abs(g[:, 0]) <= np.abs(g[:, -1]), s_grid[0], s_grid[-1])
        s_pt = np.where(found, s_pt, end)
        lo, hi = np.where(found, sa, s_pt), np.where(found, sb, s_pt)
        for _ in range(30):
            gs = self._ruling_cross(s_pt, flat)
            h = 1e-7 * (s_grid[-1] - s_grid[0])
            slope = (self._ruling_cross(s_pt + h, flat) - self._ruling_cross(s_pt - h, flat)) / (2 * h)
            step = np.where(found & (np.abs(slope) > 1e-300), gs / np.where(slope == 0, 1, slope), 0.0)
            s_pt = np.clip(s_pt - step, lo, hi)
            if np.max(np.abs(step)) < 1e-13 * (s_grid[-1] - s_grid[0]):
                break
        tp, nlp, Tp, mp = self._frames(s_pt)
        bp = self._beta(s_pt)[:, None]
        rp = np.cos(bp) * tp + np.sin(bp) * nlp
        Rp = np.cos(bp) * Tp + np.sin(bp) * mp
        # the in-tangent-plane unit vectors perpendicular to the ruling, flat and in space
        rq = np.column_stack([-rp[:, 1], rp[:, 0]])
        Rq = np.cross(np.cross(Tp, mp), Rp)
        rel_p = flat - self._x(s_pt)
        a = np.sum(rel_p * rp, axis=1)[:, None]
        b = np.sum(rel_p * rq, axis=1)[:, None]
        return self._X(s_pt) + a * Rp + b * Rq

    def _ruling_cross(self, s: np.ndarray, flat: np.ndarray) -> np.ndarray:
        s = np.clip(s, self.s[0], self.s[-1])
        d1 = self._x(s, 1)
        t = d1 / np.linalg.norm(d1, axis=1, keepdims=True)
        nl = np.column_stack([-t[:, 1], t[:, 0]])
        beta = self._beta(s)[:, None]
        r = np.cos(beta) * t + np.sin(beta) * nl
        rel = flat - self._x(s)
        return r[:, 0] * rel[:, 1] - r[:, 1] * rel[:, 0]


def ruled_isometric_panel(
    crease_flat: np.ndarray,
    crease_xyz: np.ndarray,
    panel: Polygon,
    sign: int,
    parameter: np.ndarray | None = None,
) -> RuledPanel:
    """Build the stretch-free panel with fold sign `sign` (±1) from a rigid crease (eqs. 1–3).

    Args:
        crease_flat: the crease in the flat pattern (n, 2) [mm], with the panel on its left.
        crease_xyz: the rigid crease in space (n, 3) [mm], the same material points.
        panel: the flat panel region (its boundary contains the crease).
        sign: +1 or −1, which of the two solutions φ = ±arccos(k/K).
        parameter: a smooth increasing parameter of the samples (n,), e.g. the ruling parameter u;
            defaults to the chord length, whose small kinks cost accuracy in the third derivatives.

    Raises:
        InfeasibleStateError: lengths differ, |k| > K, a straight crease, or rulings crossing in the panel.
    """
    if sign not in (1, -1):
        raise ValueError(f"sign must be +1 or -1, got {sign}")
    xf, xs = np.asarray(crease_flat, float), np.asarray(crease_xyz, float)
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xf, axis=0), axis=1))])
    s = chord if parameter is None else np.asarray(parameter, float)
    s3 = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xs, axis=0), axis=1))])
    if abs(s3[-1] - chord[-1]) > 1e-3 * chord[-1]:
        raise InfeasibleStateError(
            f"the crease is {chord[-1]:.4g} mm long in the flat pattern but {s3[-1]:.4g} mm in space: no "
            "stretch-free configuration can join them"
        )
    # quintic splines: eq. 2 needs φ′, a third derivative of the crease, and cubic splines give it
    # only to first order at the crease's ends
    flat_spline, space_spline = _spline(s, xf), _spline(s, xs)
    d1, d2 = flat_spline(s, 1), flat_spline(s, 2)
    k = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3
    D1, D2, D3 = space_spline(s, 1), space_spline(s, 2), space_spline(s, 3)
    cross = np.cross(D1, D2)
    K = np.linalg.norm(cross, axis=1) / np.linalg.norm(D1, axis=1) ** 3
    if np.any(K < 1e-9):
        raise InfeasibleStateError(
            "the rigid crease is straight somewhere (K = 0): its osculating plane and the fold angle "
            "φ = arccos(k/K) are undefined there"
        )
    tau = np.sum(cross * D3, axis=1) / np.sum(cross * cross, axis=1)
    ratio = k / K
    if np.any(np.abs(ratio) > 1 + 1e-6):
        j = int(np.argmax(np.abs(ratio)))
        raise InfeasibleStateError(
            f"|k| > K at s = {s[j]:.4g} mm (k = {k[j]:.4g}, K = {K[j]:.4g} 1/mm): the flat crease curves "
            "more than the rigid one, so no second stretch-free state exists (eq. 3)"
        )
    phi = sign * np.arccos(np.clip(ratio, -1.0, 1.0))
    if np.any(np.abs(np.sin(phi)) < 1e-9):
        raise InfeasibleStateError("k = ±K: the surface would be tangent to the crease's osculating plane")
    phi_spline = _spline(s, phi)
    speed = np.linalg.norm(d1, axis=1)  # ds/dp: φ′ in eq. 2 is per unit arc length
    cot_beta = (tau + phi_spline(s, 1) / speed) / (K * np.sin(phi))
    beta = np.arctan2(1.0, cot_beta)  # β ∈ (0, π): the ruling enters the panel
    beta_spline = _spline(s, beta)
    t = d1 / np.linalg.norm(d1, axis=1, keepdims=True)
    nl = np.column_stack([-t[:, 1], t[:, 0]])
    r = np.cos(beta)[:, None] * t + np.sin(beta)[:, None] * nl
    ruling_length = _ruling_lengths(xf, r, panel)
    _check_rulings_do_not_cross(xf, r, ruling_length, s)
    return RuledPanel(
        s, phi, beta, K, tau, k, ruling_length, flat_spline, space_spline, phi_spline, beta_spline
    )


def _spline(s: np.ndarray, values: np.ndarray) -> BSpline:
    return make_interp_spline(s, values, k=5)


def _ruling_lengths(base: np.ndarray, direction: np.ndarray, panel: Polygon) -> np.ndarray:
    """Length of the flat ruling from each crease point to where it leaves the panel (n,) [mm]."""
    minx, miny, maxx, maxy = panel.bounds
    reach = 2.0 * np.hypot(maxx - minx, maxy - miny)
    # start a hair inside so the ray is not cut at its own base
    eps = 1e-7 * reach
    starts = base + eps * direction
    lines = shapely.linestrings(np.stack([starts, base + reach * direction], axis=1))
    inside = shapely.intersection(lines, panel.buffer(1e-9 * reach))
    lengths = np.zeros(len(base))
    for i, (geom, p) in enumerate(zip(inside, starts, strict=True)):
        parts = getattr(geom, "geoms", [geom])
        for part in parts:
            if not part.is_empty and part.distance(shapely.points(p)) < 1e-6 * reach:
                lengths[i] = part.length + eps
                break
    return lengths


def _check_rulings_do_not_cross(
    base: np.ndarray, direction: np.ndarray, length: np.ndarray, s: np.ndarray
) -> None:
    """Raise if two rulings cross inside the panel (the ruled surface would fold over itself)."""
    shrink = 1e-6 * max(length.max(), 1e-12)
    segments = [
        LineString([b + shrink * d, b + (L - shrink) * d])
        for b, d, L in zip(base, direction, length, strict=True)
        if L > 2 * shrink
    ]
    keep = np.flatnonzero(length > 2 * shrink)
    tree = shapely.STRtree(segments)
    pairs = tree.query(segments, predicate="intersects")
    crossing = pairs[:, pairs[0] < pairs[1]] if pairs.size else pairs
    if crossing.size:
        i, j = keep[crossing[0, 0]], keep[crossing[1, 0]]
        raise InfeasibleStateError(
            f"rulings from s = {s[i]:.4g} mm and s = {s[j]:.4g} mm cross inside the panel: this stretch-free "
            "state would fold through itself"
        )
