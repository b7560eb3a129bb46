/*
 * Tests of csrc/bb_fit.c, the curve fit.
 *
 *  - targets made from known parameters are recovered to 1e-6 (relative; absolute 1e-6 rad for
 *    rest angles) from a different start, for a u-SEA (torque at one motor angle; torque at two
 *    motor angles, which separates q0 from r_m; motor torque; stiffness over taut points), a
 *    passive tendon and a biarticular tendon (torques of both joints; stiffness).
 *    Identifiable sets: the tendon length depends on |fixed|, |attach| and the angle between
 *    them only (rotating both leaves it unchanged), so at most three of the four point
 *    coordinates; q0 and r_m enter only through L(q0) - |theta| r_m, so both only with two or
 *    more motor angles; q0_1 and q0_2 only through L(q10, q20), so one of them;
 *  - the objective's gradient and the constraint Jacobian match central differences;
 *  - the values without derivatives (bb_fit_values, bb_fit_eval without grad) are bit for bit
 *    those the gradient kernels report;
 *  - bad fits are refused with messages naming the argument and the rule, among them bounds
 *    that let the tendon reach zero length; bounds right next to that limit still give finite
 *    objectives everywhere;
 *  - the attachment-radius constraints hold at the answer.
 */
#include <string.h>

#include "bb_test.h"
#include "biobiped/biobiped.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define NQ 46

static double qs[NQ * 2], bs[NQ * 2], target[NQ * 3 * 2];

static bb_mono vas_start(void) {
  bb_preset p;
  bb_mono m;
  bb_preset_default(&p);
  BB_CHECK(bb_preset_mono(&p, BB_VAS, 5, 15000.0, -60.0 * DEG, &m, NULL, 0) == BB_OK);
  return m;
}

/* Knee angles from -90 to 0 deg (twice over with the second motor angle when ntheta = 2). */
static size_t fill_points(int ntheta, double th1, double th2) {
  size_t i, n = 0;
  int t;
  for (t = 0; t < ntheta; t++)
    for (i = 0; i < NQ; i++, n++) {
      qs[n] = (-90.0 + 2.0 * (double)i) * DEG;
      bs[n] = t == 0 ? th1 : th2;
    }
  return n;
}

/* Keep only the points where the tendon is taut (by 1 mm) both at the truth and at the start:
 * the stiffness jumps from -k L'^2 to 0 where a tendon turns slack, so a stiffness objective
 * over such points is discontinuous in the parameters. */
static void keep_taut(bb_fit *fit, const double *truth) {
  double x0[BB_FIT_MAXVARY];
  size_t i, kept = 0;
  bb_fit_start(fit, x0);
  for (i = 0; i < fit->npoint; i++) {
    double dl[2];
    int s;
    for (s = 0; s < 2; s++) {
      bb_mono m;
      bb_biart b;
      BB_CHECK(bb_fit_apply(fit, s ? truth : x0, &m, &b, NULL, 0) == BB_OK);
      if (fit->kind == BB_FIT_BIART) {
        bb_biart_out o;
        bb_biart_eval(&b, fit->q[i], fit->b[i], &o);
        dl[s] = o.elongation;
      } else {
        bb_mono_out o;
        bb_mono_eval(&m, fit->q[i], fit->b ? fit->b[i] : 0.0, &o);
        dl[s] = o.elongation;
      }
    }
    if (dl[0] > 1e-3 && dl[1] > 1e-3) {
      qs[kept] = fit->q[i];
      bs[kept] = fit->b ? fit->b[i] : 0.0;
      kept++;
    }
  }
  BB_CHECK(kept >= 10);
  fit->npoint = kept;
}

