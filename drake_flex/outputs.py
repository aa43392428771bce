"""Write a run's outputs: metrics.json, log.npz, log.csv, plots, diagram.

Everything is written into a temporary folder first and moved into place
file by file at the end, so a failure leaves nothing half-written.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
from pathlib import Path
import shutil
import subprocess
import tempfile

import numpy as np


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


def check_writable(out: str | os.PathLike, create: bool = False) -> Path:
    """Make sure files can be written in ``out``: an existing folder takes
    a probe file; a missing one must be creatable (its nearest existing
    parent a writable folder), and is created only with ``create``, so
    that an input refused later leaves nothing behind.

    Raises OSError with the reason when not.
    """
    path = Path(out)
    if create:
        path.mkdir(parents=True, exist_ok=True)
    if path.exists():
        if not path.is_dir():
            raise NotADirectoryError(errno.ENOTDIR, "not a folder", str(path))
        with tempfile.NamedTemporaryFile(dir=path, prefix=".probe-"):
            pass
        return path
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "not a folder", str(parent))
    if not os.access(parent, os.W_OK | os.X_OK):
        raise PermissionError(errno.EACCES, "Permission denied", str(parent))
    return path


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


def _write_diagram(result, folder: Path) -> list[str]:
    dot_text = result.built.diagram.GetGraphvizString(max_depth=2)
    (folder / "diagram.dot").write_text(dot_text)
    names = ["diagram.dot"]
    dot = shutil.which("dot")
    if dot:
        for fmt in ("svg", "png"):
            subprocess.run(
                [dot, f"-T{fmt}", "diagram.dot", "-o", f"diagram.{fmt}"],
                cwd=folder, check=True, capture_output=True,
            )
            names.append(f"diagram.{fmt}")
    return names


def write_outputs(result, out: str | os.PathLike, plots: bool = True) -> list:
    """Write the contract's files under ``out``; return their paths."""
    out = check_writable(out, create=True)
    tmp = Path(tempfile.mkdtemp(dir=out, prefix=".partial-"))
    try:
        (tmp / "metrics.json").write_text(
            json.dumps(result.metrics, indent=2) + "\n"
        )
        arrays = {}
        for name, (t, values) in result.signals.items():
            arrays[f"{name}_t"] = t
            arrays[name] = values
        np.savez_compressed(tmp / "log.npz", **arrays)
        _write_csv(result, tmp / "log.csv")
        if plots:
            from drake_flex.plotting import save_figures

            save_figures(result, tmp)
        _write_diagram(result, tmp)
        written = []
        for item in sorted(tmp.iterdir()):
            target = out / item.name
            os.replace(item, target)
            written.append(target)
        return written
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def write_text(filename: Path, text: str) -> None:
    """Write ``text`` to ``filename`` atomically: a temporary file of a
    unique name created exclusively beside it (``mkstemp``: O_EXCL, no
    symlink followed, so neither a planted link nor a second writer can
    redirect it), then renamed over ``filename`` (a link there is replaced,
    not followed)."""
    filename = Path(filename)
    fd, tmp = tempfile.mkstemp(dir=filename.parent,
                               prefix=f".{filename.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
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
