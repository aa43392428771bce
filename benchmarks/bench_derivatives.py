#!/usr/bin/env python3
"""Cost of one plant derivative evaluation (the inner loop of every run).

    python benchmarks/bench_derivatives.py [--calls 20000] [--repeats 5]

Prints the median time per EvalTimeDerivatives call for each plant (float
and AutoDiffXd), side by side in one run, and the ratio to rigid2; the
last two rows are arms on the planar chain. Then, per thesis arm, its
model's forward dynamics on floats by the thesis's closed forms
beside the planar chain's own equations for the same arm (the model is an
instance of the chain, drake_flex.models.closed_form).
"""

import argparse
import statistics
import time

import numpy as np
from pydrake.autodiffutils import AutoDiffXd

from drake_flex.models.chain_arm import ChainArmModel
from drake_flex.models.params import RigidFlexibleParams
from drake_flex.systems.plants import (
    FlexibleLinkPlant,
    RigidFlexibleTwoLinkPlant,
    RigidTwoLinkPlant,
    TwoFlexibleLinkPlant,
)


def per_call(plant, calls: int, repeats: int, autodiff: bool) -> float:
    system = plant.ToAutoDiffXd() if autodiff else plant
    ctx = system.CreateDefaultContext()
    nx = ctx.get_continuous_state_vector().size()
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.5, 0.5, nx)
    u = rng.uniform(-1, 1, plant.model.n_u)
    if autodiff:
        x = np.array([AutoDiffXd(v, np.eye(nx)[i]) for i, v in enumerate(x)])
        u = np.array([AutoDiffXd(v) for v in u])
    system.get_input_port(0).FixValue(ctx, u)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            ctx.SetContinuousState(x)  # invalidates the cache each call
            system.EvalTimeDerivatives(ctx)
        times.append((time.perf_counter() - start) / calls)
    return statistics.median(times)


def forward_dynamics_per_call(model, generic: bool, calls: int,
                              repeats: int) -> float:
    """Seconds per float forward_dynamics call: the model's closed forms,
    or (``generic``) the chain's equations (ChainArmModel's method)."""
    rng = np.random.default_rng(0)
    q, v = rng.uniform(-0.5, 0.5, (2, model.n_q))
    tau = rng.uniform(-1, 1, model.n_u)
    method = ChainArmModel.forward_dynamics if generic \
        else type(model).forward_dynamics
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            method(model, q, v, tau)
        times.append((time.perf_counter() - start) / calls)
    return statistics.median(times)


def stiffened() -> RigidFlexibleParams:
    """flex2's parameters with geometric stiffening (its planar chain)."""
    params = RigidFlexibleParams()
    params.beam.geometric_stiffening = True
    return params


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    plants = {
        "rigid2": RigidTwoLinkPlant(),
        "flex1 (2 modes)": FlexibleLinkPlant(n_modes=2),
        "flex2 (2 modes)": RigidFlexibleTwoLinkPlant(n_modes=2),
        "flex2 (5 modes)": RigidFlexibleTwoLinkPlant(n_modes=5),
        # the planar chain (drake_flex.models.chain)
        "flexflex (2 + 2)": TwoFlexibleLinkPlant(n_modes=2),
        "flex2 stiffened (3)": RigidFlexibleTwoLinkPlant(stiffened(), 3),
    }
    print(f"{'plant':18} {'float [us]':>11} {'ratio':>6} "
          f"{'AutoDiffXd [us]':>16}")
    base = None
    for name, plant in plants.items():
        t = per_call(plant, args.calls, args.repeats, False)
        t_ad = per_call(plant, max(args.calls // 10, 100), args.repeats,
                        True)
        base = base or t
        print(f"{name:18} {1e6 * t:11.1f} {t / base:6.2f} "
              f"{1e6 * t_ad:16.1f}")
    print(f"\n{'forward dynamics':18} {'closed [us]':>11} "
          f"{'chain [us]':>11} {'ratio':>6}")
    for name in ("rigid2", "flex1 (2 modes)", "flex2 (2 modes)",
                 "flex2 (5 modes)"):
        model = plants[name].model
        closed, chain = (forward_dynamics_per_call(model, generic,
                                                   args.calls, args.repeats)
                         for generic in (False, True))
        print(f"{name:18} {1e6 * closed:11.1f} {1e6 * chain:11.1f} "
              f"{chain / closed:6.2f}")


if __name__ == "__main__":
    main()
