"""Ctrl-C is never swallowed, wherever it lands: a run on each backend
(CasADi's CVODES, whose right-hand side checks for signals itself; the
native library; Drake's Simulator on the Python systems) is sent SIGINT
at seeded random times, from the diagram's build to the last step, and
each signal that arrives before the run returns must surface as
KeyboardInterrupt (drake_flex.base.interrupts), never as a diverged or
finished run, nor as a library's error; likewise on a digital law's
compiled sampled-data loop."""

import os
from pathlib import Path
import random
import signal
import threading
import time
import traceback

import pytest

from drake_flex.base import interrupts
from drake_flex.run import run
from drake_flex.scenario import load_scenario

SEED = 20261223
LANDINGS = 20  # per backend: 60 in all
# long enough that most signals arrive while the run is still going
SCENARIOS = {
    "casadi": "plant: flex2\ncontroller: dynamic\nduration: 300\n"
              "log_period: 0.01\nfast_path_backend: casadi\n",
    "native": "plant: flex2\ncontroller: dynamic\nduration: 200\n"
              "log_period: 0.01\nfast_path_backend: native\n"
              "fast_path_integrator: dopri5\n",
    "python": "plant: flex1\ncontroller: dynamic\nduration: 30\n"
              "fast_path: false\n",
}


def _signal_during_run(text: str, delay: float) -> tuple[bool, str]:
    """(whether SIGINT was sent before the run returned, the outcome)."""
    lock = threading.Lock()
    state = {"active": True, "sent": False}

    def fire() -> None:
        with lock:
            if state["active"]:
                state["sent"] = True
                os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(delay, fire)
    try:
        timer.start()
        result = run(load_scenario(data=text))
        with lock:
            state["active"] = False
        outcome = f"returned: diverged={result.diverged} " \
                  f"{result.metrics.get('reason')}"
    except KeyboardInterrupt:
        outcome = "interrupted"
    except Exception as err:  # a failure the interrupt caused
        where = traceback.extract_tb(err.__traceback__)[-3:]
        outcome = f"{type(err).__name__}: {err} at " + "; ".join(
            f"{Path(f.filename).name}:{f.lineno}" for f in where)
    finally:
        with lock:
            state["active"] = False
        timer.join()
    return state["sent"], outcome


@pytest.mark.parametrize("backend", sorted(SCENARIOS))
def test_ctrl_c_always_wins(backend):
    # Python's own handler, as in a user's script (run() guards it); a
    # test runner's worker may have been started with SIGINT ignored
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        rng = random.Random(f"{SEED}-{backend}")
        text = SCENARIOS[backend]
        _signal_during_run(text, 0.0)  # the first build, interrupted too
        landed, swallowed = 0, []
        for _ in range(LANDINGS):
            delay = rng.uniform(0.0, 0.3)
            sent, outcome = _signal_during_run(text, delay)
            if sent:
                landed += 1
                if outcome != "interrupted":
                    swallowed.append((round(delay, 3), outcome))
        assert not swallowed, swallowed
        assert landed >= LANDINGS - 2, landed  # nearly every one landed
        assert interrupts.pending() is None  # nothing left over
    finally:
        signal.signal(signal.SIGINT, previous)


# a digital law (the compiled sampled-data loop): its discrete updates in
# mapped chunks of samples, the rule's design and the trace before them
HYBRID = ("plant: flex1\ncontroller: dynamic\nduration: {duration}\n"
          "log_period: 0.01\ncontrol: {{sample_period: 0.001}}\n"
          "fast_path_backend: native\n")


def test_ctrl_c_always_wins_on_a_digital_law():
    """As above, on the compiled sampled-data loop: its first build
    interrupted, then (its library built by short runs) signals at
    random times up to three times the set-up a warm run takes before it
    integrates, so that most land among the chunks of samples."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        rng = random.Random(f"{SEED}-hybrid")
        text = HYBRID.format(duration=2000.0)
        _signal_during_run(text, 0.0)
        for _ in range(2):  # the second: a warm run's set-up alone
            start = time.perf_counter()
            short = run(load_scenario(data=HYBRID.format(duration=0.01)))
            setup = time.perf_counter() - start
        assert short.metrics["backend"] in ("native", "casadi")
        landed, late, swallowed = 0, 0, []
        for _ in range(LANDINGS // 2):
            delay = rng.uniform(0.0, 3.0 * setup)
            sent, outcome = _signal_during_run(text, delay)
            if sent:
                landed += 1
                late += delay > 1.2 * setup
                if outcome != "interrupted":
                    swallowed.append((round(delay, 3), outcome))
        assert not swallowed, swallowed
        assert landed >= LANDINGS // 2 - 1, landed
        assert late >= 3, (late, setup)  # among the chunks, not the set-up
        assert interrupts.pending() is None
    finally:
        signal.signal(signal.SIGINT, previous)


def test_an_interrupt_a_library_reported_as_its_error_is_raised_again():
    with pytest.raises(interrupts.Interrupted) as caught:
        interrupts.reraise(RuntimeError("rhs failed: KeyboardInterrupt"))
    assert caught.value.exit_code == 130
    assert interrupts.reraise(RuntimeError("CVODES: CV_CONV_FAIL")) is None


def test_an_error_raised_on_a_signals_way_out_is_the_interrupt():
    """A C extension that takes the signal inside a conversion reports a
    SystemError ("returned a result with an exception set", CasADi's
    DM.__array__ among them): the guarded block raises the interrupt."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    message = "<function DM.__array__> returned a result with an exception set"
    try:
        with pytest.raises(interrupts.Interrupted):
            with interrupts.guarded():
                try:
                    os.kill(os.getpid(), signal.SIGINT)
                    for _ in range(1000):
                        pass
                except KeyboardInterrupt as err:
                    raise SystemError(message) from err
    finally:
        signal.signal(signal.SIGINT, previous)
    wrapped = SystemError(message)
    wrapped.__context__ = KeyboardInterrupt()
    with pytest.raises(interrupts.Interrupted):
        interrupts.reraise(wrapped)
    assert interrupts.reraise(SystemError("a library's own fault")) is None


def test_a_signal_waits_for_a_deferred_block_and_is_not_lost():
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    done = []
    try:
        with pytest.raises(KeyboardInterrupt):
            with interrupts.handled():
                with interrupts.deferred():
                    os.kill(os.getpid(), signal.SIGINT)
                    done.append("the block ran to its end")
                pytest.fail("the held signal was lost")
    finally:
        signal.signal(signal.SIGINT, previous)
    assert done == ["the block ran to its end"]


def test_sigterm_is_an_interrupt_with_its_own_exit_code():
    previous = signal.getsignal(signal.SIGTERM)
    try:
        with pytest.raises(interrupts.Interrupted) as caught:
            with interrupts.handled():
                os.kill(os.getpid(), signal.SIGTERM)
                for _ in range(1000):
                    pass
        assert caught.value.exit_code == 143
    finally:
        assert signal.getsignal(signal.SIGTERM) is previous  # restored


def test_a_signal_ignored_on_purpose_stays_ignored():
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with interrupts.handled():
            assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
        with interrupts.guarded():
            assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)