/* Fit, run with LD_SLSQP (the default) and tight tolerances, return the worst error. */
static double run_fit(bb_fit *fit, const double *truth, const char *what) {
  bb_opt_problem p;
  bb_opt *o;
  bb_opt_result res;
  double x[BB_FIT_MAXVARY], worst = 0.0;
  char msg[256];
  size_t j;
  BB_CHECK_MSG(bb_fit_setup(fit, msg, sizeof msg) == BB_OK, "%s: %s", what, msg);
  BB_CHECK(bb_fit_values(fit, truth, target) == BB_OK);
  bb_fit_problem(fit, &p);
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
  BB_CHECK(strcmp(bb_opt_get_algorithm(o), "LD_SLSQP") == 0);
  bb_opt_set_xtol_rel(o, 1e-14);
  bb_opt_set_ftol_abs(o, 1e-30);
  bb_opt_set_maxeval(o, 3000);
  bb_fit_start(fit, x);
  BB_CHECK_MSG(bb_opt_run(o, x, &res, msg, sizeof msg) == BB_OK, "%s: %s", what, msg);
  for (j = 0; j < fit->nvary; j++) {
    const int angle = strncmp(fit->names[j], "q0", 2) == 0;
    const double e = fabs(x[j] - truth[j]) / (angle ? 1.0 : fabs(truth[j]));
    if (e > worst) worst = e;
    BB_CHECK_MSG(e < 1e-6, "%s: %s = %.12g, want %.12g", what, fit->names[j], x[j], truth[j]);
  }
  printf("  %-34s %zu parameters: %4zu evaluations, f %.3g -> %.3g, worst error %.1e, %s\n",
         what, fit->nvary, res.evaluations, res.f_start, res.f, worst,
         bb_opt_status_name(res.status));
  bb_opt_free(o);
  return worst;
}

/* A fit of the tau_joint over the sample arrays; a u-SEA starts as Table III's VAS, other
 * kinds get their structure from the caller. */
static bb_fit make_fit(int kind, const int *vary, size_t nvary, const double *lo,
                       const double *hi) {
  bb_fit f;
  memset(&f, 0, sizeof f);
  f.kind = kind;
  if (kind == BB_FIT_USEA) f.mono = vas_start();
  f.quantity = BB_FIT_TAU_JOINT;
  f.q = qs;
  f.b = kind == BB_FIT_PASSIVE ? NULL : bs;
  f.target = target;
  f.vary = vary;
  f.nvary = nvary;
  f.lower = lo;
  f.upper = hi;
  return f;
}

static bb_fit usea_fit(const int *vary, size_t nvary, const double *lo, const double *hi) {
  return make_fit(BB_FIT_USEA, vary, nvary, lo, hi);
}

static void test_recover_usea(void) {
  /* k, attach (x, y), q0 at one motor angle; the fixed point and r_m stay. */
  static const int vary[5] = {BB_MONO_K, BB_MONO_ATTACH_X, BB_MONO_ATTACH_Y, BB_MONO_Q0,
                              BB_MONO_R_M};
  const double lo[5] = {1000.0, 0.01, 0.01, -1.6, 0.005}, hi[5] = {50000.0, 0.08, 0.08, 0.5, 0.05};
  const double truth[5] = {11000.0, 0.052, 0.031, -0.95, 0.024};
  bb_fit f = usea_fit(vary, 4, lo, hi);
  f.npoint = fill_points(1, 0.6, 0.0);
  run_fit(&f, truth, "u-SEA tau_joint, one theta");
  /* With two motor angles r_m separates from q0. */
  f = usea_fit(vary, 5, lo, hi);
  f.npoint = fill_points(2, 0.3, 1.1);
  run_fit(&f, truth, "u-SEA tau_joint, two theta, + r_m");
  /* The stiffness -k (L'^2 + dl L'') sees q0 only through the small dl L'' term (a fit of q0
   * from the stiffness stops on its bound, f down by 4e3 but not to 0): k and the attachment. */
  f = usea_fit(vary, 3, lo, hi);
  f.quantity = BB_FIT_STIFFNESS;
  f.npoint = fill_points(1, 1.6, 0.0);
  keep_taut(&f, truth);
  run_fit(&f, truth, "u-SEA stiffness (taut points)");
  /* The motor torque: k, r_m and the attachment (through L), weighted. */
  {
    static const int vm[4] = {BB_MONO_K, BB_MONO_ATTACH_X, BB_MONO_ATTACH_Y, BB_MONO_R_M};
    const double lm[4] = {1000.0, 0.01, 0.01, 0.005}, hm[4] = {50000.0, 0.08, 0.08, 0.05};
    const double tm[4] = {11000.0, 0.052, 0.031, 0.024};
    double w[NQ * 2];
    size_t i;
    f = usea_fit(vm, 4, lm, hm);
    f.quantity = BB_FIT_TAU_MOTOR;
    f.npoint = fill_points(2, 0.8, 1.4);
    for (i = 0; i < f.npoint; i++) w[i] = 1.0 + (double)(i % 3);
    f.weight = w;
    run_fit(&f, tm, "u-SEA tau_motor, weighted");
  }
}

