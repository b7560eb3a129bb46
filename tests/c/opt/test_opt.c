/*
 * Tests of csrc/bb_design.c, the optimizer layer over NLopt.
 *
 *  - every NLopt return code has our name (NLopt's own, checked against nlopt_result_to_string)
 *    and a meaning;
 *  - smooth test problems converge with gradient-based, derivative-free, global and meta
 *    algorithms, unconstrained and with inequality constraints, with variables of very
 *    different magnitude, and with objectives of 1e5 where raw SLSQP stops at its first step;
 *  - the budget (maxeval) holds exactly, also for CRS2, which ignores NLopt's force-stop;
 *    progress callbacks stop runs early; evaluation errors and NaNs abort with their code;
 *  - the history buffer and the progress records agree, the start point is evaluated once;
 *  - bad problems and options are refused with messages naming the rule;
 *  - the set-point of bb_leg_setpoint (closed form) is the minimiser of the squared torque
 *    residual found by NLopt.
 */
#include <nlopt.h>
#include <string.h>

#include "bb_test.h"
#include "biobiped/biobiped.h"

/* ---- test problems --------------------------------------------------------------------------- */

/* f = sum_j w_j (x_j - t_j)^2 + amp sin(x_0) (amp 0.1 by default); optional constraint
 * offset + sum_j x_j / s_j <= 0
 * (offset -1 by default); counts
 * its calls and can fail or return NaN at a chosen call. */
typedef struct quad {
  double t[3], w[3], s[3], offset, amp;
  int calls, fail_at, nan_at;
} quad;

static int quad_eval(size_t n, const double *x, double *f, double *grad, size_t m, double *c,
                     double *cgrad, void *data) {
  quad *q = (quad *)data;
  size_t j;
  double sum = q->amp * sin(x[0]);
  q->calls++;
  if (q->fail_at && q->calls == q->fail_at) return BB_ERR_DIVERGED;
  for (j = 0; j < n; j++) sum += q->w[j] * (x[j] - q->t[j]) * (x[j] - q->t[j]);
  *f = q->nan_at && q->calls == q->nan_at ? NAN : sum;
  if (grad)
    for (j = 0; j < n; j++)
      grad[j] = 2.0 * q->w[j] * (x[j] - q->t[j]) + (j == 0 ? q->amp * cos(x[0]) : 0.0);
  if (m > 0) {
    c[0] = q->offset;
    for (j = 0; j < n; j++) c[0] += x[j] / q->s[j];
    if (cgrad)
      for (j = 0; j < n; j++) cgrad[j] = 1.0 / q->s[j];
  }
  return BB_OK;
}

static const char *const qnames[3] = {"a", "b", "c"};
static const double qlo[3] = {-2.0, -2.0, -2.0}, qhi[3] = {2.0, 2.0, 2.0};

static quad make_quad(void) {
  quad q;
  memset(&q, 0, sizeof q);
  q.t[0] = 0.7;
  q.t[1] = -0.4;
  q.t[2] = 1.1;
  q.w[0] = q.w[1] = q.w[2] = 1.0;
  q.s[0] = q.s[1] = q.s[2] = 1.0;
  q.offset = -1.0;
  q.amp = 0.1;
  return q;
}

static bb_opt_problem quad_problem(quad *q, size_t m, int gradient) {
  bb_opt_problem p;
  p.n = 3;
  p.names = qnames;
  p.lower = qlo;
  p.upper = qhi;
  p.m = m;
  p.eval = quad_eval;
  p.data = q;
  p.gradient = gradient;
  return p;
}

/* Run alg on the quad problem from x = (1.5, 1.5, -1.5); returns the code, fills x and res. */
static int run_quad(quad *q, size_t m, int gradient, const char *alg, size_t maxeval, double x[3],
                    bb_opt_result *res, char *msg) {
  bb_opt_problem p = quad_problem(q, m, gradient);
  bb_opt *o;
  int rc;
  x[0] = 1.5;
  x[1] = 1.5;
  x[2] = -1.5;
  BB_CHECK(bb_opt_create(&p, &o, msg, 256) == BB_OK);
  if (alg) BB_CHECK_MSG(bb_opt_set_algorithm(o, alg, msg, 256) == BB_OK, "%s: %s", alg, msg);
  bb_opt_set_maxeval(o, maxeval);
  bb_opt_set_xtol_rel(o, 1e-10);
  rc = bb_opt_run(o, x, res, msg, 256);
  bb_opt_free(o);
  return rc;
}

