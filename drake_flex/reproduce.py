"""Reproduce the thesis's chapter 3 tables (3-1 to 3-12) and tracking runs.

Every table row becomes a Scenario, runs in a worker process (Python
systems do not pickle, so each worker builds its own diagram from a plain
row description), and is reported beside the thesis's numbers, with the
first-principles prediction where one exists (steady errors under the
disturbance, peak torques at t = 0).
"""

import copy
import dataclasses
import json
import math
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_flex.arms.rigid2 import INITIAL_CONDITIONS
from drake_flex.catalog import resolve
from drake_flex.laws.ct import thesis_ct_gains
from drake_flex.models.rigid2 import RigidTwoLinkModel
from drake_flex.progress import Progress
from drake_flex.scenario import RIGID_TARGET, Scenario, load_scenario
from drake_flex.thesis_tables import CHAPTER3, CHAPTER4, CHAPTER5

# relative cost of a 10 s run, to start the slow ones first
COST = {"dynamic": 6.0, "rigid-dynamic": 6.0, "loc": 2.0, "ct": 1.2,
        "pd": 1.0}
PLANT_COST = {"rigid2": 1.0, "flex1": 3.0, "flex2": 4.0}


@dataclasses.dataclass
class Row:
    """One run: a table row or a tracking case (plain data, picklable)."""

    table: str
    ctrl: str
    ic: str
    gains: object
    tau_d: float
    reference: str = "step"
    thesis: dict | None = None
    plant: str = "rigid2"


def chapter3_rows(tables: set[str] | None = None, tracking: bool = True):
    """Every row of tables 3-1 to 3-12, plus r = sin t for each law."""
    rows = []
    for ctrl, by_table in CHAPTER3.items():
        for table, (ic, entries) in by_table.items():
            if tables and table not in tables:
                continue
            for gains, tau_d, ts, er1, er2, tau1, tau2 in entries:
                rows.append(Row(table, ctrl, ic, gains, tau_d, "step", {
                    "t_s": ts, "er": [er1, er2], "max_abs_torque": [tau1,
                                                                    tau2],
                }))
    for table, (plant, ctrl, entries) in CHAPTER4.items():
        wanted = {table} | {t for t, rows_ in CHAPTER5.items()
                            if any(src == table for src, _ in rows_)}
        if tables and not (wanted & tables):
            continue
        for gains, er1, er2, ts, tau in entries:
            rows.append(Row(table, ctrl, "-", gains, 0.0, "step", {
                "t_s": ts, "er_tip": er1, "er_y": er2, "max_abs_torque": tau,
            }, plant))
    if not tables or "4.4" in tables:
        # section 4.4: the rigid design on flex1 (thesis: unstable)
        rows.append(Row("4.4", "rigid-dynamic", "-", 100, 0.0, "step",
                        {"stable": False}, "flex1"))
    if not tables or "tracking" in tables:
        # chapter 4 tracking r = sin(0.1 t) on flex2 (thesis 4.3.2: about
        # 0.004 and 23 N m for computed torque, about 0.17, independent of
        # the gain, and 0.2 N m for the dynamic controller)
        for ctrl, gains, er in (("ct", (100, 100), 0.004),
                                ("dynamic", 100, 0.17)):
            rows.append(Row("tracking-4", ctrl, "-", gains, 0.0, "sine",
                            {"er": er}, "flex2"))
    if tracking and (not tables or "tracking" in tables):
        defaults = {"pd": (100, 20), "ct": 0.5, "loc": (100, 200),
                    "dynamic": 40}
        for ctrl, gains in defaults.items():
            for tau_d in (0.0, 10.0):
                # start at rest at r(0) = 0 (set III): the thesis gives no
                # initial condition for its tracking figures
                rows.append(Row("tracking", ctrl, "III", gains, tau_d,
                                "sine"))
    return rows


