"""Simulations of the paper's generalisations (Fig. 5) beyond the two-handle hinge study.

* :func:`relax_one_handle`: a stretch-free state of a shell held by its bottom handle alone (the top
  crease a free edge), relaxed by the thin-shell model. A non-planar fixed crease (Fig. 5E) carries the
  top crease off its designed shape in the folded state, so only the one-handle shell is bistable; the
  relaxed state must approach the stretch-free prediction as t → 0, since stretching (∝ t) then
  dominates bending (∝ t³).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from curvefold.designs.design import Design
from curvefold.mechanics import Material, Model, Shell
from curvefold.mechanics.minimize import minimize

__all__ = ["OneHandleState", "relax_one_handle"]


@dataclass(frozen=True)
class OneHandleState:
    """A stretch-free state of the one-handle shell, relaxed (lengths mm, energies N·mm).

    Attributes:
        state: "designed" or "folded" (the stretch-free state it started from).
        thickness: sheet thickness t [mm].
        points: relaxed panel vertices (n, 3); predicted: the stretch-free prediction (n, 3).
        max_distance, rms_distance: max and RMS distance of the relaxed vertices from the prediction.
        stretching, bending: U_S and U_B of the relaxed state.
        negative_eigenvalues: of the reduced Hessian there (0: a stable state).
    """

    state: str
    thickness: float
    points: np.ndarray
    predicted: np.ndarray
    max_distance: float
    rms_distance: float
    stretching: float
    bending: float
    negative_eigenvalues: int

    @property
    def stable(self) -> bool:
        return self.negative_eigenvalues == 0


def relax_one_handle(design: Design, state: str = "folded", thickness: float | None = None) -> OneHandleState:
    """Relax the panel from its stretch-free state `state`, held only along the bottom crease.

    The bottom crease's vertices are fixed (a pinned, free hinge, as in the hinge study); the top crease
    is a free edge and the top handle is left out. The shell's rest shape is the designed surface.

    Args:
        design: any design whose folded state exists (e.g. presets.bump_crease()).
        state: "designed" or "folded".
        thickness: t [mm] to simulate (default: the design's).

    Raises:
        curvefold.geometry.isometry.InfeasibleStateError: no such stretch-free state.
        curvefold.mechanics.minimize.MinimizationDidNotConverge: no stable equilibrium was reached.
    """
    if state not in ("designed", "folded"):
        raise ValueError(f"state must be 'designed' or 'folded', got {state!r}")
    if thickness is not None:
        design = dataclasses.replace(design, thickness=thickness)
    mesh = design.panel_mesh
    predicted = design.panel_map(state)(mesh.vertices)
    shell = Shell(
        design.surface.to_3d(mesh.vertices),
        mesh.faces,
        thickness=design.thickness,
        material=Material(E=design.youngs_modulus, nu=design.poisson_ratio),
        rest="as_given",
    )
    model = Model(shell, positions=predicted)
    model.fix(mesh.boundary_vertices(design.lower.name))
    result = minimize(model, model.initial_state())
    points = model.positions(result.state)
    energies = model.face_energies(result.state)
    distance = np.linalg.norm(points - predicted, axis=1)
    return OneHandleState(
        state,
        design.thickness,
        points,
        predicted,
        float(distance.max()),
        float(np.sqrt(np.mean(distance**2))),
        float(energies.stretching.sum()),
        float(energies.bending.sum()),
        result.inertia.negative,
    )
