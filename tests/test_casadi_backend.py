"""The casadi backend's functions kept per loop structure
(drake_flex.compiled.backends.casadi): loops that differ only in their numbers
share one set, read their numbers from its parameter vector, and a run
on kept functions is the run on freshly built ones, bit for bit."""

import numpy as np

import drake_flex.compiled.backends.casadi as casadi_backend
from drake_flex.run import run
from drake_flex.scenario import Scenario


def _run(payload: float):
    s = Scenario.for_plant("flex1", "pd")
    s.duration = 0.3
    s.fast_path_backend = "casadi"
    s.flex1.beam.payload_mass = payload
    result = run(s)
    assert result.metrics["backend"] == "casadi"
    return result.signals["state"][1]


def test_loops_that_differ_in_numbers_share_their_functions():
    casadi_backend._COMPILED.clear()
    light = _run(0.2)
    assert len(casadi_backend._COMPILED) == 1
    heavy = _run(0.5)  # the payload is data: the same structure
    assert len(casadi_backend._COMPILED) == 1
    assert np.max(np.abs(heavy - light)) > 1e-3  # read from p, not kept
    casadi_backend._COMPILED.clear()
    fresh = _run(0.5)
    np.testing.assert_array_equal(fresh, heavy)


def test_runs_in_threads_keep_their_own_buffers():
    """Loops of one structure traced and run in threads at once give each
    its own serial run: they share the functions, not the arrays, and
    each thread traces its own diagram (drake_flex.base.linalg.sharing)."""
    from concurrent.futures import ThreadPoolExecutor

    payloads = [0.2, 0.5] * 6
    serial = {m: _run(m) for m in (0.2, 0.5)}
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(_run, payloads))
    for payload, states in zip(payloads, threaded, strict=True):
        np.testing.assert_array_equal(states, serial[payload])