def base_scenario_name(row: Row) -> str:
    """The shipped scenario file (``diagrams/``) a row starts from."""
    if row.table == "4.4":
        return "section4-4_rigid_design"
    if row.table == "tracking":
        return f"tracking3_{row.ctrl}"
    if row.table == "tracking-4":
        return f"tracking4_{row.ctrl}"
    return f"table{row.table}"


def scenario_for(row: Row) -> Scenario:
    """The Scenario of one row: its table's scenario file with the row's
    gains and disturbance (thesis sections 3 and 4, design 4)."""
    s = load_scenario(filename=str(resolve(base_scenario_name(row))))
    n = s.num_joints()
    s.disturbance.torque = [float(row.tau_d)] + [0.0] * (n - 1)
    if row.ctrl == "pd":
        kp, kd = row.gains
        s.pd.kp, s.pd.kd = [float(kp)] * n, [float(kd)] * n
    elif row.ctrl == "ct" and row.plant == "rigid2":
        kp, kd = thesis_ct_gains(row.gains)
        s.ct.kp, s.ct.kd = [kp] * n, [kd] * n
        s.reference.prefilter.T = row.gains
    elif row.ctrl == "ct":
        s.ct.kp = [float(row.gains[0])] * n
        s.ct.kd = [float(row.gains[1])] * n
    elif row.ctrl == "loc":
        s.loc.K = [float(k) for k in row.gains]
    else:
        s.dynamic.K1 = [float(row.gains)] * n
    return s


def predictions(row: Row, q_final: np.ndarray) -> dict:
    """First-principles final errors r - y and t = 0 peak torques."""
    if row.reference != "step" or row.plant != "rigid2":
        return {}
    model = RigidTwoLinkModel()
    r = np.asarray(RIGID_TARGET)
    q0 = np.asarray(INITIAL_CONDITIONS[row.ic])
    tau_d = np.array([row.tau_d, 0.0])
    D_inv_tau = np.linalg.solve(model.mass_matrix(q_final), tau_d)
    out: dict = {}
    if row.ctrl == "pd":
        kp = row.gains[0]
        out["er"] = (-tau_d / kp).tolist()  # -kp e + tau_d = 0
        out["max_abs_torque"] = (kp * np.abs(r - q0)).tolist()
    elif row.ctrl == "ct":
        T = row.gains
        out["er"] = (-D_inv_tau / thesis_ct_gains(T)[0]).tolist()
        if not row.tau_d:
            # prefilter at rest at q0: u(0) = qd''(0) = (r - q0) / T^2
            out["max_abs_torque"] = np.abs(
                model.mass_matrix(q0) @ ((r - q0) / T**2)).tolist()
    elif row.ctrl == "loc":
        out["er"] = (-D_inv_tau / np.asarray(row.gains, float)).tolist()
        # filter at rest at q0: yhat'' = 0, u(0) = D(q0) diag(K) F(q0, 0, r)
        Td = scenario_for(row).loc.Td
        out["max_abs_torque"] = np.abs(model.mass_matrix(q0) @ (
            np.asarray(row.gains, float) * (r - q0)) / Td**2).tolist()
    elif row.ctrl == "dynamic":
        # the reference model's own residual at 10 s; the disturbance is
        # rejected by the law's integral action (D0 = 0)
        out["er"] = (-(q0 - r) * 11.0 * math.exp(-10.0)).tolist()
    return out


def record_for(row: Row, result: dict) -> dict:
    """The report's record of one row from its sweep record."""
    x_final = result.get("x_final")
    q_final = np.asarray(x_final[:2]) if x_final else np.full(2, np.nan)
    return {
        "table": row.table, "ctrl": row.ctrl, "ic": row.ic,
        "plant": row.plant,
        "gains": row.gains, "tau_d": row.tau_d, "reference": row.reference,
        "thesis": row.thesis, "ours": result["metrics"],
        "predicted": predictions(row, q_final) if x_final else {},
        "status": result["status"], "error": result.get("error"),
        "wall_time": result["wall_time"],
    }


