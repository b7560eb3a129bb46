/*
 * The optimizer layer over NLopt (include/biobiped/opt.h, docs/design.md).
 *
 * A run hands NLopt two callbacks, objective and constraints, that share one evaluation of the
 * problem per point (cached by the point), so a simulation runs once per design. Around NLopt
 * the layer
 *   - scales each variable by a power of two near its bounds' magnitude (exact in floating
 *     point), so that N/m and m are equally well conditioned, and the objective by its value
 *     at the start: with f and df/dx of order 1e4 and more, NLopt 2.7's SLSQP can end its first
 *     line search in "positive directional derivative" (mode 8), which it reports as
 *     FTOL_REACHED after one evaluation;
 *   - keeps the best design itself, records the history and calls the progress callback;
 *   - enforces the evaluation budget and early stops itself: in NLopt 2.7, CRS2 ignores
 *     nlopt_force_stop and MLSL evaluates once more after it;
 *   - always gives MLSL and AUGLAG a local optimizer: NLopt 2.7.1 crashes in GN_MLSL, GD_MLSL
 *     (with or without _LDS) and LN_AUGLAG without one.
 */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <ctype.h>
#include <limits.h>
#include <math.h>
#include <nlopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/bb_internal.h"
#include "biobiped/biobiped.h"

/* Why a run is stopping, as decided by the layer (not by NLopt). */
enum { STOP_NONE, STOP_BUDGET, STOP_PROGRESS, STOP_EVAL, STOP_NONFINITE };

struct bb_opt {
  bb_opt_problem p; /* the caller's problem; p.lower and p.upper point at lower and upper */
  int alg, local;   /* NLopt algorithms; local < 0: the default for alg */
  double xtol_rel, ftol_rel, ftol_abs, stopval, maxtime, ctol;
  size_t maxeval;
  unsigned population;
  unsigned long seed;
  bb_opt_progress_fn progress;
  void *progress_data;
  size_t hist_cap;
  double *hist_x, *hist_f, *hist_c;
  /* One block of n- and m-sized arrays, allocated by bb_opt_create. */
  double *lower, *upper;         /* bounds in the problem's units (n) */
  double *scale, *lower_s, *upper_s; /* power-of-two scales and the scaled bounds (n) */
  double *x, *u, *u_last, *grad; /* point evaluated, NLopt's scaled point, last one, df/dx */
  double *best_x;                /* best design so far (n) */
  double *c, *ctol_vec, *cgrad;  /* constraints (m), NLopt's tolerances (m), Jacobian (m n) */
  /* State of the current run. */
  nlopt_opt nl;
  int need_grad, cache_valid, stop, eval_rc;
  double f_last, f_start, v_start, best_f, best_v, t0;
  double f_scale; /* NLopt sees f / f_scale: |f| at the start point */
  size_t nevals;
};

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- status codes ---------------------------------------------------------------------------- */

const char *bb_opt_status_name(int status) {
  switch (status) {
  case BB_OPT_FAILURE: return "FAILURE";
  case BB_OPT_INVALID_ARGS: return "INVALID_ARGS";
  case BB_OPT_OUT_OF_MEMORY: return "OUT_OF_MEMORY";
  case BB_OPT_ROUNDOFF_LIMITED: return "ROUNDOFF_LIMITED";
  case BB_OPT_FORCED_STOP: return "FORCED_STOP";
  case BB_OPT_SUCCESS: return "SUCCESS";
  case BB_OPT_STOPVAL_REACHED: return "STOPVAL_REACHED";
  case BB_OPT_FTOL_REACHED: return "FTOL_REACHED";
  case BB_OPT_XTOL_REACHED: return "XTOL_REACHED";
  case BB_OPT_MAXEVAL_REACHED: return "MAXEVAL_REACHED";
  case BB_OPT_MAXTIME_REACHED: return "MAXTIME_REACHED";
  default: return "UNKNOWN";
  }
}

