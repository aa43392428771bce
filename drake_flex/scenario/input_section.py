"""The scenario section ``input``: a recorded table played into the run."""

import dataclasses
import functools
import math
from pathlib import Path

import numpy as np

from drake_flex.base.checks import check_choice
from drake_flex.base.tables import HOLDS, Table, load_table

INPUT_KINDS = ("reference", "command", "motion")
OPEN_LOOP = "open_loop"  # the law that plays input.kind command or motion
PLAYED_OPEN_LOOP = ("command", "motion")


def shipped_records() -> Path:
    """The package's own measured records (drake_flex/data)."""
    return Path(__file__).resolve().parent.parent / "data"


@functools.lru_cache(maxsize=8)
def _load(path: str, version, columns: tuple, time_column: str) -> Table:
    return load_table(path, list(columns), time_column)


@dataclasses.dataclass
class InputConfig:
    """``file`` (null: no recording): a table (.csv with a header row of
    names, .npz or .mat; drake_flex.base.tables) whose ``time_column``
    [s] and ``column`` (one name per joint) are played from t = 0 with a
    zero-order (``hold`` zoh) or first-order (foh) hold; a relative path
    not found from the working directory is looked up among the
    package's records (drake_flex/data). ``kind`` reference: the law's
    reference r (r' and r'' from the hold); command: the law's command,
    open loop (``controller: open_loop``): joint torques, or motor
    voltages with ``actuators.drive`` voltage; motion: the joints' angles,
    prescribed (``controller: open_loop``, ``hold: cubic``; the flexible
    coordinates follow, drake_flex.systems.prescribed). ``offset``: a
    constant added to each column as it is played (one per column, or
    none)."""

    file: str | None = None
    column: list[str] = dataclasses.field(default_factory=list)
    time_column: str = "t"
    kind: str = "reference"
    hold: str = "zoh"
    # added to each played column (an amplifier's or a card's bias, in the
    # column's unit); empty: none
    offset: list[float] = dataclasses.field(default_factory=list)

    def path(self) -> Path:
        path = Path(self.file)
        if path.is_absolute() or path.exists():
            return path
        shipped = shipped_records() / path
        return shipped if shipped.exists() else path

    def played(self, table: Table) -> np.ndarray:
        """The columns as played: rows per joint, each plus its offset."""
        values = table.signals(self.column)
        if self.offset:
            values = values + np.asarray(self.offset, float)[:, None]
        return values

    def table(self) -> Table:
        """The table, read once per file version (a scenario is validated
        at every override: a fit reads it once, not per evaluation)."""
        path = self.path()
        try:
            stat = path.stat()
            version = (stat.st_mtime_ns, stat.st_size)
        except OSError:
            version = None  # load_table says what is wrong
        return _load(str(path), version, tuple(self.column),
                     self.time_column)

    def validate(self, n: int, law: str, duration: float) -> Table | None:
        """ValueError naming the first invalid field (the file's problem
        in one line, never its content); the table when there is one."""
        if self.file is None:
            if law == OPEN_LOOP:
                raise ValueError("controller open_loop plays a recorded "
                                 "command: set input.file, input.column "
                                 "and input.kind command")
            return None
        if not isinstance(self.file, str) or not self.file:
            raise ValueError("input.file must be a file name")
        check_choice("input.kind", self.kind, INPUT_KINDS)
        check_choice("input.hold", self.hold, HOLDS)
        names = self.column
        if isinstance(names, str):
            names = self.column = [names]
        if not isinstance(names, list) or len(names) != n or not all(
                isinstance(c, str) and c for c in names):
            raise ValueError(f"input.column must name {n} column(s), one "
                             "per joint")
        if not isinstance(self.offset, list) or len(self.offset) not in (
                0, n) or not all(isinstance(v, (int, float)) and not
                                 isinstance(v, bool) and math.isfinite(v)
                                 for v in self.offset):
            raise ValueError(f"input.offset must be empty or {n} finite "
                             "number(s), one per column")
        if (self.kind in PLAYED_OPEN_LOOP) != (law == OPEN_LOOP):
            raise ValueError("input.kind command or motion is played by "
                             "controller open_loop (and open_loop plays "
                             "those only)")
        if self.kind == "motion" and self.hold != "cubic":
            raise ValueError("input.kind motion needs input.hold cubic (the "
                             "joints' accelerations come from the hold)")
        table = self.table()
        if duration > table.time[-1] + 1e-9:
            raise ValueError(
                f"duration {duration:g} s runs past the record's end at "
                f"{table.time[-1]:g} s (input.file)")
        return table
