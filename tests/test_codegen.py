"""Generated C (drake_flex.compiled.codegen, drake_flex.compiled.native) against
Drake's own evaluation of the same expressions, and the native module's cache
and failure modes."""

import numpy as np
from pydrake.symbolic import (
    Expression,
    Variable,
    atan2,
    cos,
    exp,
    if_then_else,
    log,
    logical_and,
    sin,
    sqrt,
    tanh,
)
from pydrake.symbolic import abs as sym_abs
from pydrake.symbolic import max as sym_max
from pydrake.symbolic import min as sym_min
from pydrake.symbolic import pow as sym_pow
import pytest

from drake_flex.compiled import codegen, native, native_library
from drake_flex.compiled.backends.steps import StepLog, hermite

x, y, z, t = Variable("x"), Variable("y"), Variable("z"), Variable("t")


def _expressions() -> list[Expression]:
    s = sin(x) * cos(y)
    return [
        3 * x + 2 * y - z + 1.5,
        x * y * z ** 2 / (1 + y ** 2),
        sym_pow(x, 3) - sym_pow(y, -2) + sym_pow(sym_abs(z) + 0.1, 0.5),
        sym_pow(sym_abs(x) + 1, y),  # a non-integer, variable exponent
        s + s * s + sqrt(s ** 2 + 1),  # a repeated subexpression
        atan2(y, x) + tanh(z) + exp(-x ** 2) + log(1 + y ** 2),
        sym_min(x, y) + sym_max(y, z) + sym_abs(x - z),
        if_then_else(x < y, x * t, y - t),
        if_then_else(logical_and(x >= 0.1, y > z), Expression(1.0),
                     Expression(-2.0)),
        Expression(4.25) + 0 * x,
        t ** 2 - 3 * t,
    ]


def _build(outputs):
    """(module, p): signals are ``outputs`` of (t, [x, y, z]), rhs is
    (x y, t, -z)."""
    source, p = codegen.c_source(t, [x, y, z], [], {
        "rhs": [x * y, t, -z], "signals": outputs})
    return native.build(source, 3, len(outputs), len(p)), np.array(p)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DRAKE_FLEX_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_generated_c_equals_drake_evaluation(cache):
    exprs = _expressions()
    module, p = _build(exprs)
    rng = np.random.default_rng(5)
    for _ in range(50):
        values = rng.uniform(-2.0, 2.0, 3)
        time = float(rng.uniform(0.0, 3.0))
        env = {x: values[0], y: values[1], z: values[2], t: time}
        expected = np.array([e.Evaluate(env) for e in exprs])
        out = np.empty((len(exprs), 1))
        module.signals(np.array([time]), values[None, :], p, out)
        np.testing.assert_allclose(out[:, 0], expected, rtol=1e-13,
                                   atol=1e-13)
        xdot = np.empty(3)
        module.rhs(time, values, p, xdot)
        np.testing.assert_array_equal(
            xdot, [values[0] * values[1], time, -values[2]])


def test_shared_stages_are_computed_before_the_outputs(cache):
    w = Variable("w")
    stages = [([w], [x * y + 1])]
    source, p = codegen.c_source(t, [x, y], stages, {
        "rhs": [w * w, w + t], "signals": [Expression(w)]})
    module = native.build(source, 2, 1, len(p))
    p = np.array(p)
    out = np.empty(2)
    module.rhs(0.5, np.array([2.0, 3.0]), p, out)
    np.testing.assert_array_equal(out, [49.0, 7.5])
    times, states = np.array([0.0, 1.0]), np.array([[1.0, 1.0], [2.0, 5.0]])
    signals = np.empty((1, 2))
    module.signals(times, states, p, signals)
    np.testing.assert_array_equal(signals[0], [2.0, 11.0])
    assert module.first_violation(np.array([1.0, -3.0]),
                                  np.array([2.0, 2.0])) == 1
    assert module.first_violation(np.array([np.nan, 0.0]),
                                  np.array([2.0, 2.0])) == 0
    assert module.first_violation(np.array([1.0, 1.0]),
                                  np.array([2.0, 2.0])) == -1
    with pytest.raises(ValueError, match="expected 2 float64"):
        module.rhs(0.0, np.zeros(3), p, out)
    read_only = np.zeros(2)
    read_only.setflags(write=False)
    with pytest.raises((BufferError, ValueError)):
        module.rhs(0.0, np.zeros(2), p, read_only)