const char *bb_opt_status_string(int status) {
  switch (status) {
  case BB_OPT_FAILURE: return "the optimizer failed for an unspecified reason";
  case BB_OPT_INVALID_ARGS: return "the optimizer rejected its arguments (bounds or options)";
  case BB_OPT_OUT_OF_MEMORY: return "the optimizer ran out of memory";
  case BB_OPT_ROUNDOFF_LIMITED:
    return "rounding errors limited progress (the design found is often still useful)";
  case BB_OPT_FORCED_STOP:
    return "the run was stopped early, by its progress callback or a failed evaluation";
  case BB_OPT_SUCCESS: return "the optimizer converged";
  case BB_OPT_STOPVAL_REACHED: return "the objective reached the requested stop value";
  case BB_OPT_FTOL_REACHED: return "the objective changed by less than ftol_rel or ftol_abs";
  case BB_OPT_XTOL_REACHED: return "the design changed by less than xtol_rel";
  case BB_OPT_MAXEVAL_REACHED: return "the evaluation budget (maxeval) was used up";
  case BB_OPT_MAXTIME_REACHED: return "the time budget (maxtime) was used up";
  default: return "unknown optimizer status";
  }
}

/* ---- algorithms ------------------------------------------------------------------------------ */

static const char *alg_str(int a) { return nlopt_algorithm_to_string((nlopt_algorithm)a); }

/* NLopt's names say it: [GL]D_ use gradients, G... are global; MLSL and AUGLAG run a local
 * optimizer. */
static int alg_gradient(int a) {
  const char *s = alg_str(a);
  return (s[0] == 'G' || s[0] == 'L') && s[1] == 'D' && s[2] == '_';
}
static int alg_global(int a) { return alg_str(a)[0] == 'G'; }
static int alg_meta(int a) {
  const char *s = alg_str(a);
  return strstr(s, "MLSL") != NULL || strstr(s, "AUGLAG") != NULL;
}
static int alg_compiled(int a) {
  return strstr(nlopt_algorithm_name((nlopt_algorithm)a), "NOT COMPILED") == NULL;
}

static double probe_constraint(unsigned n, const double *x, double *grad, void *data) {
  (void)n, (void)x, (void)grad, (void)data;
  return 0.0;
}

/* Whether NLopt takes nonlinear inequality constraints with an algorithm: it knows best, so
 * ask it (1, 0, or BB_ERR_NOMEM). */
static int alg_constraints(int a) {
  nlopt_opt t = nlopt_create((nlopt_algorithm)a, 1);
  nlopt_result r;
  if (t == NULL) return BB_ERR_NOMEM;
  r = nlopt_add_inequality_constraint(t, probe_constraint, NULL, 0.0);
  nlopt_destroy(t);
  return r > 0;
}

/* The local optimizer a meta-algorithm gets by default: bound-constrained, gradient-based when
 * the family (LD_, GD_) or, for G_MLSL and AUGLAG, the problem has gradients. SLSQP rather than
 * L-BFGS: NLopt 2.7.1's AUGLAG with LD_LBFGS ends in FAILURE on the fit-knee problem, with
 * LD_SLSQP it converges (docs/design.md). */
static int default_local(const bb_opt *o, int a) {
  const char *s = alg_str(a);
  const int grad = s[1] == 'D' ? 1 : s[1] == 'N' ? 0 : o->p.gradient != 0;
  return grad ? NLOPT_LD_SLSQP : NLOPT_LN_BOBYQA;
}

const char *bb_opt_algorithm_name(int i, const char **description) {
  if (i < 0 || i >= (int)NLOPT_NUM_ALGORITHMS) return NULL;
  if (description) *description = nlopt_algorithm_name((nlopt_algorithm)i);
  return alg_str(i);
}

