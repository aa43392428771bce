"""Reproduce the thesis's chapter 3 tables (3-1 to 3-12) and tracking runs.

Every table row becomes a Scenario, runs in a worker process (Python
systems do not pickle, so each worker builds its own diagram from a plain
row description), and is reported beside the thesis's numbers, with the
first-principles prediction where one exists (steady errors under the
disturbance, peak torques at t = 0).
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from drake_flex.app.progress import Progress
from drake_flex.kinds.arm_kinds.rigid2 import INITIAL_CONDITIONS
from drake_flex.kinds.law_kinds.ct import thesis_ct_gains
from drake_flex.models.rigid2 import RigidTwoLinkModel
from drake_flex.scenario import RIGID_TARGET, Scenario, load_scenario
from drake_flex.scenario.catalog import resolve
from drake_flex.thesis.printed import CHAPTER3, CHAPTER4, CHAPTER5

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
    from drake_flex.app.sweep import run_sweep
    from drake_flex.app.sweep_jobs import Job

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


def write_report(records: list[dict], out: Path, wall: float) -> None:
    """``report.md`` and ``report.json`` in ``out`` (drake_flex.
    reproduce_report)."""
    from drake_flex.thesis.report import write_report as write

    write(records, out, wall)
