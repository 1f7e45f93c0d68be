"""Preset designs: the paper's reference "butterfly" sample, a long hinge and a cone hinge.

Convention of the reference sample (written once here, drawn in docs/conventions.md):

* the cylinder's axis is z (vertical); its cross-section is a circular arc of radius R centred on the
  z axis with its apex at (0, R, 0), half arc length s0, so the chord is along x;
* the flat pattern has coordinates (s, z): s the arc length from the apex line, z the height;
* the top crease plane contains the line {y = R, z = +g} parallel to x and is tilted by θ from the
  horizontal, falling towards the apex: z = g + (R − y)·tan θ; the bottom crease plane is its mirror
  image z = −g − (R − y)·tan θ. The panel is 2g wide at the apex and widens towards the arc's ends;
* the bottom handle is fixed; the top handle's rotation φ is measured about the line where the two
  crease planes meet, {y = R + g·cot θ, z = 0}, oriented along −x, in [0°, 360°). The folded
  stretch-free state has φ* = 2·(180° − 2θ) (100° for θ = 65°).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from curvefold.designs.design import Design
from curvefold.geometry.creases import planar_crease
from curvefold.geometry.curves import PlanarCurve, circular_arc, periodic_arcs
from curvefold.geometry.rigid import Plane
from curvefold.geometry.surfaces import DevelopableSurface, GeneralizedCone, GeneralizedCylinder

__all__ = ["PRESETS", "DesignParameterError", "cone_hinge", "long_hinge", "reference"]


class DesignParameterError(ValueError):
    """A design parameter outside its allowed range."""

    def __init__(self, parameter: str, value: float, allowed: str):
        self.parameter, self.value, self.allowed = parameter, value, allowed
        super().__init__(f"{parameter} = {value:g} is out of range: it must be {allowed}")


def _check(parameter: str, value: float, ok: bool, allowed: str) -> None:
    if not (ok and math.isfinite(value)):
        raise DesignParameterError(parameter, value, allowed)


def _check_common(
    R: float,
    theta: float,
    s0: float,
    g: float,
    t: float,
    handle_width: float,
    E: float,
    nu: float,
    mesh_size: float,
) -> None:
    _check("R", R, R > 0, "> 0 mm")
    _check("theta", theta, 0 < theta < 90, "in (0°, 90°)")
    _check("s0", s0, 0 < s0 < math.pi * R, f"in (0, πR) = (0, {math.pi * R:.4g}) mm")
    _check("g", g, g > 0, "> 0 mm")
    t_max = min(g, 0.1 * R)
    _check("t", t, 0 < t < t_max, f"in (0, min(g, R/10)) = (0, {t_max:.4g}) mm for a thin shell")
    _check("handle_width", handle_width, handle_width > 0, "> 0 mm")
    _check("E", E, E > 0, "> 0 MPa")
    _check("nu", nu, -1 < nu < 0.5, "in (−1, 0.5)")
    _check("mesh_size", mesh_size, 0 < mesh_size <= g, f"in (0, g] = (0, {g:g}] mm")


def _butterfly(
    name: str,
    surface: DevelopableSurface,
    apex_y: float,
    theta_deg: float,
    g: float,
    t: float,
    handle_width: float,
    E: float,
    nu: float,
    mesh_size: float,
    parameters: dict,
) -> Design:
    """Two crease planes through the apex line at z = ±g, tilted ±θ (see module docstring)."""
    th = math.radians(theta_deg)
    top = Plane(np.array([0.0, apex_y, g]), np.array([0.0, math.sin(th), math.cos(th)]))
    bottom = Plane(np.array([0.0, apex_y, -g]), np.array([0.0, -math.sin(th), math.cos(th)]))
    lower = planar_crease(surface, bottom, "bottom_crease")
    upper = planar_crease(surface, top, "top_crease")
    axis_point = np.array([0.0, apex_y + g / math.tan(th), 0.0])
    return Design(
        name,
        surface,
        lower,
        upper,
        handle_width,
        t,
        (axis_point, np.array([-1.0, 0.0, 0.0])),
        E,
        nu,
        parameters,
        mesh_size,
    )


def reference(
    R: float = 55.0,
    theta: float = 65.0,
    s0: float = 30.0,
    g: float = 6.0,
    t: float = 0.5,
    handle_width: float = 10.0,
    E: float = 1500.0,
    nu: float = 0.4,
    mesh_size: float = 1.5,
) -> Design:
    """The paper's reference butterfly sample (R = 55 mm, θ = 65°, s0 = 30 mm, g = 6 mm, t = 0.5 mm)."""
    _check_common(R, theta, s0, g, t, handle_width, E, nu, mesh_size)
    params = dict(
        preset="reference",
        R=R,
        theta=theta,
        s0=s0,
        g=g,
        t=t,
        handle_width=handle_width,
        E=E,
        nu=nu,
        mesh_size=mesh_size,
    )
    surface = GeneralizedCylinder(circular_arc(R, s0))
    return _butterfly("reference", surface, R, theta, g, t, handle_width, E, nu, mesh_size, params)