/* The unconstrained minimiser: x_j = t_j except x_0, which solves 2 (x - t) + 0.1 cos x = 0. */
static double quad_x0(double t) {
  double x = t;
  int i;
  for (i = 0; i < 50; i++) x -= (2.0 * (x - t) + 0.1 * cos(x)) / (2.0 - 0.1 * sin(x));
  return x;
}

/* ---- tests ----------------------------------------------------------------------------------- */

static void test_status_names(void) {
  int s, named = 0;
  for (s = -5; s <= 6; s++) {
    if (s == 0) continue;
    BB_CHECK_MSG(strcmp(bb_opt_status_name(s), nlopt_result_to_string((nlopt_result)s)) == 0,
                 "%d: %s", s, bb_opt_status_name(s));
    BB_CHECK(strcmp(bb_opt_status_string(s), "unknown optimizer status") != 0);
    named++;
  }
  BB_CHECK(named == 11);
  BB_CHECK(strcmp(bb_opt_status_name(0), "UNKNOWN") == 0);
  BB_CHECK(strcmp(bb_opt_status_name(-6), "UNKNOWN") == 0);
  BB_CHECK(strcmp(bb_opt_status_name(7), "UNKNOWN") == 0);
  BB_CHECK(strcmp(bb_opt_status_string(99), "unknown optimizer status") == 0);
  BB_CHECK(BB_OPT_XTOL_REACHED == (int)NLOPT_XTOL_REACHED);
  BB_CHECK(BB_OPT_FORCED_STOP == (int)NLOPT_FORCED_STOP);
}

static void test_algorithms_converge(void) {
  /* name, uses gradients, budget, tolerance on x */
  static const struct {
    const char *alg;
    int grad;
    size_t budget;
    double tol;
  } cases[] = {{"LD_SLSQP", 1, 0, 1e-7},   {"LD_MMA", 1, 0, 1e-6},     {"LD_LBFGS", 1, 0, 1e-7},
               {"LN_BOBYQA", 0, 0, 1e-7},  {"LN_SBPLX", 0, 0, 1e-6},   {"LN_COBYLA", 0, 0, 1e-6},
               {"LN_NELDERMEAD", 0, 0, 1e-6}, {"G_MLSL_LDS", 1, 400, 1e-6},
               {"GN_MLSL_LDS", 0, 2000, 1e-5}, {"GN_ISRES", 0, 6000, 3e-2},
               {"GN_CRS2_LM", 0, 3000, 1e-3}, {"AUGLAG", 0, 3000, 1e-5}};
  size_t i;
  const double want0 = quad_x0(0.7);
  for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    quad q = make_quad();
    double x[3];
    char msg[256];
    bb_opt_result res;
    int rc = run_quad(&q, 0, cases[i].grad, cases[i].alg, cases[i].budget, x, &res, msg);
    BB_CHECK_MSG(rc == BB_OK, "%s: %s", cases[i].alg, msg);
    BB_CHECK_MSG(fabs(x[0] - want0) < cases[i].tol && fabs(x[1] + 0.4) < cases[i].tol &&
                     fabs(x[2] - 1.1) < cases[i].tol,
                 "%s: x = (%g, %g, %g) after %zu evaluations", cases[i].alg, x[0], x[1], x[2],
                 res.evaluations);
    BB_CHECK(strcmp(res.algorithm, cases[i].alg) == 0);
    BB_CHECK(res.f <= res.f_start && res.feasible && res.evaluations == (size_t)q.calls);
    BB_CHECK(cases[i].budget == 0 || res.evaluations <= cases[i].budget);
    printf("  %-14s %5zu evaluations, |x - x*| <= %.1e, %s%s%s\n", cases[i].alg, res.evaluations,
           fmax(fabs(x[0] - want0), fmax(fabs(x[1] + 0.4), fabs(x[2] - 1.1))),
           bb_opt_status_name(res.status), res.local_algorithm ? " with " : "",
           res.local_algorithm ? res.local_algorithm : "");
  }
}

