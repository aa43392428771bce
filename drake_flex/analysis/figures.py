"""The figures of ``scripts/analyze.py`` (drake_flex.analysis.study):
mode shapes, the zeros over alpha, the open-loop channels' Bode plots and
the laws' sensitivities. Each returns a matplotlib Figure (Agg)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _title(result: dict, what: str) -> str:
    return f"{result['plant']}, {result['n_modes']} modes: {what}"


def plot_modes(result: dict):
    """The deflected shapes along the flexible link, hub free and hub
    clamped, labelled with their frequencies."""
    m = result["_modes"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for ax, shapes, freqs, where in (
            (axes[0], m.free_shapes, m.free, "hub free"),
            (axes[1], m.clamped_shapes, m.clamped, "hub clamped")):
        for shape, omega in zip(shapes, freqs, strict=True):
            ax.plot(m.xi, shape, label=f"{omega:.2f} rad/s")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set(xlabel="xi = x / l along the flexible link",
               title=_title(result, f"mode shapes, {where}"))
        ax.grid(True)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("w(xi) (largest entry 1)")
    fig.tight_layout()
    return fig


def plot_zeros(result: dict):
    """The zeros of the torque-to-y_alpha channel: the largest real part
    against alpha, alpha* marked, and the zeros in the complex plane
    coloured by alpha."""
    alphas, locus = result["_alphas"], result["_locus"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    largest = [np.max(z.real, initial=-np.inf) for z in locus]
    axes[0].plot(alphas, largest)
    axes[0].axhline(0.0, color="k", lw=0.5)
    a_star = result["alpha_star_zeros"]
    axes[0].axvline(a_star, color="C3", ls="--",
                    label=f"alpha* = {a_star:.4f}")
    axes[0].axvline(result["alpha"], color="C2", ls=":",
                    label=f"the arm's alpha = {result['alpha']:g}")
    axes[0].set(xlabel="alpha", ylabel="largest Re(zero) [1/s]",
                title=_title(result, "zeros against alpha"))
    axes[0].set_ylim(-60, 60)
    axes[0].legend(fontsize=8)
    colours = plt.cm.viridis(alphas)
    for z, colour in zip(locus, colours, strict=True):
        axes[1].scatter(z.real, z.imag, s=4, color=colour)
    axes[1].axvline(0.0, color="k", lw=0.5)
    axes[1].set(xlabel="Re [1/s]", ylabel="Im [rad/s]",
                title=_title(result, "zeros for alpha in [0, 1]"))
    scale = plt.cm.ScalarMappable(cmap="viridis")
    scale.set_array(alphas)
    fig.colorbar(scale, ax=axes[1], label="alpha")
    for ax in axes:
        ax.grid(True)
    fig.tight_layout()
    return fig


def plot_bode(result: dict):
    """Open loop: the flexible link's joint torque to the joint angle,
    the tip angle and y_alpha."""
    omega = result["_omega"]
    fig, (mag, phase) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, g in result["_channels"].items():
        mag.loglog(omega, np.abs(g), label=label)
        phase.semilogx(omega, np.degrees(np.unwrap(np.angle(g))))
    j = result["_channel"] + 1
    mag.set(ylabel="|G| [rad / (N m)]",
            title=_title(result, f"torque {j} to the outputs (open loop)"))
    phase.set(xlabel="omega [rad/s]", ylabel="phase [deg]")
    mag.legend(fontsize=8)
    for ax in (mag, phase):
        ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    return fig


def plot_sensitivity(result: dict):
    """|S_jj| and |T_jj| at the plant's input of each law, channel of the
    flexible link's joint."""
    omega, j = result["_omega"], result["_channel"]
    laws = {k: v for k, v in result["laws"].items() if "S" in v}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for name, data in laws.items():
        pm = data["phase_margin_deg"][j]
        axes[0].loglog(omega, np.abs(data["S"][:, j, j]),
                       label=f"{name}: Ms = {data['peak_sensitivity'][j]:.3g}"
                       f", PM = {pm:.3g} deg")
        axes[1].loglog(omega, np.abs(data["T"][:, j, j]), label=name)
    axes[0].set(xlabel="omega [rad/s]", ylabel="magnitude",
                title=_title(result, f"|S| at input {j + 1}"))
    axes[1].set(xlabel="omega [rad/s]",
                title=_title(result, f"|T| at input {j + 1}"))
    for ax in axes:
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


FIGURES = {"modes": plot_modes, "zeros": plot_zeros, "bode": plot_bode,
           "sensitivity": plot_sensitivity}