/* An algorithm by name: NLopt's, without or with the "NLOPT_" prefix, in any case. */
static int parse_algorithm(const char *what, const char *name, char *errbuf, size_t errlen) {
  char buf[40];
  size_t i, len = strlen(name);
  int a;
  if (len >= sizeof buf) len = sizeof buf - 1;
  for (i = 0; i < len; i++) buf[i] = (char)toupper((unsigned char)name[i]);
  buf[len] = '\0';
  a = (int)nlopt_algorithm_from_string(strncmp(buf, "NLOPT_", 6) == 0 ? buf + 6 : buf);
  if (a < 0 || a >= (int)NLOPT_NUM_ALGORITHMS)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "%s: unknown NLopt algorithm '%s'; for example LD_SLSQP, LD_MMA, "
                     "LN_COBYLA, LN_BOBYQA, LN_SBPLX, GN_ISRES or G_MLSL_LDS",
                     what, name);
  return a;
}

static const char *var_name(const bb_opt *o, size_t j, char buf[24]) {
  if (o->p.names && o->p.names[j]) return o->p.names[j];
  snprintf(buf, 24, "x[%zu]", j);
  return buf;
}

/* Refuse an algorithm the problem cannot use, saying why. */
static int check_algorithm(const bb_opt *o, const char *what, int a, int as_local, char *errbuf,
                           size_t errlen) {
  const char *s = alg_str(a);
  size_t j;
  if (!alg_compiled(a))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: %s is not compiled into this NLopt build",
                     what, s);
  if (as_local && (s[0] != 'L' || alg_meta(a)))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "%s: %s is not a local optimizer; choose an LN_ or LD_ algorithm such as "
                     "LN_BOBYQA or LD_LBFGS",
                     what, s);
  if (alg_gradient(a) && !o->p.gradient)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "%s: %s needs gradients, but this problem has none; choose a "
                     "derivative-free algorithm (LN_ or GN_), for example LN_COBYLA",
                     what, s);
  if (!as_local && o->p.m > 0) {
    const int ok = alg_constraints(a);
    if (ok < 0) return bbu_error(ok, errbuf, errlen, "out of memory");
    if (!ok)
      return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                       "%s: %s takes no nonlinear constraints, but this problem has %zu; choose "
                       "LN_COBYLA, LD_SLSQP, LD_MMA, GN_ISRES or AUGLAG with a local optimizer",
                       what, s, o->p.m);
  }
  if (!as_local && alg_global(a))
    for (j = 0; j < o->p.n; j++)
      if (!isfinite(o->lower[j]) || !isfinite(o->upper[j])) {
        char nb[24];
        return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                         "%s: %s is a global algorithm and needs finite bounds, but %s has "
                         "[%g, %g]",
                         what, s, var_name(o, j, nb), o->lower[j], o->upper[j]);
      }
  return BB_OK;
}

/* ---- the handle ------------------------------------------------------------------------------ */

/* A power of two close to (and not below) the magnitude of a variable's bounds. */
static double pow2_scale(double lo, double hi) {
  double mag = 0.0;
  int e;
  if (isfinite(lo) && fabs(lo) > mag) mag = fabs(lo);
  if (isfinite(hi) && fabs(hi) > mag) mag = fabs(hi);
  if (mag == 0.0) return 1.0;
  frexp(mag, &e);
  return ldexp(1.0, e);
}