def run_rows(rows: list[Row], workers: int | None = None,
             executor: str = "processes", out=None) -> list[dict]:
    """Run rows through the sweep machinery (all cores by default, the
    costly rows first, a progress bar); with ``out`` each finished run is
    kept under ``out/runs`` and a rerun resumes."""
    from drake_flex.sweep import Job, run_sweep

    order = sorted(range(len(rows)), key=lambda i: -COST[rows[i].ctrl]
                   * PLANT_COST[rows[i].plant])
    jobs = [Job(i, {"table": rows[i].table, "ctrl": rows[i].ctrl,
                    "ic": rows[i].ic, "gains": str(rows[i].gains),
                    "tau_d": rows[i].tau_d},
                yaml_dump_typed(scenario_for(rows[i]), schema=Scenario))
            for i in order]
    results = run_sweep(jobs, executor, workers, out,
                        progress=Progress(len(rows), "reproduce"))
    records: list = [None] * len(rows)
    for job, result in zip(jobs, results, strict=True):
        if result["status"] == "error":
            raise RuntimeError(f"row {rows[job.index]}: {result['error']}")
        records[job.index] = record_for(rows[job.index], result)
    return records


def _fmt(v) -> str:
    if v is None:
        return "-"
    if v == 0:
        return "0"
    if isinstance(v, float) and (abs(v) >= 1e4 or 0 < abs(v) < 1e-3):
        return f"{v:.2e}"
    return f"{v:.4g}"


def _ratio(ours, thesis, floor: float) -> str:
    """|ours| / |thesis| where the thesis's number is meaningful."""
    if ours is None or thesis is None or abs(thesis) < floor:
        return "-"
    return f"{abs(ours) / abs(thesis):.2f}"


def gains_text(rec: dict) -> str:
    g = rec["gains"]
    return {
        "pd": lambda: f"kp={g[0]}, kd={g[1]}",
        "ct": lambda: "T={} (Kp={:g}, Kd={:g})".format(
            g, *thesis_ct_gains(g)),
        "loc": lambda: f"K=({g[0]}, {g[1]})",
        "dynamic": lambda: f"K1={g}",
    }[rec["ctrl"]]()


TITLES = {"pd": "PD (3.2)", "ct": "computed torque (3.10-3.14)",
          "loc": "localization (3.17-3.24)", "dynamic": "dynamic (3.33-3.35)"}


def markdown_table(records: list[dict]) -> list[str]:
    head = ("| gains | tau_d | t_s thesis | t_s ours | t_s ours (5%) | "
            "t_s ours (final value) | er1 thesis | er1 ours | "
            "er1 predicted | er2 thesis | "
            "er2 ours | er2 predicted | tau1 thesis | tau1 ours | ratio | "
            "tau2 thesis | tau2 ours | ratio |")
    lines = [head, "|" + " --- |" * 18]
    for rec in records:
        th, ours, pred = rec["thesis"], rec["ours"], rec["predicted"]
        cells = [gains_text(rec), _fmt(rec["tau_d"]), _fmt(th["t_s"])]
        cells.append(", ".join(_fmt(v) for v in ours["settling_time"]))
        cells.append(", ".join(
            _fmt(v) for v in ours.get("settling_time_5pct", [])))
        cells.append(", ".join(
            _fmt(v) for v in ours.get("settling_time_final_value", [])))
        for i in range(2):
            cells += [_fmt(th["er"][i]), _fmt(ours["final_error"][i]),
                      _fmt(pred["er"][i]) if "er" in pred else "-"]
        for i in range(2):
            t_th, t_ours = th["max_abs_torque"][i], ours["max_abs_torque"][i]
            cells += [_fmt(t_th), _fmt(t_ours), _ratio(t_ours, t_th, 1e-9)]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _max_rel(pairs) -> float:
    vals = [abs(a - b) / abs(b) for a, b in pairs if abs(b) > 0]
    return max(vals) if vals else float("nan")


