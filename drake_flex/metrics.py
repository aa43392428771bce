"""Metrics of a run, computed from the logged signals (design section 2).

- settling time: per output, the last time |r - y| is outside a band of 2%
  of the step size |r(t_f) - y(0)| (for a step reference); 0 if never out;
  ``settling_time_final_value`` uses the same band around y(t_f) instead of
  r (the classical definition; it differs when a steady error remains);
  ``settling_time_5pct`` uses a 5% band;
- for tracking (sine): ``tracking_error_bound``, max |r - y| after 5 s;
- final errors r - y and tip errors r - tip angle at t_final;
- peak torque: max |actuation| at the actuators (after saturation,
  the external disturbance excluded, as in the thesis's tables);
- for a step: ``overshoot`` (% of the step), ``rise_time`` (10% to 90% of
  the step), and for every run ``control_effort``, the integral of tau^2;
- flexible arms: ``max_tip_deflection`` and ``residual_vibration``, the
  largest |w(l)/l - its final value| of the flexible link's tip once
  every output is inside its 5% band (rad).
"""

from __future__ import annotations

import numpy as np

BAND = 0.02
BAND_5 = 0.05  # the band the thesis's computed-torque and dynamic t_s fit
TRACKING_START = 5.0


def settling_time(t: np.ndarray, e: np.ndarray, band: float) -> float:
    """Last time |e| is outside ``band``, the sample after it (s)."""
    outside = np.flatnonzero(np.abs(e) > band)
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    return float(t[min(last + 1, t.size - 1)])


def overshoot(y: np.ndarray, target: float) -> float:
    """How far y goes past ``target``, in % of the step from y[0]."""
    step = target - y[0]
    if step == 0.0:
        return 0.0
    return float(max(0.0, np.max((y - target) * np.sign(step)))
                 / abs(step) * 100.0)


def rise_time(t: np.ndarray, y: np.ndarray, target: float) -> float | None:
    """From 10% to 90% of the step from y[0] (s); None if never at 90%."""
    step = target - y[0]
    if step == 0.0:
        return 0.0
    progress = (y - y[0]) / step
    low, high = np.flatnonzero(progress >= 0.1), np.flatnonzero(
        progress >= 0.9)
    if high.size == 0:
        return None
    return float(t[high[0]] - t[low[0]])


def is_growing(t: np.ndarray, e: np.ndarray) -> bool:
    """True when the error envelope of the last quarter of the run is more
    than twice that of the third quarter (and not negligible)."""
    if t.size < 8:
        return False
    k = t.size // 4
    late = np.max(np.abs(e[:, 3 * k:]))
    before = np.max(np.abs(e[:, 2 * k:3 * k]))
    return bool(late > 2.0 * before and late > 1e-3)


def compute_metrics(
    plant: str,
    ctrl: str,
    reference_kind: str,
    signals: dict[str, tuple[np.ndarray, np.ndarray]],
    n: int,
    diverged_at: float | None = None,
    reason: str | None = None,
) -> dict:
    """The contract's metrics dictionary from ``signals`` (name -> (t, x))."""
    t, y_all = signals["controlled_output"]
    y = y_all[:n]
    if "command" in signals:
        r = signals["command"][1][:n]
    else:
        r = signals["reference"][1][:n]
    k = min(t.size, r.shape[1])
    t, y, r = t[:k], y[:, :k], r[:, :k]
    e = r - y
    tip = signals["tip_angle"][1][:, :k]
    torque = signals["torque"][1]
    finite = bool(np.all(np.isfinite(e)))
    metrics: dict = {
        "plant": plant,
        "ctrl": ctrl,
        "reference": reference_kind,
        "t_final": float(t[-1]) if t.size else 0.0,
        "final_error": e[:, -1].tolist() if k else [],
        "tip_error": (r[:, -1] - tip[:, -1]).tolist() if k else [],
        "max_abs_torque": np.max(np.abs(torque), axis=1).tolist(),
    }
    if reference_kind == "step" and k:
        step = np.abs(r[:, -1] - y[:, 0])
        metrics["settling_time"] = [
            settling_time(t, e[i], BAND * step[i]) for i in range(n)
        ]
        # settled: inside the band at t_final (else settling_time is the
        # final time only because the run ended there)
        metrics["settled"] = [
            bool(abs(e[i, -1]) <= BAND * step[i]) for i in range(n)
        ]
        metrics["settling_time_5pct"] = [
            settling_time(t, e[i], BAND_5 * step[i]) for i in range(n)
        ]
        metrics["settling_time_final_value"] = [
            settling_time(t, y[i] - y[i, -1], BAND * step[i])
            for i in range(n)
        ]
        metrics["overshoot"] = [overshoot(y[i], r[i, -1]) for i in range(n)]
        metrics["rise_time"] = [rise_time(t, y[i], r[i, -1])
                                for i in range(n)]
    else:
        metrics["settling_time"] = [None] * n
        late = t >= TRACKING_START
        metrics["tracking_error_bound"] = (
            np.max(np.abs(e[:, late]), axis=1).tolist()
            if np.any(late) else [None] * n
        )
    t_tau = signals["torque"][0]
    metrics["control_effort"] = (
        np.trapezoid(torque**2, t_tau, axis=1).tolist() if t_tau.size > 1
        else [0.0] * torque.shape[0])
    growing = finite and k > 0 and is_growing(t, e)
    metrics["stable"] = bool(diverged_at is None and finite and not growing)
    if diverged_at is not None:
        metrics["diverged_at"] = float(diverged_at)
        metrics["reason"] = reason
    elif growing:
        metrics["reason"] = "the error envelope grows at the end of the run"
    return metrics