static void test_constraints(void) {
  /* Minimise |x - t|^2 + 0.1 sin x0 with x0 + x1 + x2 <= 1: the KKT point lies on the plane. */
  static const char *algs[] = {"LD_SLSQP", "LD_MMA", "LN_COBYLA", "AUGLAG", "GN_ISRES"};
  size_t i;
  for (i = 0; i < 5; i++) {
    quad q = make_quad();
    double x[3], g[3], lam;
    char msg[256];
    bb_opt_result res;
    const int grad = i < 2, global = i == 4;
    int rc = run_quad(&q, 1, grad, algs[i], global ? 20000 : 5000, x, &res, msg);
    BB_CHECK_MSG(rc == BB_OK, "%s: %s", algs[i], msg);
    BB_CHECK(res.feasible && res.violation <= 1e-8);
    /* On the plane, the gradient is parallel to (1, 1, 1). */
    g[0] = 2 * (x[0] - 0.7) + 0.1 * cos(x[0]);
    g[1] = 2 * (x[1] + 0.4);
    g[2] = 2 * (x[2] - 1.1);
    lam = -(g[0] + g[1] + g[2]) / 3.0;
    BB_CHECK_MSG(fabs(x[0] + x[1] + x[2] - 1.0) < (global ? 1e-2 : 1e-6) &&
                     fabs(g[0] + lam) + fabs(g[1] + lam) + fabs(g[2] + lam) < (global ? 0.2 : 1e-5),
                 "%s: x = (%g, %g, %g)", algs[i], x[0], x[1], x[2]);
    printf("  %-10s constrained: %5zu evaluations, sum x - 1 = %.1e, %s\n", algs[i],
           res.evaluations, x[0] + x[1] + x[2] - 1.0, bb_opt_status_name(res.status));
  }
  /* An infeasible problem: the best design is the least violating one, flagged infeasible. */
  {
    quad q = make_quad();
    double x[3];
    char msg[256];
    bb_opt_result res;
    q.offset = 100.0; /* 100 + sum x <= 0 cannot hold for x in [-2, 2]^3 */
    BB_CHECK(run_quad(&q, 1, 0, "LN_COBYLA", 2000, x, &res, msg) == BB_OK);
    BB_CHECK_MSG(!res.feasible && res.violation < 94.0 + 1e-6 && res.violation >= 94.0,
                 "violation %g at (%g, %g, %g)", res.violation, x[0], x[1], x[2]);
  }
}

static void test_scaling(void) {
  /* Targets of 1.5e4 (N/m) and 0.05 (m) with matching bounds: both found to 1e-9 relative
   * (unscaled, SLSQP's first quasi-Newton steps would be off by eight orders of magnitude). */
  static const char *const names[2] = {"k", "attach_x"};
  const double lo[2] = {1000.0, 0.0}, hi[2] = {50000.0, 0.07};
  quad q = make_quad();
  bb_opt_problem p;
  bb_opt *o;
  bb_opt_result res;
  double x[2] = {40000.0, 0.01};
  char msg[256];
  q.amp = 0.0;
  q.t[0] = 15000.0;
  q.t[1] = 0.05;
  q.w[0] = 1.0 / (15000.0 * 15000.0);
  q.w[1] = 1.0 / (0.05 * 0.05);
  p = quad_problem(&q, 0, 1);
  p.n = 2;
  p.names = names;
  p.lower = lo;
  p.upper = hi;
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
  bb_opt_set_xtol_rel(o, 1e-12);
  BB_CHECK_MSG(bb_opt_run(o, x, &res, msg, sizeof msg) == BB_OK, "%s", msg);
  BB_CHECK_MSG(fabs(x[0] - 15000.0) < 1e-9 * 15000.0 && fabs(x[1] - 0.05) < 1e-9 * 0.05,
               "x = (%.12g, %.12g), %zu evaluations", x[0], x[1], res.evaluations);
  bb_opt_free(o);
}

/* A one-variable problem on [*lo, *hi] with an exact derivative. */
static bb_opt_problem one_var(const double *lo, const double *hi, bb_opt_eval_fn eval,
                              void *data, const char *const *names) {
  bb_opt_problem p;
  p.n = 1;
  p.names = names;
  p.lower = lo;
  p.upper = hi;
  p.m = 0;
  p.eval = eval;
  p.data = data;
  p.gradient = 1;
  return p;
}

/* f = (280 (x - c))^2 on [c - 0.7, c + 1.1]: raw NLopt 2.7.1 LD_SLSQP stops after its first
 * evaluation from x = c + 1.1 or c + 0.92 (its line search ends in "positive directional
 * derivative", reported as FTOL_REACHED). The layer's objective scaling makes it converge. */