def test_loops_differing_only_in_numbers_share_one_source(cache):
    loops = [(0.3 * x + 9.81 * sin(y), -x / 0.7),
             (0.45 * x + 1.62 * sin(y), -x / 0.2)]
    sources = [codegen.c_source(t, [x, y], [], {"rhs": list(f),
                                                "signals": []})
               for f in loops]
    assert sources[0][0] == sources[1][0]  # the structure
    assert sources[0][1] != sources[1][1]  # the numbers
    module = native.build(sources[0][0], 2, 0, len(sources[0][1]))
    out = np.empty(2)
    for f, (_, p) in zip(loops, sources, strict=True):
        module.rhs(0.0, np.array([1.0, 2.0]), np.array(p), out)
        expected = [e.Evaluate({x: 1.0, y: 2.0}) for e in f]
        np.testing.assert_allclose(out, expected, rtol=1e-14)
    # small integers are structure: a different one is another source
    assert codegen.c_source(t, [x], [], {"rhs": [2 * x]})[0] != \
        codegen.c_source(t, [x], [], {"rhs": [3 * x]})[0]


def test_a_built_module_is_loaded_from_the_cache(cache, monkeypatch):
    exprs = [x + 2 * y + 3 * z + 0.125]  # a source no other test builds
    _build(exprs)
    (library,) = cache.glob(f"drake_flex_loop_*{native.SUFFIX}")
    stamp = library.stat().st_mtime_ns
    del native.LOADED[library.name.split(".")[0]]

    def no_compiler(*args):
        raise AssertionError("compiled again")

    monkeypatch.setattr(native, "_compile", no_compiler)
    module, p = _build(exprs)
    out = np.empty((1, 1))
    module.signals(np.zeros(1), np.ones((1, 3)), p, out)
    assert out[0, 0] == 6.125
    assert library.stat().st_mtime_ns == stamp


def test_no_compiler_is_a_compile_error(cache, monkeypatch):
    monkeypatch.setenv("CC", "")
    monkeypatch.setattr(native.shutil, "which", lambda name: None)
    with pytest.raises(native.CompileError, match="no C compiler"):
        _build([x * 7.0 + y * 0.375 - z])


def test_hermite_interpolation_is_exact_for_cubics():
    # x(t) = t^3 - 2 t, x' = 3 t^2 - 2: cubic Hermite reproduces it
    knots = np.array([0.0, 0.3, 0.3, 1.1, 2.0])  # a repeated step end
    states = (knots ** 3 - 2 * knots)[:, None]

    def slopes(times, _states):
        return (3 * times ** 2 - 2)[:, None]

    times = np.linspace(0.0, 2.0, 41)
    out = hermite(knots, states, slopes, times)
    np.testing.assert_allclose(out[:, 0], times ** 3 - 2 * times,
                               atol=1e-13)


def test_a_damaged_library_is_rebuilt_not_loaded(cache):
    """A file in the cache that is not the library this build recorded
    (here: text) is never loaded: it is rebuilt, and its record matches."""
    exprs = [x * 0.8125 - y]  # a source no other test builds
    source, p = codegen.c_source(t, [x, y, z], [], {
        "rhs": [x, y, z], "signals": exprs})
    native.module_folder()  # the private cache folder
    module_name = native.module_name(source, 3, 1, len(p))
    library = cache / f"{module_name}{native.SUFFIX}"
    library.write_text("not a library")
    module = native.build(source, 3, 1, len(p))
    out = np.empty((1, 1))
    module.signals(np.zeros(1), np.array([[1.0, 0.5, 0.0]]), np.array(p),
                   out)
    assert out[0, 0] == 0.3125
    assert native._intact(library)


def test_a_library_that_cannot_be_loaded_is_a_compile_error(cache,
                                                            monkeypatch):
    exprs = [x * z - y * y * z]  # a structure no other test builds
    source, p = codegen.c_source(t, [x, y, z], [], {
        "rhs": [x, y, z], "signals": exprs})

    def refuse(*args, **kwargs):
        raise OSError("cannot map the library (noexec?)")

    monkeypatch.setattr(native_library.ctypes, "CDLL", refuse)
    with pytest.raises(native.CompileError, match="cannot load"):
        native.build(source, 3, 1, len(p))


def test_the_step_log_keeps_every_step_across_blocks():
    log = StepLog(2, block=3)
    assert log.arrays()[0].size == 0
    for k in range(8):
        log.add(0.1 * k, np.array([k, -k], float))
    t, x = log.arrays()
    np.testing.assert_allclose(t, 0.1 * np.arange(8))
    np.testing.assert_array_equal(x[:, 0], np.arange(8))
    np.testing.assert_array_equal(x[:, 1], -np.arange(8))
