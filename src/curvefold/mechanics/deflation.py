"""Deflated Newton (Farrell, Birkisson & Funke 2015): new equilibria at a fixed load factor.

Given known equilibria ``q_1 … q_k`` at the load factor λ, solve the deflated system

    F(q) = M(q) r(q) = 0,     M(q) = Π_i m_i(q),     m_i(q) = ‖q − q_i‖^(−p) + σ

(p = 2, σ = 1 by default). ``M > 0`` everywhere away from the known solutions, so the roots of F are the roots
of r, except that each known root is "deflated": F does not vanish there (M r → const · r / ‖q − q_i‖² ↛ 0
along any direction where r is linear), so Newton on F is repelled from it. σ > 0 keeps F ≈ σ^k r far from
all known roots, where Newton on F behaves like Newton on r.

**Newton step** (the paper's closed form, derived here). With ``g = ∇M`` the Jacobian of F is
``J = M H + r gᵀ`` (H the reduced Hessian). Try ``δ = α d`` with the ordinary step ``d = −H⁻¹ r``:
``(M H + r gᵀ) α d = −M α r + α (gᵀd) r``, which equals ``−M r`` iff ``α (gᵀd − M) = −M``, i.e.

    δ = d / (1 − gᵀd / M),        gᵀd / M = ∇(log M)·d = Σ_i (−p ‖e_i‖^(−p−2) e_iᵀ d) / (‖e_i‖^(−p) + σ),

``e_i = q − q_i``: one factorisation of H per iteration, as for plain Newton (Sherman–Morrison with the
rank-one term along r). Near a known root, ``d ≈ −e_i`` and ``gᵀd/M ≈ p``, so ``δ ≈ d / (1 − p) = +e_i`` for
p = 2: the step is reflected away from the known solution.

State machine per iteration: evaluate (r, H) at q → converged? (‖r‖ below the tolerance of
:mod:`.newton` **and** the distance to every known root above ``min_distance``) → d = −H⁻¹ r → deflated step
δ → backtrack on ‖F‖ (accept the first trial that decreases it; if none of ``max_backtracks`` halvings does,
take the full step anyway: a deflated iteration must be allowed to climb out of a known root's basin) →
next q.
A converged iterate is polished by plain Newton (``merit="residual"``, which also converges to unstable
equilibria) and checked again for distinctness; the result carries the inertia of its Hessian.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .linalg import Inertia, SingularMatrixError, factorize
from .model import Evaluation, Model, State
from .newton import NewtonHistory, NewtonOptions, newton


class DeflationDidNotConverge(RuntimeError):  # noqa: N818  (the name says what happened)
    """Deflated Newton found no new equilibrium. ``reason``: 'max_iter', 'singular', 'nan', 'known' (the
    polished iterate is one of the known solutions)."""

    def __init__(self, reason: str, history: NewtonHistory, state: State, message: str = "") -> None:
        self.reason, self.history, self.state = reason, history, state
        super().__init__(
            f"deflated Newton found no new equilibrium ({reason}){': ' + message if message else ''}\n"
            f"{history.table()}"
        )


@dataclass
class DeflationOptions:
    """``power`` p and ``shift`` σ of the deflation operator; ``rtol``/``atol``: residual tolerance as in
    :class:`~.newton.NewtonOptions`; ``min_distance``: a root counts as new when ``‖q − q_i‖ >
    min_distance · (1 + ‖q_i‖)`` for every known q_i; ``max_iter``; ``max_backtracks``; ``max_step``: cap on
    ‖δ‖ [units of q] (None: no cap), useful when the deflated step is huge right next to a known root;
    ``polish``: finish with plain Newton."""

    power: float = 2.0
    shift: float = 1.0
    rtol: float = 1e-9
    atol: float = 1e-12
    min_distance: float = 1e-6
    max_iter: int = 50
    max_backtracks: int = 10
    max_step: float | None = None
    polish: bool = True


@dataclass
class DeflationResult:
    """A new equilibrium: its state, inertia (None if its Hessian is singular), deflated iterations, history
    (residual ‖r‖, not ‖F‖), the distances ‖q − q_i‖ to the known solutions and the final evaluation."""

    state: State
    inertia: Inertia | None
    iterations: int
    history: NewtonHistory = field(default_factory=NewtonHistory)
    distances: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    evaluation: Evaluation | None = None

    @property
    def converged(self) -> bool:
        return True


def deflation_factor(
    q: NDArray[np.float64], known: list[NDArray[np.float64]], power: float = 2.0, shift: float = 1.0
) -> tuple[float, NDArray[np.float64]]:
    """M(q) [-] and ∇log M(q) (n_q,) for the known roots (module docstring)."""
    M, glog = 1.0, np.zeros_like(q)
    for qi in known:
        e = q - qi
        n2 = float(e @ e)
        if n2 == 0.0:
            return np.inf, np.full_like(q, np.nan)
        m = n2 ** (-power / 2) + shift
        M *= m
        glog += (-power * n2 ** (-power / 2 - 1) / m) * e
    return M, glog


def _tolerance(ev: Evaluation, lam: float, opts: DeflationOptions, load_norm: float) -> float:
    # the convergence test of newton.py: rtol · force scale + atol + residual round-off
    return opts.rtol * max(abs(lam) * load_norm, ev.force_scale) + opts.atol + ev.roundoff


def deflated_solve(
    model: Model, state: State, known: list[State], options: DeflationOptions | None = None
) -> DeflationResult:
    """A new equilibrium at ``state.lam`` from the initial guess ``state``, distinct from ``known``.

    ``known`` are equilibria at the same λ (their λ is not checked against ``state.lam``; only their q is
    used). Raises :class:`DeflationDidNotConverge` after ``max_iter`` iterations or if the result is a known
    root. Note that an initial guess with a symmetry the problem shares (a perfectly flat strip under axial
    load) keeps it through every iteration: Newton steps, deflated or not, stay in the symmetric subspace, so
    break the symmetry in the guess to reach the buckled solutions.
    """
    opts = options or DeflationOptions()
    qs = [k.q for k in known]
    hist = NewtonHistory()
    st = state.copy()
    ev = model.evaluate(st, hessian=True, dr_dlam=True)
    load_norm = float(np.linalg.norm(ev.dr_dlam))

    def distinct(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array([np.linalg.norm(q - qi) / (1.0 + np.linalg.norm(qi)) for qi in qs])

    for it in range(opts.max_iter + 1):
        rn = float(np.linalg.norm(ev.residual))
        hist.residual.append(rn)
        hist.energy.append(ev.energy)
        if not np.isfinite(rn):
            raise DeflationDidNotConverge("nan", hist, st, "non-finite residual")
        d_rel = distinct(st.q)
        if rn <= _tolerance(ev, st.lam, opts, load_norm) and np.all(d_rel > opts.min_distance):
            break
        if it == opts.max_iter:
            raise DeflationDidNotConverge("max_iter", hist, st, f"after {opts.max_iter} iterations")
        try:
            d = -factorize(ev.hessian).solve(ev.residual)
        except SingularMatrixError:
            raise DeflationDidNotConverge("singular", hist, st, "singular Hessian") from None
        M, glog = deflation_factor(st.q, qs, opts.power, opts.shift)
        denom = 1.0 - float(glog @ d)
        if not np.isfinite(M) or denom == 0.0:
            raise DeflationDidNotConverge("singular", hist, st, "iterate on a known root")
        delta = d / denom
        if opts.max_step is not None and np.linalg.norm(delta) > opts.max_step:
            delta *= opts.max_step / np.linalg.norm(delta)
        f0 = M * rn
        alpha, chosen = 1.0, None
        for _ in range(opts.max_backtracks):
            trial = State(st.q + alpha * delta, st.lam, st.refs)
            ev_t = model.evaluate(trial, hessian=False)
            r1 = float(np.linalg.norm(ev_t.residual))
            if np.isfinite(r1) and deflation_factor(trial.q, qs, opts.power, opts.shift)[0] * r1 < f0:
                chosen = trial
                break
            alpha *= 0.5
        if chosen is None:  # no decrease of ‖F‖: take the full deflated step (escape a basin)
            alpha, chosen = 1.0, State(st.q + delta, st.lam, st.refs)
        hist.alpha.append(alpha)
        hist.step.append(alpha * float(np.linalg.norm(delta)))
        st = chosen
        ev = model.evaluate(st, hessian=True, dr_dlam=True)
    iterations = it
    if opts.polish:
        res = newton(model, st, NewtonOptions(rtol=opts.rtol, atol=opts.atol, merit="residual"))
        if res.converged:
            st, ev = res.state, res.evaluation
    d_rel = distinct(st.q)
    if np.any(d_rel <= opts.min_distance):
        raise DeflationDidNotConverge("known", hist, st, "the iterate converged onto a known solution")
    st = model.commit(st)
    try:
        inertia = factorize(model.evaluate(st, hessian=True).hessian).inertia
    except SingularMatrixError:
        inertia = None
    dist = np.array([np.linalg.norm(st.q - qi) for qi in qs])
    return DeflationResult(st, inertia, iterations, hist, dist, ev)
