"""The thesis reproduction's report: chapter 4, section 4.4, the tracking
runs and ``report.md`` / ``report.json``."""

import copy
import json
import math
from pathlib import Path

import numpy as np

from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import resolve
from drake_flex.thesis.printed import CHAPTER4, CHAPTER5
from drake_flex.thesis.tables import (
    TITLES,
    findings,
    fmt,
    gains_text,
    markdown_table,
    ratio,
)


def _ch4_line(rec: dict, label: str = "") -> str:
    th, m = rec["thesis"], rec["ours"]
    if rec["ctrl"] == "ct":
        g = f"kp={rec['gains'][0]}, kd={rec['gains'][1]}"
    else:
        g = f"K1={rec['gains']}"
    tip, y = m["tip_error"][-1], m["final_error"][-1]
    tau = max(m["max_abs_torque"])
    ts = max(v for v in m["settling_time"] if v is not None)
    status = "" if m["stable"] else " (diverged)"
    return (f"| {label}{g}{status} | {fmt(th['er_tip'])} | {fmt(tip)} | "
            f"{fmt(th['er_y'])} | {fmt(y)} | {fmt(th['t_s'])} | "
            f"{fmt(ts)} | {fmt(th['max_abs_torque'])} | {fmt(tau)} | "
            f"{ratio(tau, th['max_abs_torque'], 1e-9)} |")


CH4_HEAD = ("| gains | er_1 (tip) thesis | ours | er_2 (y) thesis | ours | "
            "t_s thesis | ours | tau max thesis | ours | ratio |")


def chapter4_sections(records: list[dict]) -> list[str]:
    """Tables 4-1 to 4-4 and 5-1, 5-2 (flexible arms, y from 0 to 1)."""
    ch4 = [r for r in records if r["plant"] != "rigid2" and r["thesis"]
           and r["table"] in CHAPTER4]
    extra = _section_4_4_and_tracking(records)
    if not ch4:
        return extra
    lines = [
        "## Chapter 4: flexible arms, y from 0 to 1 rad",
        "",
        "Ours use alpha = 0.7 (flex1) and 0.45 (flex2): the thesis's 0.84 "
        "for flex1 lies above alpha* (0.725 with its damping, 0.758 "
        "undamped; design 3.5), where computed torque is refused. "
        "Computed torque steps through the prefilter with T = 1, d = 0.9 "
        "(the thesis's t_s = 5 s fits it; it gives no prefilter for "
        "chapter 4). er is the last link's value at 10 s; tau max over "
        "both joints. The dynamic controller's mu, D1, K0 and filter "
        "follow our design rule (the thesis gives none; "
        "docs/controllers.md, 'the design rule'): K0 = M_jj, mu = 0.01 "
        "or less so that the fast loop "
        "lags at most 2 ms, the filter chosen on the 12-mode model; its "
        "errors at 10 s are then the reference model's own residual "
        f"(1 + t) e^-t = {step_residual(10.0, 1.0, 1.0):.3g} for every K1, "
        "so the thesis's fall of the "
        "error with K1 is not reproduced, and its transients, hence peak "
        "torques, differ. With the prefilter the computed-torque output "
        "follows it exactly (the linearization is exact on the model), so "
        "our errors (the prefilter's residual at 10 s) and torques do not "
        "depend on the gains; the thesis's torques growing with kp (4, 8, "
        "30 N m) suggest it stepped the law directly.",
        "",
    ]
    for table, (plant, ctrl, _) in CHAPTER4.items():
        recs = [r for r in ch4 if r["table"] == table]
        if recs:
            lines += [f"## Table {table}: {plant} + {TITLES[ctrl]}", "",
                      CH4_HEAD, "|" + " --- |" * 10,
                      *[_ch4_line(r) for r in recs], ""]
    for table, picks in CHAPTER5.items():
        recs = [r for src, gains in picks for r in ch4
                if r["table"] == src and r["gains"] == gains]
        if len(recs) == len(picks):
            lines += [f"## Table {table}: computed torque against dynamic "
                      f"control ({recs[0]['plant']})", "", CH4_HEAD,
                      "|" + " --- |" * 10,
                      *[_ch4_line(r, f"{r['ctrl']}: ") for r in recs], ""]
            if table == "5-2":
                lines += [ranking_text(), ""]
    return lines + extra