typedef struct line1 {
  double c;
} line1;

static int line_eval(size_t n, const double *x, double *f, double *grad, size_t m, double *c,
                     double *cgrad, void *data) {
  const double r = 280.0 * (x[0] - ((const line1 *)data)->c);
  (void)n, (void)m, (void)c, (void)cgrad;
  *f = r * r;
  if (grad) grad[0] = 2.0 * r * 280.0;
  return BB_OK;
}

static void test_objective_scaling(void) {
  static const double fracs[4] = {1.0, 0.95, 0.5, 0.0};
  line1 d = {0.335714};
  const double lo = d.c - 0.7, hi = d.c + 1.1;
  const bb_opt_problem p = one_var(&lo, &hi, line_eval, &d, NULL);
  int i;
  for (i = 0; i < 4; i++) {
    bb_opt *o;
    bb_opt_result res;
    double x = lo + fracs[i] * (hi - lo);
    char msg[256];
    BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
    bb_opt_set_xtol_rel(o, 1e-12);
    BB_CHECK(bb_opt_run(o, &x, &res, msg, sizeof msg) == BB_OK);
    BB_CHECK_MSG(fabs(x - d.c) < 1e-9 && res.evaluations > 2,
                 "start %g of the bracket: x = %.12g after %zu evaluations, %s", fracs[i], x,
                 res.evaluations, bb_opt_status_name(res.status));
    bb_opt_free(o);
  }
}

static void test_budget(void) {
  static const char *algs[] = {"LD_SLSQP",  "LD_MMA",      "LN_BOBYQA",   "LN_SBPLX",
                               "LN_COBYLA", "GN_ISRES",    "GN_CRS2_LM",  "GN_ESCH",
                               "GN_DIRECT_L", "G_MLSL_LDS", "GN_MLSL",    "AUGLAG"};
  static const size_t budgets[3] = {1, 2, 25};
  size_t i, b;
  int spent = 0;
  for (i = 0; i < sizeof algs / sizeof algs[0]; i++)
    for (b = 0; b < 3; b++) {
      /* A stiff, wavy valley that few of them solve in 25 evaluations. */
      quad q = make_quad();
      double x[3];
      char msg[256];
      bb_opt_result res;
      const int grad = algs[i][1] == 'D' || (algs[i][0] == 'G' && algs[i][1] == '_');
      int rc;
      q.amp = 3.0;
      q.w[1] = 100.0;
      rc = run_quad(&q, 0, grad, algs[i], budgets[b], x, &res, msg);
      BB_CHECK_MSG(rc == BB_OK, "%s: %s", algs[i], msg);
      /* Never more than the budget; when it runs out, it was used to the last evaluation. */
      BB_CHECK_MSG(res.evaluations == (size_t)q.calls && res.evaluations <= budgets[b] &&
                       (res.status != BB_OPT_MAXEVAL_REACHED || res.evaluations == budgets[b]),
                   "%s, budget %zu: %zu evaluations (%d calls), %s", algs[i], budgets[b],
                   res.evaluations, q.calls, bb_opt_status_name(res.status));
      spent += budgets[b] == 25 && res.status == BB_OPT_MAXEVAL_REACHED;
    }
  BB_CHECK_MSG(spent >= 9, "only %d of 12 algorithms used up a budget of 25", spent);
}

typedef struct stopper {
  size_t stop_at, seen;
  double last_best;
  size_t cap;
  double xs[64 * 3], fs[64];
} stopper;

static int stop_progress(const bb_opt_record *r, void *data) {
  stopper *s = (stopper *)data;
  BB_CHECK(r->index == s->seen && r->n == 3 && r->m == 0 && r->c == NULL);
  BB_CHECK(r->best_f <= r->f && (r->index == 0 || r->best_f <= s->last_best));
  if (r->index < 64) {
    memcpy(s->xs + 3 * r->index, r->x, 3 * sizeof(double));
    s->fs[r->index] = r->f;
  }
  s->last_best = r->best_f;
  s->seen++;
  return s->stop_at > 0 && r->index + 1 == s->stop_at;
}

