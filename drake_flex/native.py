"""Compile generated C into a CPython extension, cached on disk.

The fast path's native backend (drake_flex.fastpath) writes the closed
loop's derivatives and signals as C (drake_flex.codegen); this module
wraps them in a small extension module (sizes ``n``, ``m``, ``n_p``)
and builds it with the machine's C
compiler, once per distinct source: the shared library is kept under the
cache folder by the source's hash, so the next run of the same loop only
loads it. The module has::

    rhs(t, x, p, out)                    out = f(t, x; p)       (one state)
    rhs_at(times, states, p, out)        out[k] = f(t_k, x_k; p)  (k samples)
    signals(times, states, p, out)       out[k] = s(t_k, x_k; p)
    first_violation(x, limits) -> int    first i with x_i not finite or
                                         |x_i| > limits_i, else -1

p is the parameter vector drake_flex.codegen returned with the source
(loops that differ only in their numbers share a module). Arguments are
float64 buffers (numpy arrays, Drake's state views). The
cache folder is ``$DRAKE_FLEX_CACHE``, else ``$XDG_CACHE_HOME/drake_flex``,
else ``~/.cache/drake_flex``. ``CompileError`` (a RuntimeError) says why
a module could not be built: no compiler, no Python headers, a compiler
error.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
from pathlib import Path
import shutil
import subprocess
import sys
import sysconfig
import tempfile


class CompileError(RuntimeError):
    """The native module could not be built here."""


_TEMPLATE = r"""
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

%(functions)s

static int get_buffer(PyObject* obj, Py_buffer* view, int writable,
                      Py_ssize_t size, const char* what) {
  int flags = PyBUF_C_CONTIGUOUS | (writable ? PyBUF_WRITABLE : 0);
  if (PyObject_GetBuffer(obj, view, flags) != 0) return -1;
  if (view->len != size * (Py_ssize_t)sizeof(double) ||
      view->itemsize != sizeof(double)) {
    PyErr_Format(PyExc_ValueError, "%%s: expected %%zd float64 values",
                 what, size);
    PyBuffer_Release(view);
    return -1;
  }
  return 0;
}

static PyObject* py_rhs(PyObject* self, PyObject* const* args,
                        Py_ssize_t nargs) {
  (void)self;
  if (nargs != 4) {
    PyErr_SetString(PyExc_TypeError, "rhs(t, x, p, out)");
    return NULL;
  }
  double t = PyFloat_AsDouble(args[0]);
  if (t == -1.0 && PyErr_Occurred()) return NULL;
  Py_buffer x, p, out;
  if (get_buffer(args[1], &x, 0, %(n)d, "x") != 0) return NULL;
  if (get_buffer(args[2], &p, 0, %(np)d, "p") != 0) {
    PyBuffer_Release(&x);
    return NULL;
  }
  if (get_buffer(args[3], &out, 1, %(n)d, "out") != 0) {
    PyBuffer_Release(&x);
    PyBuffer_Release(&p);
    return NULL;
  }
  rhs(t, (const double*)x.buf, (const double*)p.buf, (double*)out.buf);
  PyBuffer_Release(&x);
  PyBuffer_Release(&p);
  PyBuffer_Release(&out);
  Py_RETURN_NONE;
}

static PyObject* batch(PyObject* const* args, Py_ssize_t nargs,
                       void (*fn)(double, const double*, const double*,
                                  double*),
                       Py_ssize_t width) {
  if (nargs != 4) {
    PyErr_SetString(PyExc_TypeError, "(times, states, p, out)");
    return NULL;
  }
  Py_buffer times, states, p, out;
  if (PyObject_GetBuffer(args[0], &times, PyBUF_C_CONTIGUOUS) != 0)
    return NULL;
  Py_ssize_t k = times.len / (Py_ssize_t)sizeof(double);
  if (get_buffer(args[1], &states, 0, k * %(n)d, "states") != 0) {
    PyBuffer_Release(&times);
    return NULL;
  }
  if (get_buffer(args[2], &p, 0, %(np)d, "p") != 0) {
    PyBuffer_Release(&times);
    PyBuffer_Release(&states);
    return NULL;
  }
  if (get_buffer(args[3], &out, 1, k * width, "out") != 0) {
    PyBuffer_Release(&times);
    PyBuffer_Release(&states);
    PyBuffer_Release(&p);
    return NULL;
  }
  const double* t = (const double*)times.buf;
  const double* xs = (const double*)states.buf;
  const double* pv = (const double*)p.buf;
  double* o = (double*)out.buf;
  for (Py_ssize_t i = 0; i < k; ++i)
    fn(t[i], xs + i * %(n)d, pv, o + i * width);
  PyBuffer_Release(&times);
  PyBuffer_Release(&states);
  PyBuffer_Release(&p);
  PyBuffer_Release(&out);
  Py_RETURN_NONE;
}

static PyObject* py_signals(PyObject* self, PyObject* const* args,
                            Py_ssize_t nargs) {
  (void)self;
  return batch(args, nargs, signals, %(m)d);
}

static PyObject* py_rhs_at(PyObject* self, PyObject* const* args,
                           Py_ssize_t nargs) {
  (void)self;
  return batch(args, nargs, rhs, %(n)d);
}