int bb_opt_create(const bb_opt_problem *p, bb_opt **out, char *errbuf, size_t errlen) {
  bb_opt *o;
  double *block;
  size_t n, m, j, total;
  if (out == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "out: NULL");
  *out = NULL;
  if (p == NULL || p->eval == NULL || p->lower == NULL || p->upper == NULL)
    return bbu_error(BB_ERR_NULL, errbuf, errlen, "problem: NULL problem, eval or bounds");
  n = p->n;
  m = p->m;
  if (n == 0)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "n: a problem needs at least one design variable");
  if (n > UINT_MAX || m > UINT_MAX || (m > 0 && n > SIZE_MAX / sizeof(double) / 16 / m))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "n, m: too many variables or constraints");
  for (j = 0; j < n; j++) {
    const double lo = p->lower[j], hi = p->upper[j];
    const char *name = p->names && p->names[j] ? p->names[j] : "a variable";
    if (isnan(lo) || isnan(hi))
      return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "bounds of %s: must not be NaN", name);
    if (lo > hi)
      return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                       "bounds of %s: lower (%g) must not exceed upper (%g)", name, lo, hi);
    if (lo == HUGE_VAL || hi == -HUGE_VAL)
      return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                       "bounds of %s: [%g, %g] contains no number", name, lo, hi);
  }
  o = (bb_opt *)calloc(1, sizeof *o);
  /* Ten arrays of n (lower .. best_x below), c and ctol_vec (m each), cgrad (m n). */
  total = 10 * n + 2 * m + m * n;
  block = (double *)calloc(total, sizeof(double));
  if (o == NULL || block == NULL) {
    free(o);
    free(block);
    return bbu_error(BB_ERR_NOMEM, errbuf, errlen, "out of memory");
  }
  o->lower = block;
  o->upper = o->lower + n;
  o->scale = o->upper + n;
  o->lower_s = o->scale + n;
  o->upper_s = o->lower_s + n;
  o->x = o->upper_s + n;
  o->u = o->x + n;
  o->u_last = o->u + n;
  o->grad = o->u_last + n;
  o->best_x = o->grad + n;
  o->c = o->best_x + n;
  o->ctol_vec = o->c + m;
  o->cgrad = o->ctol_vec + m;
  for (j = 0; j < n; j++) {
    o->lower[j] = p->lower[j];
    o->upper[j] = p->upper[j];
    o->scale[j] = pow2_scale(p->lower[j], p->upper[j]);
    o->lower_s[j] = p->lower[j] / o->scale[j];
    o->upper_s[j] = p->upper[j] / o->scale[j];
  }
  o->p = *p;
  o->p.lower = o->lower;
  o->p.upper = o->upper;
  o->alg = p->gradient ? NLOPT_LD_SLSQP : m > 0 ? NLOPT_LN_COBYLA : NLOPT_LN_BOBYQA;
  o->local = -1;
  o->xtol_rel = 1e-8;
  o->stopval = -HUGE_VAL;
  o->seed = 1;
  bb_opt_set_ctol(o, 1e-8);
  *out = o;
  return BB_OK;
}

void bb_opt_free(bb_opt *o) {
  if (o == NULL) return;
  free(o->lower);
  free(o);
}

int bb_opt_set_algorithm(bb_opt *o, const char *name, char *errbuf, size_t errlen) {
  int a, rc;
  if (o == NULL || name == NULL)
    return bbu_error(BB_ERR_NULL, errbuf, errlen, "algorithm: NULL argument");
  if ((a = parse_algorithm("algorithm", name, errbuf, errlen)) < 0) return a;
  if ((rc = check_algorithm(o, "algorithm", a, 0, errbuf, errlen)) != BB_OK) return rc;
  o->alg = a;
  return BB_OK;
}

int bb_opt_set_local_algorithm(bb_opt *o, const char *name, char *errbuf, size_t errlen) {
  int a, rc;
  if (o == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "local_algorithm: NULL handle");
  if (name == NULL) {
    o->local = -1;
    return BB_OK;
  }
  if ((a = parse_algorithm("local_algorithm", name, errbuf, errlen)) < 0) return a;
  if ((rc = check_algorithm(o, "local_algorithm", a, 1, errbuf, errlen)) != BB_OK) return rc;
  o->local = a;
  return BB_OK;
}

const char *bb_opt_get_algorithm(const bb_opt *o) { return o ? alg_str(o->alg) : NULL; }

/* A tolerance or budget: finite and >= 0. */
static int set_nonneg(bb_opt *o, double *field, double v) {
  if (o == NULL) return BB_ERR_NULL;
  if (!isfinite(v) || v < 0.0) return BB_ERR_RANGE;
  *field = v;
  return BB_OK;
}

