"""From a design to a mechanics model: the panel as a shell between two rigid handles.

The paper's set-up is the default: the bottom handle is fixed, so the vertices of the bottom crease are
pinned; the top handle is a rigid body attached along the top crease, driven by a prescribed rotation φ
about the hinge axis (the line where the crease planes meet, oriented as the design says) with its two
translations normal to the axis (y, z) free. The load factor λ is φ/φ_max.

Measurements on a solved state (fold angle at each crease, handle pose) live here too, so that branches
can be named by what the shell does, not by the order they were found in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.spatial.transform import Rotation

from curvefold.designs.design import Design
from curvefold.mechanics import Material, Model, PlanarRigidBody, Probe, Shell, State, factorize

__all__ = ["HingeModel", "build_hinge_model"]

RestShape = Literal["designed", "flat"]
Attachment = Literal["pinned", "clamped"]
Start = Literal["designed", "folded", "pseudocrease-upper", "pseudocrease-lower"]


@dataclass
class HingeModel:
    """A design's panel between its handles, ready to solve.

    Attributes:
        design: the design.
        model: the mechanics model (λ = φ/φ_max).
        handle: the driven top handle (PlanarRigidBody: dofs u1, u2 in the plane normal to the axis, ψ).
        phi_max: rotation at λ = 1 [rad].
        bottom, top: panel vertex indices on the bottom and top creases.
        probes: ψ, u1, u2 of the handle, read at every path point.
        phi_offset: the handle rotation [rad] of the model's starting configuration (0 when it starts as
            designed, the stretch-free folded rotation when it starts folded); φ = phi_offset + ψ.
        rest, attachment: as given to :func:`build_hinge_model`.
    """

    design: Design
    model: Model
    handle: PlanarRigidBody
    phi_max: float
    bottom: np.ndarray
    top: np.ndarray
    probes: tuple[Probe, ...]
    phi_offset: float = 0.0
    rest: RestShape = "designed"
    attachment: Attachment = "pinned"

    def phi(self, state: State) -> float:
        """Driven-handle rotation [rad] about the hinge axis, from the designed pose."""
        return self.phi_offset + float(self.model.body_dofs(state, self.handle)[2])

    def lam(self, phi: float) -> float:
        """The load factor that prescribes handle rotation `phi` [rad]."""
        return (phi - self.phi_offset) / self.phi_max

    def moment(self, state: State) -> float:
        """M = ∂Π/∂φ at fixed unknowns [N·mm/rad]: at an equilibrium, the moment driving the handle."""
        h = 1e-6
        plus = self.model.energy(State(state.q, state.lam + h, state.refs))
        minus = self.model.energy(State(state.q, state.lam - h, state.refs))
        return (plus - minus) / (2 * h * self.phi_max)

    def stiffness(self, state: State) -> float:
        """dM/dφ along the equilibrium branch through `state` [N·mm/rad²]: the Schur complement
        ∂²Π/∂φ² − (∂r/∂φ)ᵀ H⁻¹ ∂r/∂φ, the rotational stiffness the handle feels (positive where the
        released handle would be stable)."""
        h = 1e-4
        energies = [self.model.energy(State(state.q, state.lam + k * h, state.refs)) for k in (-1, 0, 1)]
        pi_ll = (energies[0] - 2 * energies[1] + energies[2]) / h**2
        ev = self.model.evaluate(state, hessian=True, dr_dlam=True)
        coupling = ev.dr_dlam @ factorize(ev.hessian).solve(ev.dr_dlam)
        return (pi_ll - coupling) / self.phi_max**2

    def handle_translation(self, state: State) -> tuple[float, float]:
        """The handle's (y, z) displacement of its axis point [mm] (u1, u2 in the body's plane)."""
        p = self.model.body_dofs(state, self.handle)
        offset = p[0] * self.handle.e1 + p[1] * self.handle.e2
        return float(offset[1]), float(offset[2])

    def transfer(self, other: HingeModel, state: State) -> State:
        """The state of `other` (the same design, started elsewhere) as a state of this model: the same
        vertex positions, director angles and handle pose. Both models must share mesh and supports."""
        model = self.model
        red = model.reduction
        n = model.shell.n_vertices
        psi = other.phi(state) - self.phi_offset
        guess = State(np.zeros(red.n_q), psi / self.phi_max, tuple(b.initial_ref() for b in model.bodies))
        # the handle: the translation (u1, u2) that carries its crease vertices onto other's
        b = model.bodies.index(self.handle)
        cols = red.body_cols[b]
        guess.q[cols[cols >= 0]] = 0.0
        target = other.model.positions(state)
        moved = model.positions(guess)[self.top] - target[self.top]
        guess.q[cols[0]] = -float(np.mean(moved @ self.handle.e1))
        guess.q[cols[1]] = -float(np.mean(moved @ self.handle.e2))
        z = red.full(guess)
        z_target = z.copy()
        z_target[: 3 * n] = target.ravel()
        z_target[-model.shell.n_edges :] = other.model.edge_angles(state)
        nf = len(red.free_idx)
        guess.q[:nf] += (z_target - z)[red.free_idx]
        return guess

    def fold_angles(self, state: State) -> dict[str, float]:
        """Mean fold angle [rad] at each crease: between the panel faces along it and the handle surface."""
        return self._fold_angles(self.model.positions(state), self.phi(state))

    def stretch_free_folds(self) -> dict[str, float]:
        """Mean fold angle [rad] at each crease in the design's stretch-free folded state."""
        folded = self.design.states[1]
        return self._fold_angles(folded.panel_points, folded.handle_rotation)

    def _fold_angles(self, positions: np.ndarray, phi: float) -> dict[str, float]:
        faces = self.model.shell.faces
        rotation = Rotation.from_rotvec(phi * self.handle.axis).as_matrix()
        out = {}
        flat = self.design.panel_mesh.vertices
        for name, vertices, handle_rotation in (
            (self.design.lower.name, self.bottom, np.eye(3)),
            (self.design.upper.name, self.top, rotation),
        ):
            on = np.zeros(len(positions), dtype=bool)
            on[vertices] = True
            edge_faces = np.flatnonzero(on[faces].sum(axis=1) >= 2)
            p = positions[faces[edge_faces]]
            n_panel = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
            n_panel /= np.linalg.norm(n_panel, axis=1, keepdims=True)
            centre = flat[faces[edge_faces]].mean(axis=1)
            n_handle = self.design.surface.normal(centre) @ handle_rotation.T
            cos = np.clip(np.sum(n_panel * n_handle, axis=1), -1.0, 1.0)
            out[name] = float(np.mean(np.arccos(cos)))
        return out


