"""Write a run's outputs: metrics.json, log.npz, log.csv, plots, diagram,
and log.mat when asked.

Everything is written into a temporary folder first and moved into place
file by file at the end, so a failure leaves nothing half-written.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
import contextlib
import dataclasses
import json
import os
from pathlib import Path
import re
import shutil
import subprocess
import tempfile

import numpy as np

from drake_flex.app.run_folder import FolderWriter


def signal_columns(name: str, size: int, model) -> list[str]:
    """Human-readable column names for a logged signal."""
    n = model.n_u
    if name == "state":
        return model.state_names()
    if name == "controlled_output":
        return [f"y{i + 1}" for i in range(n)] + [
            f"ydot{i + 1}" for i in range(n)
        ]
    if name == "reference":
        return [f"{p}{i + 1}" for p in ("r", "rdot", "rddot")
                for i in range(n)]
    if name == "tip_position":
        return ["tip_x", "tip_y"]
    if name == "estimate":
        return [f"{p}{i + 1}" for p in ("y_hat", "ydot_hat", "yddot_hat")
                for i in range(n)]
    if name == "command":
        return [f"r_cmd{i + 1}" for i in range(size)]
    prefix = {"torque": "tau", "disturbance": "tau_d", "tip_angle":
              "tip_angle"}.get(name, name)
    return [f"{prefix}{i + 1}" for i in range(size)]


def _write_csv(result, filename: Path) -> None:
    model = result.built.plant.model
    t = result.signals["state"][0]
    k = min(v[0].size for v in result.signals.values())
    columns, data = ["time"], [t[:k]]
    for name, (_, values) in result.signals.items():
        columns += signal_columns(name, values.shape[0], model)
        data += list(values[:, :k])
    np.savetxt(
        filename, np.column_stack(data), delimiter=",",
        header=",".join(columns), comments="", fmt="%.10g",
    )


_NODE = re.compile(r"^(s\d+) \[shape=none.*?^>\];\n", re.S | re.M)


def without_log_sinks(dot_text: str) -> str:
    """Drake's Graphviz text of a diagram without its VectorLogSinks and
    the edges into them (every signal a run keeps has one; drawn, they
    hide the loop). A comment line names the sinks left out."""
    sinks, names = set(), []

    def drop(match):
        block = match.group(0)
        if "<B>VectorLogSink</B>" not in block:
            return block
        sinks.add(match.group(1))
        found = re.search(r"name=(\S+)", block)
        names.append(found.group(1) if found else match.group(1))
        return ""

    text = _NODE.sub(drop, dot_text)
    lines = [line for line in text.splitlines(keepends=True)
             if not any(f"-> {sink}:" in line for sink in sinks)]
    note = f"// log sinks left out: {', '.join(names)}\n" if names else ""
    return note + "".join(lines)


def _write_diagram(result, folder: Path) -> list[str]:
    dot_text = without_log_sinks(
        result.built.diagram.GetGraphvizString(max_depth=2))
    (folder / "diagram.dot").write_text(dot_text)
    names = ["diagram.dot"]
    dot = shutil.which("dot")
    if dot:  # both drawings at once
        drawings = {fmt: subprocess.Popen(
            [dot, f"-T{fmt}", "diagram.dot", "-o", f"diagram.{fmt}"],
            cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            for fmt in ("svg", "png")}
        for fmt, drawing in drawings.items():
            _, err = drawing.communicate()
            if drawing.returncode:
                raise subprocess.CalledProcessError(
                    drawing.returncode, drawing.args, stderr=err)
            names.append(f"diagram.{fmt}")
    return names


def _write_mat(filename: Path, arrays: dict) -> None:
    """The log for MATLAB (the thesis's tool): load('log.mat')."""
    from scipy.io import savemat

    savemat(filename, arrays, oned_as="row")


UNITS = {"t_final": "s", "settling_time": "s", "settling_time_5pct": "s",
         "settling_time_final_value": "s", "diverged_at": "s",
         "final_error": "rad", "tip_error": "rad",
         "tracking_error_bound": "rad", "max_abs_torque": "N m",
         "overshoot": "%", "rise_time": "s", "control_effort": "N^2 m^2 s",
         "residual_vibration": "rad", "max_tip_deflection": "1 (of l)",
         "solve_time_mean": "s", "solve_time_worst": "s",
         "real_time_factor": "1 (period / worst solve)"}


def described(metrics: dict, name: str) -> dict:
    """``metrics`` with the scenario's name, the units of its figures and
    the versions that produced them (for metrics.json)."""
    from importlib import metadata

    versions = {}
    for package in ("drake-flex", "drake"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            versions[package] = None
    return {"scenario": name, **metrics,
            "units": {k: u for k, u in UNITS.items() if k in metrics},
            "versions": versions}


def write_outputs(result, out: str | os.PathLike, plots: bool = True,
                  name: str | None = None, mat: bool = False) -> list:
    """Write the contract's files, ``scenario.yaml`` (the resolved
    scenario: ``--scenario OUT/scenario.yaml`` repeats the run), with
    ``mat`` the log for MATLAB's ``load`` too (scipy's writer: its import
    alone takes longer than the main scenario's run) and the run's marker
    under ``out``; return their paths. ``out`` must be new,
    empty or an earlier run of ``name`` (default ``plant_ctrl``), whose
    files are all replaced (OutputConflict otherwise)."""
    from pydrake.common.yaml import yaml_dump_typed

    from drake_flex.scenario import Scenario

    scenario = result.scenario
    name = name or f"{scenario.plant}_{scenario.law_label()}"
    folder = FolderWriter(out, name)
    with folder as tmp:
        (tmp / "scenario.yaml").write_text(
            yaml_dump_typed(scenario, schema=Scenario))
        metrics = described(result.metrics, name)
        (tmp / "metrics.json").write_text(json.dumps(metrics, indent=2)
                                          + "\n")
        arrays = {}
        for signal, (t, values) in result.signals.items():
            arrays[f"{signal}_t"] = t
            arrays[signal] = values
        # the binary writers and Graphviz beside the CSV and figures (the
        # logs are stored, not compressed: zlib took as long as the CSV to
        # save a third of the size)
        with ThreadPoolExecutor(max_workers=3) as pool:
            jobs = [pool.submit(np.savez, tmp / "log.npz", **arrays),
                    pool.submit(_write_diagram, result, tmp)]
            if mat:
                jobs.append(pool.submit(_write_mat, tmp / "log.mat", arrays))
            _write_csv(result, tmp / "log.csv")
            if plots:
                from drake_flex.app.plotting import save_figures

                # the figures' titles name the scenario too
                save_figures(dataclasses.replace(result, metrics=metrics),
                             tmp)
            for job in jobs:
                job.result()
    return folder.written


def write_text(filename: Path, text: str | bytes) -> None:
    """Write ``text`` (or bytes) to ``filename`` atomically: a temporary
    file of a unique name created exclusively beside it (``mkstemp``:
    O_EXCL, no symlink followed, so neither a planted link nor a second
    writer can redirect it), then renamed over ``filename`` (a link there
    is replaced, not followed)."""
    filename = Path(filename)
    fd, tmp = tempfile.mkstemp(dir=filename.parent,
                               prefix=f".{filename.name}.", suffix=".tmp")
    try:
        data = text.encode("utf-8") if isinstance(text, str) else text
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, filename)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _umask() -> int:
    """The process's umask (read by setting and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
