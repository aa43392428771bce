"""The C source of a native module (drake_flex.native): a %-format string
whose ``functions``, ``n``, ``m`` and ``n_p`` the builder fills in."""

TEMPLATE = r"""
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#define N_STATES %(n)d

/* The first state entry that is not finite or out of its limit, or -1
   (the divergence check: first_violation() and dopri5.c's steps). */
static long first_out(const double* x, const double* limits) {
  for (long i = 0; i < N_STATES; ++i)
    if (!isfinite(x[i]) || fabs(x[i]) > limits[i]) return i;
  return -1;
}

%(functions)s

/* Acquire count float64 buffers: objects[i] with sizes[i] values (-1: any
   number), writable where writable[i]; on failure none is held and a
   Python error is set. */
static int get_buffers(PyObject* const* objects, Py_buffer* views, int count,
                       const Py_ssize_t* sizes, const int* writable,
                       const char* const* names) {
  for (int i = 0; i < count; ++i) {
    int flags = PyBUF_C_CONTIGUOUS | (writable[i] ? PyBUF_WRITABLE : 0);
    int ok = PyObject_GetBuffer(objects[i], &views[i], flags) == 0;
    if (ok && (views[i].itemsize != sizeof(double) ||
               (sizes[i] >= 0 &&
                views[i].len != sizes[i] * (Py_ssize_t)sizeof(double)))) {
      PyErr_Format(PyExc_ValueError, "%%s: expected %%zd float64 values",
                   names[i], sizes[i]);
      PyBuffer_Release(&views[i]);
      ok = 0;
    }
    if (!ok) {
      while (i-- > 0) PyBuffer_Release(&views[i]);
      return -1;
    }
  }
  return 0;
}

static void release_buffers(Py_buffer* views, int count) {
  for (int i = 0; i < count; ++i) PyBuffer_Release(&views[i]);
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
  static const Py_ssize_t sizes[] = {%(n)d, %(np)d, %(n)d};
  static const int writable[] = {0, 0, 1};
  static const char* const names[] = {"x", "p", "out"};
  Py_buffer v[3];
  if (get_buffers(args + 1, v, 3, sizes, writable, names) != 0) return NULL;
  rhs(t, (const double*)v[0].buf, (const double*)v[1].buf,
      (double*)v[2].buf);
  release_buffers(v, 3);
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
  static const int writable[] = {0, 0, 0, 1};
  static const char* const names[] = {"times", "states", "p", "out"};
  Py_buffer v[4];
  Py_ssize_t any[] = {-1};
  if (get_buffers(args, v, 1, any, writable, names) != 0) return NULL;
  Py_ssize_t k = v[0].len / (Py_ssize_t)sizeof(double);
  Py_ssize_t sizes[] = {k * %(n)d, %(np)d, k * width};
  if (get_buffers(args + 1, v + 1, 3, sizes, writable + 1,
                  names + 1) != 0) {
    release_buffers(v, 1);
    return NULL;
  }
  const double* t = (const double*)v[0].buf;
  const double* xs = (const double*)v[1].buf;
  const double* pv = (const double*)v[2].buf;
  double* o = (double*)v[3].buf;
  for (Py_ssize_t i = 0; i < k; ++i)
    fn(t[i], xs + i * %(n)d, pv, o + i * width);
  release_buffers(v, 4);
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
  static const Py_ssize_t sizes[] = {%(n)d, %(n)d};
  static const int writable[] = {0, 0};
  static const char* const names[] = {"x", "limits"};
  Py_buffer v[2];
  if (get_buffers(args, v, 2, sizes, writable, names) != 0) return NULL;
  long found = first_out((const double*)v[0].buf,
                         (const double*)v[1].buf);
  release_buffers(v, 2);
  return PyLong_FromLong(found);
}

static PyObject* py_advance(PyObject* self, PyObject* const* args,
                            Py_ssize_t nargs) {
  (void)self;
  if (nargs != 9) {
    PyErr_SetString(PyExc_TypeError, "advance(t_to, w, p, opts, limits, "
                    "grid, samples, stats, x_to)");
    return NULL;
  }
  double t_to = PyFloat_AsDouble(args[0]);
  if (t_to == -1.0 && PyErr_Occurred()) return NULL;
  static const int writable[] = {1, 0, 0, 0, 0, 1, 1, 1};
  static const char* const names[] = {"w", "p", "opts", "limits", "grid",
                                      "samples", "stats", "x_to"};
  Py_buffer v[8];
  Py_ssize_t first[] = {W_SIZE, %(np)d, 5, %(n)d, -1};
  if (get_buffers(args + 1, v, 5, first, writable, names) != 0) return NULL;
  Py_ssize_t k = v[4].len / (Py_ssize_t)sizeof(double);
  Py_ssize_t rest[] = {k * %(n)d, 4, %(n)d};
  if (get_buffers(args + 6, v + 5, 3, rest, writable + 5,
                  names + 5) != 0) {
    release_buffers(v, 5);
    return NULL;
  }
  int status = advance(t_to, (double*)v[0].buf, (const double*)v[1].buf,
                       (const double*)v[2].buf, (const double*)v[3].buf,
                       (const double*)v[4].buf, (long)k, (double*)v[5].buf,
                       (double*)v[6].buf, (double*)v[7].buf);
  release_buffers(v, 8);
  return PyLong_FromLong(status);
}

static PyMethodDef methods[] = {
  {"advance", (PyCFunction)(void (*)(void))py_advance, METH_FASTCALL,
   "advance(t_to, w, p, opts, limits, grid, samples, stats, x_to) -> "
   "status: Dormand-Prince 5(4) from w's time to t_to (dopri5.c)"},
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
      PyModule_AddIntConstant(m, "n_p", %(np)d) < 0 ||
      PyModule_AddIntConstant(m, "w_size", W_SIZE) < 0) {
    Py_DECREF(m);
    return NULL;
  }
  return m;
}
"""