int bb_opt_set_xtol_rel(bb_opt *o, double tol) {
  return set_nonneg(o, o ? &o->xtol_rel : NULL, tol);
}
int bb_opt_set_ftol_rel(bb_opt *o, double tol) {
  return set_nonneg(o, o ? &o->ftol_rel : NULL, tol);
}
int bb_opt_set_ftol_abs(bb_opt *o, double tol) {
  return set_nonneg(o, o ? &o->ftol_abs : NULL, tol);
}
int bb_opt_set_maxtime(bb_opt *o, double s) { return set_nonneg(o, o ? &o->maxtime : NULL, s); }

int bb_opt_set_ctol(bb_opt *o, double tol) {
  size_t i;
  int rc = set_nonneg(o, o ? &o->ctol : NULL, tol);
  if (rc != BB_OK) return rc;
  for (i = 0; i < o->p.m; i++) o->ctol_vec[i] = tol;
  return BB_OK;
}

int bb_opt_set_stopval(bb_opt *o, double stopval) {
  if (o == NULL) return BB_ERR_NULL;
  if (isnan(stopval) || stopval == HUGE_VAL) return BB_ERR_RANGE;
  o->stopval = stopval;
  return BB_OK;
}

int bb_opt_set_maxeval(bb_opt *o, size_t maxeval) {
  if (o == NULL) return BB_ERR_NULL;
  o->maxeval = maxeval;
  return BB_OK;
}

int bb_opt_set_population(bb_opt *o, unsigned population) {
  if (o == NULL) return BB_ERR_NULL;
  o->population = population;
  return BB_OK;
}

int bb_opt_set_seed(bb_opt *o, unsigned long seed) {
  if (o == NULL) return BB_ERR_NULL;
  o->seed = seed;
  return BB_OK;
}

int bb_opt_set_progress(bb_opt *o, bb_opt_progress_fn fn, void *data) {
  if (o == NULL) return BB_ERR_NULL;
  o->progress = fn;
  o->progress_data = data;
  return BB_OK;
}

int bb_opt_set_history(bb_opt *o, size_t capacity, double *x, double *f, double *c) {
  if (o == NULL) return BB_ERR_NULL;
  o->hist_cap = capacity;
  o->hist_x = x;
  o->hist_f = f;
  o->hist_c = c;
  return BB_OK;
}

/* ---- one run --------------------------------------------------------------------------------- */

static void request_stop(bb_opt *o, int why) {
  o->stop = why;
  if (o->nl) nlopt_force_stop(o->nl);
}

/* Is (f, v) better than the best so far: feasible beats infeasible; then the lower objective
 * among feasible designs, the smaller violation among infeasible ones. */
static int better(const bb_opt *o, double f, double v) {
  const int feas = v <= o->ctol, best_feas = o->best_v <= o->ctol;
  if (o->nevals == 0) return 1;
  if (feas != best_feas) return feas;
  return feas ? f < o->best_f : v < o->best_v;
}

/* Book-keeping after a successful evaluation of o->x. */
static void record(bb_opt *o) {
  const size_t n = o->p.n, m = o->p.m, i = o->nevals;
  const double f = o->f_last;
  double v = 0.0;
  size_t k;
  for (k = 0; k < m; k++)
    if (o->c[k] > v) v = o->c[k];
  if (i == 0) {
    o->f_start = f;
    o->v_start = v;
  }
  if (better(o, f, v)) {
    o->best_f = f;
    o->best_v = v;
    memcpy(o->best_x, o->x, n * sizeof(double));
  }
  if (i < o->hist_cap) {
    if (o->hist_x) memcpy(o->hist_x + i * n, o->x, n * sizeof(double));
    if (o->hist_f) o->hist_f[i] = f;
    if (o->hist_c && m > 0) memcpy(o->hist_c + i * m, o->c, m * sizeof(double));
  }
  o->nevals = i + 1;
  if (o->progress) {
    bb_opt_record r;
    r.index = i;
    r.n = n;
    r.m = m;
    r.x = o->x;
    r.f = f;
    r.c = m > 0 ? o->c : NULL;
    r.violation = v;
    r.best_f = o->best_f;
    r.best_violation = o->best_v;
    r.budget = o->maxeval;
    r.seconds = now() - o->t0;
    if (o->progress(&r, o->progress_data)) request_stop(o, STOP_PROGRESS);
  }
}

