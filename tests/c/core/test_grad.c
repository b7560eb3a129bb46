/*
 * Tests of csrc/bb_grad.c: closed-form derivatives of torques and stiffness with respect to the
 * design parameters, against central finite differences.
 *
 *  - every parameter of random monoarticular (u-SEA and passive) and biarticular tendons, at
 *    random taut configurations at least 1e-4 m from the slack boundary: relative error below
 *    1e-6 of |derivative| + its natural scale (k R^2 per unit of the parameter, R the geometry's
 *    size), with the rest length re-derived by set-up for every perturbed design;
 *  - slack configurations give exactly zero derivatives;
 *  - the values written beside the gradient are those of bb_mono_eval / bb_biart_eval;
 *  - parameter names, indices and accessors agree.
 */
#include <string.h>

#include "bb_test.h"
#include "biobiped/biobiped.h"
#include "bb_random.h"

#define NCONF 10000

/* Step and unit of a parameter: k relative, lengths in m, angles in rad. */
static void step_unit(const char *name, double value, double R, double *h, double *unit) {
  if (strcmp(name, "k") == 0) {
    *h = 1e-6 * value;
    *unit = value;
  } else if (strncmp(name, "q0", 2) == 0) {
    *h = 1e-6;
    *unit = 1.0;
  } else {
    *h = 1e-6 * R;
    *unit = R;
  }
}

static double worst_mono = 0.0, worst_biart = 0.0;

/* Check one derivative: |an - fd| <= 1e-6 (|an| + scale). */
static void check_fd(double an, double fd, double scale, double *worst) {
  const double e = fabs(an - fd) / (fabs(an) + scale);
  if (e > *worst) *worst = e;
  BB_CHECK_CLOSE(an, fd, 1e-6, fabs(an) + scale);
}

static void test_mono_fd(void) {
  tst_rng r = {21};
  int i, p, checked = 0;
  for (i = 0; i < NCONF; i++) {
    const int motor = i % 2;
    const bb_mono m = random_mono(&r, motor);
    const double q = tst_uniform(&r, -PI, PI);
    const double th = motor ? tst_uniform(&r, -2 * PI, 2 * PI) : 0.0;
    const double R = hypot(m.fixed[0], m.fixed[1]) + hypot(m.attach[0], m.attach[1]);
    const double T = m.k * R * R; /* a torque scale [N m] */
    bb_mono_out o;
    bb_mono_grad g;
    int skip = 0;
    bb_mono_param_grad(&m, q, th, &o, &g);
    if (o.elongation < 1e-4) continue;
    for (p = 0; p < BB_MONO_NPARAM && !skip; p++) {
      const double v = bb_mono_param(&m, p);
      double h, unit;
      bb_mono mp = m, mm = m;
      bb_mono_out op, om;
      if (!motor && p == BB_MONO_R_M) continue;
      step_unit(bb_mono_param_name(p), v, R, &h, &unit);
      bb_mono_set_param(&mp, p, v + h);
      bb_mono_set_param(&mm, p, v - h);
      BB_CHECK(bb_mono_setup(&mp, NULL, 0) == BB_OK && bb_mono_setup(&mm, NULL, 0) == BB_OK);
      bb_mono_eval(&mp, q, th, &op);
      bb_mono_eval(&mm, q, th, &om);
      if (op.elongation <= 0.0 || om.elongation <= 0.0) {
        skip = 1;
        break;
      }
      check_fd(g.tau_joint[p], (op.tau_joint - om.tau_joint) / (2 * h), T / unit, &worst_mono);
      check_fd(g.tau_motor[p], (op.tau_motor - om.tau_motor) / (2 * h), T / unit, &worst_mono);
      check_fd(g.dtau_joint_dq[p], (op.dtau_joint_dq - om.dtau_joint_dq) / (2 * h), T / unit,
               &worst_mono);
    }
    checked += !skip;
  }
  BB_CHECK(checked > NCONF / 5);
  printf("  mono: %d taut configurations x 7 parameters x 3 outputs, max FD relative error %.3g\n",
         checked, worst_mono);
}

static void test_biart_fd(void) {
  tst_rng r = {22};
  int i, p, k, checked = 0;
  for (i = 0; i < NCONF; i++) {
    const bb_biart b = random_biart(&r);
    const double q1 = tst_uniform(&r, -PI, PI), q2 = tst_uniform(&r, -PI, PI);
    const double R = hypot(b.fixed[0], b.fixed[1]) + hypot(b.offset[0], b.offset[1]) +
                     hypot(b.attach[0], b.attach[1]);
    const double T = b.k * R * R;
    bb_biart_out o;
    bb_biart_grad g;
    int skip = 0;
    bb_biart_param_grad(&b, q1, q2, &o, &g);
    if (o.elongation < 1e-4) continue;
    for (p = 0; p < BB_BIART_NPARAM && !skip; p++) {
      const double v = bb_biart_param(&b, p);
      double h, unit, fd[5], an[5];
      bb_biart bp = b, bm = b;
      bb_biart_out op, om;
      step_unit(bb_biart_param_name(p), v, R, &h, &unit);
      bb_biart_set_param(&bp, p, v + h);
      bb_biart_set_param(&bm, p, v - h);
      BB_CHECK(bb_biart_setup(&bp, NULL, 0) == BB_OK && bb_biart_setup(&bm, NULL, 0) == BB_OK);
      bb_biart_eval(&bp, q1, q2, &op);
      bb_biart_eval(&bm, q1, q2, &om);
      if (op.elongation <= 0.0 || om.elongation <= 0.0) {
        skip = 1;
        break;
      }
      fd[0] = (op.tau_joint[0] - om.tau_joint[0]) / (2 * h);
      fd[1] = (op.tau_joint[1] - om.tau_joint[1]) / (2 * h);
      fd[2] = (op.stiffness[0][0] - om.stiffness[0][0]) / (2 * h);
      fd[3] = (op.stiffness[0][1] - om.stiffness[0][1]) / (2 * h);
      fd[4] = (op.stiffness[1][1] - om.stiffness[1][1]) / (2 * h);
      an[0] = g.tau_joint[0][p];
      an[1] = g.tau_joint[1][p];
      an[2] = g.stiffness[0][p];
      an[3] = g.stiffness[1][p];
      an[4] = g.stiffness[2][p];
      for (k = 0; k < 5; k++) check_fd(an[k], fd[k], T / unit, &worst_biart);
    }
    checked += !skip;
  }
  BB_CHECK(checked > NCONF / 5);
  printf("  biart: %d taut configurations x 9 parameters x 5 outputs, max FD relative error "
         "%.3g\n",
         checked, worst_biart);
}