def step_residual(t: float, T: float, d: float) -> float:
    """1 - x(t) of T^2 x'' + 2 T d x' + x = 1 from rest at 0 (d <= 1)."""
    a = t / T
    if d >= 1.0:
        return (1.0 + a) * math.exp(-a)
    w = math.sqrt(1.0 - d * d)
    return math.exp(-d * a) * (math.cos(w * a) + d / w * math.sin(w * a))


def ranking_text() -> str:
    """Why computed torque ends closer than the dynamic controller: both
    follow their second-order targets, so their 10 s errors are those
    targets' own residuals."""
    ct, ct1 = step_residual(10.0, 1.0, 0.9), step_residual(10.0, 1.0, 1.0)
    dyn = step_residual(10.0, 1.0, 1.0)
    return ("Both laws realise a second-order target, so their errors at "
            "10 s are that target's own residual: computed torque's "
            f"prefilter (T = 1, d = 0.9) leaves {ct:.3g}, the dynamic "
            f"controller's reference model (Td = 1, xi = 1) {dyn:.3g}. The "
            "ranking comes from d = 0.9 against xi = 1: with d = 1 the "
            f"prefilter leaves {ct1:.3g}, the same as the reference model.")


SECTION_4_4_FILTERS = (5e-4, 2e-4, 1e-4, 8e-5, 5e-5, 2e-5)


def section_4_4_sweep(K1: float) -> list[tuple[str, float]]:
    """(acceleration estimate, largest real part of the closed loop's
    poles) for the rigid design on flex1: the filters of
    SECTION_4_4_FILTERS and the exact acceleration (Drake's linearisation
    about the final equilibrium)."""
    from drake_flex.analysis import closed_loop_poles

    base = load_scenario(filename=str(resolve("section4-4_rigid_design")))
    base.dynamic.K1 = [float(K1)] * base.num_joints()
    out = []
    for fm in (*SECTION_4_4_FILTERS, None):
        s = copy.deepcopy(base)
        if fm is None:
            s.dynamic.acceleration = "exact"
        else:
            s.dynamic.filter_mu = fm
        label = "exact" if fm is None else f"filter_mu = {fm:g} s"
        out.append((label, float(np.max(closed_loop_poles(s).poles.real))))
    return out


def _section_4_4_and_tracking(records: list[dict]) -> list[str]:
    lines = []
    demo = [r for r in records if r["table"] == "4.4"]
    for r in demo:
        m = r["ours"]
        state = ("diverged at t = " + fmt(m["diverged_at"]) + " s: "
                 + m["reason"]) if not m["stable"] else "stable"
        from drake_flex.diagram import build_diagram

        base = load_scenario(filename=str(resolve(
            "section4-4_rigid_design")))
        mu, fm = base.dynamic.rigid_design_mu()
        lam = build_diagram(base).controller.design.lam
        lines += ["## Section 4.4: the rigid design on flex1", "",
                  "The dynamic controller designed on the rigid model "
                  "(y = q, K0 = M_jj, the rigid filter rule mu / (2 "
                  f"sqrt(K1)) = {fm:.3g} s), K1 = {r['gains']}: thesis "
                  f"unstable; ours {state}. K0 is the flexible rule's; "
                  "what fails is the filter, sized for a fast loop of gain "
                  "1 while the hub answers with eig(B K0) = "
                  f"{fmt(float(lam[-1]))} (hub inertia against hub + "
                  "link). Drake's linearisation "
                  "about the final equilibrium, largest real part of the "
                  "poles [1/s]:", "",
                  "| acceleration | largest real part | stable |",
                  "| --- | --- | --- |"]
        for label, re in section_4_4_sweep(r["gains"]):
            lines.append(f"| {label} | {re:.4g} | "
                         f"{'yes' if re < 0 else 'no'} |")
        lines.append("")
    track = [r for r in records if r["table"] == "tracking-4"]
    if track:
        lines += ["## Chapter 4 tracking: flex2, r = sin(0.1 t)", "",
                  "| law | error bound after 5 s, thesis | ours (per "
                  "joint) | tau max |", "| --- | --- | --- | --- |"]
        for r in track:
            m = r["ours"]
            lines.append(
                f"| {r['ctrl']} | {fmt(r['thesis']['er'])} | "
                + ", ".join(fmt(v) for v in m["tracking_error_bound"])
                + f" | {fmt(max(m['max_abs_torque']))} |")
        lines += ["", tracking_reading_text(), ""]
    return lines


