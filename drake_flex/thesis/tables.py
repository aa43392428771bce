"""The thesis reproduction's tables: each record beside the thesis's
numbers and the first-principles prediction, and the findings on where and
why they differ (chapter 3)."""

import numpy as np

from drake_flex.kinds.law_kinds.ct import thesis_ct_gains


def fmt(v) -> str:
    if v is None:
        return "-"
    if v == 0:
        return "0"
    if isinstance(v, float) and (abs(v) >= 1e4 or 0 < abs(v) < 1e-3):
        return f"{v:.2e}"
    return f"{v:.4g}"


def ratio(ours, thesis, floor: float) -> str:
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
        cells = [gains_text(rec), fmt(rec["tau_d"]), fmt(th["t_s"])]
        cells.append(", ".join(fmt(v) for v in ours["settling_time"]))
        cells.append(", ".join(
            fmt(v) for v in ours.get("settling_time_5pct", [])))
        cells.append(", ".join(
            fmt(v) for v in ours.get("settling_time_final_value", [])))
        for i in range(2):
            cells += [fmt(th["er"][i]), fmt(ours["final_error"][i]),
                      fmt(pred["er"][i]) if "er" in pred else "-"]
        for i in range(2):
            t_th, t_ours = th["max_abs_torque"][i], ours["max_abs_torque"][i]
            cells += [fmt(t_th), fmt(t_ours), ratio(t_ours, t_th, 1e-9)]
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

