"""The C source of a native library (drake_flex.compiled.native): a %-format
string whose ``functions``, ``n``, ``m`` and ``np`` the builder fills in.
Plain C with no Python headers; drake_flex.compiled.native loads it with
ctypes."""

TEMPLATE = r"""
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

long df_sizes(long i) {
  const long sizes[4] = {%(n)d, %(m)d, %(np)d, W_SIZE};
  return i >= 0 && i < 4 ? sizes[i] : -1;
}

void df_rhs(double t, const double* x, const double* p, double* out) {
  rhs(t, x, p, out);
}

void df_rhs_at(long k, const double* t, const double* xs, const double* p,
               double* out) {
  for (long i = 0; i < k; ++i)
    rhs(t[i], xs + i * %(n)d, p, out + i * %(n)d);
}

void df_signals(long k, const double* t, const double* xs, const double* p,
                double* out) {
  /* out[m][k]: each signal entry's samples together */
  double row[%(m)d + 1];
  for (long i = 0; i < k; ++i) {
    signals(t[i], xs + i * %(n)d, p, row);
    for (long j = 0; j < %(m)d; ++j)
      out[j * k + i] = row[j];
  }
}

long df_first_violation(const double* x, const double* limits) {
  return first_out(x, limits);
}

int df_advance(double t_to, double* w, const double* p, const double* opts,
               const double* limits, const double* grid, long n_grid,
               double* samples, double* stats, double* x_to) {
  return advance(t_to, w, p, opts, limits, grid, n_grid, samples, stats,
                 x_to);
}
"""
