"""The scenario section ``input``: a recorded table played into the run."""

import dataclasses
import functools
from pathlib import Path

from drake_flex.base.checks import check_choice
from drake_flex.base.tables import HOLDS, Table, load_table

INPUT_KINDS = ("reference", "command")
OPEN_LOOP = "open_loop"  # the law that plays input.kind command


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
    voltages with ``actuators.drive`` voltage."""

    file: str | None = None
    column: list[str] = dataclasses.field(default_factory=list)
    time_column: str = "t"
    kind: str = "reference"
    hold: str = "zoh"

    def path(self) -> Path:
        path = Path(self.file)
        if path.is_absolute() or path.exists():
            return path
        shipped = shipped_records() / path
        return shipped if shipped.exists() else path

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
        if (self.kind == "command") != (law == OPEN_LOOP):
            raise ValueError("input.kind command is played by controller "
                             "open_loop (and open_loop plays input.kind "
                             "command only)")
        table = self.table()
        if duration > table.time[-1] + 1e-9:
            raise ValueError(
                f"duration {duration:g} s runs past the record's end at "
                f"{table.time[-1]:g} s (input.file)")
        return table
