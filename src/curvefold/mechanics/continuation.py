"""Path following in (unknowns q, load factor λ): load control, displacement control, pseudo-arclength.

One corrector for all three: Newton on the bordered system

    [ H      ∂r/∂λ ] [Δq]     [ r ]
    [ c_qᵀ   c_λ   ] [Δλ] = − [ c ]

with the constraint c(q, λ) = 0 of the method:

* ``"arclength"`` (Keller): ``t̂ᵀ (ŷ − ŷ_pred) = 0`` in scaled variables ``ŷ = (q / s_q, λ)``, t̂ the unit
  tangent at the last point, ``s_q = ‖dq/dλ‖`` at the start (so a step ``ds`` first changes λ by about
  ``ds/√2``); it passes limit points in load and in displacement (snap-through, snap-back);
* ``"load"``: ``λ − λ_target = 0``;
* ``"displacement"``: ``probe(q) − target = 0`` for a :class:`Probe` on a free unknown (a vertex component or
  a rigid-body DOF).

The bordered matrix is factorised by SuperLU with pivoting (it stays regular at limit points where H is
singular); the inertia of H itself is computed at every converged point (symmetric factorisation). Step sizes
adapt to the number of corrector iterations. Every :class:`PathPoint` keeps its full :class:`State` and unit
tangent, so a path can be restarted from any point (``continuation(..., start=point)``) — the hook for branch
switching, which perturbs ``start`` along a critical eigenvector instead of the tangent.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .linalg import Inertia, SingularMatrixError, factorize
from .model import Model, State
from .newton import NewtonDidNotConverge, NewtonOptions, newton
from .rigid_body import _Body

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Probe:
    """A scalar read at every path point: a vertex displacement component, or a rigid-body DOF.

    ``Probe("w_tip", vertex=12, component="z")`` or ``Probe("psi", body=handle, dof="psi")``. On a 6-DOF
    :class:`~.rigid_body.RigidBody` the rotation DOFs are incremental (zero after each commit); read its
    attitude with :meth:`~.model.Model.body_rotation`.
    """

    name: str
    vertex: int | None = None
    component: str | int = "z"
    body: _Body | None = None
    dof: str | int = 0

    def _comp(self) -> int:
        return _AXES[self.component] if isinstance(self.component, str) else int(self.component)

    def value(self, model: Model, state: State) -> float:
        if self.body is not None:
            p = model.body_dofs(state, self.body)
            return float(p[self.body._dof_index(self.dof)[0]])
        return float(model.displacements(state)[self.vertex, self._comp()])

    def gradient(self, model: Model) -> np.ndarray:
        """∂probe/∂q (n_q,); only probes on a free unknown are supported (displacement control)."""
        red = model.reduction
        g = np.zeros(red.n_q)
        if self.body is not None:
            b = model.bodies.index(self.body)
            col = red.body_cols[b][self.body._dof_index(self.dof)[0]]
        else:
            col = red.free_pos[3 * self.vertex + self._comp()]
        if col < 0:
            raise ValueError(f"probe {self.name!r} is not a free unknown; it cannot control the path")
        g[col] = 1.0
        return g


@dataclass
class ContinuationOptions:
    """Path-following settings. ``ds`` is in scaled arclength (≈ √2·Δλ at the start) for ``"arclength"``, in λ
    for ``"load"``, in mm (or rad) of the probe for ``"displacement"``."""

    method: str = "arclength"
    ds: float = 0.05
    ds_min: float = 1e-6
    ds_max: float = 0.5
    max_steps: int = 200
    lam_max: float = 1.0
    lam_min: float = -np.inf
    probe_limit: float | None = None  # displacement control: stop when the control probe reaches it
    target_iterations: int = 5
    max_corrector_iterations: int = 12
    rtol: float = 1e-9
    step_tol: float = 1e-8
    direction: float = 1.0  # initial direction of λ (arclength) or of the control
    lam_step_max: float = np.inf  # arclength: the most λ may change in one step
    # arclength: reject a corrector that moves farther than this × ds from the prediction (scaled
    # variables) — it has jumped to another branch; None accepts any converged corrector
    max_correction: float | None = None


@dataclass
class PathPoint:
    """An equilibrium on the path: load factor, energies [N·mm], inertia, probes, state and unit tangent."""

    lam: float
    state: State
    stretching: float
    bending: float
    potential: float
    inertia: Inertia | None
    probes: dict[str, float]
    tangent: np.ndarray | None  # (n_q + 1,) in scaled variables (q / q_scale, λ)
    iterations: int = 0
    q_scale: float = 1.0
    next_ds: float = 0.0  # the step the tracer tries next, in ContinuationOptions.ds units (0: unknown)

    @property
    def stable(self) -> bool | None:
        return None if self.inertia is None else self.inertia.negative == 0


@dataclass
class Path:
    """Points of a traced path, with the arclength scale and why tracing stopped."""

    points: list[PathPoint] = field(default_factory=list)
    q_scale: float = 1.0
    stopped: str = ""

    def column(self, name: str) -> np.ndarray:
        """Values along the path: 'lam', 'stretching', 'bending', 'potential', 'n_negative', or a probe
        name."""
        if name == "n_negative":
            return np.array([np.nan if p.inertia is None else p.inertia.negative for p in self.points])
        if name in ("lam", "stretching", "bending", "potential"):
            return np.array([getattr(p, name) for p in self.points])
        return np.array([p.probes[name] for p in self.points])

    @property
    def lam(self) -> np.ndarray:
        return self.column("lam")

    def columns(self) -> dict[str, np.ndarray]:
        """All scalar columns (λ, energies, number of negative eigenvalues, probes), e.g. for a CSV."""
        names = ["lam", "stretching", "bending", "potential", "n_negative"]
        if self.points:
            names += list(self.points[0].probes)
        return {name: self.column(name) for name in names}


def _point(model: Model, state: State, probes, inertia, tangent, iterations, q_scale=1.0) -> PathPoint:
    fe = model.face_energies(state)
    values = {p.name: p.value(model, state) for p in probes}
    return PathPoint(
        state.lam,
        state,
        float(fe.stretching.sum()),
        float(fe.bending.sum()),
        model.energy(state),
        inertia,
        values,
        tangent,
        iterations,
        q_scale,
    )


class _Tracer:
    """State: the model, the options, the scale s_q, the last point and tangent."""

    def __init__(self, model: Model, opts: ContinuationOptions, probes, control: Probe | None):
        self.model, self.opts, self.probes, self.control = model, opts, list(probes), control
        self.c_q = control.gradient(model) if control is not None else None
        if opts.method == "displacement" and control is None:
            raise ValueError("displacement control needs a control probe")
        if opts.method not in ("arclength", "load", "displacement"):
            raise ValueError(f"unknown continuation method {opts.method!r}")
        self.s_q = 1.0

    def tangent(self, state: State, ev, prev: np.ndarray | None, fac=None) -> np.ndarray:
        """Unit tangent (scaled) at an equilibrium: H τ = −∂r/∂λ; direction kept from ``prev``. ``fac``: H's
        factorisation if it is at hand."""
        fac = fac or factorize(ev.hessian)
        tau = -fac.solve(ev.dr_dlam)
        t = np.concatenate([tau / self.s_q, [1.0]])
        t /= np.linalg.norm(t)
        if prev is not None and t @ prev < 0.0:
            t = -t
        return t

    def bordered_tangent(self, ev, prev: np.ndarray) -> np.ndarray:
        """Tangent from the bordered system (regular at limit points): [H r_λ; t_prevᵀ] t = [0; 1]."""
        n = len(ev.residual)
        K = self._bordered(ev, prev[:n] / self.s_q, prev[n])
        rhs = np.zeros(n + 1)
        rhs[-1] = 1.0
        sol = spla.splu(K).solve(rhs)
        t = np.concatenate([sol[:n] * self.s_q, sol[n:]])
        t /= np.linalg.norm(t)
        return t if t @ prev > 0 else -t

    def _bordered(self, ev, c_q, c_lam) -> sp.csc_matrix:
        return sp.bmat([[ev.hessian, ev.dr_dlam[:, None]], [c_q[None, :], np.array([[c_lam]])]], format="csc")

    def _bordered_solve(self, ev, c_q, c_lam, r, c) -> tuple[np.ndarray, float]:
        """[H r_λ; c_qᵀ c_λ] [Δq; Δλ] = −[r; c]: by block elimination on the symmetric factorisation of H
        (one factorisation, two solves); where H is singular or the elimination is ill-conditioned (at a
        limit point), on the bordered matrix itself (LU with pivoting)."""
        try:
            fac = factorize(ev.hessian)
            a, b = -fac.solve(r), fac.solve(ev.dr_dlam)
            denominator = c_lam - c_q @ b
            if abs(denominator) > 1e-8 * (abs(c_lam) + np.linalg.norm(c_q) * np.linalg.norm(b)):
                dlam = float((-c - c_q @ a) / denominator)
                return a - b * dlam, dlam
        except SingularMatrixError:
            pass
        sol = spla.splu(self._bordered(ev, c_q, c_lam)).solve(-np.concatenate([r, [c]]))
        return sol[:-1], float(sol[-1])

    def correct(self, state: State, constraint, c_q, c_lam):
        """Bordered Newton from ``state``; returns (state, evaluation, iterations) or None."""
        opts = self.opts
        st = state.copy()
        last = np.inf
        for it in range(opts.max_corrector_iterations + 1):
            ev = self.model.evaluate(st, hessian=True, dr_dlam=True)
            r = ev.residual
            c = constraint(st)
            if not (np.all(np.isfinite(r)) and np.isfinite(c)):
                return None
            f_ref = max(abs(st.lam) * float(np.linalg.norm(ev.dr_dlam)), ev.force_scale)
            small_step = last <= opts.step_tol * (1 + np.linalg.norm(st.q))
            if np.linalg.norm(r) <= opts.rtol * f_ref + ev.roundoff and small_step:
                return st, ev, it
            if it == opts.max_corrector_iterations:
                return None
            try:
                dq, dlam = self._bordered_solve(ev, c_q, c_lam, r, c)
            except RuntimeError:
                return None
            st = State(st.q + dq, st.lam + dlam, st.refs)
            last = float(np.linalg.norm(dq))
        return None

    def start(self, state: State, tangent: np.ndarray | None, q_scale: float | None) -> np.ndarray:
        """Set the scale s_q (from the start's dq/dλ unless given) and return the unit starting tangent."""
        if tangent is None or q_scale is None:
            ev = self.model.evaluate(state, hessian=True, dr_dlam=True)
            tau = -factorize(ev.hessian).solve(ev.dr_dlam)
            self.s_q = max(float(np.linalg.norm(tau)), 1e-12) if q_scale is None else q_scale
            if tangent is None:
                tangent = self.opts.direction * self.tangent(state, ev, None)
        else:
            self.s_q = q_scale
        return tangent

    def steps(self, state: State, tangent: np.ndarray) -> Iterator[PathPoint]:
        """Accepted path points, one per step, until a stop condition; returns (StopIteration.value) why."""
        model, opts = self.model, self.opts
        unit = np.sqrt(2.0) if opts.method == "arclength" else 1.0
        ds = opts.ds * unit
        current, t = state, tangent
        for _ in range(opts.max_steps):
            n = len(current.q)
            if opts.method == "arclength":
                # cap the step so that λ moves by at most lam_step_max
                ds = min(ds, opts.lam_step_max / max(abs(t[n]), 1e-12))
                pred = State(current.q + ds * t[:n] * self.s_q, current.lam + ds * t[n], current.refs)
                c_q, c_lam = t[:n] / self.s_q, t[n]
                q_p, lam_p = pred.q.copy(), pred.lam

                def constraint(s, q_p=q_p, lam_p=lam_p, c_q=c_q, c_lam=c_lam):
                    return float(c_q @ (s.q - q_p) + c_lam * (s.lam - lam_p))
            elif opts.method == "load":
                step = opts.direction * ds
                lam_t = (
                    min(current.lam + step, opts.lam_max)
                    if step > 0
                    else max(current.lam + step, opts.lam_min)
                )
                dlam = lam_t - current.lam
                slope = t[:n] * self.s_q / t[n] if abs(t[n]) > 1e-8 else np.zeros(n)  # dq/dλ
                pred = State(current.q + dlam * slope, lam_t, current.refs)
                c_q, c_lam = np.zeros(n), 1.0

                def constraint(s, lam_t=lam_t):
                    return s.lam - lam_t
            else:
                target = self.control.value(model, current) + opts.direction * ds
                if opts.probe_limit is not None and (target - opts.probe_limit) * opts.direction > 0:
                    target = opts.probe_limit
                dq_dc = t[:n] * self.s_q / (self.c_q @ (t[:n] * self.s_q) or 1.0)
                dc = target - self.control.value(model, current)
                pred = State(
                    current.q + dc * dq_dc,
                    current.lam + dc * t[n] / (self.c_q @ (t[:n] * self.s_q) or 1.0),
                    current.refs,
                )
                c_q, c_lam = self.c_q, 0.0

                def constraint(s, target=target):
                    return self.control.value(model, s) - target

            out = self.correct(pred, constraint, c_q, c_lam)
            if out is not None and opts.method == "arclength" and opts.max_correction is not None:
                # a corrector that lands far from the prediction has jumped to another branch
                moved = np.concatenate([(out[0].q - pred.q) / self.s_q, [out[0].lam - pred.lam]])
                if np.linalg.norm(moved) > opts.max_correction * ds:
                    out = None
            if out is None:
                ds *= 0.5
                if ds < opts.ds_min:
                    return "step size below ds_min (corrector failed)"
                continue
            new, ev_new, its = out
            new = model.commit(new)
            try:
                fac = factorize(ev_new.hessian)
                inertia = fac.inertia
                t_new = self.tangent(new, ev_new, t, fac)
            except SingularMatrixError:
                inertia = None
                t_new = self.bordered_tangent(ev_new, t)
            ds = float(
                np.clip(
                    ds * np.clip(opts.target_iterations / max(its, 1), 0.5, 2.0), opts.ds_min, opts.ds_max
                )
            )
            point = _point(model, new, self.probes, inertia, t_new, its, self.s_q)
            point.next_ds = ds / unit
            yield point
            current, t = new, t_new
            if current.lam >= opts.lam_max - 1e-12 or current.lam <= opts.lam_min + 1e-12:
                return "load factor limit reached"
            if self.control is not None and opts.probe_limit is not None:
                if (self.control.value(model, current) - opts.probe_limit) * opts.direction >= -1e-12:
                    return "control probe limit reached"
        return "max_steps reached"


def equilibrium_point(
    model: Model, state: State, probes=(), q_scale: float | None = None, direction: float = 1.0
) -> PathPoint:
    """A converged equilibrium as a :class:`PathPoint` (inertia, unit tangent with dλ/ds of the sign of
    ``direction``), ready to start :func:`follow` from. ``q_scale`` defaults to ‖dq/dλ‖ there."""
    ev = model.evaluate(state, hessian=True, dr_dlam=True)
    fac = factorize(ev.hessian)
    tau = -fac.solve(ev.dr_dlam)
    s_q = max(float(np.linalg.norm(tau)), 1e-12) if q_scale is None else q_scale
    t = np.concatenate([tau / s_q, [1.0]])
    t *= np.sign(direction) / np.linalg.norm(t)
    return _point(model, state, probes, fac.inertia, t, 0, s_q)


def follow(
    model: Model,
    start: PathPoint,
    options: ContinuationOptions | None = None,
    probes=(),
    control: Probe | None = None,
) -> Iterator[PathPoint]:
    """The path from ``start`` (an equilibrium with tangent and scale, e.g. from :func:`equilibrium_point`),
    one accepted point per ``next``: the caller decides when to stop (a change of inertia, a target).
    The generator's return value (``StopIteration.value``) says why it stopped by itself."""
    opts = options or ContinuationOptions()
    tracer = _Tracer(model, opts, probes, control)
    tangent = tracer.start(start.state, start.tangent, start.q_scale)
    return tracer.steps(start.state, tangent)


def continuation(
    model: Model,
    options: ContinuationOptions | None = None,
    probes=(),
    control: Probe | None = None,
    start: PathPoint | State | None = None,
) -> Path:
    """Trace an equilibrium path from ``start`` (a state, a path point to restart from, or the rest state).

    The starting state must be an equilibrium (it is corrected by Newton at its λ first). Returns a
    :class:`Path` whose first point is the start.
    """
    opts = options or ContinuationOptions()
    tangent, q_scale = None, 1.0
    if isinstance(start, PathPoint):
        state, tangent, q_scale = start.state.copy(), start.tangent, start.q_scale
    else:
        state = model.initial_state() if start is None else start.copy()
    res = newton(model, state, NewtonOptions(merit="residual"))
    if not res.converged:
        raise NewtonDidNotConverge(
            res.reason, res.history, res.state, "the starting point is not an equilibrium"
        )
    state = model.commit(res.state)
    tracer = _Tracer(model, opts, probes, control)
    inertia = res.factorization.inertia if res.factorization is not None else None
    first = _point(model, state, tracer.probes, inertia, tangent, res.iterations, q_scale)
    first.tangent = tracer.start(state, tangent, q_scale if tangent is not None else None)
    first.q_scale = tracer.s_q
    path = Path([first], q_scale=tracer.s_q)
    steps = tracer.steps(state, first.tangent)
    while True:
        try:
            path.points.append(next(steps))
        except StopIteration as stop:
            path.stopped = stop.value
            return path


def load_control(model: Model, lams, probes=(), state: State | None = None, max_bisections: int = 8) -> Path:
    """Equilibria at the given load factors, in order, by Newton with a tangent predictor; an increment that
    fails is bisected (up to ``max_bisections`` times). Every value in ``lams`` is hit exactly."""
    st = model.initial_state() if state is None else state.copy()
    path = Path()
    res = newton(model, st)
    if not res.converged:
        raise NewtonDidNotConverge(res.reason, res.history, res.state, "at the starting load factor")
    st = model.commit(res.state)
    path.points.append(
        _point(
            model, st, probes, res.factorization.inertia if res.factorization else None, None, res.iterations
        )
    )
    for lam_target in lams:
        lam_target = float(lam_target)
        if lam_target == st.lam:
            continue
        depth, todo = 0, [lam_target]
        while todo:
            lam = todo[-1]
            ev = model.evaluate(st, hessian=True, dr_dlam=True)
            try:
                dq = -factorize(ev.hessian).solve(ev.dr_dlam) * (lam - st.lam)
            except SingularMatrixError:
                dq = np.zeros_like(st.q)
            res = newton(model, State(st.q + dq, lam, st.refs))
            if not res.converged:
                depth += 1
                if depth > max_bisections:
                    raise NewtonDidNotConverge(res.reason, res.history, res.state, f"at load factor {lam:g}")
                todo.append(0.5 * (st.lam + lam))
                continue
            st = model.commit(res.state)
            todo.pop()
        inertia = res.factorization.inertia if res.factorization is not None else None
        path.points.append(_point(model, st, probes, inertia, None, res.iterations))
    path.stopped = "all load factors reached"
    return path
