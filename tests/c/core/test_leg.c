/*
 * Tests of csrc/bb_leg.c: joint output torques (24)-(26) and their Jacobians (22)-(23).
 */
#include <string.h>

#include "bb_test.h"
#include "biobiped/biobiped.h"

#define PI 3.14159265358979323846

static bb_leg all_structures(void) {
  bb_preset p;
  bb_leg leg;
  bb_preset_default(&p);
  BB_CHECK(bb_preset_leg(&p, 0, &leg, NULL, 0) == BB_OK);
  return leg;
}

/* The total is the sum of what each structure's own kernel gives. */
static void test_sum_of_structures(void) {
  bb_leg leg = all_structures();
  tst_rng r = {11};
  int i;
  for (i = 0; i < 2000; i++) {
    double q[3], th[3], qd[3], td[3], tj[3] = {0, 0, 0}, tm[3] = {0, 0, 0};
    bb_leg_out o;
    bb_bsea_out bs;
    bb_mono_out m;
    bb_biart_out b;
    int j;
    q[0] = tst_uniform(&r, -0.5, 0.8);
    q[1] = tst_uniform(&r, -1.6, 0.1);
    q[2] = tst_uniform(&r, -0.7, 0.6);
    for (j = 0; j < 3; j++) {
      th[j] = tst_uniform(&r, 0.0, 2.5);
      qd[j] = tst_uniform(&r, -5, 5);
      td[j] = tst_uniform(&r, -5, 5);
    }
    bb_leg_eval(&leg, q, th, qd, td, &o);
    bb_bsea_eval(&leg.glil, q[0], th[0], qd[0], td[0], &bs);
    tj[0] += bs.tau_joint;
    tm[0] += bs.tau_motor;
    bb_mono_eval(&leg.vas, q[1], th[1], &m);
    tj[1] += m.tau_joint;
    tm[1] += m.tau_motor;
    bb_mono_eval(&leg.sol, q[2], th[2], &m);
    tj[2] += m.tau_joint;
    tm[2] += m.tau_motor;
    bb_mono_eval(&leg.pl, q[1], 0.0, &m);
    tj[1] += m.tau_joint;
    bb_mono_eval(&leg.ta, q[2], 0.0, &m);
    tj[2] += m.tau_joint;
    bb_biart_eval(&leg.gas, q[1], q[2], &b);
    tj[1] += b.tau_joint[0];
    tj[2] += b.tau_joint[1];
    bb_biart_eval(&leg.rf, q[0], q[1], &b);
    tj[0] += b.tau_joint[0];
    tj[1] += b.tau_joint[1];
    bb_biart_eval(&leg.bf, q[0], q[1], &b);
    tj[0] += b.tau_joint[0];
    tj[1] += b.tau_joint[1];
    for (j = 0; j < 3; j++) {
      BB_CHECK_CLOSE(o.tau_joint[j], tj[j], 1e-12, 1.0 + fabs(tj[j]));
      BB_CHECK_CLOSE(o.tau_motor[j], tm[j], 1e-12, 1.0 + fabs(tm[j]));
    }
    /* Per-structure contributions add up to the totals. */
    {
      double sum[3] = {0, 0, 0};
      int s, j1, j2;
      for (s = 0; s < BB_NSTRUCT; s++) {
        BB_CHECK(bb_structure_joints(s, &j1, &j2) == BB_OK);
        sum[j1] += o.tau_struct[s][0];
        if (j2 >= 0) sum[j2] += o.tau_struct[s][1];
      }
      for (j = 0; j < 3; j++) BB_CHECK_CLOSE(sum[j], o.tau_joint[j], 1e-12, 1.0 + fabs(sum[j]));
    }
  }
}

