"""A small progress line for long work: counts, elapsed time, estimate."""

import sys
import time


class Progress:
    """Prints ``label [k/N] elapsed, remaining`` to stderr as work ends.

    On a terminal the line is rewritten in place; elsewhere (CI, logs) one
    line is printed per step.
    """

    def __init__(self, total: int, label: str = "", stream=None) -> None:
        self.total, self.label, self.done = total, label, 0
        self.skipped = 0
        self.stream = stream or sys.stderr
        self.start = time.monotonic()
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()

    def skip(self, count: int) -> None:
        """Count ``count`` items finished earlier (a resumed sweep)."""
        if count:
            self.done += count
            self.skipped += count
            self.stream.write(f"{self.label}: {count} of {self.total} "
                              "already done, kept\n")
            self.stream.flush()

    def step(self, what: str = "") -> None:
        """Count one finished item and print the line."""
        self.done += 1
        elapsed = time.monotonic() - self.start
        rate = elapsed / max(self.done - self.skipped, 1)
        remaining = rate * (self.total - self.done)
        width = 24
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "." * (width - filled)
        line = (f"{self.label} [{bar}] {self.done}/{self.total} "
                f"{elapsed:6.1f} s elapsed, ~{remaining:5.1f} s left {what}")
        end = "\r" if self.tty and self.done < self.total else "\n"
        self.stream.write(line + end)
        self.stream.flush()