static PyObject* py_first_violation(PyObject* self, PyObject* const* args,
                                    Py_ssize_t nargs) {
  (void)self;
  if (nargs != 2) {
    PyErr_SetString(PyExc_TypeError, "first_violation(x, limits)");
    return NULL;
  }
  Py_buffer x, limits;
  if (get_buffer(args[0], &x, 0, %(n)d, "x") != 0) return NULL;
  if (get_buffer(args[1], &limits, 0, %(n)d, "limits") != 0) {
    PyBuffer_Release(&x);
    return NULL;
  }
  const double* v = (const double*)x.buf;
  const double* lim = (const double*)limits.buf;
  long found = -1;
  for (long i = 0; i < %(n)d; ++i) {
    if (!isfinite(v[i]) || fabs(v[i]) > lim[i]) {
      found = i;
      break;
    }
  }
  PyBuffer_Release(&x);
  PyBuffer_Release(&limits);
  return PyLong_FromLong(found);
}

static PyMethodDef methods[] = {
  {"rhs", (PyCFunction)(void (*)(void))py_rhs, METH_FASTCALL,
   "rhs(t, x, p, out): x' = f(t, x)"},
  {"signals", (PyCFunction)(void (*)(void))py_signals, METH_FASTCALL,
   "signals(times, states, p, out): the logged signals at each sample"},
  {"rhs_at", (PyCFunction)(void (*)(void))py_rhs_at, METH_FASTCALL,
   "rhs_at(times, states, p, out): f(t, x) at each sample"},
  {"first_violation", (PyCFunction)(void (*)(void))py_first_violation,
   METH_FASTCALL, "first state entry out of its limit, or -1"},
  {NULL, NULL, 0, NULL}
};

static struct PyModuleDef module = {
  PyModuleDef_HEAD_INIT, "%(name)s", NULL, -1, methods
};

PyMODINIT_FUNC PyInit_%(name)s(void) {
  PyObject* m = PyModule_Create(&module);
  if (m == NULL) return NULL;
  if (PyModule_AddIntConstant(m, "n", %(n)d) < 0 ||
      PyModule_AddIntConstant(m, "m", %(m)d) < 0 ||
      PyModule_AddIntConstant(m, "n_p", %(np)d) < 0) {
    Py_DECREF(m);
    return NULL;
  }
  return m;
}
"""


def cache_dir() -> Path:
    """Where compiled modules are kept (see the module doc)."""
    if os.environ.get("DRAKE_FLEX_CACHE"):
        return Path(os.environ["DRAKE_FLEX_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "drake_flex"


def compiler() -> str:
    """The C compiler: ``$CC``, else Python's own, else ``cc``; raises
    CompileError when none is on PATH."""
    for candidate in (os.environ.get("CC"),
                      (sysconfig.get_config_var("CC") or "").split(" ")[0],
                      "cc", "gcc"):
        if candidate and shutil.which(candidate):
            return candidate
    raise CompileError("no C compiler found (set CC, or install gcc)")


SUFFIX = importlib.machinery.EXTENSION_SUFFIXES[0]


def module_name(functions: str, n: int, m: int, n_p: int) -> str:
    """The module's (and its library's) name: a hash of everything the
    library depends on, this template and the functions, the sizes and
    the Python it is built for."""
    key = "\n".join([sys.version, _TEMPLATE, functions, f"{n} {m} {n_p}"])
    return "drake_flex_loop_" + hashlib.sha1(key.encode()).hexdigest()[:20]


def build(functions: str, n: int, m: int, n_p: int):
    """The extension module for ``functions`` (C defining ``rhs`` with n
    outputs and ``signals`` with m outputs, both reading n_p parameters),
    compiled or from the cache."""
    name = module_name(functions, n, m, n_p)
    if name in sys.modules:
        return sys.modules[name]
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=folder)
        probe.close()
    except OSError:
        folder = Path(tempfile.gettempdir()) / f"drake_flex_{os.getuid()}"
        folder.mkdir(parents=True, exist_ok=True)
    library = folder / f"{name}{SUFFIX}"
    if not library.exists():
        _compile(_TEMPLATE % {"functions": functions, "n": n, "m": m,
                              "np": n_p, "name": name}, library)
    try:
        spec = importlib.util.spec_from_file_location(name, library)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    except (ImportError, OSError) as err:  # e.g. a noexec cache folder
        raise CompileError(f"cannot load {library}: "
                           f"{str(err).splitlines()[0]}") from None
    sys.modules[name] = module
    return module


def _compile(source: str, library: Path) -> None:
    include = sysconfig.get_paths()["include"]
    if not (Path(include) / "Python.h").exists():
        raise CompileError(f"no Python headers in {include} (install "
                           "the Python development package)")
    cc = compiler()
    with tempfile.TemporaryDirectory(dir=library.parent) as tmp:
        c_file = Path(tmp) / "loop.c"
        c_file.write_text(source)
        out = Path(tmp) / library.name
        result = subprocess.run(
            [cc, "-O2", "-shared", "-fPIC", "-fno-math-errno",
             f"-I{include}", str(c_file), "-o", str(out), "-lm"],
            capture_output=True, text=True)
        if result.returncode != 0:
            first = (result.stderr.strip().splitlines() or ["?"])[0]
            raise CompileError(f"{cc} failed: {first}")
        os.replace(out, library)  # atomic: concurrent builders agree
