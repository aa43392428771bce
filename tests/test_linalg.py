"""The scalar-generic SPD solve against numpy."""

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
import pytest

from drake_flex.base.linalg import solve_spd


@pytest.mark.parametrize("n", [2, 3, 5])
def test_solve_spd_matches_numpy_for_float_and_autodiff(n):
    rng = np.random.default_rng(n)
    A = rng.normal(size=(n, n))
    M = A @ A.T + n * np.eye(n)
    b = rng.normal(size=n)
    x = np.linalg.solve(M, b)
    np.testing.assert_allclose(solve_spd(M, b), x, rtol=1e-12)
    M_ad = np.array([[AutoDiffXd(v, [1.0]) for v in row] for row in M])
    b_ad = np.array([AutoDiffXd(v, [0.0]) for v in b])
    x_ad = solve_spd(M_ad, b_ad)
    np.testing.assert_allclose([v.value() for v in x_ad], x, rtol=1e-12)
    # d/ds of (M + s 11^T)^-1 b at s = 0 is -M^-1 11^T x
    J = np.ones((n, n))
    expected = -np.linalg.solve(M, J @ x)
    np.testing.assert_allclose([v.derivatives()[0] for v in x_ad], expected,
                               rtol=1e-10, atol=1e-12)
    # matrix right-hand side
    B = rng.normal(size=(n, 2))
    np.testing.assert_allclose(np.asarray(solve_spd(M, B), float),
                               np.linalg.solve(M, B), rtol=1e-12)


def test_sharing_is_per_thread():
    """A trace in one thread does not take the shared values of a trace
    in another (diagrams traced in threads at once)."""
    import threading

    from pydrake.symbolic import Expression, Variable

    from drake_flex.base import linalg

    values = np.array([Expression(Variable("a")) * 2.0], dtype=object)
    seen, inside, done = [], threading.Event(), threading.Event()

    def trace_in_a():
        with linalg.sharing(lambda v: seen.append(v)):
            inside.set()
            done.wait(5.0)

    a = threading.Thread(target=trace_in_a)
    a.start()
    assert inside.wait(5.0)
    out = linalg.shared(values)  # this thread is not tracing
    done.set()
    a.join()
    assert out is values and seen == []