def _ts_fit(rs, key: str) -> float:
    """Mean |ours / thesis - 1| of the undisturbed settling times (the
    slower joint) against the thesis's t_s column."""
    vals = [abs(max(r["ours"][key]) / r["thesis"]["t_s"] - 1.0)
            for r in rs if not r["tau_d"] and r["thesis"].get("t_s")
            and r["ours"].get(key)]
    return float(np.mean(vals)) if vals else float("nan")


def loc_er_text(rs) -> str:
    """The thesis's disturbed joint-1 errors against K1: K1 er is constant
    for any law linear in the error, the thesis's is not."""
    first = {}
    for r in rs:  # one row per gain pair (the sets agree)
        if r["tau_d"]:
            first.setdefault(r["gains"][0], r)
    rows = sorted((k, abs(r["thesis"]["er"][0]), abs(r["predicted"]["er"][0]))
                  for k, r in first.items())
    if not rows:
        return "no disturbed rows"
    thesis = ", ".join(f"{k * e:.2g}" for k, e, _ in rows)
    ours = ", ".join(f"{k * p:.3g}" for k, _, p in rows)
    return (f"K1 |er1| is {thesis} in the thesis for K1 = "
            f"{', '.join(f'{k:g}' for k, _, _ in rows)}, against {ours} "
            "predicted (constant up to D(q_f)); no reading of a law linear "
            "in the error gives the thesis's, and we found none that does")


def loc_torque_text(rs) -> str:
    """Peak torques against the t = 0 value D(q0) diag(K) (r - q0)/Td^2
    (the filter at rest at q0, so yhat'' = 0)."""
    pairs = [(r["ours"]["max_abs_torque"][i],
              r["predicted"]["max_abs_torque"][i])
             for r in rs if not r["tau_d"] for i in range(2)]
    hit = [r for r in rs if not r["tau_d"] and _max_rel([
        (r["ours"]["max_abs_torque"][i], r["predicted"]["max_abs_torque"][i])
        for i in range(2)]) < 1e-3]
    sets = sorted({r["ic"] for r in hit})
    return ("Undisturbed peak torques equal the t = 0 value "
            "D(q0) diag(K) (r - q0) / Td^2 (the filter at rest at q0) for "
            f"set(s) {', '.join(sets) or 'none'} (the 'predicted' columns); "
            "elsewhere the filter's transient exceeds it (largest ratio "
            f"ours/t=0 {max(a / b for a, b in pairs if b):.2f}).")


def settling_finding(by: dict) -> str:
    """Which band (2% or 5% of the step) each law's thesis t_s fits."""
    parts = []
    for ctrl, rs in by.items():
        if not rs:
            continue
        two, five = _ts_fit(rs, "settling_time"), _ts_fit(
            rs, "settling_time_5pct")
        best = "5%" if five < two else "2%"
        verdict = (f"fits the {best} band" if min(two, five) < 0.15
                   else "fits neither band")
        parts.append(f"{ctrl} {verdict} (mean deviation {two:.0%} with 2%, "
                     f"{five:.0%} with 5%)")
    return ("- **Settling time.** `settling_time` is the design's: the last "
            "time |r - y| leaves a band of 2% of the step; the tables also "
            "show a 5% band and the classical band around y(t_f). Against "
            "the thesis's undisturbed t_s: " + "; ".join(parts) + ". With a "
            "steady disturbance error larger than the band, t_s = t_final.")


