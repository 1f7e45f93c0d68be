"""A physical curved-crease sample: surface, two creases, the panel, handles, sheet and material.

The bottom (lower) handle is held fixed and the top (upper) handle is the driven one. The stretch-free
states are predicted by one of two routes of the paper:

* ``"reflection"`` (both creases planar): the second state is the panel reflected through the lower
  crease plane, and the top handle moves by the composition of the two reflections;
* ``"rulings"`` (any crease): the second state is built from the rulings of the rigid lower crease
  (eqs. 1–3, :mod:`curvefold.geometry.isometry`), and the top handle follows by a rigid fit of its crease.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
import shapely

from curvefold.geometry.creases import Crease
from curvefold.geometry.intersections import edges_of, point_triangle_distances, segments_hit_triangles
from curvefold.geometry.isometry import InfeasibleStateError, RuledPanel, ruled_isometric_panel
from curvefold.geometry.meshing import FlatMesh, mesh_flat_region
from curvefold.geometry.panel import HandleRegion, PanelRegion, handle_region, panel_between
from curvefold.geometry.rigid import apply, fit_rigid_motion, signed_rotation_angle
from curvefold.geometry.surfaces import DevelopableSurface

__all__ = ["Design", "StretchFreeState"]

Route = Literal["reflection", "rulings"]
RULING_SAMPLES = 101


@dataclass(frozen=True)
class StretchFreeState:
    """One stretch-free configuration of a design.

    Attributes:
        name: "designed" or "folded".
        panel_points: the panel mesh's vertices in this state (n, 3) [mm].
        handle_poses: 4×4 rigid motion of each handle from its designed position, by handle name.
        handle_rotation: rotation of the driven handle about the hinge axis [rad] in [0, 2π).
        route: how the state was found.
        crease_mismatch: RMS distance [mm] between the driven crease carried by the panel and the rigid
            driven handle's crease (0 when both handles can stay rigid).
    """

    name: str
    panel_points: np.ndarray
    handle_poses: dict[str, np.ndarray]
    handle_rotation: float
    route: Route
    crease_mismatch: float = 0.0


@dataclass
class Design:
    """A curved-crease shell design (all lengths mm, modulus MPa).

    Attributes:
        name: preset or user name.
        surface: the developable surface, as designed.
        lower, upper: the two creases; the panel lies between them (lower has the smaller v).
        handle_width: width of each handle's tab beyond its crease [mm].
        thickness: sheet thickness t [mm].
        youngs_modulus, poisson_ratio: sheet material (defaults: polypropylene, E = 1500 MPa, ν = 0.4).
        hinge_axis: (point (3,), unit direction (3,)) about which the driven handle's rotation is measured.
        parameters: the inputs that built the design (for design.json and reproducibility).
        mesh_size: target edge length of the panel mesh [mm].
    """

    name: str
    surface: DevelopableSurface
    lower: Crease
    upper: Crease
    handle_width: float
    thickness: float
    hinge_axis: tuple[np.ndarray, np.ndarray]
    youngs_modulus: float = 1500.0
    poisson_ratio: float = 0.4
    parameters: dict = field(default_factory=dict)
    mesh_size: float = 1.5

    @cached_property
    def panel(self) -> PanelRegion:
        return panel_between(self.surface, self.lower, self.upper)

    @cached_property
    def handles(self) -> tuple[HandleRegion, HandleRegion]:
        """(fixed bottom handle, driven top handle)."""
        w = self.handle_width
        bottom = handle_region(self.surface, self.lower, -1, w, "bottom_handle", fixed=True)
        top = handle_region(self.surface, self.upper, +1, w, "top_handle", fixed=False)
        return bottom, top

    @cached_property
    def panel_mesh(self) -> FlatMesh:
        return mesh_flat_region(self.panel.boundary, self.mesh_size)

    @cached_property
    def handle_meshes(self) -> dict[str, FlatMesh]:
        return {h.name: mesh_flat_region(h.boundary, self.mesh_size) for h in self.handles}

    def route(self) -> Route:
        return "reflection" if self.lower.is_planar and self.upper.is_planar else "rulings"

    def _rotation(self, pose: np.ndarray) -> float:
        return signed_rotation_angle(pose, self.hinge_axis[1])

    @cached_property
    def states(self) -> tuple[StretchFreeState, StretchFreeState]:
        """The designed and the folded stretch-free states, by the route the creases allow."""
        return (self.designed_state(), self.folded_state(self.route()))

    def designed_state(self) -> StretchFreeState:
        poses = {h.name: np.eye(4) for h in self.handles}
        points = self.surface.to_3d(self.panel_mesh.vertices)
        return StretchFreeState("designed", points, poses, 0.0, self.route())

    def folded_state(self, route: Route) -> StretchFreeState:
        """The second stretch-free state: the panel folded at the fixed (lower) crease."""
        bottom, top = self.handles
        flat = self.panel_mesh.vertices
        if route == "reflection":
            if not (self.lower.is_planar and self.upper.is_planar):
                raise ValueError("the reflection route needs both creases planar; use route='rulings'")
            fold_lower = self.lower.plane.reflection()
            pose = fold_lower @ self.upper.plane.reflection()
            points = apply(fold_lower, self.surface.to_3d(flat))
            poses = {bottom.name: np.eye(4), top.name: pose}
            return StretchFreeState("folded", points, poses, self._rotation(pose), route)
        ruled = self.ruled_panel(self.designed_fold_sign() * -1)
        points = ruled.map_points(flat)
        carried = ruled.map_points(self.upper.flat)
        pose, mismatch = fit_rigid_motion(self.upper.xyz, carried)
        poses = {bottom.name: np.eye(4), top.name: pose}
        return StretchFreeState("folded", points, poses, self._rotation(pose), route, mismatch)

    def ruled_panel(self, sign: int, samples: int = RULING_SAMPLES) -> RuledPanel:
        """The panel's stretch-free state of fold sign `sign` from the rulings of the lower crease.

        The crease is resampled to `samples` points: eq. 2 needs third derivatives of the crease, whose
        round-off grows as the samples get closer (the error is ~1e-9 mm at 101 samples on the reference).
        """
        c = self.lower
        pick = np.unique(np.linspace(0, len(c.u) - 1, samples).round().astype(int))
        return ruled_isometric_panel(c.flat[pick], c.xyz[pick], self.panel.polygon, sign, c.u[pick])

    def designed_fold_sign(self) -> int:
        """Which sign of φ = ±arccos(k/K) the designed surface itself has at the lower crease.

        With n = cos φ B − sin φ N (isometry module), sin φ = −n·N for the surface normal n and the
        crease's Frenet normal N, read off where the crease is most curved.
        """
        c = self.lower
        tangent = np.gradient(c.xyz, c.u, axis=0)
        bend = np.gradient(tangent, c.u, axis=0)
        speed = np.linalg.norm(tangent, axis=1, keepdims=True)
        t = tangent / speed
        normal_part = bend - np.sum(bend * t, axis=1, keepdims=True) * t
        j = int(np.argmax(np.linalg.norm(normal_part, axis=1)))
        frenet_normal = normal_part[j] / np.linalg.norm(normal_part[j])
        return 1 if -(self.surface.normal(c.flat[j : j + 1])[0] @ frenet_normal) > 0 else -1

    def verdicts(self) -> list[dict]:
        """Feasibility checks of the second state, each {check, ok, detail}."""
        out = []
        try:
            folded = self.states[1]
        except InfeasibleStateError as err:
            return [{"check": "second stretch-free state exists", "ok": False, "detail": str(err)}]
        out.append({"check": "second stretch-free state exists", "ok": True, "detail": folded.route})
        rigid_ok = folded.crease_mismatch < 1e-3 * self.upper.length
        out.append(
            {
                "check": "both handles stay rigid in the folded state",
                "ok": bool(rigid_ok),
                "detail": f"driven-crease mismatch {folded.crease_mismatch:.3g} mm",
            }
        )
        hits = self.intersections(folded)
        out.append(
            {
                "check": "folded state free of self-intersection and of handle intersection",
                "ok": not hits,
                "detail": "; ".join(hits) if hits else "no intersections",
            }
        )
        return out

    def handle_points(self, state: StretchFreeState) -> dict[str, np.ndarray]:
        """Each handle mesh's vertices (n, 3) [mm] in `state`."""
        return {
            name: apply(state.handle_poses[name], self.surface.to_3d(mesh.vertices))
            for name, mesh in self.handle_meshes.items()
        }

    def intersections(self, state: StretchFreeState) -> list[str]:
        """Where `state` passes through itself or a handle (empty when it is free of intersections).

        Pairs of elements within 1.5 mesh sizes of a shared crease are skipped: they meet at the fold.
        Beyond that band the panel must also stay at least one sheet thickness away from each handle.
        """
        panel, faces = state.panel_points, self.panel_mesh.faces
        found = []
        pairs = segments_hit_triangles(panel, edges_of(faces), panel, faces, same_mesh=True)
        if len(pairs):
            found.append(f"the panel passes through itself ({len(pairs)} edge-face crossings)")
        near = 1.5 * self.mesh_size
        flat = self.panel_mesh.vertices
        for handle, points in zip(self.handles, self.handle_points(state).values(), strict=True):
            hmesh = self.handle_meshes[handle.name]
            crease = shapely.LineString(handle.crease.flat)
            panel_far = shapely.distance(shapely.points(flat), crease) > near
            handle_far = shapely.distance(shapely.points(hmesh.vertices), crease) > near
            panel_edges = edges_of(faces)
            panel_edges = panel_edges[panel_far[panel_edges].all(axis=1)]
            handle_faces = hmesh.faces[handle_far[hmesh.faces].all(axis=1)]
            hits = len(segments_hit_triangles(panel, panel_edges, points, handle_faces))
            handle_edges = edges_of(hmesh.faces)
            handle_edges = handle_edges[handle_far[handle_edges].all(axis=1)]
            panel_faces = faces[panel_far[faces].all(axis=1)]
            hits += len(segments_hit_triangles(points, handle_edges, panel, panel_faces))
            if hits:
                found.append(f"the panel passes through the {handle.name} ({hits} edge-face crossings)")
            # a sheet lying on a handle collides even without crossing it
            gap = point_triangle_distances(panel[panel_far], points, handle_faces)
            if len(gap) and gap.min() < self.thickness:
                found.append(
                    f"the panel comes within {gap.min():.3g} mm of the {handle.name}, less than the sheet "
                    f"thickness t = {self.thickness:g} mm"
                )
        return found