def build_hinge_model(
    design: Design,
    phi_max_deg: float = 120.0,
    rest: RestShape = "designed",
    attachment: Attachment = "pinned",
    start: Start = "designed",
) -> HingeModel:
    """The paper's boundary conditions on `design` (see the module docstring).

    Args:
        phi_max_deg: the handle rotation at load factor 1 [deg].
        rest: "designed" (stress-free as designed) or "flat" (cut flat and forced into the handles:
            zero rest curvature, so the sheet is prestressed).
        attachment: "pinned" (the creases are free hinges, as in the paper) or "clamped".
        start: the configuration at λ = 0: as designed, the stretch-free folded state (panel reflected,
            handle at its predicted rotation), or the sharp-pseudocrease model with the upper or lower crease
            folded — to reach a branch without driving through the others.
    """
    if rest not in ("designed", "flat"):
        raise ValueError(f"rest must be 'designed' or 'flat', got {rest!r}")
    if attachment not in ("pinned", "clamped"):
        raise ValueError(f"attachment must be 'pinned' or 'clamped', got {attachment!r}")
    mesh = design.panel_mesh
    vertices = design.surface.to_3d(mesh.vertices)
    material = Material(E=design.youngs_modulus, nu=design.poisson_ratio)
    shell = Shell(
        vertices,
        mesh.faces,
        thickness=design.thickness,
        material=material,
        rest="flat" if rest == "flat" else "as_given",
    )
    bottom = mesh.boundary_vertices(design.lower.name)
    top = mesh.boundary_vertices(design.upper.name)
    point, axis = design.hinge_axis
    handle = PlanarRigidBody(axis, point, name="top_handle").prescribe_rotation(math.radians(phi_max_deg))
    positions, offset = _start_configuration(design, start)
    model = Model(shell, positions=positions)
    if attachment == "clamped":
        model.clamp(vertices=bottom)
    else:
        model.fix(bottom)
    model.attach(handle, top, clamp=attachment == "clamped")
    probes = (
        Probe("psi", body=handle, dof="psi"),
        Probe("u1", body=handle, dof="u1"),
        Probe("u2", body=handle, dof="u2"),
    )
    return HingeModel(
        design, model, handle, math.radians(phi_max_deg), bottom, top, probes, offset, rest, attachment
    )


def _start_configuration(design: Design, start: Start) -> tuple[np.ndarray | None, float]:
    """Panel vertex positions (n, 3) [mm] and handle rotation [rad] of a starting configuration."""
    if start == "designed":
        return None, 0.0
    if start == "folded":
        folded = design.states[1]
        return folded.panel_points, folded.handle_rotation
    if start in ("pseudocrease-upper", "pseudocrease-lower"):
        from curvefold.geometry.pseudocrease import pseudocrease_state
        from curvefold.geometry.rigid import signed_rotation_angle

        state = pseudocrease_state(
            design.surface, design.lower, design.upper, start.split("-")[1], design.panel_mesh.vertices
        )
        return state.panel_points, signed_rotation_angle(state.handle_pose, design.hinge_axis[1])
    raise ValueError(
        f"start must be one of designed, folded, pseudocrease-upper, pseudocrease-lower; got {start!r}"
    )