def tracking_amplitude(b1: float, w: float = 0.1, Td: float = 1.0,
                       xi: float = 1.0, b0: float = 1.0) -> float:
    """|1 - H(jw)| of the reference model H = (b1 s + b0)/(Td^2 s^2 +
    2 xi Td s + 1): the steady tracking error per unit of r = sin(w t)."""
    s = 1j * w
    return float(abs(1.0 - (b1 * s + b0) / (Td**2 * s * s + 2 * xi * Td * s
                                             + 1.0)))


def tracking_reading_text() -> str:
    """Which reading of the reference model gives the thesis's 0.17: the
    steady amplitudes, and a run with b1 = 0 (exact acceleration: the
    bound is the reference model's, not the filter's)."""
    from drake_flex.run import run

    s = load_scenario(filename=str(resolve("tracking4_dynamic")))
    s.dynamic.b1, s.dynamic.acceleration = 0.0, "exact"
    bound = max(run(s).metrics["tracking_error_bound"])
    return ("The dynamic controller tracks its reference model, whose "
            "steady error per unit of r = sin(0.1 t) is |1 - H(0.1 j)|: "
            f"{tracking_amplitude(2.0):.3g} with b1 = 2 (ours, and what the "
            f"thesis's chapter 3 model says) and {tracking_amplitude(0.0):.3g}"
            " with b1 = 0 (the r' term left out); a run with b1 = 0 gives "
            f"an error bound after 5 s of {bound:.3g}. The thesis's 0.17, "
            "independent of the gain, is the b1 = 0 reading.")


def write_report(records: list[dict], out: Path, wall: float) -> None:
    """report.md and report.json under ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    # the records first: a report that fails to format loses no run
    (out / "report.json").write_text(json.dumps(records, indent=1) + "\n")
    lines = [
        "# Thesis tables reproduced (chapters 3, 4 and 5)",
        "",
        f"Generated by `python scripts/reproduce_thesis.py` in {wall:.0f} s "
        f"({len(records)} runs). Each table lists the thesis's numbers "
        "beside ours and, where one exists, the first-principles "
        "prediction. er = r - y at 10 s (rad), torques in N m.",
        "",
        "## Where and why ours differ",
        "",
        *findings(records),
        "",
    ]
    tables = sorted({r["table"] for r in records
                     if r["thesis"] and r["plant"] == "rigid2"},
                    key=lambda t: int(t.split("-")[1]))
    for table in tables:
        recs = [r for r in records if r["table"] == table]
        ctrl = recs[0]["ctrl"]
        ic = recs[0]["ic"]
        lines += [f"## Table {table}: {TITLES[ctrl]}, initial condition "
                  f"{ic}", "", *markdown_table(recs), ""]
    lines += chapter4_sections(records)
    tracking = [r for r in records
                if r["reference"] == "sine" and r["plant"] == "rigid2"]
    if tracking:
        lines += ["## Tracking r = sin t on rigid2 (thesis figures only)",
                  "", "| controller | tau_d | error bound after 5 s | "
                  "tau1 max | tau2 max |", "| --- | --- | --- | --- | --- |"]
        for r in tracking:
            m = r["ours"]
            lines.append(
                f"| {r['ctrl']} ({gains_text(r)}) | {fmt(r['tau_d'])} | "
                + ", ".join(fmt(v) for v in m["tracking_error_bound"])
                + f" | {fmt(m['max_abs_torque'][0])} | "
                f"{fmt(m['max_abs_torque'][1])} |")
        lines.append("")
    (out / "report.md").write_text("\n".join(lines))