static void test_recover_passive_and_biart(void) {
  bb_preset pre;
  bb_fit f;
  bb_preset_default(&pre);
  {
    /* PL: k, the fixed point and q0 (the attachment stays: three point coordinates at most). */
    static const int vary[4] = {BB_MONO_K, BB_MONO_FIXED_X, BB_MONO_FIXED_Y, BB_MONO_Q0};
    const double lo[4] = {1000.0, -0.06, 0.06, -1.6}, hi[4] = {30000.0, 0.0, 0.14, 0.2};
    const double truth[4] = {6000.0, -0.018, 0.115, -1.2};
    f = make_fit(BB_FIT_PASSIVE, vary, 4, lo, hi);
    BB_CHECK(bb_preset_mono(&pre, BB_PL, 3, 8000.0, -60.0 * DEG, &f.mono, NULL, 0) == BB_OK);
    f.npoint = fill_points(1, 0.0, 0.0);
    run_fit(&f, truth, "passive tau_joint");
  }
  {
    /* GAS over a (knee, ankle) grid: k, the heel attachment and the ankle rest angle. */
    static const int vary[4] = {BB_BIART_K, BB_BIART_ATTACH_X, BB_BIART_ATTACH_Y,
                                BB_BIART_Q0_2};
    const double lo[4] = {1000.0, -0.08, -0.05, -1.0}, hi[4] = {30000.0, -0.01, 0.01, 0.6};
    const double truth[4] = {9000.0, -0.05, -0.012, 0.1};
    size_t i, j, n = 0;
    for (i = 0; i < 9; i++)
      for (j = 0; j < 9; j++, n++) {
        qs[n] = (-90.0 + 11.0 * (double)i) * DEG;
        bs[n] = (-40.0 + 10.0 * (double)j) * DEG;
      }
    f = make_fit(BB_FIT_BIART, vary, 4, lo, hi);
    BB_CHECK(bb_preset_biart(&pre, BB_GAS, 1, 1, 8000.0, -45.0 * DEG, -10.0 * DEG, &f.biart, NULL,
                             0) == BB_OK);
    f.npoint = n;
    run_fit(&f, truth, "biarticular tau_joint (both joints)");
    f.quantity = BB_FIT_STIFFNESS;
    keep_taut(&f, truth);
    run_fit(&f, truth, "biarticular stiffness (taut points)");
  }
}

