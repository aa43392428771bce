"""Which compiled backend ``auto`` runs where a C compiler builds both
(drake_flex.compiled.backends): native (dopri5 in C) unless the loop is
stiff for an explicit method and its derivatives are clean of amplified
rounding; there CVODES (casadi) steps over the fast modes that bound
dopri5's steps.

Both estimates come from the Jacobian J of x' = f(t, x) at the start:

- dopri5's steps: at least T rho / 3.3 (its stability bound), rho the
  spectral radius of J.
- the rounding index T nu / accuracy, nu = eps max_i sum_j |J_ij| s_j:
  the rounding a derivative carries when the states are of order one
  (s_j = 1; SI units, radians), an error coordinate's (drake_flex.
  error_coordinates) of its own size at the start (s_j = |x0_j|; zero
  for a filter at rest). A derivative that one rounding of a state moves
  by nu makes every error-controlled integrator take steps of about
  accuracy / nu: the step counts of both backends then grow as
  1 / accuracy, and CVODES's steps cost more than dopri5's.

The thresholds come from benchmarks/bench.py's loops (docs/performance.md):
casadi was the faster on every loop above STIFF_STEPS whose index is below
ROUNDING_INDEX, native on every loop above the index (the thesis's filter
at K1 = 1e4 integrated in value coordinates: index 3e8, casadi 13x
slower; 8.9e3 in error coordinates). Below STIFF_STEPS native was the
faster on most loops; casadi was on flex2's thesis filter at K1 = 100 and
1000 (bounds 8.7e3 and 2.7e4, by 20-33%), native on flex1's at 1.8e4
(table 4-3): the bound in steps does not see what an evaluation costs
(benchmarks/bench_choice.py --shipped).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.compiled.backends.loop import (
    DOPRI5_STABILITY,
    jacobian,
    spectral_radius,
)

STIFF_STEPS = 3e4  # dopri5 steps above which CVODES is the faster
ROUNDING_INDEX = 1e6  # T nu / accuracy below which the derivatives are clean


@dataclasses.dataclass
class Estimate:
    """What the start tells of a loop (module doc)."""

    rate: float  # the spectral radius of J [1/s]
    steps: float  # dopri5's stability bound over the run
    index: float  # the rounding index T nu / accuracy

    def figures(self) -> str:
        return (f"dopri5's stability bound: about {self.steps:.2g} steps "
                f"(fastest rate {self.rate:.3g} 1/s); rounding index "
                f"{self.index:.2g}")


def estimate(f, t0: float, x0: np.ndarray, t_end: float,
             accuracy: float,
             errors: tuple[int, ...] = ()) -> Estimate | None:
    """The estimates for x' = f(t, x) from x0 at t0 to t_end, or None
    where the derivatives at the start are not finite; ``errors`` are
    the entries of x in error coordinates (module doc)."""
    J = jacobian(f, t0, x0)
    if J is None:
        return None
    T = t_end - t0
    rate = spectral_radius(J)
    scale = np.ones(J.shape[1])
    scale[list(errors)] = np.abs(np.asarray(x0, float)[list(errors)])
    nu = np.finfo(float).eps * float(np.max(np.abs(J) @ scale,
                                            initial=0.0))
    return Estimate(rate, T * rate / DOPRI5_STABILITY, T * nu / accuracy)


def estimate_for(loop, x0: np.ndarray, t_end: float,
                 accuracy: float) -> Estimate | None:
    """``estimate`` for a compiled loop (drake_flex.compiled.backends.Loop) from
    the diagram's continuous state x0 at t = 0."""
    return estimate(loop.derivatives, 0.0, loop.loop_state(x0), t_end,
                    accuracy, errors=loop.errors)


def prefer_casadi(e: Estimate | None) -> tuple[bool, str]:
    """(whether casadi should run, why) for a loop with the estimates
    ``e`` (``estimate``; module doc)."""
    if e is None:
        return False, "native: its derivatives at the start are not finite"
    if e.steps <= STIFF_STEPS:
        return False, (f"native: {e.figures()}, not stiff "
                       f"(<= {STIFF_STEPS:g})")
    if e.index >= ROUNDING_INDEX:
        return False, (f"native: {e.figures()}, rounding-bound (>= "
                       f"{ROUNDING_INDEX:g}: both integrators chase "
                       f"rounding, dopri5's steps are cheaper)")
    return True, (f"casadi: {e.figures()}, stiff (> {STIFF_STEPS:g}) and "
                  f"clean of rounding (< {ROUNDING_INDEX:g})")