static void test_early_stop_and_history(void) {
  static const char *algs[] = {"LD_SLSQP", "LN_BOBYQA", "GN_CRS2_LM", "G_MLSL_LDS", "GN_ISRES"};
  size_t i;
  for (i = 0; i < 5; i++) {
    quad q = make_quad();
    bb_opt_problem p = quad_problem(&q, 0, 1);
    bb_opt *o;
    bb_opt_result res;
    stopper st;
    double x[3] = {1.5, 1.5, -1.5}, hx[10 * 3], hf[10];
    char msg[256];
    size_t k;
    memset(&st, 0, sizeof st);
    st.stop_at = 17;
    BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
    BB_CHECK(bb_opt_set_algorithm(o, algs[i], msg, sizeof msg) == BB_OK);
    bb_opt_set_maxeval(o, 1000);
    bb_opt_set_progress(o, stop_progress, &st);
    bb_opt_set_history(o, 10, hx, hf, NULL);
    BB_CHECK(bb_opt_run(o, x, &res, msg, sizeof msg) == BB_ERR_INTERRUPTED);
    BB_CHECK_MSG(res.status == BB_OPT_FORCED_STOP && res.evaluations == 17 && q.calls == 17 &&
                     st.seen == 17,
                 "%s: %zu evaluations, %d calls", algs[i], res.evaluations, q.calls);
    BB_CHECK(strstr(msg, "progress callback") != NULL && res.recorded == 10);
    for (k = 0; k < 10; k++)
      BB_CHECK(hf[k] == st.fs[k] && memcmp(hx + 3 * k, st.xs + 3 * k, 3 * sizeof(double)) == 0);
    /* The start is evaluation 0 and f_start its value; the best design is returned. */
    BB_CHECK(hx[0] == 1.5 && hx[1] == 1.5 && hx[2] == -1.5 && res.f_start == hf[0]);
    BB_CHECK(res.f == st.last_best);
    /* A second run reuses the handle from scratch. */
    st.stop_at = 0;
    st.seen = 0;
    q.calls = 0;
    x[0] = 1.5;
    x[1] = 1.5;
    x[2] = -1.5;
    BB_CHECK(bb_opt_run(o, x, &res, msg, sizeof msg) == BB_OK && st.seen == res.evaluations);
    bb_opt_free(o);
  }
}

static void test_eval_errors(void) {
  quad q = make_quad();
  double x[3];
  char msg[256];
  bb_opt_result res;
  q.fail_at = 9;
  BB_CHECK(run_quad(&q, 0, 0, "LN_BOBYQA", 0, x, &res, msg) == BB_ERR_DIVERGED);
  BB_CHECK(res.status == BB_OPT_FORCED_STOP && res.evaluations == 8 && q.calls == 9);
  BB_CHECK(strstr(msg, "BB_ERR_DIVERGED") != NULL && res.f < res.f_start);
  q = make_quad();
  q.nan_at = 5;
  BB_CHECK(run_quad(&q, 0, 1, "LD_SLSQP", 0, x, &res, msg) == BB_ERR_NONFINITE);
  BB_CHECK(res.evaluations == 4 && strstr(msg, "not finite") != NULL);
  /* Failing at the start: nothing evaluated, x unchanged. */
  q = make_quad();
  q.fail_at = 1;
  BB_CHECK(run_quad(&q, 0, 0, NULL, 0, x, &res, msg) == BB_ERR_DIVERGED);
  BB_CHECK(res.evaluations == 0 && x[0] == 1.5 && isnan(res.f));
}

static void test_seed(void) {
  double a[3], b[3], c[3];
  char msg[256];
  bb_opt_result r1, r2;
  quad q = make_quad();
  BB_CHECK(run_quad(&q, 0, 0, "GN_ISRES", 300, a, &r1, msg) == BB_OK);
  q = make_quad();
  BB_CHECK(run_quad(&q, 0, 0, "GN_ISRES", 300, b, &r2, msg) == BB_OK);
  BB_CHECK(memcmp(a, b, sizeof a) == 0 && r1.f == r2.f);
  {
    bb_opt_problem p = quad_problem(&q, 0, 0);
    bb_opt *o;
    c[0] = 1.5;
    c[1] = 1.5;
    c[2] = -1.5;
    BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
    BB_CHECK(bb_opt_set_algorithm(o, "gn_isres", msg, sizeof msg) == BB_OK); /* any case */
    bb_opt_set_maxeval(o, 300);
    bb_opt_set_seed(o, 2);
    BB_CHECK(bb_opt_run(o, c, &r2, msg, sizeof msg) == BB_OK);
    BB_CHECK(memcmp(a, c, sizeof a) != 0);
    bb_opt_free(o);
  }
}