SMALL_DEFLECTION = 0.1  # of the link's length: the assumed-modes range
MAX_DEFLECTION = 1.0  # of the link's length: no beam state at all


def relative_tip_deflections(model, delta) -> np.ndarray:
    """w_i(l_i) / l_i of each flexible link (rows)."""
    lengths = np.array([link.length for _, link, _ in model.flexible_links])
    return model.tip_deflections(delta) / lengths[:, None]


def moving_average(w: np.ndarray, window: int) -> np.ndarray:
    """The mean of each row of ``w`` over ``window`` samples about each
    sample, the ends held (scipy.ndimage.uniform_filter1d with mode
    nearest, whose import costs more than a run of the main command)."""
    before = window // 2
    padded = np.concatenate([np.repeat(w[:, :1], before, axis=1), w,
                             np.repeat(w[:, -1:], window - 1 - before,
                                       axis=1)], axis=1)
    c = np.concatenate([np.zeros((w.shape[0], 1)),
                        np.cumsum(padded, axis=1)], axis=1)
    return (c[:, window:] - c[:, :-window]) / window


def residual_vibration(metrics: dict, model, signals: dict) -> None:
    """``residual_vibration`` of a flexible arm's step (rad): the largest
    oscillation of the tip, w(l)/l less its average over one period of
    the arm's first hub-free mode, after the command's last change (the
    move's end: 0 for a plain step, the last impulse of a shaped one),
    half a period of the average's edges left out."""
    if model.n_q == model.n_u or "state" not in signals or \
            metrics.get("reference") != "step":
        return
    from drake_flex.models.zero_dynamics import natural_frequencies

    t, x = signals["state"]
    if t.size < 3:
        return
    w = relative_tip_deflections(model, x[model.n_u:model.n_q])
    omega = natural_frequencies(model)
    period = 2.0 * np.pi / np.min(omega[omega > 0.0])
    dt = float(t[1] - t[0])
    window = max(1, int(round(period / dt)))
    vibration = w - moving_average(w, window)
    tc, command = signals.get("command", signals["reference"])
    command = command[:model.n_u]
    moves = np.flatnonzero(np.any(np.diff(command, axis=1) != 0.0, axis=0))
    end = float(tc[moves[-1] + 1]) if moves.size else 0.0
    keep = (t >= end + 0.5 * period) & (t <= t[-1] - 0.5 * period)
    if np.any(keep) and np.all(np.isfinite(vibration)):
        metrics["residual_vibration"] = float(
            np.max(np.abs(vibration[:, keep])))


def flag_large_deflection(metrics: dict, model, signals: dict) -> None:
    """``max_tip_deflection`` (the largest |w(L)| / L over the run) for a
    flexible arm. Beyond SMALL_DEFLECTION the assumed-modes model no
    longer describes the beam: a warning. Beyond MAX_DEFLECTION (the tip a
    link's length off its rigid line) the state is not a beam's: the run
    is not ``stable``, whatever its error did."""
    if model.n_q == model.n_u or "state" not in signals:
        return
    x = signals["state"][1]
    delta = x[model.n_u:model.n_q]
    if delta.size == 0:
        return
    w = np.abs(relative_tip_deflections(model, delta))
    peak = float(np.max(w)) if np.all(np.isfinite(w)) else float("inf")
    metrics["max_tip_deflection"] = peak
    what = (f"the tip deflection reached {100 * peak:.3g}% of the link's "
            "length")
    if peak > MAX_DEFLECTION and metrics.get("stable"):
        metrics["stable"] = False
        metrics["reason"] = (f"{what}: no beam's state (the tip a link's "
                             "length off its rigid line)")
    elif peak > SMALL_DEFLECTION:
        metrics.setdefault("warnings", []).append(
            f"{what}, beyond the {100 * SMALL_DEFLECTION:.0f}% a "
            "small-deflection (assumed modes) model describes: read the "
            "run as qualitative")


def estimation_error(metrics: dict, signals: dict, n: int) -> None:
    """``estimation_error`` with sensors: per joint, the largest error of
    the estimated y and the RMS and largest error of the estimated ydot
    [rad, rad/s] against the arm's own, over the run."""
    if "estimated_output" not in signals:
        return
    _, estimate = signals["estimated_output"]
    _, exact = signals["controlled_output"]
    error = estimate - exact
    metrics["estimation_error"] = {
        "y_max": np.max(np.abs(error[:n]), axis=1).tolist(),
        "ydot_rms": np.sqrt(np.mean(error[n:2 * n]**2, axis=1)).tolist(),
        "ydot_max": np.max(np.abs(error[n:2 * n]), axis=1).tolist()}


def solve_times(metrics: dict, signals: dict) -> None:
    """For a law that solves a problem each sample (its ``solve_time``
    logged once per sample): ``solve_time_mean`` and ``solve_time_worst``
    [s] of the wall-clock time of its solves, and ``real_time_factor``,
    the period over the worst solve (at least 1: every solve fitted in
    its period on the machine that ran it); ``solve_failures``, the
    samples whose quadratic program failed (their input the best found)."""
    if "solve_time" not in signals:
        return
    t, logged = signals["solve_time"]
    done = np.isfinite(logged[0])
    spent = logged[0][done]
    if spent.size == 0 or t.size < 2:
        return
    worst = float(np.max(spent))
    metrics["solve_time_mean"] = float(np.mean(spent))
    metrics["solve_time_worst"] = worst
    metrics["real_time_factor"] = float(t[1] - t[0]) / max(worst, 1e-12)
    metrics["solve_failures"] = int(np.sum(logged[1][done] > 0))