/* Slack: every derivative exactly zero; taut: the values are the evaluation's. */
static void test_slack_and_values(void) {
  tst_rng r = {23};
  int i, p, slack_m = 0, slack_b = 0;
  for (i = 0; i < NCONF / 2; i++) {
    const bb_mono m = random_mono(&r, i % 2);
    const bb_biart b = random_biart(&r);
    const double q = tst_uniform(&r, -PI, PI), th = tst_uniform(&r, -1.0, 1.0);
    bb_mono_out om, em;
    bb_mono_grad gm;
    bb_biart_out ob, eb;
    bb_biart_grad gb;
    bb_mono_param_grad(&m, q, th, &om, &gm);
    bb_mono_eval(&m, q, th, &em);
    BB_CHECK(memcmp(&om, &em, sizeof om) == 0);
    if (em.elongation <= 0.0) {
      slack_m++;
      for (p = 0; p < BB_MONO_NPARAM; p++)
        BB_CHECK(gm.tau_joint[p] == 0.0 && gm.tau_motor[p] == 0.0 && gm.dtau_joint_dq[p] == 0.0);
    }
    bb_biart_param_grad(&b, q, th, &ob, &gb);
    bb_biart_eval(&b, q, th, &eb);
    BB_CHECK(memcmp(&ob, &eb, sizeof ob) == 0);
    if (eb.elongation <= 0.0) {
      slack_b++;
      for (p = 0; p < BB_BIART_NPARAM; p++)
        BB_CHECK(gb.tau_joint[0][p] == 0.0 && gb.tau_joint[1][p] == 0.0 &&
                 gb.stiffness[0][p] == 0.0 && gb.stiffness[1][p] == 0.0 &&
                 gb.stiffness[2][p] == 0.0);
    }
    /* At the rest configuration the tendon is exactly at rest: slack, zero derivatives. */
    bb_mono_param_grad(&m, m.q0, 0.0, &om, &gm);
    BB_CHECK(om.elongation == 0.0 && gm.tau_joint[BB_MONO_K] == 0.0);
  }
  BB_CHECK(slack_m > NCONF / 10 && slack_b > NCONF / 10);
  printf("  exact zeros at %d monoarticular and %d biarticular slack configurations\n", slack_m,
         slack_b);
}

static void test_names_and_accessors(void) {
  tst_rng r = {24};
  bb_mono m = random_mono(&r, 1);
  bb_biart b = random_biart(&r);
  int p;
  for (p = 0; p < BB_MONO_NPARAM; p++) {
    BB_CHECK(bb_mono_param_index(bb_mono_param_name(p)) == p);
    bb_mono_set_param(&m, p, 0.25 + p);
    BB_CHECK(bb_mono_param(&m, p) == 0.25 + p);
  }
  BB_CHECK(m.k == 0.25 && m.attach[0] == 1.25 && m.attach[1] == 2.25 && m.fixed[0] == 3.25 &&
           m.fixed[1] == 4.25 && m.q0 == 5.25 && m.r_m == 6.25);
  for (p = 0; p < BB_BIART_NPARAM; p++) {
    BB_CHECK(bb_biart_param_index(bb_biart_param_name(p)) == p);
    bb_biart_set_param(&b, p, 0.5 + p);
    BB_CHECK(bb_biart_param(&b, p) == 0.5 + p);
  }
  BB_CHECK(b.k == 0.5 && b.fixed[0] == 1.5 && b.fixed[1] == 2.5 && b.offset[0] == 3.5 &&
           b.offset[1] == 4.5 && b.attach[0] == 5.5 && b.attach[1] == 6.5 && b.q0[0] == 7.5 &&
           b.q0[1] == 8.5);
  BB_CHECK(bb_mono_param_name(7) == NULL && bb_mono_param_name(-1) == NULL);
  BB_CHECK(bb_biart_param_name(9) == NULL && bb_mono_param_index("q0_1") == -1);
  BB_CHECK(bb_biart_param_index("r_m") == -1 && bb_biart_param_index(NULL) == -1);
  BB_CHECK(strcmp(bb_biart_param_name(BB_BIART_Q0_2), "q0_2") == 0);
}

int main(void) {
  BB_RUN(test_mono_fd);
  BB_RUN(test_biart_fd);
  BB_RUN(test_slack_and_values);
  BB_RUN(test_names_and_accessors);
  return tst_summary("test_grad");
}