def long_hinge(
    R: float = 55.0,
    theta: float = 65.0,
    s0: float = 20.0,
    g: float = 6.0,
    t: float = 0.5,
    n_arcs: int = 4,
    handle_width: float = 10.0,
    E: float = 1500.0,
    nu: float = 0.4,
    mesh_size: float = 2.0,
) -> Design:
    """A long snapping hinge: the butterfly construction over n periodically joined arcs (Fig. 5A)."""
    _check_common(R, theta, s0, g, t, handle_width, E, nu, mesh_size)
    _check("n_arcs", n_arcs, n_arcs >= 1 and float(n_arcs).is_integer(), "an integer ≥ 1")
    _check("s0", s0, s0 < 0.5 * math.pi * R, f"< πR/2 = {0.5 * math.pi * R:.4g} mm for joined arcs")
    params = dict(
        preset="long-hinge",
        R=R,
        theta=theta,
        s0=s0,
        g=g,
        t=t,
        n_arcs=int(n_arcs),
        handle_width=handle_width,
        E=E,
        nu=nu,
        mesh_size=mesh_size,
    )
    surface = GeneralizedCylinder(periodic_arcs(R, s0, int(n_arcs)))
    return _butterfly("long-hinge", surface, R, theta, g, t, handle_width, E, nu, mesh_size, params)


def cone_hinge(
    R: float = 55.0,
    theta: float = 65.0,
    s0: float = 30.0,
    g: float = 6.0,
    t: float = 0.5,
    apex_depth: float = 150.0,
    handle_width: float = 10.0,
    E: float = 1500.0,
    nu: float = 0.4,
    mesh_size: float = 1.5,
) -> Design:
    """The butterfly construction on a cone over the arc, apex at (0, 0, −apex_depth) (Fig. 5B).

    The apex lies below the sheet so that the distance from the apex grows from the bottom crease to
    the top one, as the height does on the cylinder.
    """
    _check_common(R, theta, s0, g, t, handle_width, E, nu, mesh_size)
    _check("apex_depth", apex_depth, apex_depth > 4 * g, f"> 4g = {4 * g:g} mm")
    params = dict(
        preset="cone-hinge",
        R=R,
        theta=theta,
        s0=s0,
        g=g,
        t=t,
        apex_depth=apex_depth,
        handle_width=handle_width,
        E=E,
        nu=nu,
        mesh_size=mesh_size,
    )
    directrix: PlanarCurve = circular_arc(R, s0)
    surface = GeneralizedCone(directrix, (0.0, 0.0, -apex_depth))
    return _butterfly("cone-hinge", surface, R, theta, g, t, handle_width, E, nu, mesh_size, params)


PRESETS: dict[str, Callable[..., Design]] = {
    "reference": reference,
    "long-hinge": long_hinge,
    "cone-hinge": cone_hinge,
}
