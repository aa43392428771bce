#!/usr/bin/env python3
"""Run a script and print its own peak resident memory.

    python benchmarks/peak_memory.py SCRIPT [ARGS...]

Runs SCRIPT as ``__main__`` in this interpreter with ARGS and, when it
exits with status 0, prints on its last lines::

    PEAK <bytes>
    STATUS {'RssAnon': ..., 'RssFile': ..., 'Threads': ...}

The peak is the kernel's high-water mark of this process's resident set
(``VmHWM`` in ``/proc/self/status``), which starts afresh with each
program. ``getrusage``'s ``ru_maxrss`` is not used where ``/proc`` is
there: Linux carries it over from the parent through ``fork`` and
``exec``, so a script started by a large process (a test worker that
has grown to 400 MB) would report the parent's size instead of its own.
STATUS says where the memory sits at the end (anonymous or file-backed
pages) for a report that needs to explain a peak.
"""

import resource
import runpy
import sys


def status() -> dict[str, str]:
    """The fields of /proc/self/status, empty where there is no /proc."""
    try:
        with open("/proc/self/status") as file:
            return dict(line.rstrip("\n").split(":\t", 1) for line in file
                        if ":\t" in line)
    except OSError:
        return {}


def peak() -> int:
    """This process's peak resident memory [bytes] (see the module doc)."""
    hwm = status().get("VmHWM", "").split()
    if hwm and hwm[-1] == "kB":
        return int(hwm[0]) * 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def main() -> None:
    if len(sys.argv) < 2:
        sys.exit("usage: peak_memory.py SCRIPT [ARGS...]")
    sys.argv = sys.argv[1:]
    try:
        runpy.run_path(sys.argv[0], run_name="__main__")
    except SystemExit as exit:
        if exit.code:
            raise
    fields = status()
    print("PEAK", peak())
    print("STATUS", {k: fields.get(k, "").strip()
                     for k in ("RssAnon", "RssFile", "Threads")})


if __name__ == "__main__":
    main()
