"""A recorded table: a time column and named signal columns, from a CSV
file (a header row of names), a NumPy ``.npz`` archive (one array per
name) or a MATLAB ``.mat`` file (one variable per name, scipy.io), checked
so that a bad file is one line naming the file's problem and never its
content.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

SUFFIXES = (".csv", ".npz", ".mat")
# how a recorded signal is held between samples: its last value, the line
# to the next, or a cubic spline with continuous second derivatives (a
# prescribed motion's acceleration)
HOLDS = ("zoh", "foh", "cubic")
MAX_BYTES = 512 * 2**20  # a larger file is refused before it is read
NAME_CHARS = 60  # a name quoted in an error is cut to this


@dataclasses.dataclass(frozen=True)
class Table:
    """``time`` [s] (strictly increasing) and ``columns`` (name -> values,
    each as long as ``time``)."""

    time: np.ndarray
    columns: dict

    def signals(self, names) -> np.ndarray:
        """The named columns as rows, (len(names), len(time))."""
        return np.vstack([self.columns[name] for name in names])


def _short(text: str) -> str:
    text = str(text)
    return text if len(text) <= NAME_CHARS else text[:NAME_CHARS] + "..."


def _read_csv(path: Path) -> dict:
    with path.open(encoding="utf-8", errors="strict") as f:
        header = f.readline()
    names = [n.strip() for n in header.strip().split(",")]
    if not names or not all(names):
        raise ValueError("its first row must name every column "
                         "(comma separated)")
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError:
        raise ValueError("every row after the header must hold one number "
                         "per column") from None
    if data.shape[1] != len(names):
        raise ValueError(f"its rows hold {data.shape[1]} numbers for "
                         f"{len(names)} named columns")
    return {name: data[:, i] for i, name in enumerate(names)}


def _read_npz(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as archive:
        return {name: np.asarray(archive[name]) for name in archive.files}


def _read_mat(path: Path) -> dict:
    from scipy.io import loadmat

    found = loadmat(path)
    return {name: np.asarray(value) for name, value in found.items()
            if not name.startswith("__")}


def load_table(path, columns, time_column: str = "t") -> Table:
    """The table of ``path`` with ``time_column`` and ``columns`` (names);
    ValueError in one line when the file cannot be read or a column is
    missing, not numeric, not finite or not as long as the time, or the
    time is not strictly increasing."""
    path = Path(path)
    where = f"input file {_short(path.name)!r}"
    if path.suffix.lower() not in SUFFIXES:
        raise ValueError(f"{where}: the format must be one of "
                         f"{', '.join(SUFFIXES)}")
    if not path.is_file():
        raise ValueError(f"{where}: no such file")
    if path.stat().st_size > MAX_BYTES:
        raise ValueError(f"{where}: larger than {MAX_BYTES >> 20} MiB")
    reader = {".csv": _read_csv, ".npz": _read_npz, ".mat": _read_mat}[
        path.suffix.lower()]
    try:
        found = reader(path)
    except ValueError as err:
        raise ValueError(f"{where}: {str(err).splitlines()[0][:120]}") \
            from None
    except (OSError, UnicodeDecodeError, KeyError, TypeError) as err:
        raise ValueError(f"{where}: unreadable as {path.suffix} "
                         f"({type(err).__name__})") from None
    wanted = [time_column, *columns]
    missing = [name for name in wanted if name not in found]
    if missing:
        raise ValueError(
            f"{where}: no column {_short(missing[0])!r} (it has "
            f"{_short(', '.join(sorted(found)))})")
    values = {}
    for name in wanted:
        try:
            v = np.asarray(found[name], float).ravel()
        except (TypeError, ValueError):
            raise ValueError(f"{where}: column {_short(name)!r} is not "
                             "numeric") from None
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{where}: column {_short(name)!r} holds a "
                             "value that is not finite (NaN or inf)")
        values[name] = v
    time = values.pop(time_column)
    if time.size < 2:
        raise ValueError(f"{where}: needs at least two samples")
    for name, v in values.items():
        if v.size != time.size:
            raise ValueError(f"{where}: column {_short(name)!r} has {v.size}"
                             f" values for {time.size} times")
    if not np.all(np.diff(time) > 0.0):
        raise ValueError(f"{where}: the time column {_short(time_column)!r}"
                         " must be strictly increasing")
    return Table(time, values)


__all__ = ["HOLDS", "SUFFIXES", "Table", "load_table"]