def findings(records: list[dict]) -> list[str]:
    """The account of agreement and differences, computed from records."""
    out = []
    steps = [r for r in records
             if r["reference"] == "step" and r["plant"] == "rigid2"]
    by = {c: [r for r in steps if r["ctrl"] == c] for c in TITLES}

    def disturbed(rs):
        return [r for r in rs if r["tau_d"]]

    def er_pairs(rs, source):
        return [(r["ours"]["final_error"][i], r[source]["er"][i])
                for r in disturbed(rs) for i in range(2)
                if abs(r[source]["er"][i]) >= 1e-3]

    def torque_pairs(rs, swap=False):
        pairs = []
        for r in rs:
            th = r["thesis"]["max_abs_torque"]
            th = th[::-1] if swap else th
            pairs += [(r["ours"]["max_abs_torque"][i], th[i])
                      for i in range(2)]
        return pairs

    def swapped_tables(rs):
        """Tables whose torque columns fit ours better swapped."""
        tables = sorted({r["table"] for r in rs})
        return [t for t in tables if _max_rel(torque_pairs(
            [r for r in rs if r["table"] == t], swap=True)) < _max_rel(
            torque_pairs([r for r in rs if r["table"] == t]))]

    if by["pd"]:
        rs = by["pd"]
        swapped = swapped_tables(rs)
        if swapped:
            kept = [r for r in rs if r["table"] not in swapped]
            fixed = [r for r in rs if r["table"] in swapped]
            out.append(
                f"- **PD, table(s) {', '.join(swapped)}.** The thesis's "
                "|tau_1|max and |tau_2|max columns are swapped: swapped, "
                "they are within "
                f"{_max_rel(torque_pairs(fixed, swap=True)):.0%} of ours "
                "(unswapped "
                f"{_max_rel(torque_pairs(fixed)):.0%}); the other PD tables "
                f"agree within {_max_rel(torque_pairs(kept)):.0%}.")
        out.append(
            "- **PD.** With the disturbance our joint-1 error equals "
            "-tau_d/kp to a relative "
            f"{_max_rel(er_pairs(rs, 'predicted')):.1e}; the thesis's "
            "printed errors are within "
            f"{_max_rel([(t, o) for o, t in er_pairs(rs, 'thesis')]):.0%} "
            "of ours. Our peak torque is kp times the initial error, "
            "exactly (largest deviation from that "
            f"{_max_rel([(r['ours']['max_abs_torque'][i], r['predicted']['max_abs_torque'][i]) for r in rs for i in range(2)]):.1e}"  # noqa: E501
            "); the thesis rounds it (1414 printed as 1500).")
    if by["ct"]:
        rs = by["ct"]
        fast = [r for r in rs if r["gains"] < 1.0]
        slow = [r for r in rs if r["gains"] >= 1.0]
        out.append(
            "- **Computed torque.** Disturbed errors equal "
            "D(q_f)^-1 tau_d / Kp at the final configuration to a relative "
            f"{_max_rel(er_pairs(fast, 'predicted')):.1e} for T < 1 and "
            f"{_max_rel(er_pairs(slow, 'predicted')):.1e} for T = 1, whose "
            "prefilter (time constant 1 s) still moves at 10 s, so the "
            "Kd e' term has not vanished; undisturbed, that same motion "
            "leaves the T = 1 errors of about 4e-4. The thesis's "
            "magnitudes are within "
            f"{_max_rel([(abs(t), abs(o)) for o, t in er_pairs(rs, 'thesis')]):.0%}"  # noqa: E501
            " of ours (its signs are loose). Undisturbed, our peak torques "
            "are the t = 0 value D(q0)(r - q0)/T^2 of the prefilter started "
            "at rest at q0 (largest deviation "
            f"{_max_rel([(r['ours']['max_abs_torque'][i], r['predicted']['max_abs_torque'][i]) for r in rs if 'max_abs_torque' in r['predicted'] for i in range(2)]):.1e}"  # noqa: E501
            "); with the disturbance the loop's rejection of it adds to "
            "them. Joint 1 agrees with the thesis; for set I the thesis prints "
            "the joint-1 value again for joint 2 (190/190, 13/13, 3/3), "
            "while its set II shows the same 3.5:1 ratio as ours.")
    if by["loc"]:
        rs = by["loc"]
        out.append(
            "- **Localization.** Reading the gain pair as k = D(q) diag(K1, "
            "K2), the disturbed errors equal -Td^2 K^-1 D(q_f)^-1 tau_d "
            f"(relative {_max_rel(er_pairs(rs, 'predicted')):.1e}) and "
            "match the thesis's (-0.07, 0.035) for (100, 200). Its "
            "later rows are not that prediction rounded: " +
            loc_er_text(rs) + ". Settling times (2% band) are "
            f"{min(min(r['ours']['settling_time']) for r in rs if not r['tau_d']):.2f}"  # noqa: E501
            "-"
            f"{max(max(r['ours']['settling_time']) for r in rs if not r['tau_d']):.2f}"  # noqa: E501
            " s undisturbed, the thesis's 3 s. " + loc_torque_text(rs))
    if by["dynamic"]:
        rs = by["dynamic"]
        errs = [abs(e) for r in rs for e in r["ours"]["final_error"]]
        pairs = [(r["ours"]["final_error"][i], r["predicted"]["er"][i])
                 for r in rs for i in range(2)]
        diffs = []
        for r0 in rs:
            if r0["tau_d"]:
                continue
            for r1 in rs:
                if (r1["tau_d"] and r1["gains"] == r0["gains"]
                        and r1["ic"] == r0["ic"]):
                    diffs += [abs(a - b) for a, b in zip(
                        r0["ours"]["final_error"], r1["ours"]["final_error"],
                        strict=True)]
        out.append(
            "- **Dynamic.** The final errors "
            f"({min(errs):.1e} to {max(errs):.1e}) are the reference "
            "model's own residual (1 + t) e^-t (q0 - r) at 10 s: largest "
            "absolute deviation from it "
            f"{max(abs(a - b) for a, b in pairs):.1e} rad; with and without "
            "the disturbance they differ by at most "
            f"{max(diffs) if diffs else float('nan'):.1e} rad. The thesis "
            "gives no mu, D0, D1 or K0 (ours: mu = 0.01, D0 = 0, D1 = "
            "2 sqrt(K1), K0 = D(0), filter mu = mu / (2 sqrt(K1))), so its "
            "peak torques, which the fast transient sets, are not "
            "reproducible: its set II values (600-2000 N m) are two orders "
            "of magnitude above its own sets I and III and above ours.")
    if not steps:
        return out
    out.append(settling_finding(by))
    out.append(
        "- **Residuals.** Undisturbed final errors of 1e-5 to 1e-8 in the "
        "thesis are its integrator's residue; ours are smaller. Ratios are "
        "shown only where the thesis's number is at least 1e-3.")
    return out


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
    return (f"| {label}{g}{status} | {_fmt(th['er_tip'])} | {_fmt(tip)} | "
            f"{_fmt(th['er_y'])} | {_fmt(y)} | {_fmt(th['t_s'])} | "
            f"{_fmt(ts)} | {_fmt(th['max_abs_torque'])} | {_fmt(tau)} | "
            f"{_ratio(tau, th['max_abs_torque'], 1e-9)} |")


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
        "follow our design rule (the thesis gives none; README, 'the "
        "design rule'): K0 = M_jj, mu = 0.01 or less so that the fast loop "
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
        state = ("diverged at t = " + _fmt(m["diverged_at"]) + " s: "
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
                  f"{_fmt(float(lam[-1]))} (hub inertia against hub + "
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
                f"| {r['ctrl']} | {_fmt(r['thesis']['er'])} | "
                + ", ".join(_fmt(v) for v in m["tracking_error_bound"])
                + f" | {_fmt(max(m['max_abs_torque']))} |")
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
                f"| {r['ctrl']} ({gains_text(r)}) | {_fmt(r['tau_d'])} | "
                + ", ".join(_fmt(v) for v in m["tracking_error_bound"])
                + f" | {_fmt(m['max_abs_torque'][0])} | "
                f"{_fmt(m['max_abs_torque'][1])} |")
        lines.append("")
    (out / "report.md").write_text("\n".join(lines))
