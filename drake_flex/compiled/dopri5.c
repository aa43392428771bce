/* Dormand-Prince 5(4) with error control: scipy's RK45, step for step.

   The same tableau, error estimate (RMS norm of the error over
   atol + rtol max(|y|, |y_new|)), step-size rule (safety 0.9, factors
   0.2 to 10, no growth right after a rejection), first-step choice
   (Hairer, Norsett and Wanner, Sec. II.4) and 4th-order dense output as
   scipy.integrate.RK45 (scipy 1.11-1.17), so that the two give the same
   steps on the same right-hand side (tests/test_dopri5.py checks it).

   Included by the native module after the generated functions; N_STATES
   is the state size, rhs(t, x, p, out) the right-hand side and
   first_out(x, limits) the divergence check. The
   integrator's whole state is one float64 vector w (the Drake system's
   second discrete state), laid out as below, so that a run can be
   stopped, copied and resumed like any Drake state. */

enum {
  W_T_OLD = 0,  /* start of the last step */
  W_T = 1,      /* where the integration is */
  W_H_ABS = 2,  /* the next step's size; 0 before the first step */
  W_Y_OLD = 3,
  W_Y = W_Y_OLD + N_STATES,
  W_F = W_Y + N_STATES,         /* f(t, y) */
  W_Q = W_F + N_STATES,         /* the last step's dense output, 4 x N */
  W_SIZE = W_Q + 4 * N_STATES
};

/* advance()'s outcome */
enum { DP_REACHED = 0, DP_LIMIT = 1, DP_TOO_SMALL = 2, DP_NOT_FINITE = 3,
       DP_BUDGET = 4 };

static const double DP_C[7] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9,
                               1.0, 1.0};
static const double DP_A[6][5] = {
  {0, 0, 0, 0, 0},
  {1.0 / 5, 0, 0, 0, 0},
  {3.0 / 40, 9.0 / 40, 0, 0, 0},
  {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0},
  {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0},
  {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176,
   -5103.0 / 18656}};
static const double DP_B[6] = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192,
                               -2187.0 / 6784, 11.0 / 84};
static const double DP_E[7] = {-71.0 / 57600, 0, 71.0 / 16695,
                               -71.0 / 1920, 17253.0 / 339200,
                               -22.0 / 525, 1.0 / 40};
static const double DP_P[7][4] = {
  {1, -8048581381.0 / 2820520608, 8663915743.0 / 2820520608,
   -12715105075.0 / 11282082432},
  {0, 0, 0, 0},
  {0, 131558114200.0 / 32700410799, -68118460800.0 / 10900136933,
   87487479700.0 / 32700410799},
  {0, -1754552775.0 / 470086768, 14199869525.0 / 1410260304,
   -10690763975.0 / 1880347072},
  {0, 127303824393.0 / 49829197408, -318862633887.0 / 49829197408,
   701980252875.0 / 199316789632},
  {0, -282668133.0 / 205662961, 2019193451.0 / 616988883,
   -1453857185.0 / 822651844},
  {0, 40617522.0 / 29380423, -110615467.0 / 29380423,
   69997945.0 / 29380423}};

static double rms(const double* v, const double* scale) {
  double s = 0.0;
  for (int i = 0; i < N_STATES; ++i) {
    double r = v[i] / scale[i];
    s += r * r;
  }
  return sqrt(s / N_STATES);
}

/* The state at time t within the last step (t_old <= t <= t). */
static void dense(const double* w, double t, double* out) {
  double h = w[W_T] - w[W_T_OLD];
  double x = h > 0.0 ? (t - w[W_T_OLD]) / h : 0.0;
  double p[4] = {x, x * x, x * x * x, x * x * x * x};
  for (int i = 0; i < N_STATES; ++i) {
    const double* q = w + W_Q + 4 * i;
    out[i] = w[W_Y_OLD + i] +
             h * (q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3] * p[3]);
  }
}

/* scipy's select_initial_step; f = f(t, y) is already in w. */
static double first_step(const double* w, const double* p, double t_bound,
                         double rtol, double atol, double max_step,
                         long* evals) {
  const double* y = w + W_Y;
  const double* f = w + W_F;
  double t = w[W_T], scale[N_STATES], y1[N_STATES], f1[N_STATES],
      df[N_STATES];
  double length = fabs(t_bound - t);
  if (length == 0.0) return 0.0;
  for (int i = 0; i < N_STATES; ++i) scale[i] = atol + fabs(y[i]) * rtol;
  double d0 = rms(y, scale), d1 = rms(f, scale);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  if (h0 > length) h0 = length;
  for (int i = 0; i < N_STATES; ++i) y1[i] = y[i] + h0 * f[i];
  rhs(t + h0, y1, p, f1);
  ++*evals;
  for (int i = 0; i < N_STATES; ++i) df[i] = f1[i] - f[i];
  double d2 = rms(df, scale) / h0;
  double h1 = (d1 <= 1e-15 && d2 <= 1e-15)
                  ? fmax(1e-6, h0 * 1e-3)
                  : pow(0.01 / fmax(d1, d2), 1.0 / 5);
  return fmin(fmin(100 * h0, h1), fmin(length, max_step));
}