/* The objective's gradient and the constraints' Jacobian against central differences. */
static void test_fit_gradient(void) {
  static const int vary[5] = {BB_MONO_K, BB_MONO_ATTACH_X, BB_MONO_ATTACH_Y, BB_MONO_Q0,
                              BB_MONO_R_M};
  const double lo[5] = {1000.0, 0.01, 0.01, -1.6, 0.005}, hi[5] = {50000.0, 0.08, 0.08, 0.5, 0.05};
  const double truth[5] = {11000.0, 0.052, 0.031, -0.95, 0.024};
  tst_rng r = {41};
  bb_fit f = usea_fit(vary, 5, lo, hi);
  double worst = 0.0;
  int t, j;
  f.npoint = fill_points(2, 0.3, 1.1);
  f.attach_radius[0] = 0.03;
  f.attach_radius[1] = 0.07;
  BB_CHECK(bb_fit_setup(&f, NULL, 0) == BB_OK && f.ncon == 2);
  BB_CHECK(bb_fit_values(&f, truth, target) == BB_OK);
  for (t = 0; t < 200; t++) {
    double x[5], g[5], c[2], cg[10], fv;
    for (j = 0; j < 5; j++) {
      const double pad = 0.01 * (hi[j] - lo[j]);
      x[j] = tst_uniform(&r, lo[j] + pad, hi[j] - pad);
    }
    BB_CHECK(bb_fit_eval(5, x, &fv, g, 2, c, cg, &f) == BB_OK);
    for (j = 0; j < 5; j++) {
      const double h = 1e-7 * (hi[j] - lo[j]);
      double xp[5], xm[5], fp, fm, cp[2], cm[2], fd, e;
      memcpy(xp, x, sizeof x);
      memcpy(xm, x, sizeof x);
      xp[j] += h;
      xm[j] -= h;
      bb_fit_eval(5, xp, &fp, NULL, 2, cp, NULL, &f);
      bb_fit_eval(5, xm, &fm, NULL, 2, cm, NULL, &f);
      fd = (fp - fm) / (2 * h);
      /* Scale: the objective over the parameter's range. */
      e = fabs(fd - g[j]) / (fabs(g[j]) + fabs(fv) / (hi[j] - lo[j]));
      if (e > worst) worst = e;
      BB_CHECK_MSG(e < 1e-5, "d f / d %s: %.10g vs FD %.10g", f.names[j], g[j], fd);
      BB_CHECK_CLOSE(cg[j], (cp[0] - cm[0]) / (2 * h), 1e-6, 1.0 / (hi[j] - lo[j]));
      BB_CHECK_CLOSE(cg[5 + j], (cp[1] - cm[1]) / (2 * h), 1e-6, 1.0 / (hi[j] - lo[j]));
    }
  }
  printf("  objective gradient vs central differences at 200 designs: max relative error %.2g\n",
         worst);
}

/* The values at one design as bb_fit_values gives them, bit for bit against what the gradient
 * kernels (bb_*_param_grad) report alongside their derivatives; and bb_fit_eval's objective is
 * the same with and without the gradient. */
static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

static void check_values_paths(bb_fit *f, tst_rng *r, const char *what) {
  double y[NQ * 2 * 3], x[BB_FIT_MAXVARY], g[BB_FIT_MAXVARY];
  size_t i, j, same = 0, total = 0;
  int t;
  BB_CHECK_MSG(bb_fit_setup(f, NULL, 0) == BB_OK, "%s", what);
  for (i = 0; i < f->npoint * f->ncomp; i++) target[i] = 0.01 * (double)(i % 7);
  for (t = 0; t < 20; t++) {
    bb_mono m;
    bb_biart b;
    double fg, fn;
    for (j = 0; j < f->nvary; j++) x[j] = tst_uniform(r, f->lower[j], f->upper[j]);
    BB_CHECK(bb_fit_values(f, x, y) == BB_OK);
    BB_CHECK(bb_fit_apply(f, x, &m, &b, NULL, 0) == BB_OK);
    for (i = 0; i < f->npoint; i++) {
      double want[3];
      size_t c;
      if (f->kind == BB_FIT_BIART) {
        bb_biart_out o;
        bb_biart_grad gr;
        bb_biart_param_grad(&b, f->q[i], f->b[i], &o, &gr);
        want[0] = f->quantity == BB_FIT_TAU_JOINT ? o.tau_joint[0] : o.stiffness[0][0];
        want[1] = f->quantity == BB_FIT_TAU_JOINT ? o.tau_joint[1] : o.stiffness[0][1];
        want[2] = o.stiffness[1][1];
      } else {
        bb_mono_out o;
        bb_mono_grad gr;
        bb_mono_param_grad(&m, f->q[i], f->kind == BB_FIT_USEA ? f->b[i] : 0.0, &o, &gr);
        want[0] = f->quantity == BB_FIT_TAU_MOTOR   ? o.tau_motor
                  : f->quantity == BB_FIT_STIFFNESS ? o.dtau_joint_dq
                                                    : o.tau_joint;
      }
      for (c = 0; c < f->ncomp; c++, total++)
        same += (size_t)same_bits(y[i * f->ncomp + c], want[c]);
    }
    BB_CHECK(bb_fit_eval(f->nvary, x, &fg, g, 0, NULL, NULL, f) == BB_OK);
    BB_CHECK(bb_fit_eval(f->nvary, x, &fn, NULL, 0, NULL, NULL, f) == BB_OK);
    BB_CHECK_MSG(same_bits(fg, fn), "%s: f %.17g with the gradient, %.17g without", what, fg, fn);
  }
  BB_CHECK_MSG(same == total, "%s: %zu of %zu values differ from the gradient path", what,
               total - same, total);
}

