"""Small scalar-generic linear algebra.

``np.linalg.solve`` works on float arrays only; ``pydrake.math.inv`` is
limited on Expression. Mass matrices are symmetric positive definite, so an
unpivoted LDL^T factorisation is exact and works for every scalar type
(``solve_spd``; a system of Expressions larger than 2 x 2 without shared
values is left unformed, see ``_unformed``).
"""

from __future__ import annotations

import contextlib
import threading

import numpy as np
from pydrake.symbolic import Expression, uninterpreted_function

# ``share`` is set by drake_flex.compiled.tracing while it traces a diagram
# symbolically (``sharing``), per thread (diagrams traced in threads at
# once each have their own): called with an array of Expressions that will
# be used more than once; it may return fresh variables standing for them
# (evaluated once per step).
_tracing = threading.local()


@contextlib.contextmanager
def sharing(share):
    """Within the block, ``shared`` (in this thread) hands its values to
    ``share``."""
    _tracing.share = share
    try:
        yield
    finally:
        _tracing.share = None


def _is_tracing() -> bool:
    return getattr(_tracing, "share", None) is not None


def shared(values: np.ndarray) -> np.ndarray:
    """Mark ``values`` as a common subexpression (a no-op outside the fast
    path's tracing; Drake's Expression trees have no sharing of their own,
    so a value used twice is otherwise evaluated twice)."""
    share = getattr(_tracing, "share", None)
    if share is None or np.asarray(values).dtype != object:
        return values
    out = share(np.asarray(values))
    return values if out is None else out


def solve_spd(M: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve M x = b for a symmetric positive definite M, any scalar type.

    ``b`` may be a vector or a matrix of right-hand sides.
    """
    M = np.asarray(M)
    b = np.asarray(b)
    if M.shape == (2, 2) and b.ndim == 1:
        # Cramer's rule: exact for any scalar type and ~10x cheaper than
        # np.linalg.solve's per-call overhead on a 2 x 2 system.
        return solve_small(M, b)
    if M.dtype != object and b.dtype != object:
        return np.linalg.solve(M, b)
    n = M.shape[0]
    if not _is_tracing() and any(isinstance(e, Expression) for e in M.flat):
        return _unformed(M, b)
    L = np.eye(n, dtype=object)
    d = np.empty(n, dtype=object)
    for j in range(n):  # each pivot and column is read again: shared
        d[j] = shared(np.array([M[j, j] - sum(
            L[j, k] * L[j, k] * d[k] for k in range(j))]))[0]
        column = [(M[i, j] - sum(L[i, k] * L[j, k] * d[k]
                                 for k in range(j))) / d[j]
                  for i in range(j + 1, n)]
        if column:
            L[j + 1:, j] = shared(np.array(column, dtype=object))
    x = np.array(b, dtype=object)
    # each unknown is read by every later row: shared, or the substitution
    # doubles the expression per row
    for i in range(n):  # L y = b
        for k in range(i):
            x[i] = x[i] - L[i, k] * x[k]
        x[i] = _share_row(x[i])
    for i in range(n):  # D z = y
        x[i] = x[i] / d[i]
    for i in reversed(range(n)):  # L^T x = z
        for k in range(i + 1, n):
            x[i] = x[i] - L[k, i] * x[k]
        x[i] = _share_row(x[i])
    return x


def _share_row(row):
    """``shared`` for one unknown (a scalar, or a row of several
    right-hand sides)."""
    if isinstance(row, np.ndarray):
        return shared(row)
    return shared(np.array([row], dtype=object))[0]


def _unformed(M, b):
    """M^-1 b of Expressions outside the fast path's tracing (more than 2
    unknowns): uninterpreted functions of M's and b's entries. Their
    variables are the solve's (all that Drake's feedthrough analysis
    reads, when a diagram is built); their value is not formed, since an
    elimination without shared values grows exponentially with its size.
    The fast path traces with shared values and forms it exactly."""
    args = [e if isinstance(e, Expression) else Expression(float(e))
            for e in np.asarray(M).flat]
    cols = b.reshape(b.shape[0], -1)
    x = np.empty(cols.shape, dtype=object)
    for k in range(cols.shape[1]):
        column = args + [e if isinstance(e, Expression) else
                         Expression(float(e)) for e in cols[:, k]]
        for i in range(M.shape[0]):
            x[i, k] = uninterpreted_function(f"solve_{i}", column)
    return x[:, 0] if b.ndim == 1 else x


def solve_small(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve A x = b for a general (not symmetric) A, any scalar type:
    1 x 1 and 2 x 2 in closed form; floats by np.linalg.solve; larger
    systems of other scalars by an LU factorisation without pivoting
    (``_solve_lu``)."""
    A = np.asarray(A)
    b = np.asarray(b)
    if A.shape == (1, 1):
        return np.array([b[0] / A[0, 0]])
    if A.shape == (2, 2):
        det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        return np.array([
            (A[1, 1] * b[0] - A[0, 1] * b[1]) / det,
            (A[0, 0] * b[1] - A[1, 0] * b[0]) / det,
        ])
    if A.dtype != object and b.dtype != object:
        return np.linalg.solve(A, b)
    if not _is_tracing() and any(isinstance(e, Expression) for e in A.flat):
        return _unformed(A, b)
    return _solve_lu(A, b)


def _solve_lu(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A^-1 b by Doolittle's LU without pivoting, its pivots and
    multipliers shared. Without pivoting it needs A's leading minors away
    from zero: true of the laws' gains (a computed-torque B = H11 + psi H21
    is the SPD H11 at alpha = 0 and stays near it below alpha*)."""
    n = A.shape[0]
    U = np.array(A, dtype=object)
    L = np.eye(n, dtype=object)
    for j in range(n):
        U[j, j:] = shared(U[j, j:])  # the pivot row is read by every row
        for i in range(j + 1, n):
            L[i, j] = _share_row(U[i, j] / U[j, j])
            U[i, j + 1:] = U[i, j + 1:] - L[i, j] * U[j, j + 1:]
    x = np.array(b, dtype=object)
    for i in range(n):  # L y = b
        for k in range(i):
            x[i] = x[i] - L[i, k] * x[k]
        x[i] = _share_row(x[i])
    for i in reversed(range(n)):  # U x = y
        for k in range(i + 1, n):
            x[i] = x[i] - U[i, k] * x[k]
        x[i] = _share_row(x[i] / U[i, i])
    return x
