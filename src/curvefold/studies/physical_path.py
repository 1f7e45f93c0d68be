"""The physical quasi-static path: the handle angle driven up, then down, with every snap recorded.

A small state machine over (stable equilibrium, branch label):

* **follow**: step the prescribed angle by Δφ; predict with the tangent (H dq = −∂r/∂λ Δλ), correct by
  Newton; accept if Newton converges to a *stable* equilibrium close to the prediction (a converged point
  far from it is a silent jump to another branch and is not accepted);
* **refine**: a rejected step is halved until the step is below `phi_tol`: the branch's last stable
  point is then within `phi_tol` of its limit point. After a success the next step may only double, so
  the approach to a limit point does not retry the largest step each time;
* **snap**: from that point the structure leaves along the critical (smallest) eigenvector: both signs
  are tried at the next angle and minimised (:func:`curvefold.mechanics.minimize.minimize`); the lower
  landing is where it comes to rest. The jump (angles, energies before/after, U_S and U_B before/after)
  is recorded and following resumes on the new branch. A landing that releases no energy is not a snap
  (the corrector merely struggled): it is kept as the next point of the same path.

Branches are labelled by their fold state (see :func:`fold_label`), so the loading and unloading paths
share names.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from curvefold.mechanics import NewtonOptions, State, factorize, newton, smallest_eigenpairs
from curvefold.mechanics.linalg import SingularMatrixError
from curvefold.mechanics.minimize import MinimizationDidNotConverge, minimize
from curvefold.studies.hinge import HingeModel

__all__ = ["Equilibrium", "Jump", "PhysicalPath", "fold_label", "physical_path"]


@dataclass
class Equilibrium:
    """One stable equilibrium on the physical path (energies N·mm, angles rad, lengths mm)."""

    phi: float
    energy: float
    stretching: float
    bending: float
    y: float
    z: float
    negative_eigenvalues: int
    folds: dict[str, float]
    branch: str
    direction: str
    state: State = field(repr=False)


@dataclass
class Jump:
    """A snap: the branch lost stability at phi_from and the shell came to rest at phi_to.

    `kind` says how the branch ended: "limit point" (no equilibrium beyond it) or "bifurcation" (the
    branch continues, unstable, past a change of inertia).
    """

    phi_from: float
    phi_to: float
    from_branch: str
    to_branch: str
    energy_before: float
    energy_after: float
    stretching_before: float
    stretching_after: float
    bending_before: float
    bending_after: float
    direction: str
    moment_before: float = 0.0
    kind: str = "limit point"

    @property
    def released(self) -> float:
        """Energy released [N·mm]: the old branch carried to the landing angle (E + M·Δφ) less the landing."""
        return self.energy_before + self.moment_before * (self.phi_to - self.phi_from) - self.energy_after


@dataclass
class PhysicalPath:
    """The stable equilibria visited in order, the snaps between them, and how many targets are reached."""

    points: list[Equilibrium] = field(default_factory=list)
    jumps: list[Jump] = field(default_factory=list)
    targets_reached: int = 0


def fold_label(folds: dict[str, float], lower: str, upper: str, threshold: float) -> str:
    """Branch name from the fold state: "0" none folded, "1" top, "1'" bottom, "2" both."""
    top, bottom = folds[upper] > threshold, folds[lower] > threshold
    return {(False, False): "0", (True, False): "1", (False, True): "1'", (True, True): "2"}[(top, bottom)]


def _equilibrium(
    hinge: HingeModel, state: State, n_neg: int, direction: str, threshold: float
) -> Equilibrium:
    model = hinge.model
    fe = model.face_energies(state)
    folds = hinge.fold_angles(state)
    y, z = hinge.handle_translation(state)
    label = fold_label(folds, hinge.design.lower.name, hinge.design.upper.name, threshold)
    return Equilibrium(
        hinge.phi(state),
        model.energy(state),
        float(fe.stretching.sum()),
        float(fe.bending.sum()),
        y,
        z,
        n_neg,
        folds,
        label,
        direction,
        state,
    )


def _step(hinge: HingeModel, state: State, lam: float) -> tuple[State | None, str]:
    """Tangent predictor and Newton corrector to λ.

    Returns the new stable equilibrium and "stable", or None and why not: "unstable" (the branch goes
    on nearby but with a negative eigenvalue: it has crossed a bifurcation), or "no equilibrium" (Newton
    found none near the prediction: the branch has folded back at a limit point).
    """
    model = hinge.model
    ev = model.evaluate(state, hessian=True, dr_dlam=True)
    try:
        dq = -factorize(ev.hessian).solve(ev.dr_dlam) * (lam - state.lam)
    except SingularMatrixError:
        return None, "no equilibrium"
    predicted = State(state.q + dq, lam, state.refs)
    res = newton(model, predicted, NewtonOptions(merit="residual", max_iter=12))
    if not res.converged or res.factorization is None:
        return None, "no equilibrium"
    correction = float(np.linalg.norm(res.state.q - predicted.q))
    if correction > 0.5 * float(np.linalg.norm(dq)) + 1e-3 * math.sqrt(len(dq)) * hinge.design.thickness:
        return None, "no equilibrium"
    if res.factorization.inertia.negative:
        return None, "unstable"
    return model.commit(res.state), "stable"


def _snap(hinge: HingeModel, state: State, lam: float) -> State:
    """Leave `state` along its critical eigenvector, both ways, minimise at λ; the lower landing wins."""
    model = hinge.model
    ev = model.evaluate(state, hessian=True)
    _, vectors = smallest_eigenpairs(ev.hessian, k=1)
    # a push along the mode whose largest component is 2 % of the handle width: enough to leave the
    # flat neighbourhood of the limit point, small against the shell
    kick = 0.02 * hinge.design.handle_width * vectors[:, 0] / np.max(np.abs(vectors[:, 0]))
    landings = []
    for sign in (1.0, -1.0):
        try:
            landings.append(minimize(model, State(state.q + sign * kick, lam, state.refs)))
        except MinimizationDidNotConverge:
            continue
    if not landings:
        raise MinimizationDidNotConverge(
            f"the shell snapped at φ = {math.degrees(hinge.phi(state)):.3f}° but no stable state was "
            "found to land on",
            state,
            [],
        )
    return min(landings, key=lambda r: r.energy).state


def physical_path(
    hinge: HingeModel,
    phi_targets_deg: np.ndarray,
    phi_tol_deg: float = 0.05,
    max_step_deg: float = 2.0,
    fold_threshold_deg: float = 15.0,
    on_point: Callable[[Equilibrium], None] | None = None,
    on_jump: Callable[[Jump], None] | None = None,
    on_target: Callable[[int], None] | None = None,
    resume: PhysicalPath | None = None,
) -> PhysicalPath:
    """Drive the handle through the angles `phi_targets_deg` (in order), recording the stable path.

    Args:
        phi_targets_deg: angles [deg] to visit, e.g. 0 → 110 → 0; all within ±φ_max.
        phi_tol_deg: how closely each snap angle is located [deg].
        max_step_deg: the largest angle step along a branch [deg].
        fold_threshold_deg: a crease whose mean fold exceeds this counts as folded (branch names).
        on_point, on_jump: called with every accepted equilibrium and every snap (progress, saving).
        on_target: called with the number of targets reached, each time one is.
        resume: a path already partly traced (from a checkpoint) to continue.
    """
    model = hinge.model
    threshold = math.radians(fold_threshold_deg)
    path = resume if resume is not None else PhysicalPath()
    if not path.points:
        start = minimize(model, model.initial_state())
        path.points.append(_equilibrium(hinge, start.state, 0, "load", threshold))
        if on_point:
            on_point(path.points[-1])
    current = path.points[-1]
    targets = np.radians(np.asarray(phi_targets_deg, float))
    for k in range(path.targets_reached, len(targets)):
        target = targets[k]
        direction = "load" if target >= hinge.phi(current.state) else "unload"
        step_size = math.radians(max_step_deg)
        while abs(hinge.phi(current.state) - target) > 1e-12:
            phi_now = hinge.phi(current.state)
            step = float(np.clip(target - phi_now, -step_size, step_size))
            while True:
                lam = hinge.lam(phi_now + step)
                stepped, outcome = _step(hinge, current.state, lam)
                if stepped is not None:
                    current = _equilibrium(hinge, stepped, 0, direction, threshold)
                    # grow back after a success, so that steps near a limit point start small
                    step_size = min(2.0 * abs(step), math.radians(max_step_deg))
                    break
                if abs(step) > math.radians(phi_tol_deg):
                    step *= 0.5
                    continue
                # the branch ends within phi_tol of here: snap
                step_size = math.radians(max_step_deg)
                before = current
                landed = _snap(hinge, current.state, lam)
                current = _equilibrium(hinge, landed, 0, direction, threshold)
                jump = Jump(
                    before.phi,
                    current.phi,
                    before.branch,
                    current.branch,
                    before.energy,
                    current.energy,
                    before.stretching,
                    current.stretching,
                    before.bending,
                    current.bending,
                    direction,
                    hinge.moment(before.state),
                    "bifurcation" if outcome == "unstable" else "limit point",
                )
                if jump.released <= 1e-4 * max(abs(before.energy), 1.0):
                    # (next to) no energy released: the corrector only struggled, the minimiser carried on
                    break
                path.jumps.append(jump)
                if on_jump:
                    on_jump(jump)
                break
            path.points.append(current)
            if on_point:
                on_point(current)
        path.targets_reached = k + 1
        if on_target:
            on_target(path.targets_reached)
    return path