static void test_values_match_gradient_path(void) {
  static const int vu[5] = {BB_MONO_K, BB_MONO_ATTACH_X, BB_MONO_ATTACH_Y, BB_MONO_Q0,
                            BB_MONO_R_M};
  const double lu[5] = {1000.0, 0.01, 0.01, -1.6, 0.005}, hu[5] = {50000.0, 0.08, 0.08, 0.5, 0.05};
  static const int vp[4] = {BB_MONO_K, BB_MONO_FIXED_X, BB_MONO_FIXED_Y, BB_MONO_Q0};
  const double lp[4] = {1000.0, -0.06, 0.06, -1.6}, hp[4] = {30000.0, 0.0, 0.14, 0.2};
  static const int vb[4] = {BB_BIART_K, BB_BIART_ATTACH_X, BB_BIART_ATTACH_Y, BB_BIART_Q0_2};
  const double lb[4] = {1000.0, -0.08, -0.05, -1.0}, hb[4] = {30000.0, -0.01, 0.01, 0.6};
  static const int quantity[3] = {BB_FIT_TAU_JOINT, BB_FIT_TAU_MOTOR, BB_FIT_STIFFNESS};
  tst_rng r = {7};
  bb_preset pre;
  bb_fit f;
  size_t i, j, n = 0;
  int k;
  bb_preset_default(&pre);
  for (k = 0; k < 3; k++) {
    f = usea_fit(vu, 5, lu, hu);
    f.quantity = quantity[k];
    f.npoint = fill_points(2, 0.3, -1.1);
    check_values_paths(&f, &r, "u-SEA");
  }
  for (k = 0; k < 3; k += 2) {
    f = make_fit(BB_FIT_PASSIVE, vp, 4, lp, hp);
    BB_CHECK(bb_preset_mono(&pre, BB_PL, 3, 8000.0, -60.0 * DEG, &f.mono, NULL, 0) == BB_OK);
    f.quantity = quantity[k];
    f.npoint = fill_points(1, 0.0, 0.0);
    check_values_paths(&f, &r, "passive");
  }
  for (i = 0; i < 9; i++)
    for (j = 0; j < 9; j++, n++) {
      qs[n] = (-90.0 + 11.0 * (double)i) * DEG;
      bs[n] = (-40.0 + 10.0 * (double)j) * DEG;
    }
  for (k = 0; k < 3; k += 2) {
    f = make_fit(BB_FIT_BIART, vb, 4, lb, hb);
    BB_CHECK(bb_preset_biart(&pre, BB_GAS, 1, 1, 8000.0, -45.0 * DEG, -10.0 * DEG, &f.biart, NULL,
                             0) == BB_OK);
    f.quantity = quantity[k];
    f.npoint = n;
    check_values_paths(&f, &r, "biarticular");
  }
}

static void expect_refused(bb_fit *f, int code, const char *text) {
  char msg[256];
  int rc = bb_fit_setup(f, msg, sizeof msg);
  BB_CHECK_MSG(rc == code && strstr(msg, text) != NULL, "got %d '%s', want %d '%s'", rc, msg, code,
               text);
}

