"""A fair comparison of the laws: each tuned to one common settling time
on each arm, then its Pareto front of settling time against peak torque
and against peak tip deflection (``scripts/compare_laws.py``).

Each law has one tuning knob, its speed s (``KNOBS``; s = 1 is its
shipped default for the arm): PD's stiffness s kp with s^(1/2) kd (the
rigid loop's damping ratio kept); computed torque's prefilter time
constant T / s with the thesis's loop ten times faster (3.2.1: kp =
(10 s/T)^2, kd = 14 s/T); the dynamic law's reference model Td / s; the
regulators' (LQR, LQG, model-predictive, LQR on the extended Kalman
filter) joint weight s q_joint, the other weights kept. The model-
predictive law keeps the torque and tip-deflection bounds of its
scenario (``NMPC_SCENARIO``), so its front is that of a bounded law.

``tune`` finds s with the 2% settling time of the arm's step within
TOLERANCE of the target, by bisection on log s between a faster and a
slower setting (each a run of the nominal step, in this process); a law
that no s in [S_MIN, S_MAX] brings there is reported as such, with the
nearest it came.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from drake_flex import kinds

TARGETS = {"flex1": 2.5, "flex2": 5.0}  # s: the common 2% settling time
TOLERANCE = 0.025  # of the target: the tuner's; the report checks 5%
S_MIN, S_MAX = 1e-3, 1e3
MAX_RUNS = 14
NMPC_SCENARIO = {"flex1": "flex1_nmpc", "flex2": "flex2_nmpc"}
# the extended Kalman filter in the comparison: LQR at 1 kHz on its
# estimate from the encoders and gauges (sensors.kind measured)
EKF = "lqr+ekf"
EKF_SETTINGS = {"control.sample_period": 1e-3, "sensors.kind": "measured",
                "sensors.estimator": "ekf"}


def laws_for(arm: str) -> list[str]:
    """The laws the fair comparison tunes on ``arm``: every registered
    feedback law with a knob, and the LQR on the extended Kalman
    filter."""
    return [name for name, kind in kinds.laws().items()
            if kind.supports(arm) and kind.feedback and name in KNOBS] \
        + [EKF]


def _scaled(key: str, values, factor: float) -> dict:
    return {key: [v * factor for v in values]}


def _pd(cfg, s):
    return {**_scaled("pd.kp", cfg.kp, s),
            **_scaled("pd.kd", cfg.kd, math.sqrt(s))}


def _ct(cfg, s):
    T = 0.5 / s  # the thesis's design (b) at s = 1
    return {"ct.kp": [(10.0 / T) ** 2] * len(cfg.kp),
            "ct.kd": [14.0 / T] * len(cfg.kd),
            "reference.prefilter.T": T,
            "reference.prefilter.enabled": True}


def _dynamic(cfg, s):
    return {"dynamic.Td": cfg.Td / s}


def _regulator(name):
    return lambda cfg, s: _scaled(f"{name}.q_joint", cfg.q_joint, s)


KNOBS = {"pd": _pd, "ct": _ct, "dynamic": _dynamic,
         "lqr": _regulator("lqr"), "lqg": _regulator("lqg"),
         "nmpc": _regulator("nmpc")}


def base_scenario(arm: str, law: str, duration: float):
    """The nominal step of ``law`` (or EKF) on ``arm`` at s = 1."""
    from drake_flex.scenario import Scenario
    from drake_flex.scenario.catalog import load_named
    from drake_flex.scenario.overrides import apply

    if law == "nmpc":
        s = load_named(NMPC_SCENARIO[arm])
    else:
        s = Scenario.for_plant(arm, "lqr" if law == EKF else law)
    from drake_flex.app.compare import ARM_SETTINGS

    settings = {"duration": duration, **ARM_SETTINGS.get(arm, {})}
    if law == EKF:
        settings.update(EKF_SETTINGS)
    return apply(s, settings)


def at_speed(arm: str, law: str, s: float, duration: float):
    """The scenario of ``law`` on ``arm`` at speed ``s``."""
    from drake_flex.scenario.overrides import apply

    base = base_scenario(arm, law, duration)
    knob = KNOBS["lqr" if law == EKF else law]
    scenario = apply(base, knob(base.law_config(), s))
    scenario.validate()
    return scenario


def settling(metrics: dict) -> float:
    """The largest 2% settling time over the outputs; inf when a run
    did not settle or was not stable."""
    if not metrics.get("stable") or not all(metrics.get("settled", [])):
        return math.inf
    return float(max(metrics["settling_time"]))


@dataclasses.dataclass
class Tuning:
    """A law's tuning: its speed, the run's metrics there, whether the
    settling time is within TOLERANCE of the target, and every (s, t_s)
    tried."""

    law: str
    speed: float
    metrics: dict
    reached: bool
    tried: list


def search(target: float):
    """The speeds to try, as a generator: send each one's settling time
    back; it returns (by StopIteration's value) the speed chosen and
    whether it is within TOLERANCE of ``target`` (module doc)."""
    found: dict = {}

    def close(s: float) -> bool:
        return abs(found[s] - target) <= TOLERANCE * target

    s = 1.0
    found[s] = yield s
    fast = slow = None
    while not close(s) and len(found) < MAX_RUNS:
        if found[s] > target:
            slow = s
        else:
            fast = s
        if fast is not None and slow is not None:
            break
        following = s * 2.0 if found[s] > target else s / 2.0
        if not S_MIN <= following <= S_MAX:
            break
        s = following
        found[s] = yield s
    while not close(s) and fast is not None and slow is not None and \
            len(found) < MAX_RUNS:
        s = math.sqrt(fast * slow)
        found[s] = yield s
        if found[s] > target:
            slow = s
        else:
            fast = s
    best = min(found, key=lambda k: abs(found[k] - target))
    return best, close(best)


def tune(arm: str, law: str, target: float | None = None,
         duration: float | None = None) -> Tuning:
    """``law``'s speed on ``arm`` for the common settling ``target``,
    each run in this process (tune_all runs many laws at once)."""
    from drake_flex.run import run

    target = TARGETS[arm] if target is None else target
    duration = run_duration(target) if duration is None else duration
    tried, runs = [], {}
    steps = search(target)
    s = next(steps)
    while True:
        runs[s] = run(at_speed(arm, law, s, duration)).metrics
        tried.append((s, settling(runs[s])))
        try:
            s = steps.send(settling(runs[s]))
        except StopIteration as done:
            best, reached = done.value
            return Tuning(law, best, runs[best], reached, tried)


def run_duration(target: float) -> float:
    """A run long enough to see a step settle at ``target`` and stay."""
    return 2.0 * target + 1.0


def tune_all(arm: str, laws: list[str], out, workers=None,
             target: float | None = None, progress=None) -> list[Tuning]:
    """Every law's tuning on ``arm`` at once: each round one run per law
    still searching, run by the sweep machinery (all cores) into
    ``out``/round-NN, so that an interrupted tuning resumes."""
    from pydrake.common.yaml import yaml_dump_typed

    from drake_flex.app.sweep import run_sweep
    from drake_flex.app.sweep_jobs import Job
    from drake_flex.scenario import Scenario

    target = TARGETS[arm] if target is None else target
    duration = run_duration(target)
    searches = {law: search(target) for law in laws}
    pending = {law: next(steps) for law, steps in searches.items()}
    tried: dict = {law: [] for law in laws}
    metrics: dict = {law: {} for law in laws}
    done: dict = {}
    rounds = 0
    while pending:
        jobs = [Job(i, {"law": law, "speed": s}, yaml_dump_typed(
                    at_speed(arm, law, s, duration), schema=Scenario))
                for i, (law, s) in enumerate(pending.items())]
        records = run_sweep(jobs, "processes", workers,
                            Path(out) / f"round-{rounds:02d}",
                            progress=progress)
        rounds += 1
        following = {}
        for job, record in zip(jobs, records, strict=True):
            law, s = job.params["law"], job.params["speed"]
            m = record.get("metrics", {})
            metrics[law][s] = m
            tried[law].append((s, settling(m)))
            try:
                following[law] = searches[law].send(settling(m))
            except StopIteration as stop:
                done[law] = stop.value
        pending = following
    return [Tuning(law, done[law][0], metrics[law][done[law][0]],
                   done[law][1], tried[law]) for law in laws]


def front(points: list[tuple[float, float]]) -> list[int]:
    """The indices of the points (t_s, cost) no other point beats in
    both (the Pareto front, both minimised), by t_s."""
    keep = [i for i, (t, c) in enumerate(points)
            if math.isfinite(t) and math.isfinite(c) and not any(
                (t2 <= t and c2 <= c) and (t2 < t or c2 < c)
                for t2, c2 in points if math.isfinite(t2))]
    return sorted(keep, key=lambda i: points[i][0])
