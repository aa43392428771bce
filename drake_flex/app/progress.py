"""Progress of long work (a sweep, the thesis reproduction): tqdm's bar
on stderr, with the items a resumed run finds done counted apart."""

import sys

from tqdm import tqdm


class Progress:
    """``label: k/N [elapsed<remaining, rate] what`` on stderr as work
    ends (tqdm: rewritten in place on a terminal)."""

    def __init__(self, total: int, label: str = "", stream=None) -> None:
        self.total, self.label = total, label
        self.stream = stream or sys.stderr
        self.skipped = 0
        self._bar = None

    def skip(self, count: int) -> None:
        """Count ``count`` items finished earlier (a resumed sweep)."""
        if count:
            self.skipped += count
            self.stream.write(f"{self.label}: {count} of {self.total} "
                              "already done, kept\n")
            self.stream.flush()

    def step(self, what: str = "") -> None:
        """Count one finished item."""
        if self._bar is None:  # started here: the rate counts new items
            self._bar = tqdm(total=self.total, initial=self.skipped,
                             desc=self.label, file=self.stream, unit="run",
                             mininterval=0.5, dynamic_ncols=True)
        self._bar.set_postfix_str(what, refresh=False)
        self._bar.update(1)
        if self._bar.n >= self.total:
            self._bar.close()