static void test_refusals(void) {
  static const int vary[4] = {BB_MONO_K, BB_MONO_ATTACH_X, BB_MONO_ATTACH_Y, BB_MONO_Q0};
  static const int twice[2] = {BB_MONO_K, BB_MONO_K}, rm[1] = {BB_MONO_R_M}, bad[1] = {7};
  double lo[4] = {1000.0, 0.01, 0.01, -1.6}, hi[4] = {50000.0, 0.08, 0.08, 0.5};
  double w[NQ];
  bb_fit f = usea_fit(vary, 4, lo, hi);
  size_t i;
  f.npoint = fill_points(1, 0.6, 0.0);
  for (i = 0; i < NQ; i++) target[i] = 1.0;
  BB_CHECK(bb_fit_setup(&f, NULL, 0) == BB_OK);
  f.nvary = 0;
  expect_refused(&f, BB_ERR_RANGE, "vary: no parameter to vary");
  f = usea_fit(twice, 2, lo, hi);
  f.npoint = NQ;
  expect_refused(&f, BB_ERR_INVALID, "vary: k is named twice");
  f = usea_fit(bad, 1, lo, hi);
  f.npoint = NQ;
  expect_refused(&f, BB_ERR_RANGE, "vary[0]: 7 is not a parameter index (0..6)");
  f = usea_fit(rm, 1, lo, hi);
  f.npoint = NQ;
  f.kind = BB_FIT_PASSIVE;
  f.mono.r_m = 0.0;
  expect_refused(&f, BB_ERR_INVALID, "r_m is not a parameter of a passive tendon");
  f.quantity = BB_FIT_TAU_MOTOR;
  expect_refused(&f, BB_ERR_INVALID, "quantity");
  f = usea_fit(vary, 4, lo, hi);
  f.npoint = NQ;
  lo[3] = 0.6;
  expect_refused(&f, BB_ERR_RANGE, "bounds of q0: low (0.6) must not exceed high (0.5)");
  lo[3] = -1.6;
  lo[0] = -5.0;
  expect_refused(&f, BB_ERR_NEGATIVE, "bounds of k: low (-5) must be >= 0");
  lo[0] = 1000.0;
  hi[1] = HUGE_VAL;
  expect_refused(&f, BB_ERR_NONFINITE, "bounds of attach_x: both must be finite");
  /* |fixed| = 0.154 m: an attachment box reaching past that radius is refused. */
  hi[1] = 0.15;
  hi[2] = 0.15;
  expect_refused(&f, BB_ERR_GEOMETRY, "can reach zero length");
  hi[1] = hi[2] = 0.08;
  target[5] = NAN;
  expect_refused(&f, BB_ERR_NONFINITE, "target: element 5 is nan");
  target[5] = 1.0;
  for (i = 0; i < NQ; i++) w[i] = 1.0;
  w[3] = -1.0;
  f.weight = w;
  expect_refused(&f, BB_ERR_NEGATIVE, "weights: element 3 is -1");
  f.weight = NULL;
  f.npoint = 0;
  expect_refused(&f, BB_ERR_RANGE, "need at least one sample point");
  f.npoint = NQ;
  f.attach_radius[0] = 0.07;
  f.attach_radius[1] = 0.05;
  expect_refused(&f, BB_ERR_RANGE, "attach_radius: need 0 <= r_min <= r_max");
  /* Radius limits whose constraint scaling 1 / r_max^2 overflows (fuzzing/README.md, F2). */
  f.attach_radius[0] = 0.0;
  f.attach_radius[1] = 1.2e-319;
  expect_refused(&f, BB_ERR_RANGE, "attach_radius: need 0 <= r_min <= r_max");
  f.attach_radius[1] = 1e300;
  expect_refused(&f, BB_ERR_RANGE, "attach_radius: need 0 <= r_min <= r_max");
  f.attach_radius[1] = 0.0;
  f.mono.k = -1.0;
  expect_refused(&f, BB_ERR_NEGATIVE, "structure: k: must be >= 0");
  /* Bounds that leave set-up's ranges (tendon.h): a design inside them would fail set-up
   * (fuzzing/README.md, F3). */
  {
    static const int vk[1] = {BB_MONO_K}, vq[1] = {BB_MONO_Q0}, vx[1] = {BB_MONO_ATTACH_X};
    const double lk[1] = {0.0}, hk[1] = {1e300}, lq[1] = {-7.0}, hq[1] = {0.0};
    const double lx[1] = {0.0}, hx[1] = {11.0};
    bb_fit g = f;
    g.mono.k = 15000.0; /* f's structure was made invalid above */
    g.nvary = 1;
    g.vary = vk;
    g.lower = lk;
    g.upper = hk;
    expect_refused(&g, BB_ERR_RANGE, "bounds of k: high (1e+300) must not exceed");
    g.vary = vq;
    g.lower = lq;
    g.upper = hq;
    expect_refused(&g, BB_ERR_RANGE, "bounds of q0: [-7, 0] must lie within");
    g.vary = vx;
    g.lower = lx;
    g.upper = hx;
    expect_refused(&g, BB_ERR_RANGE, "bounds of attach_x: a point up to");
  }
  /* A biarticular box that lets the circles touch. */
  {
    static const int vb[2] = {BB_BIART_OFFSET_X, BB_BIART_OFFSET_Y};
    const double lb[2] = {-0.05, -0.3}, hb[2] = {0.05, 0.0};
    bb_preset pre;
    bb_preset_default(&pre);
    f = make_fit(BB_FIT_BIART, vb, 2, lb, hb);
    BB_CHECK(bb_preset_biart(&pre, BB_GAS, 1, 1, 8000.0, 0.0, 0.0, &f.biart, NULL, 0) == BB_OK);
    f.npoint = 1;
    expect_refused(&f, BB_ERR_GEOMETRY, "|offset| > |fixed| + |attach|");
  }
}