/* Jacobians against central differences; the paper's sums are the row sums. */
static void test_jacobian(void) {
  bb_leg leg = all_structures();
  tst_rng r = {12};
  const double h = 1e-6;
  int i, checked = 0;
  leg.glil.d = 0.0;
  for (i = 0; i < 2000; i++) {
    double x[6], xp[6], xm[6];
    bb_leg_out o, op, om;
    int j, c, near_kink = 0;
    x[0] = tst_uniform(&r, -0.5, 0.8);
    x[1] = tst_uniform(&r, -1.6, 0.1);
    x[2] = tst_uniform(&r, -0.7, 0.6);
    for (j = 3; j < 6; j++) x[j] = tst_uniform(&r, 0.05, 2.5);
    bb_leg_eval(&leg, x, x + 3, NULL, NULL, &o);
    /* Skip configurations within reach of a slack boundary. */
    for (c = 0; c < 6 && !near_kink; c++) {
      memcpy(xp, x, sizeof x);
      memcpy(xm, x, sizeof x);
      xp[c] += 1e-4;
      xm[c] -= 1e-4;
      bb_leg_eval(&leg, xp, xp + 3, NULL, NULL, &op);
      bb_leg_eval(&leg, xm, xm + 3, NULL, NULL, &om);
      for (j = 0; j < BB_NSTRUCT; j++)
        if ((op.force_struct[j] > 0) != (o.force_struct[j] > 0) ||
            (om.force_struct[j] > 0) != (o.force_struct[j] > 0))
          near_kink = 1;
    }
    if (near_kink) continue;
    checked++;
    for (c = 0; c < 6; c++) {
      memcpy(xp, x, sizeof x);
      memcpy(xm, x, sizeof x);
      xp[c] += h;
      xm[c] -= h;
      bb_leg_eval(&leg, xp, xp + 3, NULL, NULL, &op);
      bb_leg_eval(&leg, xm, xm + 3, NULL, NULL, &om);
      for (j = 0; j < 3; j++) {
        const double fdj = (op.tau_joint[j] - om.tau_joint[j]) / (2 * h);
        const double fdm = (op.tau_motor[j] - om.tau_motor[j]) / (2 * h);
        BB_CHECK_CLOSE(o.dtau_joint[j][c], fdj, 1e-6, fabs(fdj) + 10.0);
        BB_CHECK_CLOSE(o.dtau_motor[j][c], fdm, 1e-6, fabs(fdm) + 10.0);
      }
    }
    for (j = 0; j < 3; j++) {
      double s = 0.0;
      for (c = 0; c < 6; c++) s += o.dtau_joint[j][c];
      BB_CHECK(s == o.stiffness_sum[j]);
    }
  }
  BB_CHECK(checked > 500);
  printf("  %d configurations checked against finite differences\n", checked);
}

