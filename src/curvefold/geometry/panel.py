"""The compliant panel between two creases and the rigid handles beyond them, in the flat pattern."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon

from curvefold.geometry.creases import Crease, check_creases_apart
from curvefold.geometry.surfaces import DevelopableSurface

__all__ = ["HandleRegion", "PanelRegion", "handle_region", "panel_between"]

FREE_EDGE_START = "free_edge_start"
FREE_EDGE_END = "free_edge_end"
HANDLE_OUTLINE = "handle_outline"


@dataclass(frozen=True)
class PanelRegion:
    """The panel between a lower and an upper crease (lower has the smaller ruling parameter v).

    Attributes:
        polygon: the flat region [mm].
        boundary: (tag, polyline (k, 2)) pieces chaining counter-clockwise around it: the lower crease,
            the free edge on the last ruling, the upper crease reversed, the free edge on the first ruling.
    """

    polygon: Polygon
    boundary: list[tuple[str, np.ndarray]]
    lower: Crease
    upper: Crease


@dataclass(frozen=True)
class HandleRegion:
    """A rigid handle: the part of the sheet beyond a crease, out to a width, in the flat pattern.

    Attributes:
        name: e.g. "bottom_handle".
        crease: the crease the handle holds.
        polygon: the flat region [mm].
        boundary: (tag, polyline) pieces: the crease (tag = crease name) and the rest (handle_outline).
        fixed: whether the handle is the one held fixed (the other is driven).
    """

    name: str
    crease: Crease
    polygon: Polygon
    boundary: list[tuple[str, np.ndarray]]
    fixed: bool


def panel_between(surface: DevelopableSurface, lower: Crease, upper: Crease) -> PanelRegion:
    """The flat panel between two creases that both span the sheet; raises if they cross."""
    check_creases_apart(surface, lower, upper)
    boundary = [
        (lower.name, lower.flat),
        (FREE_EDGE_END, np.vstack([lower.flat[-1], upper.flat[-1]])),
        (upper.name, upper.flat[::-1]),
        (FREE_EDGE_START, np.vstack([upper.flat[0], lower.flat[0]])),
    ]
    polygon = Polygon(np.vstack([piece[:-1] for _, piece in boundary]))
    if not polygon.is_valid:
        raise ValueError(f"the panel between '{lower.name}' and '{upper.name}' is not a simple region")
    return PanelRegion(polygon, boundary, lower, upper)


def handle_region(
    surface: DevelopableSurface, crease: Crease, side: int, width: float, name: str, fixed: bool
) -> HandleRegion:
    """The sheet within `width` [mm] of `crease` on its `side` (−1: smaller v, +1: larger v).

    The region is the set of sheet points beyond the crease whose distance to the crease in the flat
    pattern is at most `width`, so the handle grips a tab of uniform width.
    """
    if width <= 0:
        raise ValueError(f"handle width must be > 0 mm, got {width:g}")
    u = np.linspace(surface.u_min, surface.u_max, len(crease.u))
    v = crease.v_at(surface, u)
    far = v + side * (10.0 * width + (v.max() - v.min()))
    base, d = surface.ruling_flat(u)
    far_side = Polygon(np.vstack([crease.flat, (base + far[:, None] * d)[::-1]]))
    if not far_side.is_valid:
        far_side = far_side.buffer(0)
    region = shapely.intersection(far_side, LineString(crease.flat).buffer(width, quad_segs=32))
    if region.geom_type != "Polygon":
        raise ValueError(f"handle '{name}' is not one piece; make the handle width larger than 0 and smaller")
    region = shapely.normalize(region)
    return HandleRegion(name, crease, region, _split_outline(region, crease), fixed)


def _split_outline(region: Polygon, crease: Crease) -> list[tuple[str, np.ndarray]]:
    """Split a handle outline into the part on the crease and the rest, chained counter-clockwise."""
    ring = np.asarray(shapely.geometry.polygon.orient(region, 1.0).exterior.coords)[:-1]
    line = LineString(crease.flat)
    scale = max(1.0, line.length)
    on = shapely.distance(shapely.points(ring), line) < 1e-7 * scale
    if on.all() or not on.any():
        raise ValueError(f"handle outline does not touch crease '{crease.name}' properly")
    # rotate so the ring starts at the first crease vertex after an off-crease run
    start = int(np.flatnonzero(on & ~np.roll(on, 1))[0])
    ring, on = np.roll(ring, -start, axis=0), np.roll(on, -start)
    n_on = int(np.flatnonzero(~on)[0])
    crease_part = ring[:n_on]
    rest = np.vstack([ring[n_on - 1 :], ring[:1]])
    return [(crease.name, crease_part), (HANDLE_OUTLINE, rest)]