/* Integrate w (see above) until its time reaches t_to; x_to = y(t_to).
   opts = [rtol, atol, max_step, t_bound, max_tries]: steps end exactly at
   t_bound (as scipy's do) and go freely past it; once the step attempts
   (accepted and rejected, counted over all calls) reach max_tries the
   integration stops with DP_BUDGET. Each grid time passed (grid[j]
   for j from stats[3] on, ascending) gets its state in samples[j] from
   the dense output. A step whose error is not finite is rejected (and
   shrunk 5x), as by scipy; when the step size falls below its minimum
   the integration stops with DP_TOO_SMALL, or DP_NOT_FINITE when the
   last try's error was not finite. Every accepted step's y is checked
   against limits
   (|y_i| <= limits_i, finite): a violation stops with DP_LIMIT there,
   with w at that step and no samples inside it. stats = [evaluations,
   steps, rejected steps, next grid index] is counted on. */
static int advance(double t_to, double* w, const double* p,
                   const double* opts, const double* limits,
                   const double* grid, long n_grid, double* samples,
                   double* stats, double* x_to) {
  double rtol = opts[0], atol = opts[1], max_step = opts[2],
         t_bound = opts[3], max_tries = opts[4];
  long evals = 0, steps = 0, rejected = 0, next = (long)stats[3];
  double K[7][N_STATES], y_new[N_STATES], ys[N_STATES], scale[N_STATES],
      err[N_STATES];
  int status = DP_REACHED;
  double* y = w + W_Y;
  double* f = w + W_F;
  if (w[W_H_ABS] <= 0.0) { /* first call: w holds t and y only */
    rhs(w[W_T], y, p, f);
    ++evals;
    w[W_T_OLD] = w[W_T];
    for (int i = 0; i < N_STATES; ++i) w[W_Y_OLD + i] = y[i];
    for (int i = 0; i < 4 * N_STATES; ++i) w[W_Q + i] = 0.0;
    double bound = w[W_T] < t_bound ? t_bound : w[W_T] + max_step;
    w[W_H_ABS] = first_step(w, p, bound, rtol, atol, max_step, &evals);
    while (next < n_grid && grid[next] <= w[W_T]) {
      for (int i = 0; i < N_STATES; ++i)
        samples[next * N_STATES + i] = y[i];
      ++next;
    }
  }
  while (w[W_T] < t_to) {
    double t = w[W_T];
    double min_step = 10 * fabs(nextafter(t, INFINITY) - t);
    double h_abs = w[W_H_ABS];
    if (h_abs > max_step) h_abs = max_step;
    else if (h_abs < min_step) h_abs = min_step;
    int accepted = 0, was_rejected = 0, not_finite = 0;
    double t_new = t, h = 0.0;
    while (!accepted) {
      if (stats[1] + steps + stats[2] + rejected >= max_tries) {
        status = DP_BUDGET;
        goto done;
      }
      if (h_abs < min_step) {
        status = not_finite ? DP_NOT_FINITE : DP_TOO_SMALL;
        goto done;
      }
      t_new = t + h_abs;
      if (t < t_bound && t_new > t_bound) t_new = t_bound;
      h = t_new - t;
      h_abs = fabs(h);
      for (int i = 0; i < N_STATES; ++i) K[0][i] = f[i];
      for (int s = 1; s < 6; ++s) {
        for (int i = 0; i < N_STATES; ++i) {
          double dy = 0.0;
          for (int j = 0; j < s; ++j) dy += K[j][i] * DP_A[s][j];
          ys[i] = y[i] + dy * h;
        }
        rhs(t + DP_C[s] * h, ys, p, K[s]);
      }
      for (int i = 0; i < N_STATES; ++i) {
        double dy = 0.0;
        for (int j = 0; j < 6; ++j) dy += K[j][i] * DP_B[j];
        y_new[i] = y[i] + h * dy;
      }
      rhs(t + h, y_new, p, K[6]);
      evals += 6;
      for (int i = 0; i < N_STATES; ++i) {
        double e = 0.0;
        for (int j = 0; j < 7; ++j) e += K[j][i] * DP_E[j];
        err[i] = e * h;
        scale[i] = atol + fmax(fabs(y[i]), fabs(y_new[i])) * rtol;
      }
      double norm = rms(err, scale);
      not_finite = !isfinite(norm); /* rejected below, as by scipy */
      if (norm < 1.0) {
        double factor = norm == 0.0 ? 10.0
                                    : fmin(10.0, 0.9 * pow(norm, -0.2));
        if (was_rejected) factor = fmin(1.0, factor);
        h_abs *= factor;
        accepted = 1;
      } else {
        h_abs *= fmax(0.2, 0.9 * pow(norm, -0.2));
        was_rejected = 1;
        ++rejected;
      }
    }
    ++steps;
    w[W_T_OLD] = t;
    w[W_T] = t_new;
    w[W_H_ABS] = h_abs;
    for (int i = 0; i < N_STATES; ++i) {
      w[W_Y_OLD + i] = y[i];
      y[i] = y_new[i];
      f[i] = K[6][i];
      for (int c = 0; c < 4; ++c) {
        double q = 0.0;
        for (int j = 0; j < 7; ++j) q += K[j][i] * DP_P[j][c];
        w[W_Q + 4 * i + c] = q;
      }
    }
    if (first_out(y, limits) >= 0) {
      status = DP_LIMIT;
      goto done;
    }
    while (next < n_grid && grid[next] <= t_new) {
      dense(w, grid[next], samples + next * N_STATES);
      ++next;
    }
  }
done:
  if (status == DP_REACHED) dense(w, t_to, x_to);
  else
    for (int i = 0; i < N_STATES; ++i) x_to[i] = y[i];
  stats[0] += evals;
  stats[1] += steps;
  stats[2] += rejected;
  stats[3] = next;
  return status;
}