static int all_finite(const double *v, size_t n) {
  size_t i;
  int ok = 1;
  for (i = 0; i < n; i++) ok &= isfinite(v[i]) != 0;
  return ok;
}

/* Evaluate the problem at the scaled point u, or reuse the last evaluation when u is the same.
 * Returns 0, or -1 when the run is stopping (nothing evaluated). */
static int evaluate(bb_opt *o, const double *u) {
  const size_t n = o->p.n, m = o->p.m;
  double f = 0.0;
  size_t j;
  int rc;
  if (o->cache_valid && memcmp(u, o->u_last, n * sizeof(double)) == 0) return 0;
  if (o->stop) return -1;
  if (o->maxeval > 0 && o->nevals >= o->maxeval) {
    request_stop(o, STOP_BUDGET);
    return -1;
  }
  /* NLopt keeps to the bounds; clamping makes sure the problem never sees a design outside. */
  for (j = 0; j < n; j++) {
    double xj = u[j] * o->scale[j];
    if (xj < o->lower[j]) xj = o->lower[j];
    if (xj > o->upper[j]) xj = o->upper[j];
    o->x[j] = xj;
  }
  rc = o->p.eval(n, o->x, &f, o->need_grad ? o->grad : NULL, m, m > 0 ? o->c : NULL,
                 o->need_grad && m > 0 ? o->cgrad : NULL, o->p.data);
  if (rc != BB_OK) {
    o->cache_valid = 0;
    o->eval_rc = rc;
    request_stop(o, STOP_EVAL);
    return -1;
  }
  if (!isfinite(f) || !all_finite(o->c, m) ||
      (o->need_grad && (!all_finite(o->grad, n) || !all_finite(o->cgrad, m * n)))) {
    o->cache_valid = 0;
    request_stop(o, STOP_NONFINITE);
    return -1;
  }
  o->f_last = f;
  memcpy(o->u_last, u, n * sizeof(double));
  o->cache_valid = 1;
  record(o);
  return 0;
}

/* NLopt's callbacks work in scaled variables: d/du = scale d/dx. When the run is stopping they
 * return finite, harmless values (NLopt is about to stop; the layer's best design stands). */
static double nl_objective(unsigned n, const double *u, double *grad, void *data) {
  bb_opt *o = (bb_opt *)data;
  const int ok = evaluate(o, u) == 0 && o->need_grad;
  unsigned j;
  if (grad)
    for (j = 0; j < n; j++) grad[j] = ok ? o->grad[j] * o->scale[j] / o->f_scale : 0.0;
  return (o->cache_valid ? o->f_last : o->best_f) / o->f_scale;
}

static void nl_constraints(unsigned m, double *result, unsigned n, const double *u, double *grad,
                           void *data) {
  bb_opt *o = (bb_opt *)data;
  const int ok = evaluate(o, u) == 0 && o->need_grad;
  unsigned i, j;
  for (i = 0; i < m; i++) result[i] = o->cache_valid ? o->c[i] : HUGE_VAL;
  if (grad)
    for (i = 0; i < m; i++)
      for (j = 0; j < n; j++)
        grad[i * n + j] = ok ? o->cgrad[(size_t)i * n + j] * o->scale[j] : 0.0;
}