/* Bounds right next to the zero-length limit: every design in them evaluates to a finite
 * objective, and a fit there runs normally. */
static void test_near_invalid_geometry(void) {
  static const int vary[3] = {BB_MONO_K, BB_MONO_ATTACH_X, BB_MONO_ATTACH_Y};
  bb_mono m = vas_start();
  const double rp = hypot(m.fixed[0], m.fixed[1]);
  /* |attach| up to rp (1 - 2e-6): just inside the refused region's edge. */
  const double side = rp * (1.0 - 2e-6) / sqrt(2.0);
  const double lo[3] = {1000.0, 0.0, 0.0}, hi[3] = {50000.0, side, side};
  tst_rng r = {43};
  bb_fit f = usea_fit(vary, 3, lo, hi);
  bb_opt_problem p;
  bb_opt *o;
  bb_opt_result res;
  double x[3], fv, g[3];
  char msg[256];
  int t;
  f.npoint = fill_points(1, 0.6, 0.0);
  memset(target, 0, sizeof target);
  target[0] = 20.0;
  BB_CHECK_MSG(bb_fit_setup(&f, msg, sizeof msg) == BB_OK, "%s", msg);
  for (t = 0; t < 2000; t++) {
    x[0] = tst_uniform(&r, lo[0], hi[0]);
    x[1] = t % 3 ? tst_uniform(&r, lo[1], hi[1]) : hi[1];
    x[2] = t % 3 ? tst_uniform(&r, lo[2], hi[2]) : hi[2];
    BB_CHECK(bb_fit_eval(3, x, &fv, g, 0, NULL, NULL, &f) == BB_OK);
    BB_CHECK(isfinite(fv) && isfinite(g[0]) && isfinite(g[1]) && isfinite(g[2]));
  }
  bb_fit_problem(&f, &p);
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
  bb_opt_set_maxeval(o, 300);
  bb_fit_start(&f, x);
  BB_CHECK_MSG(bb_opt_run(o, x, &res, msg, sizeof msg) == BB_OK, "%s", msg);
  BB_CHECK(isfinite(res.f) && res.f <= res.f_start);
  bb_opt_free(o);
  /* 1e-6 of rp further out is refused. */
  {
    const double side2 = rp * (1.0 + 1e-7) / sqrt(2.0);
    const double hi2[3] = {50000.0, side2, side2};
    f.upper = hi2;
    BB_CHECK(bb_fit_setup(&f, NULL, 0) == BB_ERR_GEOMETRY);
  }
}

