"""Figures like the thesis's four per run: outputs, errors, torques, tip path.

Each function takes a ``RunResult`` and returns a matplotlib Figure; the
Agg backend is used, so no display is needed.
"""

from __future__ import annotations

import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _reference(result) -> tuple[np.ndarray, np.ndarray]:
    n = result.built.plant.model.n_u
    if "command" in result.signals:
        t, r = result.signals["command"]
        return t, r[:n]
    t, r = result.signals["reference"]
    return t, r[:n]


def _designed(result):
    """(t, y_m[n, k]): what the law is designed to make y do, on a 10 ms
    grid: the dynamic law's reference model (3.30) driven by the run's r;
    None for the other laws (their designed trajectory is the prefilter's
    output, drawn as the reference)."""
    cfg = getattr(result.scenario, "dynamic", None)
    if result.scenario.controller != "dynamic" or cfg is None:
        return None
    from drake_flex.analysis.closed_loop import reference_model_response

    t, y = result.signals["controlled_output"]
    n = y.shape[0] // 2
    t_ref, ref = result.signals["reference"]
    k = min(t.size, t_ref.size)
    step = max(1, int(round(0.01 / max(t[1] - t[0], 1e-12)))) \
        if t.size > 1 else 1
    grid = np.arange(0, k, step)
    if grid.size < 2:
        return None
    y_m = [reference_model_response(
        t[grid], ref[i, grid], ref[n + i, grid], y[i, 0], y[n + i, 0],
        cfg.Td, cfg.xi, cfg.b1, cfg.b0, accuracy=1e-8) for i in range(n)]
    return t[grid], np.array(y_m)


def _title(result, what: str) -> str:
    """"flex2 + dynamic: what", led by the scenario's name where the
    metrics carry one that says more (``table4-4 (flex2 + dynamic)``)."""
    m = result.metrics
    status = "" if m["stable"] else " (UNSTABLE)"
    arm = f"{m['plant']} + {m['ctrl']}"
    name = m.get("scenario")
    if name and name != f"{m['plant']}_{m['ctrl']}":
        arm = f"{name} ({arm})"
    return f"{arm}: {what}{status}"


def plot_outputs(result):
    """Outputs y_i against the reference (and the prefiltered trajectory)."""
    n = result.built.plant.model.n_u
    t, y = result.signals["controlled_output"]
    tr, r = _reference(result)
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(7, 2.4 * n + 1))
    for i, ax in enumerate(np.atleast_1d(axes)):
        ax.plot(t, y[i], label=f"y{i + 1}")
        ax.plot(tr, r[i], "--", label=f"r{i + 1}")
        if "command" in result.signals:
            tq, qd = result.signals["reference"]
            ax.plot(tq, qd[i], ":", label=f"prefiltered r{i + 1}")
        ax.set_ylabel(f"joint {i + 1} [rad]")
        ax.grid(True)
        ax.legend(loc="best", fontsize="small")
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    fig.suptitle(_title(result, "outputs"))
    fig.tight_layout()
    return fig


def _time_plot(result, t, rows, labels, ylabel: str, what: str):
    """One axes of signals against time, titled and labelled."""
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for row, label in zip(rows, labels, strict=True):
        ax.plot(t, row, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True)
    ax.legend(loc="best", fontsize="small")
    ax.set_title(_title(result, what))
    fig.tight_layout()
    return fig


def plot_errors(result):
    """Errors r_i - y_i."""
    n = result.built.plant.model.n_u
    t, y = result.signals["controlled_output"]
    _, r = _reference(result)
    k = min(t.size, r.shape[1])
    return _time_plot(result, t[:k], r[:, :k] - y[:n, :k],
                      [f"e{i + 1} = r{i + 1} - y{i + 1}" for i in range(n)],
                      "error [rad]", "errors")


def plot_torques(result):
    """Actuator torques (after saturation)."""
    t, tau = result.signals["torque"]
    return _time_plot(result, t, tau,
                      [f"tau{i + 1}" for i in range(tau.shape[0])],
                      "torque [N m]", "joint torques")


def plot_tip(result):
    """The tip's path in the plane, with the arm drawn at start and end."""
    _, p = result.signals["tip_position"]
    _, x = result.signals["state"]
    model = result.built.plant.model
    nq = model.n_q
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    ax.plot(p[0], p[1], label="tip path")
    for idx, color, label in ((0, "0.6", "start"), (-1, "0.2", "end")):
        pts = model.link_points(x[:nq, idx])
        ax.plot(pts[:, 0], pts[:, 1], "-", color=color, lw=2.5,
                alpha=0.8, label=f"arm at {label}")
        ax.plot(pts[[0, -1], 0], pts[[0, -1], 1], "o", color=color)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True)
    ax.legend(loc="best", fontsize="small")
    ax.set_title(_title(result, "tip position"))
    fig.tight_layout()
    return fig


def plot_deflection(result):
    """Tip deflection w_e = Phi(1)^T delta of each flexible link [m]."""
    model = result.built.plant.model
    t, x = result.signals["state"]
    w_e = model.tip_deflections(x[model.n_u:model.n_q])
    return _time_plot(result, t, 1e3 * w_e, _deflection_labels(model),
                      "deflection [mm]", "tip deflection")