static void test_refusals(void) {
  quad q = make_quad();
  bb_opt_problem p = quad_problem(&q, 1, 0);
  bb_opt *o;
  char msg[256];
  double x[3] = {0.0, 0.0, 0.0}, lo[3] = {-2.0, -HUGE_VAL, -2.0}, bad[3] = {3.0, 0.0, 0.0};
  bb_opt_result res;
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
  BB_CHECK(strcmp(bb_opt_get_algorithm(o), "LN_COBYLA") == 0); /* default: constraints */
  BB_CHECK(bb_opt_set_algorithm(o, "LN_FOO", msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK(strstr(msg, "unknown NLopt algorithm 'LN_FOO'") != NULL);
  BB_CHECK(bb_opt_set_algorithm(o, "LN_BOBYQA", msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(strstr(msg, "LN_BOBYQA takes no nonlinear constraints") != NULL);
  BB_CHECK(bb_opt_set_algorithm(o, "LN_SBPLX", msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(bb_opt_set_algorithm(o, "LD_SLSQP", msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(strstr(msg, "needs gradients") != NULL);
  BB_CHECK(bb_opt_set_algorithm(o, "GD_STOGO", msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK(strstr(msg, "not compiled") != NULL);
  BB_CHECK(bb_opt_set_local_algorithm(o, "GN_ISRES", msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK(strstr(msg, "not a local optimizer") != NULL);
  BB_CHECK(bb_opt_set_algorithm(o, "NLOPT_GN_ISRES", msg, sizeof msg) == BB_OK);
  BB_CHECK(bb_opt_run(o, x, &res, msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(strstr(msg, "set maxeval or maxtime") != NULL && q.calls == 0);
  BB_CHECK(bb_opt_set_algorithm(o, "LN_COBYLA", msg, sizeof msg) == BB_OK);
  BB_CHECK(bb_opt_run(o, bad, &res, msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK(strstr(msg, "x0: a = 3 is outside its bounds [-2, 2]") != NULL);
  BB_CHECK(bb_opt_set_xtol_rel(o, -1.0) == BB_ERR_RANGE);
  BB_CHECK(bb_opt_set_ftol_abs(o, NAN) == BB_ERR_RANGE);
  BB_CHECK(bb_opt_set_maxtime(o, HUGE_VAL) == BB_ERR_RANGE);
  BB_CHECK(bb_opt_set_stopval(o, NAN) == BB_ERR_RANGE);
  bb_opt_free(o);
  /* A global algorithm needs finite bounds. */
  p.lower = lo;
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
  BB_CHECK(bb_opt_set_algorithm(o, "GN_ISRES", msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(strstr(msg, "needs finite bounds, but b has [-inf, 2]") != NULL);
  bb_opt_free(o);
  /* Bad problems. */
  p = quad_problem(&q, 0, 0);
  p.n = 0;
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_ERR_RANGE && o == NULL);
  p = quad_problem(&q, 0, 0);
  lo[0] = 2.5;
  lo[1] = -2.0;
  p.lower = lo;
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK(strstr(msg, "bounds of a: lower (2.5) must not exceed upper (2)") != NULL);
  lo[0] = NAN;
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_ERR_NONFINITE);
  p.eval = NULL;
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_ERR_NULL);
  BB_CHECK(bb_opt_create(NULL, &o, msg, sizeof msg) == BB_ERR_NULL);
  bb_opt_free(NULL);
  /* The algorithm list. */
  {
    const char *desc = NULL;
    int i, found = 0;
    for (i = 0; bb_opt_algorithm_name(i, &desc) != NULL; i++)
      found += strcmp(bb_opt_algorithm_name(i, NULL), "LD_SLSQP") == 0 &&
               strstr(desc, "SQP") != NULL;
    BB_CHECK(found == 1 && i == (int)NLOPT_NUM_ALGORITHMS);
    BB_CHECK(bb_opt_algorithm_name(-1, NULL) == NULL);
  }
}

/* ---- set-point cross-check ------------------------------------------------------------------- */

typedef struct sp_problem {
  const bb_leg *leg;
  int joint;
  double q[3], target;
} sp_problem;

/* f(theta) = (tau_joint(q, theta) - target)^2 with its exact derivative. */
static int sp_eval(size_t n, const double *x, double *f, double *grad, size_t m, double *c,
                   double *cgrad, void *data) {
  const sp_problem *s = (const sp_problem *)data;
  double th[3] = {0.0, 0.0, 0.0}, r;
  bb_leg_out o;
  (void)n, (void)m, (void)c, (void)cgrad;
  th[s->joint] = x[0];
  bb_leg_eval(s->leg, s->q, th, NULL, NULL, &o);
  r = o.tau_joint[s->joint] - s->target;
  *f = r * r;
  if (grad) grad[0] = 2.0 * r * o.dtau_joint[s->joint][3 + s->joint];
  return BB_OK;
}

static void test_setpoint_cross_check(void) {
  static const char *const names[1] = {"theta"};
  bb_preset pre;
  bb_leg leg;
  tst_rng r = {31};
  int i, compared = 0;
  double worst = 0.0;
  bb_preset_default(&pre);
  BB_CHECK(bb_preset_leg(&pre, 4, &leg, NULL, 0) == BB_OK);
  for (i = 0; i < 60; i++) {
    sp_problem sp;
    bb_opt_problem p;
    bb_opt *o;
    bb_opt_result res;
    double closed, x, lo, hi;
    char msg[256];
    sp.leg = &leg;
    sp.joint = i % 3;
    sp.q[0] = tst_uniform(&r, -0.2, 0.6);
    sp.q[1] = tst_uniform(&r, -1.4, -0.1);
    sp.q[2] = tst_uniform(&r, -0.5, 0.4);
    sp.target = tst_uniform(&r, -30.0, 30.0);
    if (bb_leg_setpoint(&leg, sp.joint, sp.q, sp.target, &closed, msg, sizeof msg) != BB_OK)
      continue;
    /* Search an asymmetric bracket up to 1.8 rad wide around the answer, cut just above the
     * angle where a u-SEA's tendon turns slack (there and below the residual is flat, and a
     * local method stops on the flat: the set-point equation has no unique solution there). */
    lo = closed - 0.7;
    if (sp.joint > 0) {
      bb_leg alone = leg;
      double taut;
      alone.enabled = BB_MASK(sp.joint == 1 ? BB_VAS : BB_SOL);
      /* No answer: the tendon is taut already at theta = 0. */
      if (bb_leg_setpoint(&alone, sp.joint, sp.q, 0.0, &taut, NULL, 0) != BB_OK) taut = 0.0;
      lo = fmax(lo, taut + 0.05 * (closed - taut));
    }
    hi = closed + 1.1;
    p = one_var(&lo, &hi, sp_eval, &sp, names);
    x = lo + (i % 2 ? 0.1 : 0.9) * (hi - lo);
    BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
    BB_CHECK(bb_opt_set_algorithm(o, i % 4 < 2 ? "LD_SLSQP" : "LN_BOBYQA", msg, sizeof msg) ==
             BB_OK);
    bb_opt_set_xtol_rel(o, 1e-12);
    bb_opt_set_ftol_abs(o, 1e-24);
    BB_CHECK_MSG(bb_opt_run(o, &x, &res, msg, sizeof msg) == BB_OK, "%s", msg);
    bb_opt_free(o);
    /* Unique where the torque depends on theta (taut): the closed form is the minimiser. */
    if (fabs(x - closed) > worst) worst = fabs(x - closed);
    BB_CHECK_MSG(fabs(x - closed) < 1e-6,
                 "joint %d: %s %.12g vs closed form %.12g (f %g, %s, %zu evaluations)", sp.joint,
                 res.algorithm, x, closed, res.f, bb_opt_status_name(res.status), res.evaluations);
    compared++;
  }
  BB_CHECK(compared >= 20);
  printf("  %d set-points: NLopt's minimiser of the squared residual within %.2g rad of the "
         "closed form\n",
         compared, worst);
}

int main(void) {
  BB_RUN(test_status_names);
  BB_RUN(test_algorithms_converge);
  BB_RUN(test_constraints);
  BB_RUN(test_scaling);
  BB_RUN(test_objective_scaling);
  BB_RUN(test_budget);
  BB_RUN(test_early_stop_and_history);
  BB_RUN(test_eval_errors);
  BB_RUN(test_seed);
  BB_RUN(test_refusals);
  BB_RUN(test_setpoint_cross_check);
  return tst_summary("test_design");
}