static void test_attach_radius_constraint(void) {
  /* The true attachment lies 70 mm out; limited to 66.5 mm (AP5), the fit ends on the limit. */
  static const int vary[3] = {BB_MONO_K, BB_MONO_ATTACH_X, BB_MONO_ATTACH_Y};
  const double lo[3] = {1000.0, 0.0, 0.0}, hi[3] = {50000.0, 0.08, 0.08};
  const double truth[3] = {12000.0, 0.07 * cos(40 * DEG), 0.07 * sin(40 * DEG)};
  static const char *algs[3] = {"LD_SLSQP", "LD_MMA", "LN_COBYLA"};
  int a;
  for (a = 0; a < 3; a++) {
    bb_fit f = usea_fit(vary, 3, lo, hi);
    bb_opt_problem p;
    bb_opt *o;
    bb_opt_result res;
    double x[3];
    char msg[256];
    f.npoint = fill_points(1, 0.6, 0.0);
    f.attach_radius[0] = 0.0364;
    f.attach_radius[1] = 0.0665;
    BB_CHECK(bb_fit_setup(&f, msg, sizeof msg) == BB_OK && f.ncon == 2);
    BB_CHECK(bb_fit_values(&f, truth, target) == BB_OK);
    bb_fit_problem(&f, &p);
    BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
    BB_CHECK(bb_opt_set_algorithm(o, algs[a], msg, sizeof msg) == BB_OK);
    bb_opt_set_maxeval(o, 3000);
    bb_opt_set_xtol_rel(o, 1e-10);
    bb_fit_start(&f, x);
    BB_CHECK_MSG(bb_opt_run(o, x, &res, msg, sizeof msg) == BB_OK, "%s: %s", algs[a], msg);
    BB_CHECK_MSG(res.feasible && fabs(hypot(x[1], x[2]) - 0.0665) < 1e-6,
                 "%s: |attach| = %.9g, violation %g", algs[a], hypot(x[1], x[2]), res.violation);
    BB_CHECK(res.f > 0.0 && res.f < res.f_start);
    printf("  %-10s attachment held at %.6f m (limit 0.0665), f %.3g -> %.3g, %zu evaluations\n",
           algs[a], hypot(x[1], x[2]), res.f_start, res.f, res.evaluations);
    bb_opt_free(o);
  }
  /* Not varied, the attachment must already be inside the limits. */
  {
    static const int vk[1] = {BB_MONO_K};
    bb_fit f = usea_fit(vk, 1, lo, hi);
    f.npoint = NQ;
    f.attach_radius[0] = 0.0;
    f.attach_radius[1] = 0.05;
    expect_refused(&f, BB_ERR_RANGE, "attach_radius: the attachment point (not varied)");
    f.attach_radius[1] = 0.07;
    BB_CHECK(bb_fit_setup(&f, NULL, 0) == BB_OK && f.ncon == 0);
  }
}

/* bb_fit_apply gives the structure at x, set up. */
static void test_apply(void) {
  static const int vary[2] = {BB_MONO_Q0, BB_MONO_K};
  const double lo[2] = {-1.0, 0.0}, hi[2] = {1.0, 1e5}, x[2] = {0.25, 321.0};
  bb_fit f = usea_fit(vary, 2, lo, hi);
  bb_mono m;
  bb_mono_out o;
  f.npoint = fill_points(1, 0.6, 0.0);
  BB_CHECK(bb_fit_setup(&f, NULL, 0) == BB_OK);
  BB_CHECK(bb_fit_apply(&f, x, &m, NULL, NULL, 0) == BB_OK);
  BB_CHECK(m.q0 == 0.25 && m.k == 321.0 && m.attach[0] == f.mono.attach[0]);
  bb_mono_eval(&m, 0.25, 0.0, &o);
  BB_CHECK(o.elongation == 0.0);
  BB_CHECK(strcmp(f.names[0], "q0") == 0 && strcmp(f.names[1], "k") == 0);
}

int main(void) {
  BB_RUN(test_recover_usea);
  BB_RUN(test_recover_passive_and_biart);
  BB_RUN(test_fit_gradient);
  BB_RUN(test_values_match_gradient_path);
  BB_RUN(test_refusals);
  BB_RUN(test_near_invalid_geometry);
  BB_RUN(test_attach_radius_constraint);
  BB_RUN(test_apply);
  return tst_summary("test_fit");
}