def _deflection_labels(model) -> list[str]:
    links = model.flexible_links
    if len(links) == 1:
        return ["w(l), the tip's deflection"]
    return [f"w{j + 1}(l{j + 1}), link {j + 1}'s tip" for j, _, _ in links]


def plot_summary(result):
    """The run on one page: outputs against the reference (the prefiltered
    trajectory and the reference model where the law has them), errors,
    torques, the tip's path; for a flexible arm also the tip's deflection
    and the run's figures of merit."""
    model = result.built.plant.model
    n, flexible = model.n_u, model.n_q > model.n_u
    fig, axes = plt.subplots(2, 3 if flexible else 2,
                             figsize=(16 if flexible else 11, 8))
    t, y = result.signals["controlled_output"]
    tr, r = _reference(result)
    ax = axes[0, 0]
    designed = _designed(result)
    for i in range(n):
        line, = ax.plot(t, y[i], label=f"y{i + 1}")
        ax.plot(tr, r[i], "--", color=line.get_color(), label=f"r{i + 1}")
        if "command" in result.signals:
            tq, qd = result.signals["reference"]
            ax.plot(tq, qd[i], ":", color=line.get_color(),
                    label=f"prefiltered r{i + 1}")
        if designed is not None:
            ax.plot(designed[0], designed[1][i], ":", color="k", lw=1,
                    label="reference model" if i == 0 else None)
    ax.set(title="outputs and reference", xlabel="time [s]",
           ylabel="angle [rad]")
    ax = axes[0, 1]
    k = min(t.size, r.shape[1])
    for i in range(n):
        ax.plot(t[:k], r[i, :k] - y[i, :k], label=f"e{i + 1} = r{i + 1} - "
                f"y{i + 1}")
    ax.set(title="errors", xlabel="time [s]", ylabel="error [rad]")
    ax = axes[1, 0]
    tt, tau = result.signals["torque"]
    for i in range(tau.shape[0]):
        ax.plot(tt, tau[i], label=f"tau{i + 1}")
    ax.set(title="joint torques", xlabel="time [s]", ylabel="torque [N m]")
    ax = axes[1, 1]
    _, p = result.signals["tip_position"]
    ax.plot(p[0], p[1], label="tip path")
    ax.plot(p[0, [0, -1]], p[1, [0, -1]], "o", color="0.3")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(title="tip position", xlabel="x [m]", ylabel="y [m]")
    if flexible:
        ts, x = result.signals["state"]
        ax = axes[0, 2]
        for w, label in zip(model.tip_deflections(x[n:model.n_q]),
                            _deflection_labels(model), strict=True):
            ax.plot(ts, 1e3 * w, label=label)
        ax.set(title="tip deflection", xlabel="time [s]",
               ylabel="deflection [mm]")
        _figures_of_merit(axes[1, 2], result.metrics)
    for ax in axes.flat:
        if ax.has_data():
            ax.grid(True)
            ax.legend(loc="best", fontsize="small")
    fig.suptitle(_title(result, "summary"))
    fig.tight_layout()
    return fig


def _figures_of_merit(ax, m: dict) -> None:
    """The run's metrics as text in ``ax``."""
    def cells(key, fmt="{:.3g}"):
        values = m.get(key)
        if values is None:
            return "-"
        values = values if isinstance(values, list) else [values]
        return ", ".join("-" if v is None else fmt.format(v) for v in values)

    settled = m.get("settled") or []
    rows = [
        ("settling time (2%) [s]", cells("settling_time") + (
            "" if all(settled) else "  (not settled)")),
        ("settling time (5%) [s]", cells("settling_time_5pct")),
        ("rise time [s]", cells("rise_time")),
        ("overshoot [%]", cells("overshoot")),
        ("final error r - y [rad]", cells("final_error", "{:.2e}")),
        ("peak |tau| [N m]", cells("max_abs_torque")),
        ("effort, int tau^2 [N^2 m^2 s]", cells("control_effort")),
        ("residual vibration [rad]", cells("residual_vibration", "{:.2e}")),
        ("max tip deflection [of l]", cells("max_tip_deflection")),
    ]
    ax.axis("off")
    ax.set_title("figures of merit")
    for k, (name, value) in enumerate(rows):
        ax.text(0.0, 0.95 - 0.1 * k, name, transform=ax.transAxes,
                fontsize=9)
        ax.text(0.62, 0.95 - 0.1 * k, value, transform=ax.transAxes,
                fontsize=9, family="monospace")


FIGURES = {
    "outputs": plot_outputs,
    "errors": plot_errors,
    "torques": plot_torques,
    "tip_position": plot_tip,
    "summary": plot_summary,
}


def save_figures(result, folder) -> list[str]:
    """Write one PNG per figure into ``folder``; return the file names."""
    names = []
    figures = dict(FIGURES)
    if result.built.plant.model.flexible_links:
        figures["deflection"] = plot_deflection
    for name, make in figures.items():
        filename = f"{name}.png"
        with warnings.catch_warnings():  # a run stopped at its start:
            warnings.simplefilter("ignore", UserWarning)  # flat axes
            fig = make(result)
            fig.savefig(f"{folder}/{filename}", dpi=110)
        plt.close(fig)
        names.append(filename)
    return names
