"""Geometry accuracy figures: isometry of the flat developments and agreement of the two routes.

Run: `python benchmarks/geometry_convergence.py`. Prints
1. max |JᵀJ − I| of to_3d (central differences) and the chord-length error of mesh edges for the
   cylinder, the long hinge and the cone, at two mesh sizes;
2. the distance between the folded panel by reflection and by the rulings of eqs. 1–3, against the
   number of crease samples (reference sample), and the predicted rotation 2·(180° − 2θ).
"""

from __future__ import annotations

import math
import time

import numpy as np
import shapely

from curvefold.designs.presets import cone_hinge, long_hinge, reference
from curvefold.geometry.creases import planar_crease
from curvefold.geometry.isometry import ruled_isometric_panel
from curvefold.geometry.meshing import mesh_flat_region
from curvefold.geometry.rigid import apply


def metric_error(surface, flat: np.ndarray, h: float = 1e-5) -> float:
    jx = (surface.to_3d(flat + [h, 0]) - surface.to_3d(flat - [h, 0])) / (2 * h)
    jy = (surface.to_3d(flat + [0, h]) - surface.to_3d(flat - [0, h])) / (2 * h)
    g = np.stack([np.sum(jx * jx, 1) - 1, np.sum(jx * jy, 1), np.sum(jy * jy, 1) - 1], axis=1)
    return float(np.abs(g).max())


def chord_error(design, size: float) -> float:
    mesh = mesh_flat_region(design.panel.boundary, size)
    x3 = design.surface.to_3d(mesh.vertices)
    edges = np.unique(
        np.sort(np.vstack([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]]), 1), axis=0
    )
    flat_len = np.linalg.norm(np.diff(mesh.vertices[edges], axis=1)[:, 0], axis=1)
    space_len = np.linalg.norm(np.diff(x3[edges], axis=1)[:, 0], axis=1)
    return float(np.max(np.abs(space_len / flat_len - 1)))


def main() -> None:
    print("== isometry of the flat development")
    print(f"{'design':<12} {'max|JᵀJ−I|':>12} {'chord err h=2':>14} {'chord err h=1':>14}")
    for build in (reference, long_hinge, cone_hinge):
        d = build()
        v = d.panel_mesh.vertices
        inner = v[shapely.distance(shapely.points(v), d.panel.polygon.exterior) > 1e-3]
        print(
            f"{d.name:<12} {metric_error(d.surface, inner):12.2e} {chord_error(d, 2.0):14.3e} "
            f"{chord_error(d, 1.0):14.3e}"
        )

    print("\n== folded panel: rulings (eqs. 1–3) vs reflection, reference sample")
    d = reference()
    pts = d.panel_mesh.vertices
    reflected = apply(d.lower.plane.reflection(), d.surface.to_3d(pts))
    print(f"{'crease samples':>15} {'max distance [mm]':>18} {'time [s]':>9}")
    for n in (13, 25, 51, 101, 201):
        c = planar_crease(d.surface, d.lower.plane, "bottom", samples=n)
        t0 = time.perf_counter()
        ruled = ruled_isometric_panel(c.flat, c.xyz, d.panel.polygon, 1, c.u)
        err = np.abs(ruled.map_points(pts) - reflected).max()
        print(f"{n:>15} {err:18.3e} {time.perf_counter() - t0:9.3f}")

    print("\n== driven-handle rotation of the folded state vs 2·(180° − 2θ)")
    for theta in (50.0, 60.0, 65.0, 70.0, 80.0):
        folded = reference(theta=theta).states[1]
        print(
            f"θ = {theta:4.0f}°: φ* = {math.degrees(folded.handle_rotation):10.6f}°, "
            f"closed form {2 * (180 - 2 * theta):8.3f}°"
        )


if __name__ == "__main__":
    main()
