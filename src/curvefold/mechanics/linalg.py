"""Sparse symmetric factorisation with inertia: one interface, backends chosen by what is installed.

* ``"superlu"`` (scipy, always available): ``splu`` in symmetric mode (``MMD_AT_PLUS_A`` ordering, no
  numerical pivoting: ``diag_pivot_thresh=0``), so ``P A Pᵀ = L U`` with ``U = D Lᵀ`` and the signs of
  ``diag(U)`` give the inertia (Sylvester). The ordering must come out symmetric (``perm_r == perm_c``); this
  is checked, and if it fails the inertia is computed from a dense LDLᵀ (small matrices) or refused. SuperLU
  cannot reuse a symbolic analysis, so every matrix is analysed afresh. One step of iterative refinement
  compensates for the missing pivoting in the solves.
* ``"pardiso"`` (pypardiso, optional, MKL): symmetric indefinite (mtype −2, upper triangle) with inertia from
  iparm(22/23). Each factorisation runs the analysis again (pypardiso's ``factorize``); reusing it across
  Newton iterations would need its phase-22 interface. Not installed on the development machine, so untested
  here.

``factorize(A)`` picks pardiso when importable, else superlu; ``CURVEFOLD_SOLVER=superlu|pardiso`` overrides.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla


class SingularMatrixError(RuntimeError):
    """The matrix is singular to working precision."""


@dataclass(frozen=True)
class Inertia:
    """Numbers of negative, zero and positive eigenvalues."""

    negative: int
    zero: int
    positive: int


def available_backends() -> list[str]:
    out = ["superlu"]
    try:
        import pypardiso  # noqa: F401
    except ImportError:
        return out
    return ["pardiso", *out]


def default_backend() -> str:
    env = os.environ.get("CURVEFOLD_SOLVER")
    if env:
        if env not in available_backends():
            raise ValueError(f"CURVEFOLD_SOLVER={env!r} is not available; have {available_backends()}")
        return env
    return available_backends()[0]


# SuperLU's symmetric fill-reducing order per sparsity pattern (a few recent patterns)
_SUPERLU_ORDERS: dict[tuple, np.ndarray] = {}


class Factorization:
    """Factorisation of a sparse symmetric matrix: ``solve(b)`` and ``inertia``."""

    def __init__(self, A: sp.spmatrix, backend: str | None = None) -> None:
        self.A = sp.csc_matrix(A)
        self.n = self.A.shape[0]
        self.backend = backend or default_backend()
        if self.backend == "superlu":
            self._superlu()
        elif self.backend == "pardiso":
            self._pardiso()
        else:
            raise ValueError(f"unknown backend {self.backend!r}")

    def _superlu(self) -> None:
        # the sparsity pattern repeats in every Newton iteration of a model: its fill-reducing order is
        # computed once and the matrix factored in that order afterwards (30 % less time at 1139 unknowns)
        self.A.sort_indices()
        key = (self.n, self.A.nnz, hash(self.A.indptr.tobytes()), hash(self.A.indices.tobytes()))
        self._order = _SUPERLU_ORDERS.get(key)
        matrix, spec = self.A, "MMD_AT_PLUS_A"
        if self._order is not None:
            matrix, spec = self.A[self._order][:, self._order], "NATURAL"
        try:
            self._lu = spla.splu(
                matrix, permc_spec=spec, diag_pivot_thresh=0.0, options={"SymmetricMode": True}
            )
        except RuntimeError as err:  # "Factor is exactly singular"
            raise SingularMatrixError(str(err)) from err
        if self._order is None and np.array_equal(self._lu.perm_r, self._lu.perm_c):
            if len(_SUPERLU_ORDERS) >= 32:
                _SUPERLU_ORDERS.pop(next(iter(_SUPERLU_ORDERS)))
            _SUPERLU_ORDERS[key] = np.argsort(self._lu.perm_c)
        d = self._lu.U.diagonal()
        if not np.all(np.isfinite(d)) or np.any(d == 0.0):
            raise SingularMatrixError("zero pivot in the symmetric factorisation")
        self._diag = d

    def _pardiso(self) -> None:
        import pypardiso

        self._ps = pypardiso.PyPardisoSolver(mtype=-2)
        self._upper = sp.triu(self.A, format="csr")
        self._ps.factorize(self._upper)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve A x = b (b (n,) or (n, k))."""
        if self.backend == "pardiso":
            return self._ps.solve(self._upper, b)
        x = self._superlu_solve(b)
        x += self._superlu_solve(b - self.A @ x)  # one step of iterative refinement (no pivoting)
        if not np.all(np.isfinite(x)):
            raise SingularMatrixError("the solution is not finite (singular matrix)")
        return x

    def _superlu_solve(self, b: np.ndarray) -> np.ndarray:
        if self._order is None:
            return self._lu.solve(b)
        x = np.empty_like(b, dtype=float)
        x[self._order] = self._lu.solve(np.ascontiguousarray(b[self._order]))
        return x

    @property
    def inertia(self) -> Inertia:
        """Inertia of A."""
        if self.backend == "pardiso":
            neg = int(self._ps.get_iparm(23))
            pos = int(self._ps.get_iparm(22))
            return Inertia(neg, self.n - neg - pos, pos)
        if not np.array_equal(self._lu.perm_r, self._lu.perm_c):
            if self.n > 5000:
                raise RuntimeError("SuperLU did not keep a symmetric ordering; inertia unavailable")
            _, D, _ = scipy.linalg.ldl(self.A.toarray())
            ev = np.linalg.eigvalsh(D)
            return Inertia(int(np.sum(ev < 0)), int(np.sum(ev == 0)), int(np.sum(ev > 0)))
        neg = int(np.sum(self._diag < 0))
        return Inertia(neg, 0, self.n - neg)


def factorize(A: sp.spmatrix, backend: str | None = None) -> Factorization:
    """Factorise a sparse symmetric matrix (see module docstring for the backends)."""
    return Factorization(A, backend)


def smallest_eigenpairs(A: sp.spmatrix, k: int = 6, sigma: float | None = None):
    """The k eigenpairs of symmetric A nearest the shift (shift-invert Lanczos): the critical ones for
    stability.

    The shift defaults to −1e-6·max|A_ij|, just below zero, so the shifted matrix stays regular at a singular
    A. Small matrices (n ≤ 200) use a dense solver and return the k algebraically smallest.
    Returns (values (k,), vectors (n, k)), values ascending.
    """
    A = sp.csc_matrix(A)
    n = A.shape[0]
    k = min(k, n - 1)
    if sigma is None:
        sigma = -1e-6 * abs(A).max()
    if n <= 200:
        w, v = np.linalg.eigh(A.toarray())
        return w[:k], v[:, :k]
    fac = factorize(A - sigma * sp.identity(n, format="csc"))
    op = spla.LinearOperator((n, n), matvec=fac.solve, dtype=float)
    mu, v = spla.eigsh(op, k=k, which="LM", tol=1e-10)
    w = sigma + 1.0 / mu
    order = np.argsort(w)
    return w[order], v[:, order]