/* Create and configure NLopt's optimizer for a run. */
static int make_nlopt(bb_opt *o, int local, char *errbuf, size_t errlen) {
  const unsigned n = (unsigned)o->p.n, m = (unsigned)o->p.m;
  /* NLopt's own count includes repeated calls at one point, which the layer answers from its
   * cache, so the layer enforces the budget; NLopt's is a backstop for algorithms that ignore
   * nlopt_force_stop (2 maxeval + 16 calls, nearly all answered without evaluating). */
  const int maxeval = o->maxeval == 0 ? 0
                      : o->maxeval > (size_t)(INT_MAX - 16) / 2 ? INT_MAX
                                                                : 2 * (int)o->maxeval + 16;
  nlopt_opt nl = nlopt_create((nlopt_algorithm)o->alg, n);
  int ok;
  if (nl == NULL) return bbu_error(BB_ERR_NOMEM, errbuf, errlen, "out of memory");
  ok = nlopt_set_lower_bounds(nl, o->lower_s) > 0 && nlopt_set_upper_bounds(nl, o->upper_s) > 0 &&
       nlopt_set_min_objective(nl, nl_objective, o) > 0 &&
       (m == 0 || nlopt_add_inequality_mconstraint(nl, m, nl_constraints, o, o->ctol_vec) > 0) &&
       nlopt_set_xtol_rel(nl, o->xtol_rel) > 0 && nlopt_set_ftol_rel(nl, o->ftol_rel) > 0 &&
       nlopt_set_ftol_abs(nl, o->ftol_abs / o->f_scale) > 0 &&
       nlopt_set_stopval(nl, o->stopval / o->f_scale) > 0 &&
       nlopt_set_maxeval(nl, maxeval) > 0 && nlopt_set_maxtime(nl, o->maxtime) > 0 &&
       (o->population == 0 || nlopt_set_population(nl, o->population) > 0);
  if (ok && local >= 0) {
    /* The local searches stop on the run's tolerances (a default if it has none). */
    nlopt_opt lo = nlopt_create((nlopt_algorithm)local, n);
    ok = lo != NULL && nlopt_set_xtol_rel(lo, o->xtol_rel > 0.0 ? o->xtol_rel : 1e-6) > 0 &&
         nlopt_set_ftol_rel(lo, o->ftol_rel) > 0 &&
         nlopt_set_ftol_abs(lo, o->ftol_abs / o->f_scale) > 0 &&
         nlopt_set_local_optimizer(nl, lo) > 0;
    nlopt_destroy(lo);
  }
  if (!ok) {
    const char *why = nlopt_get_errmsg(nl);
    bbu_error(BB_ERR_OPTIMIZER, errbuf, errlen, "NLopt refused the options of %s%s%s",
              alg_str(o->alg), why ? ": " : "", why ? why : "");
    nlopt_destroy(nl);
    return BB_ERR_OPTIMIZER;
  }
  o->nl = nl;
  return BB_OK;
}

/* The outcome of a run: its status in res and the code bb_opt_run returns. */
static int finish(bb_opt *o, nlopt_result ret, bb_opt_result *res, char *errbuf, size_t errlen) {
  const char *why = o->nl ? nlopt_get_errmsg(o->nl) : NULL;
  res->evaluations = o->nevals;
  res->recorded = o->nevals < o->hist_cap ? o->nevals : o->hist_cap;
  res->seconds = now() - o->t0;
  res->f = o->nevals > 0 ? o->best_f : NAN;
  res->violation = o->nevals > 0 ? o->best_v : NAN;
  res->feasible = o->nevals > 0 && o->best_v <= o->ctol;
  res->f_start = o->nevals > 0 ? o->f_start : NAN;
  res->violation_start = o->nevals > 0 ? o->v_start : NAN;
  switch (o->stop) {
  case STOP_BUDGET: res->status = BB_OPT_MAXEVAL_REACHED; return BB_OK;
  case STOP_PROGRESS:
    res->status = BB_OPT_FORCED_STOP;
    return bbu_error(BB_ERR_INTERRUPTED, errbuf, errlen,
                     "stopped by the progress callback after %zu evaluations", o->nevals);
  case STOP_EVAL:
    res->status = BB_OPT_FORCED_STOP;
    return bbu_error(o->eval_rc, errbuf, errlen,
                     "the problem could not be evaluated at evaluation %zu: %s (%s)", o->nevals,
                     bb_result_string(o->eval_rc), bb_result_name(o->eval_rc));
  case STOP_NONFINITE:
    res->status = BB_OPT_FORCED_STOP;
    return bbu_error(BB_ERR_NONFINITE, errbuf, errlen,
                     "the objective, a constraint or a gradient was not finite at evaluation %zu",
                     o->nevals);
  default: break;
  }
  res->status = (int)ret;
  if (ret > 0) return BB_OK;
  return bbu_error(ret == NLOPT_OUT_OF_MEMORY ? BB_ERR_NOMEM : BB_ERR_OPTIMIZER, errbuf, errlen,
                   "NLopt %s stopped with %s (%s) after %zu evaluations%s%s",
                   alg_str(o->alg), bb_opt_status_name(ret), bb_opt_status_string(ret),
                   o->nevals, why ? ": " : "", why ? why : "");
}