static void test_disabled_and_errors(void) {
  bb_leg leg = all_structures();
  double q[3] = {0.1, -0.5, 0.1}, th[3] = {0.2, 1.5, 1.0};
  bb_leg_out o;
  char msg[200];
  leg.enabled = 0;
  bb_leg_eval(&leg, q, th, NULL, NULL, &o);
  BB_CHECK(o.tau_joint[0] == 0.0 && o.tau_joint[1] == 0.0 && o.tau_joint[2] == 0.0);
  leg = all_structures();
  leg.vas.k = -5.0;
  BB_CHECK(bb_leg_setup(&leg, msg, sizeof msg) == BB_ERR_NEGATIVE);
  BB_CHECK_MSG(strncmp(msg, "vas.k:", 6) == 0, "got '%s'", msg);
  leg = all_structures();
  leg.pl.r_m = 0.01;
  BB_CHECK(bb_leg_setup(&leg, msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(strstr(msg, "pl.r_m") != NULL);
  /* A disabled structure is not validated. */
  leg = all_structures();
  leg.gas.k = NAN;
  leg.enabled &= ~BB_MASK(BB_GAS);
  BB_CHECK(bb_leg_setup(&leg, msg, sizeof msg) == BB_OK);
  leg.enabled = 1u << 12;
  BB_CHECK(bb_leg_setup(&leg, msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK(strcmp(bb_structure_name(BB_GAS), "gas") == 0 && bb_structure_name(8) == NULL);
}

/* The set-point reproduces the requested torque; zero torque means "just taut". */
static void test_setpoint(void) {
  bb_preset p;
  bb_leg leg;
  tst_rng r = {13};
  char msg[256];
  int i, solved = 0, refused = 0;
  bb_preset_default(&p);
  BB_CHECK(bb_preset_leg(&p, 4, &leg, NULL, 0) == BB_OK);
  for (i = 0; i < 3000; i++) {
    double q[3], th[3] = {0.0, 0.0, 0.0}, target;
    int j = i % 3, rc;
    bb_leg_out o;
    q[0] = tst_uniform(&r, -0.2, 0.6);
    q[1] = tst_uniform(&r, -1.5, -0.05);
    q[2] = tst_uniform(&r, -0.6, 0.5);
    target = (i % 4 == 0) ? 0.0 : tst_uniform(&r, -40.0, 40.0);
    rc = bb_leg_setpoint(&leg, j, q, target, &th[j], msg, sizeof msg);
    if (rc == BB_ERR_NOSOLUTION) {
      refused++;
      continue;
    }
    BB_CHECK_MSG(rc == BB_OK, "rc %d: %s", rc, msg);
    solved++;
    BB_CHECK(j == 0 || th[j] >= 0.0);
    bb_leg_eval(&leg, q, th, NULL, NULL, &o);
    BB_CHECK_CLOSE(o.tau_joint[j], target, 1e-9, 1.0 + fabs(target));
  }
  BB_CHECK(solved > 1000 && refused > 100);
  printf("  %d set-points solved, %d refused as impossible\n", solved, refused);
  /* With nothing else on the joint, zero torque is the angle where the tendon becomes taut. */
  for (i = 0; i < 200; i++) {
    double q[3], th[3] = {0.0, 0.0, 0.0};
    bb_leg one = leg;
    bb_mono_out m;
    int j = 1 + i % 2;
    one.enabled = BB_MASK(BB_VAS) | BB_MASK(BB_SOL);
    q[0] = 0.0;
    q[1] = tst_uniform(&r, -1.0, -0.05); /* VAS slack at theta = 0 (rest at -60 deg) */
    q[2] = tst_uniform(&r, -0.6, 0.0);   /* SOL slack at theta = 0 (rest at 3 deg) */
    BB_CHECK(bb_leg_setpoint(&one, j, q, 0.0, &th[j], msg, sizeof msg) == BB_OK);
    bb_mono_eval(j == 1 ? &one.vas : &one.sol, q[j], th[j], &m);
    BB_CHECK_CLOSE(m.elongation, 0.0, 1e-12, 1.0);
    BB_CHECK(th[j] > 0.0);
  }
  /* The knee extensor cannot hold a flexing torque at zero other load. */
  {
    double q[3] = {0.1, -0.5, 0.0}, th;
    bb_leg one = leg;
    one.enabled = BB_MASK(BB_VAS);
    BB_CHECK(bb_leg_setpoint(&one, BB_KNEE, q, -5.0, &th, msg, sizeof msg) == BB_ERR_NOSOLUTION);
    BB_CHECK(strstr(msg, "only pulls") != NULL);
    BB_CHECK(bb_leg_setpoint(&one, BB_HIP, q, 0.0, &th, msg, sizeof msg) == BB_ERR_INVALID);
    BB_CHECK(bb_leg_setpoint(&one, 3, q, 0.0, &th, msg, sizeof msg) == BB_ERR_RANGE);
  }
}

/* The structure table: every column read back through the API, each member reachable through
 * exactly the accessor of its kind, and every joint's motor driving the structure that names it. */
static void test_structure_table(void) {
  bb_leg leg;
  int s, j, j1, j2, nmotor = 0;
  memset(&leg, 0, sizeof leg);
  BB_CHECK(BB_NSTRUCT == 8 && BB_GLIL == 0 && BB_BF == 7);
  BB_CHECK(strcmp(bb_structure_name(BB_GAS), "gas") == 0);
  BB_CHECK(bb_structure_name(BB_NSTRUCT) == NULL && bb_structure_name(-1) == NULL);
  BB_CHECK(bb_structure_kind(BB_NSTRUCT) == -1 && bb_structure_motor(-1) == -1);
  BB_CHECK(bb_structure_description(BB_NSTRUCT) == NULL);
  BB_CHECK(bb_leg_bsea(&leg, BB_GLIL) == &leg.glil && bb_leg_mono(&leg, BB_TA) == &leg.ta);
  BB_CHECK(bb_leg_biart(&leg, BB_RF) == &leg.rf && bb_leg_mono(&leg, BB_GAS) == NULL);
  BB_CHECK(bb_leg_bsea(&leg, BB_NSTRUCT) == NULL && bb_leg_biart(&leg, -1) == NULL);
  for (s = 0; s < BB_NSTRUCT; s++) {
    const int kind = bb_structure_kind(s), motor = bb_structure_motor(s);
    BB_CHECK(bb_structure_joints(s, &j1, &j2) == BB_OK);
    BB_CHECK(bb_structure_description(s) != NULL);
    BB_CHECK((kind == BB_KIND_BIART) == (j2 >= 0));
    BB_CHECK((kind == BB_KIND_BSEA || kind == BB_KIND_USEA) == (motor >= 0));
    BB_CHECK(motor < 0 || (motor == j1 && bb_motor_structure(motor) == s));
    BB_CHECK((bb_leg_bsea(&leg, s) != NULL) + (bb_leg_mono(&leg, s) != NULL) +
                 (bb_leg_biart(&leg, s) != NULL) == 1);
    nmotor += motor >= 0;
  }
  BB_CHECK(nmotor == BB_NJOINT);
  for (j = 0; j < BB_NJOINT; j++) BB_CHECK(bb_structure_motor(bb_motor_structure(j)) == j);
  BB_CHECK(bb_motor_structure(BB_NJOINT) == -1 && bb_motor_structure(-1) == -1);
}

int main(void) {
  BB_RUN(test_structure_table);
  BB_RUN(test_setpoint);
  BB_RUN(test_sum_of_structures);
  BB_RUN(test_jacobian);
  BB_RUN(test_disabled_and_errors);
  return tst_summary("test_leg");
}
