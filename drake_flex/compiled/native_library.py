"""A built native library (drake_flex.compiled.native) with numpy arguments: its
C entry points through ctypes, every array checked for size and type
before a call (a wrong buffer is a ValueError, never a write out of
bounds), and unchecked fast entries for callers whose arrays are fixed."""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

_D = ctypes.POINTER(ctypes.c_double)
_SIGNATURES = {
    "df_sizes": (ctypes.c_long, [ctypes.c_long]),
    "df_rhs": (None, [ctypes.c_double, _D, _D, _D]),
    "df_rhs_at": (None, [ctypes.c_long, _D, _D, _D, _D]),
    "df_signals": (None, [ctypes.c_long, _D, _D, _D, _D]),
    "df_first_violation": (ctypes.c_long, [_D, _D]),
    "df_advance": (ctypes.c_int, [ctypes.c_double, _D, _D, _D, _D, _D,
                                  ctypes.c_long, _D, _D, _D]),
}


def _ptr(array: np.ndarray, name: str, size: int | None = None,
         writable: bool = False):
    """The data pointer of a C-contiguous float64 array of ``size``
    values (None: any), checked first: a wrong buffer is a ValueError,
    never a write out of bounds."""
    if not isinstance(array, np.ndarray) or array.dtype != np.float64 or \
            not array.flags.c_contiguous or \
            (size is not None and array.size != size):
        count = "C-contiguous" if size is None else size
        raise ValueError(f"{name}: expected {count} float64 values")
    if writable and not array.flags.writeable:
        raise ValueError(f"{name}: the array is read-only")
    return array.ctypes.data_as(_D)


class Library:
    """A built loop: its C functions with numpy arguments (module doc)."""

    def __init__(self, path: Path) -> None:
        self._lib = lib = ctypes.CDLL(str(path))
        for name, (restype, argtypes) in _SIGNATURES.items():
            fn = getattr(lib, name)
            fn.restype, fn.argtypes = restype, argtypes
        self.n, self.m, self.n_p, self.w_size = (lib.df_sizes(i)
                                                 for i in range(4))
        self._rhs = lib.df_rhs

    def rhs(self, t: float, x: np.ndarray, p: np.ndarray,
            out: np.ndarray) -> None:
        self._rhs(t, _ptr(x, "x", self.n), _ptr(p, "p", self.n_p),
                  _ptr(out, "out", self.n, True))

    def fast_rhs(self, p: np.ndarray):
        """f(t, x, out) for a caller whose arrays are known to be right
        (n C-contiguous float64 values each, ``out`` writable): Drake's
        state and derivative views, once per evaluation. It passes raw
        addresses, about 4x cheaper than ``rhs``'s checked call."""
        raw = type(self._rhs)(("df_rhs", self._lib))  # unchecked entry
        raw.restype = None
        raw.argtypes = [ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p,
                        ctypes.c_void_p]
        address = _ptr(p, "p", self.n_p) and p.ctypes.data
        # p stays alive with the function (its address is used)
        return lambda t, x, out, _p=p: raw(t, x.ctypes.data, address,
                                           out.ctypes.data)

    def fast_advance(self, p, opts, limits, grid, samples, stats):
        """advance(t_to, w, x_to) -> status with the other arrays fixed
        (checked here once, kept alive by the function): one call per
        Drake update, by raw addresses like ``fast_rhs``."""
        raw = type(self._rhs)(("df_advance", self._lib))
        raw.restype = ctypes.c_int
        raw.argtypes = [ctypes.c_double] + [ctypes.c_void_p] * 5 + [
            ctypes.c_long] + [ctypes.c_void_p] * 3
        k = grid.size
        fixed = [_ptr(p, "p", self.n_p), _ptr(opts, "opts", 5),
                 _ptr(limits, "limits", self.n), _ptr(grid, "grid")]
        _ptr(samples, "samples", k * self.n, True)
        _ptr(stats, "stats", 4, True)
        pa, oa, la, ga = (a.ctypes.data for a in (p, opts, limits, grid))
        sa, ta = samples.ctypes.data, stats.ctypes.data
        keep = (p, opts, limits, grid, samples, stats, fixed)
        w_size, n = self.w_size, self.n

        def advance(t_to: float, w: np.ndarray, x_to: np.ndarray,
                    _keep=keep) -> int:
            if w.size != w_size or x_to.size != n:
                raise ValueError(f"w, x_to: expected {w_size} and {n} "
                                 "float64 values")
            return raw(t_to, w.ctypes.data, pa, oa, la, ga, k, sa, ta,
                       x_to.ctypes.data)

        return advance

    def _batch(self, fn, width, times, states, p, out) -> None:
        k = times.size
        fn(k, _ptr(times, "times"), _ptr(states, "states", k * self.n),
           _ptr(p, "p", self.n_p), _ptr(out, "out", k * width, True))

    def rhs_at(self, times, states, p, out) -> None:
        self._batch(self._lib.df_rhs_at, self.n, times, states, p, out)

    def signals(self, times, states, p, out) -> None:
        """The signals at ``times`` (k) and ``states`` (k x n) into out
        (m x k: each entry's samples together)."""
        self._batch(self._lib.df_signals, self.m, times, states, p, out)

    def first_violation(self, x: np.ndarray, limits: np.ndarray) -> int:
        return self._lib.df_first_violation(_ptr(x, "x", self.n),
                                            _ptr(limits, "limits", self.n))

    def advance(self, t_to, w, p, opts, limits, grid, samples, stats,
                x_to) -> int:
        k = grid.size
        return self._lib.df_advance(
            t_to, _ptr(w, "w", self.w_size, True), _ptr(p, "p", self.n_p),
            _ptr(opts, "opts", 5), _ptr(limits, "limits", self.n),
            _ptr(grid, "grid"), k, _ptr(samples, "samples", k * self.n, True),
            _ptr(stats, "stats", 4, True), _ptr(x_to, "x_to", self.n, True))