int bb_opt_run(bb_opt *o, double *x, bb_opt_result *res, char *errbuf, size_t errlen) {
  const size_t n = o ? o->p.n : 0;
  nlopt_result ret = NLOPT_FORCED_STOP;
  double fopt = 0.0;
  size_t j;
  int local, rc;
  if (o == NULL || x == NULL || res == NULL)
    return bbu_error(BB_ERR_NULL, errbuf, errlen, "run: NULL argument");
  memset(res, 0, sizeof *res);
  for (j = 0; j < n; j++) {
    char nb[24];
    if (!isfinite(x[j]))
      return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "x0: %s must be finite (got %g)",
                       var_name(o, j, nb), x[j]);
    if (x[j] < o->lower[j] || x[j] > o->upper[j])
      return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                       "x0: %s = %g is outside its bounds [%g, %g]", var_name(o, j, nb), x[j],
                       o->lower[j], o->upper[j]);
  }
  if (alg_global(o->alg) && o->maxeval == 0 && o->maxtime == 0.0)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "%s is a global algorithm and stops only on a budget: set maxeval or "
                     "maxtime",
                     alg_str(o->alg));
  local = alg_meta(o->alg) ? (o->local >= 0 ? o->local : default_local(o, o->alg)) : -1;
  res->algorithm = alg_str(o->alg);
  res->local_algorithm = local >= 0 ? alg_str(local) : NULL;
  o->need_grad = alg_gradient(o->alg) || (local >= 0 && alg_gradient(local));
  o->cache_valid = 0;
  o->stop = STOP_NONE;
  o->eval_rc = BB_OK;
  o->nevals = 0;
  o->best_f = o->best_v = HUGE_VAL;
  o->t0 = now();
  o->f_scale = 1.0;
  o->nl = NULL;
  /* The start point first, outside NLopt: it defines f_start and the objective's scale. */
  for (j = 0; j < n; j++) o->u[j] = x[j] / o->scale[j];
  if (evaluate(o, o->u) == 0 && o->stop == STOP_NONE) {
    const double mag = fabs(o->f_start);
    if (mag >= 1e-30 && mag <= 1e30) o->f_scale = mag;
    if ((rc = make_nlopt(o, local, errbuf, errlen)) != BB_OK) {
      finish(o, NLOPT_INVALID_ARGS, res, NULL, 0);
      memcpy(x, o->best_x, n * sizeof(double));
      return rc;
    }
    nlopt_srand(o->seed);
    ret = nlopt_optimize(o->nl, o->u, &fopt);
  }
  rc = finish(o, ret, res, errbuf, errlen);
  if (o->nl) nlopt_destroy(o->nl);
  o->nl = NULL;
  if (o->nevals > 0) memcpy(x, o->best_x, n * sizeof(double));
  return rc;
}
