"""One interrupt rule for every long operation: SIGINT (Ctrl-C) and
SIGTERM stop it wherever the signal lands, as ``Interrupted`` (a
KeyboardInterrupt), and its caller exits 128 + the signal's number (130,
143), keeping what was finished and writing nothing half.

A signal can land inside a library's callback that turns the exception
into an error of its own: CasADi checks for signals while it builds or
evaluates its functions (CVODES's right-hand side among them) and
reports ``KeyboardInterrupt`` as a RuntimeError, which an integrator's
failure handler would read as a diverged run. So the handler records the
signal before it raises, and every place that catches a library's error
calls ``reraise(err)`` first: a recorded signal, or an error that names
KeyboardInterrupt, is raised again as ``Interrupted``. ``check()`` does
the same where no error was caught (between the steps of a run), and an
error that leaves a block with the handler in place is the signal's when
one was taken (or is in its causes): a C extension that takes the signal
in a conversion reports a SystemError, wherever that lands.

``handled()`` installs the handler for both signals (the command-line
entry points); ``guarded()`` installs it for SIGINT only, and only where
Python's own handler is in place (a run started from a user's script or
notebook, whose Ctrl-C then works as ever, but is never swallowed). A
signal the process was started with ignored (``nohup``, a background
job) stays ignored.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import contextlib
import functools
import math
import signal
import sys
import threading
import time
from typing import ParamSpec, TypeVar

P = ParamSpec("P")
R = TypeVar("R")

SIGNALS = (signal.SIGINT, signal.SIGTERM)
INTERRUPTED = tuple(128 + s for s in SIGNALS)  # their exit statuses

_received: int | None = None  # the signal taken since the handler went in


class Interrupted(KeyboardInterrupt):
    """The user's interrupt (SIGINT) or a request to stop (SIGTERM)."""

    def __init__(self, signum: int = signal.SIGINT) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)

    @property
    def exit_code(self) -> int:
        """The shell's convention: 128 + the signal's number."""
        return 128 + self.signum


def exit_code(err: BaseException) -> int:
    """The exit status for an interrupt (130 when it is not ours)."""
    return getattr(err, "exit_code", 128 + signal.SIGINT)


# a signal again within this many seconds of the one being handled is the
# same request (a second Ctrl-C, a wrapper such as timeout passing it on):
# ignored, so that the first one's unwinding ends in its one line; later
# ones raise again (a library may have swallowed the first)
REPEAT_WINDOW = 1.0
_taken_at = -math.inf


def _handler(signum: int, frame) -> None:
    global _received, _taken_at
    now = time.monotonic()
    if _received is not None and now - _taken_at < REPEAT_WINDOW:
        return
    _received, _taken_at = signum, now
    raise Interrupted(signum)


def pending() -> int | None:
    """The signal received since the handler was installed, if any."""
    return _received


def check() -> None:
    """Raise ``Interrupted`` if a signal was received (and swallowed)."""
    if _received is not None:
        raise Interrupted(_received)


def _caused_by_interrupt(err: BaseException) -> bool:
    """Whether a KeyboardInterrupt is in ``err``'s chain of causes (a C
    extension's SystemError "returned a result with an exception set")."""
    seen = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, KeyboardInterrupt):
            return True
        seen.add(id(err))
        err = err.__cause__ or err.__context__
    return False


def reraise(err: BaseException) -> None:
    """Raise ``Interrupted`` instead of ``err`` when ``err`` is an
    interrupt that a library turned into its own error; else return."""
    if isinstance(err, KeyboardInterrupt):
        raise err
    check()
    if "KeyboardInterrupt" in str(err) or _caused_by_interrupt(err):
        raise Interrupted(signal.SIGINT) from None


@contextlib.contextmanager
def _installed(signums: tuple[int, ...], own: bool) -> Iterator[None]:
    """The handler for ``signums`` inside the block, then the previous
    ones again; ``own``: replace a handler other than Python's default
    (an entry point's), else leave it to its owner."""
    global _received
    if threading.current_thread() is not threading.main_thread():
        yield  # only the main thread takes signals
        return
    saved = {}
    for signum in signums:
        current = signal.getsignal(signum)
        if current is _handler or current == signal.SIG_IGN:
            continue  # nested, or ignored on purpose
        if not own and current is not signal.default_int_handler:
            continue  # a handler of the user's own
        saved[signum] = signal.signal(signum, _handler)
    outermost = bool(saved) and not any(
        signal.getsignal(s) is _handler for s in SIGNALS
        if s not in saved)
    if outermost:
        _received = None
    try:
        yield
    except Exception as err:  # an error raised on a signal's way out
        reraise(err)
        raise
    finally:
        for signum, previous in saved.items():
            signal.signal(signum, previous)
        if outermost:
            _received = None


def handled() -> contextlib.AbstractContextManager:
    """SIGINT and SIGTERM raise ``Interrupted`` inside the block (a
    command-line entry point's whole run)."""
    return _installed(SIGNALS, own=True)


def guarded() -> contextlib.AbstractContextManager:
    """SIGINT recorded as well as raised inside the block, where Python's
    default handler is in place (a run called from Python)."""
    return _installed((signal.SIGINT,), own=False)


def guard(function: Callable[P, R]) -> Callable[P, R]:
    """``function`` run ``guarded()``, its result returned only when no
    signal was swallowed on the way."""

    @functools.wraps(function)
    def guarded_call(*args: P.args, **kwargs: P.kwargs) -> R:
        with guarded():
            result = function(*args, **kwargs)
            check()
            return result

    return guarded_call


def entry_point(prog: str) -> Callable[[Callable[P, int]],
                                      Callable[P, int]]:
    """A command's ``main`` run ``handled()``: an interrupt its own
    handlers do not report is one line on stderr and the exit status
    128 + the signal's number, never a traceback."""

    def decorate(main: Callable[P, int]) -> Callable[P, int]:
        @functools.wraps(main)
        def handled_main(*args: P.args, **kwargs: P.kwargs) -> int:
            with handled():
                try:
                    code = main(*args, **kwargs)
                except KeyboardInterrupt as err:
                    print(f"{prog}: interrupted", file=sys.stderr,
                          flush=True)
                    code = exit_code(err)
            if code in INTERRUPTED and \
                    threading.current_thread() is threading.main_thread():
                # the command is over and exits: a second Ctrl-C (or a
                # signal a wrapper passes on) must not raise in the
                # interpreter's shutdown (a pool's threads joined there)
                for signum in SIGNALS:
                    signal.signal(signum, signal.SIG_IGN)
            return code

        return handled_main

    return decorate


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back for the block (a few renames that
    publish a folder as a whole); a signal received meanwhile is handled
    as it would have been when the block ends. (The handlers are swapped,
    not the signal mask: a signal sent to the process reaches whichever
    thread does not block it, and its handler runs in the main thread
    all the same.)"""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    held: list[int] = []
    saved = {signum: signal.signal(signum, lambda n, f: held.append(n))
             for signum in SIGNALS
             if signal.getsignal(signum) != signal.SIG_IGN}
    try:
        yield
    finally:
        for signum, previous in saved.items():
            signal.signal(signum, previous)
        for signum in dict.fromkeys(held):
            previous = saved[signum]
            if callable(previous):
                previous(signum, None)
            else:  # the default action (SIGTERM ends the process)
                signal.raise_signal(signum)
