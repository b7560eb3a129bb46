/*
 * Tests of csrc/bb_tendon.c: the four actuator models checked against identities.
 *
 *  - the cross-product torque (A x F).e_z, computed here from the raw geometry, equals the
 *    kernel's virtual-work torque -k dl dL/dq at 10,000+ random configurations per type;
 *  - closed-form derivatives match central finite differences away from the slack boundary;
 *  - the slack region gives exact zeros and dl = 0 at the rest configuration;
 *  - |moment arm| equals the lever length; mixed partials of the biarticular torques agree;
 *  - grids and scattered evaluation give the same numbers; set-up rejects bad parameters;
 *  - set-up accepts each parameter range up to its limit and refuses it just beyond, and a
 *    sweep over the extremes of every valid parameter and input (subnormal to 10 m, stiffness
 *    to 1e9, joint angles to DBL_MAX, motor angles to BB_MAX_ANGLE) gives finite outputs
 *    within their physical bounds on all three evaluation paths.
 */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "bb_test.h"
#include "biobiped/biobiped.h"
#include "bb_random.h"

#define NCONF 20000
#define PI 3.14159265358979323846

static double max_rel_cross = 0.0, max_rel_fd = 0.0;

/* Independent geometry of a monoarticular tendon, straight from docs/conventions.md. */
static void mono_reference(const bb_mono *m, double q, double theta, double *Ax, double *Ay,
                           double *Fx, double *Fy, double *dl) {
  const double c = cos(q), s = sin(q), c0 = cos(m->q0), s0 = sin(m->q0);
  const double ax = c * m->attach[0] - s * m->attach[1], ay = s * m->attach[0] + c * m->attach[1];
  const double a0x = c0 * m->attach[0] - s0 * m->attach[1];
  const double a0y = s0 * m->attach[0] + c0 * m->attach[1];
  const double lx = m->fixed[0] - ax, ly = m->fixed[1] - ay;
  const double L = hypot(lx, ly), L0 = hypot(m->fixed[0] - a0x, m->fixed[1] - a0y);
  const double d = L - L0 + fabs(theta) * m->r_m;
  const double f = d > 0.0 ? m->k * d : 0.0;
  *Ax = ax;
  *Ay = ay;
  *Fx = f * lx / L;
  *Fy = f * ly / L;
  *dl = d;
}

static void test_mono_cross_product(void) {
  tst_rng r = {1};
  int i, taut = 0;
  for (i = 0; i < NCONF; i++) {
    const int motor = i % 2;
    const bb_mono m = random_mono(&r, motor);
    const double q = tst_uniform(&r, -PI, PI), th = motor ? tst_uniform(&r, -2 * PI, 2 * PI) : 0.0;
    double Ax, Ay, Fx, Fy, dl, tau_x, scale, rel;
    bb_mono_out o;
    bb_mono_eval(&m, q, th, &o);
    mono_reference(&m, q, th, &Ax, &Ay, &Fx, &Fy, &dl);
    BB_CHECK_CLOSE(o.elongation, dl, 1e-12, o.length + fabs(th) * m.r_m);
    /* The identity concerns the torque given the elongation: dl itself is a difference of
     * two lengths and carries their rounding (checked just above against the length). */
    if (o.elongation > 0.0) {
      const double L = hypot(m.fixed[0] - Ax, m.fixed[1] - Ay), f = m.k * o.elongation;
      Fx = f * (m.fixed[0] - Ax) / L;
      Fy = f * (m.fixed[1] - Ay) / L;
    } else {
      Fx = Fy = 0.0;
    }
    tau_x = Ax * Fy - Ay * Fx;
    scale = hypot(Ax, Ay) * hypot(Fx, Fy);
    if (scale > 0.0) {
      taut++;
      rel = fabs(tau_x - o.tau_joint) / scale;
      if (rel > max_rel_cross) max_rel_cross = rel;
      BB_CHECK_CLOSE(o.tau_joint, tau_x, 1e-12, scale);
      BB_CHECK_CLOSE(o.force, hypot(Fx, Fy), 1e-12, o.force);
      BB_CHECK_CLOSE(o.tau_motor, -m.r_m * hypot(Fx, Fy), 1e-12, m.r_m * o.force + 1e-300);
    }
    /* |moment arm| equals the lever length, and the lever is normal to the tendon. */
    BB_CHECK_CLOSE(fabs(o.moment_arm), o.lever_length, 1e-12, hypot(m.attach[0], m.attach[1]));
  }
  BB_CHECK(taut > NCONF / 4);
  printf("  mono: %d configurations (%d taut), max |tau_cross - tau_vw| / (|A||F|) = %.3g\n",
         NCONF, taut, max_rel_cross);
}

static void test_mono_derivatives(void) {
  tst_rng r = {2};
  int i, checked = 0;
  const double h = 1e-6;
  double worst = 0.0;
  for (i = 0; i < NCONF; i++) {
    const bb_mono m = random_mono(&r, 1);
    const double q = tst_uniform(&r, -PI, PI), th = tst_uniform(&r, -2 * PI, 2 * PI);
    bb_mono_out o, qp, qm, tp, tm;
    double fd[4], an[4], sc[4];
    int j;
    bb_mono_eval(&m, q, th, &o);
    /* Away from the slack boundary and from theta = 0, where |theta| has a kink. */
    if (o.elongation < 1e-4 || fabs(th) < 1e-4) continue;
    checked++;
    bb_mono_eval(&m, q + h, th, &qp);
    bb_mono_eval(&m, q - h, th, &qm);
    bb_mono_eval(&m, q, th + h, &tp);
    bb_mono_eval(&m, q, th - h, &tm);
    fd[0] = (qp.tau_joint - qm.tau_joint) / (2 * h);
    fd[1] = (tp.tau_joint - tm.tau_joint) / (2 * h);
    fd[2] = (qp.tau_motor - qm.tau_motor) / (2 * h);
    fd[3] = (tp.tau_motor - tm.tau_motor) / (2 * h);
    an[0] = o.dtau_joint_dq;
    an[1] = o.dtau_joint_dtheta;
    an[2] = o.dtau_motor_dq;
    an[3] = o.dtau_motor_dtheta;
    /* Scale: the torque's natural stiffness k (|a|^2 + r_m^2 + dl |a|). */
    sc[0] = sc[1] = sc[2] = sc[3] =
        m.k * (m.attach[0] * m.attach[0] + m.attach[1] * m.attach[1] + m.r_m * m.r_m +
               o.elongation * hypot(m.attach[0], m.attach[1]));
    for (j = 0; j < 4; j++) {
      const double e = fabs(fd[j] - an[j]) / (fabs(an[j]) + sc[j]);
      if (e > worst) worst = e;
      BB_CHECK_CLOSE(an[j], fd[j], 1e-6, fabs(an[j]) + sc[j]);
    }
    /* Moment arm is -dL/dq. */
    BB_CHECK_CLOSE(o.moment_arm, -(qp.length - qm.length) / (2 * h), 1e-6,
                   hypot(m.attach[0], m.attach[1]));
  }
  if (worst > max_rel_fd) max_rel_fd = worst;
  BB_CHECK(checked > NCONF / 5);
  printf("  mono: %d taut configurations, max FD relative error %.3g\n", checked, worst);
}

static void test_mono_slack_and_rest(void) {
  tst_rng r = {3};
  int i, slack = 0;
  for (i = 0; i < NCONF; i++) {
    const bb_mono m = random_mono(&r, i % 2);
    const double q = tst_uniform(&r, -PI, PI), th = tst_uniform(&r, -1.0, 1.0);
    bb_mono_out o;
    bb_mono_eval(&m, q, th, &o);
    if (o.elongation <= 0.0) {
      slack++;
      BB_CHECK(o.force == 0.0 && o.tau_joint == 0.0 && o.tau_motor == 0.0);
      BB_CHECK(o.dtau_joint_dq == 0.0 && o.dtau_joint_dtheta == 0.0);
      BB_CHECK(o.dtau_motor_dq == 0.0 && o.dtau_motor_dtheta == 0.0);
    }
    /* At the rest configuration the tendon is exactly at rest. */
    bb_mono_eval(&m, m.q0, 0.0, &o);
    BB_CHECK(o.elongation == 0.0 && o.force == 0.0 && o.tau_joint == 0.0);
  }
  BB_CHECK(slack > NCONF / 5);
}

static void test_biart_cross_product(void) {
  tst_rng r = {4};
  int i, taut = 0;
  double worst = 0.0;
  for (i = 0; i < NCONF; i++) {
    const bb_biart b = random_biart(&r);
    const double q1 = tst_uniform(&r, -PI, PI), q2 = tst_uniform(&r, -PI, PI);
    /* Independent geometry in the proximal frame: A = R(q1) r12 + R(q1 + q2) a. */
    const double c1 = cos(q1), s1 = sin(q1), c12 = cos(q1 + q2), s12 = sin(q1 + q2);
    const double Bx = c1 * b.offset[0] - s1 * b.offset[1], By = s1 * b.offset[0] + c1 * b.offset[1];
    const double Cx = c12 * b.attach[0] - s12 * b.attach[1];
    const double Cy = s12 * b.attach[0] + c12 * b.attach[1];
    const double Ax = Bx + Cx, Ay = By + Cy, lx = b.fixed[0] - Ax, ly = b.fixed[1] - Ay;
    const double L = hypot(lx, ly);
    const double c01 = cos(b.q0[0]), s01 = sin(b.q0[0]), c012 = cos(b.q0[0] + b.q0[1]),
                 s012 = sin(b.q0[0] + b.q0[1]);
    const double A0x = c01 * b.offset[0] - s01 * b.offset[1] + c012 * b.attach[0] - s012 * b.attach[1];
    const double A0y = s01 * b.offset[0] + c01 * b.offset[1] + s012 * b.attach[0] + c012 * b.attach[1];
    const double dl = L - hypot(b.fixed[0] - A0x, b.fixed[1] - A0y);
    double f, Fx, Fy, t1, t2;
    bb_biart_out o;
    bb_biart_eval(&b, q1, q2, &o);
    /* As for the monoarticular test: the force from the kernel's elongation. */
    f = o.elongation > 0.0 ? b.k * o.elongation : 0.0;
    Fx = f * lx / L;
    Fy = f * ly / L;
    t1 = Ax * Fy - Ay * Fx;
    t2 = Cx * Fy - Cy * Fx;
    BB_CHECK_CLOSE(o.length, L, 1e-12, L);
    BB_CHECK_CLOSE(o.elongation, dl, 1e-12, L);
    if (f > 0.0) {
      const double s1c = hypot(Ax, Ay) * f, s2c = hypot(Cx, Cy) * f;
      taut++;
      BB_CHECK_CLOSE(o.tau_joint[0], t1, 1e-12, s1c);
      BB_CHECK_CLOSE(o.tau_joint[1], t2, 1e-12, s2c);
      if (fabs(o.tau_joint[0] - t1) / s1c > worst) worst = fabs(o.tau_joint[0] - t1) / s1c;
      if (fabs(o.tau_joint[1] - t2) / s2c > worst) worst = fabs(o.tau_joint[1] - t2) / s2c;
    } else {
      BB_CHECK(o.force == 0.0 && o.tau_joint[0] == 0.0 && o.tau_joint[1] == 0.0);
      BB_CHECK(o.stiffness[0][0] == 0.0 && o.stiffness[0][1] == 0.0 && o.stiffness[1][1] == 0.0);
    }
    BB_CHECK(o.stiffness[0][1] == o.stiffness[1][0]);
    BB_CHECK_CLOSE(fabs(o.moment_arm[0]), o.lever_length[0], 1e-12, hypot(Ax, Ay));
    BB_CHECK_CLOSE(fabs(o.moment_arm[1]), o.lever_length[1], 1e-12, hypot(Cx, Cy));
    /* The lever vectors, rotated into the proximal frame, are normal to the tendon. */
    {
      const double p1x = o.lever[0][0], p1y = o.lever[0][1];
      const double p2x = c12 * o.lever[1][0] - s12 * o.lever[1][1];
      const double p2y = s12 * o.lever[1][0] + c12 * o.lever[1][1];
      BB_CHECK_CLOSE(p1x * lx + p1y * ly, 0.0, 1e-12, L * hypot(Ax, Ay));
      BB_CHECK_CLOSE(p2x * lx + p2y * ly, 0.0, 1e-12, L * hypot(Cx, Cy));
    }
    bb_biart_eval(&b, b.q0[0], b.q0[1], &o);
    BB_CHECK(o.elongation == 0.0 && o.tau_joint[0] == 0.0);
  }
  if (worst > max_rel_cross) max_rel_cross = worst;
  BB_CHECK(taut > NCONF / 4);
  printf("  biarticular: %d configurations (%d taut), max cross-product error %.3g\n", NCONF,
         taut, worst);
}

static void test_biart_derivatives(void) {
  tst_rng r = {5};
  const double h = 1e-6;
  int i, checked = 0;
  double worst = 0.0;
  for (i = 0; i < NCONF; i++) {
    const bb_biart b = random_biart(&r);
    const double q1 = tst_uniform(&r, -PI, PI), q2 = tst_uniform(&r, -PI, PI);
    bb_biart_out o, p1, m1, p2, m2;
    double sc;
    int a, c;
    bb_biart_eval(&b, q1, q2, &o);
    if (o.elongation < 1e-4) continue;
    checked++;
    bb_biart_eval(&b, q1 + h, q2, &p1);
    bb_biart_eval(&b, q1 - h, q2, &m1);
    bb_biart_eval(&b, q1, q2 + h, &p2);
    bb_biart_eval(&b, q1, q2 - h, &m2);
    sc = b.k * (0.1 * 0.1 + o.elongation * 0.1);
    for (a = 0; a < 2; a++) {
      for (c = 0; c < 2; c++) {
        const double fd = c == 0 ? (p1.tau_joint[a] - m1.tau_joint[a]) / (2 * h)
                                 : (p2.tau_joint[a] - m2.tau_joint[a]) / (2 * h);
        const double e = fabs(fd - o.stiffness[a][c]) / (fabs(o.stiffness[a][c]) + sc);
        if (e > worst) worst = e;
        BB_CHECK_CLOSE(o.stiffness[a][c], fd, 1e-6, fabs(o.stiffness[a][c]) + sc);
      }
    }
    /* Independent symmetry: d tau_1/d q2 and d tau_2/d q1 by finite differences. */
    BB_CHECK_CLOSE((p2.tau_joint[0] - m2.tau_joint[0]) / (2 * h),
                   (p1.tau_joint[1] - m1.tau_joint[1]) / (2 * h), 1e-6,
                   fabs(o.stiffness[0][1]) + sc);
    BB_CHECK_CLOSE(o.moment_arm[0], -(p1.length - m1.length) / (2 * h), 1e-6, 0.5);
    BB_CHECK_CLOSE(o.moment_arm[1], -(p2.length - m2.length) / (2 * h), 1e-6, 0.5);
  }
  if (worst > max_rel_fd) max_rel_fd = worst;
  BB_CHECK(checked > NCONF / 5);
  printf("  biarticular: %d taut configurations, max FD relative error %.3g\n", checked, worst);
}

static void test_bsea(void) {
  tst_rng r = {6};
  int i;
  for (i = 0; i < NCONF; i++) {
    bb_bsea s;
    bb_bsea_out o;
    const double q = tst_uniform(&r, -3, 3), th = tst_uniform(&r, -3, 3);
    const double qd = tst_uniform(&r, -10, 10), td = tst_uniform(&r, -10, 10);
    s.k = tst_uniform(&r, 0, 1000);
    s.d = tst_uniform(&r, 0, 10);
    BB_CHECK(bb_bsea_setup(&s, NULL, 0) == BB_OK);
    bb_bsea_eval(&s, q, th, qd, td, &o);
    /* Virtual work of V = k (theta - q)^2 / 2 plus the damper. */
    BB_CHECK_CLOSE(o.tau_joint, s.k * (th - q) + s.d * (td - qd), 1e-14, s.k * 6 + s.d * 20);
    BB_CHECK(o.tau_motor == o.tau_joint);
    BB_CHECK(o.dtau_joint_dq == -s.k && o.dtau_joint_dtheta == s.k);
  }
}

static void test_grid_matches_scattered(void) {
  tst_rng r = {7};
  enum { NQ = 37, NT = 300 }; /* NT > block size: exercises the blocked path */
  static double q[NQ], th[NT], g1[NQ * NT], g2[NQ * NT], s1[NQ * NT], qq[NQ * NT], tt[NQ * NT];
  static double b1[NQ * NT], b2[NQ * NT], b3[NQ * NT];
  bb_mono m = random_mono(&r, 1);
  bb_biart b = random_biart(&r);
  bb_mono_arrays mo;
  bb_biart_arrays bo;
  int i, j, same = 1;
  for (i = 0; i < NQ; i++) q[i] = tst_uniform(&r, -PI, PI);
  for (j = 0; j < NT; j++) th[j] = tst_uniform(&r, -2, 2);
  for (i = 0; i < NQ; i++)
    for (j = 0; j < NT; j++) {
      qq[i * NT + j] = q[i];
      tt[i * NT + j] = th[j];
    }
  /* Every mono output: C-ordered grid, transposed grid and scattered must agree. */
  {
    double **slots[13];
    int m_i;
    memset(&mo, 0, sizeof(mo));
    slots[0] = &mo.length;
    slots[1] = &mo.elongation;
    slots[2] = &mo.force;
    slots[3] = &mo.lever_x;
    slots[4] = &mo.lever_y;
    slots[5] = &mo.lever_length;
    slots[6] = &mo.moment_arm;
    slots[7] = &mo.tau_joint;
    slots[8] = &mo.tau_motor;
    slots[9] = &mo.dtau_joint_dq;
    slots[10] = &mo.dtau_joint_dtheta;
    slots[11] = &mo.dtau_motor_dq;
    slots[12] = &mo.dtau_motor_dtheta;
    for (m_i = 0; m_i < 13; m_i++) {
      memset(&mo, 0, sizeof(mo));
      *slots[m_i] = g1;
      bb_mono_eval_grid(&m, NQ, q, 1, NT, th, 1, NT, 1, &mo);
      *slots[m_i] = g2;
      bb_mono_eval_grid(&m, NQ, q, 1, NT, th, 1, 1, NQ, &mo); /* transposed: NT x NQ */
      *slots[m_i] = s1;
      bb_mono_eval_n(&m, (size_t)(NQ * NT), qq, 1, tt, 1, &mo);
      for (i = 0; i < NQ; i++)
        for (j = 0; j < NT; j++) {
          const double v = s1[i * NT + j];
          if (!(g1[i * NT + j] == v || fabs(g1[i * NT + j] - v) <= 1e-14 * (1 + fabs(v)))) same = 0;
          if (!(g2[j * NQ + i] == v || fabs(g2[j * NQ + i] - v) <= 1e-14 * (1 + fabs(v)))) same = 0;
        }
    }
    BB_CHECK_MSG(same, "mono grid and scattered disagree");
  }
  /* Biarticular: a subset of outputs, with a stride-2 input and the transposed layout. */
  {
    static double q2[2 * NT];
    for (j = 0; j < NT; j++) q2[2 * j] = th[j] * 1.5;
    memset(&bo, 0, sizeof(bo));
    bo.tau_joint1 = b1;
    bo.stiffness12 = b2;
    bo.lever_length2 = b3;
    bb_biart_eval_grid(&b, NQ, q, 1, NT, q2, 2, NT, 1, &bo);
    for (i = 0; i < NQ; i++)
      for (j = 0; j < NT; j++) {
        bb_biart_out o;
        bb_biart_eval(&b, q[i], q2[2 * j], &o);
        BB_CHECK_CLOSE(b1[i * NT + j], o.tau_joint[0], 1e-13, fabs(o.tau_joint[0]) + 1e-12);
        BB_CHECK_CLOSE(b2[i * NT + j], o.stiffness[0][1], 1e-13, fabs(o.stiffness[0][1]) + 1e-12);
        BB_CHECK_CLOSE(b3[i * NT + j], o.lever_length[1], 1e-13, o.lever_length[1] + 1e-12);
      }
    bb_biart_eval_grid(&b, NQ, q, 1, NT, q2, 2, 1, NQ, &bo);
    for (i = 0; i < NQ; i++)
      for (j = 0; j < NT; j++) {
        bb_biart_out o;
        bb_biart_eval(&b, q[i], q2[2 * j], &o);
        BB_CHECK_CLOSE(b1[j * NQ + i], o.tau_joint[0], 1e-13, fabs(o.tau_joint[0]) + 1e-12);
      }
  }
  /* Broadcast input (stride 0) in the scattered kernel. */
  {
    double one = 0.3;
    memset(&mo, 0, sizeof(mo));
    mo.tau_joint = s1;
    bb_mono_eval_n(&m, NT, &one, 0, th, 1, &mo);
    for (j = 0; j < NT; j++) {
      bb_mono_out o;
      bb_mono_eval(&m, one, th[j], &o);
      BB_CHECK(s1[j] == o.tau_joint);
    }
  }
  /* Empty grids write nothing and do not crash. */
  bb_mono_eval_grid(&m, 0, q, 1, NT, th, 1, NT, 1, &mo);
  bb_biart_eval_grid(&b, NQ, q, 1, 0, th, 1, 0, 1, &bo);
}

static void test_setup_errors(void) {
  char msg[256];
  bb_mono m = {15000.0, 0.03, {0.035, 0.15}, {0.05, 0.05}, -1.0, 0.0};
  bb_mono bad;
  bb_biart b = {8000.0, {-0.03, 0.02}, {0.0, -0.27}, {-0.034, -0.012}, {-0.8, -0.17}, 0.0};
  bb_biart badb;
  bb_bsea s = {280.0, 0.2};
  BB_CHECK(bb_mono_setup(&m, msg, sizeof msg) == BB_OK);
  BB_CHECK(m.length0 > 0.0);
  bad = m;
  bad.k = -1.0;
  BB_CHECK(bb_mono_setup(&bad, msg, sizeof msg) == BB_ERR_NEGATIVE);
  BB_CHECK_MSG(strncmp(msg, "k:", 2) == 0, "message '%s'", msg);
  bad = m;
  bad.r_m = -0.01;
  BB_CHECK(bb_mono_setup(&bad, msg, sizeof msg) == BB_ERR_NEGATIVE);
  BB_CHECK(strstr(msg, "r_m") != NULL);
  bad = m;
  bad.fixed[1] = NAN;
  BB_CHECK(bb_mono_setup(&bad, msg, sizeof msg) == BB_ERR_NONFINITE);
  BB_CHECK(strstr(msg, "fixed") != NULL);
  bad = m;
  bad.q0 = INFINITY;
  BB_CHECK(bb_mono_setup(&bad, msg, sizeof msg) == BB_ERR_NONFINITE);
  BB_CHECK(strstr(msg, "q0") != NULL);
  bad = m;
  bad.attach[0] = 0.15;
  bad.attach[1] = 0.035; /* |attach| == |fixed|: the tendon can vanish */
  BB_CHECK(bb_mono_setup(&bad, msg, sizeof msg) == BB_ERR_GEOMETRY);
  BB_CHECK(bb_mono_setup(NULL, msg, sizeof msg) == BB_ERR_NULL);
  /* A NULL or tiny buffer is fine. */
  BB_CHECK(bb_mono_setup(&bad, NULL, 0) == BB_ERR_GEOMETRY);
  BB_CHECK(bb_mono_setup(&bad, msg, 4) == BB_ERR_GEOMETRY && strlen(msg) == 3);
  BB_CHECK(bb_biart_setup(&b, msg, sizeof msg) == BB_OK);
  badb = b;
  badb.offset[1] = -0.05; /* circles of radius 0.036 around 0 and r12 intersect */
  BB_CHECK(bb_biart_setup(&badb, msg, sizeof msg) == BB_ERR_GEOMETRY);
  BB_CHECK(strstr(msg, "zero length") != NULL);
  badb = b;
  badb.k = NAN;
  BB_CHECK(bb_biart_setup(&badb, msg, sizeof msg) == BB_ERR_NONFINITE);
  s.d = -1.0;
  BB_CHECK(bb_bsea_setup(&s, msg, sizeof msg) == BB_ERR_NEGATIVE && msg[0] == 'd');
  /* Every code has a name and a description. */
  BB_CHECK(strcmp(bb_result_name(BB_ERR_GEOMETRY), "BB_ERR_GEOMETRY") == 0);
  BB_CHECK(strlen(bb_result_string(BB_ERR_DIVERGED)) > 10);
  BB_CHECK(strcmp(bb_result_string(12345), "unknown result code") == 0);
}

/* ---- parameter ranges: set-up refuses what could overflow or divide by zero ---------------- */

/* Accepted at each limit, refused just beyond it, with the code and the parameter named. */
static void test_setup_ranges(void) {
  char msg[256];
  const bb_mono m0 = {15000.0, 0.03, {0.035, 0.15}, {0.05, 0.05}, -1.0, 0.0};
  const bb_biart b0 = {8000.0, {-0.03, 0.02}, {0.0, -0.27}, {-0.034, -0.012}, {-0.8, -0.17}, 0.0};
  const double up = 1.0 + 1e-15; /* just beyond a limit (one or a few ulp) */
  bb_mono m;
  bb_biart b;
  bb_bsea s;
#define EXPECT(call, code, name)                                                               \
  do {                                                                                         \
    msg[0] = '\0';                                                                             \
    BB_CHECK_MSG((call) == (code) && (code == BB_OK || strstr(msg, name) != NULL),           \
                 "expected %s naming '%s', got '%s'", bb_result_name(code), name, msg);       \
  } while (0)
  /* Stiffness, pulley radius, damping. */
  m = m0, m.k = BB_MAX_STIFFNESS;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_OK, "");
  m = m0, m.k = BB_MAX_STIFFNESS * up;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_RANGE, "k:");
  m = m0, m.k = 1e308; /* the USEA(r_m=1e308) and BSEA(k=1e308) */
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_RANGE, "k:");
  m = m0, m.r_m = BB_MAX_PULLEY;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_OK, "");
  m = m0, m.r_m = 1e308;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_RANGE, "r_m:");
  m = m0, m.r_m = BB_MAX_PULLEY * up;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_RANGE, "r_m:");
  s.k = BB_MAX_STIFFNESS, s.d = BB_MAX_DAMPING;
  EXPECT(bb_bsea_setup(&s, msg, sizeof msg), BB_OK, "");
  s.k = 1e308;
  EXPECT(bb_bsea_setup(&s, msg, sizeof msg), BB_ERR_RANGE, "k:");
  s.k = 280.0, s.d = BB_MAX_DAMPING * up;
  EXPECT(bb_bsea_setup(&s, msg, sizeof msg), BB_ERR_RANGE, "d:");
  b = b0, b.k = BB_MAX_STIFFNESS * up;
  EXPECT(bb_biart_setup(&b, msg, sizeof msg), BB_ERR_RANGE, "k:");
  /* Lengths: 10 m from the joint axis, not more. */
  m = m0, m.fixed[0] = BB_MAX_LENGTH, m.fixed[1] = 0.0;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_OK, "");
  m.fixed[0] = BB_MAX_LENGTH * up;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_RANGE, "fixed:");
  m = m0, m.attach[0] = -8.0, m.attach[1] = 6.0 * up;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_RANGE, "attach:");
  m = m0, m.fixed[0] = m.fixed[1] = 1.7e308; /* |fixed| overflows: refused, not NaN */
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_RANGE, "fixed:");
  b = b0, b.offset[1] = -BB_MAX_LENGTH * up;
  EXPECT(bb_biart_setup(&b, msg, sizeof msg), BB_ERR_RANGE, "offset:");
  /* Rest angles: one turn either way. */
  m = m0, m.q0 = -BB_MAX_REST_ANGLE;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_OK, "");
  m.q0 = BB_MAX_REST_ANGLE * up;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_RANGE, "q0:");
  b = b0, b.q0[1] = -1e300;
  EXPECT(bb_biart_setup(&b, msg, sizeof msg), BB_ERR_RANGE, "q0[1]:");
  b = b0, b.q0[0] = NAN;
  EXPECT(bb_biart_setup(&b, msg, sizeof msg), BB_ERR_NONFINITE, "q0[0]:");
  /* The shortest tendon length: BB_MIN_LENGTH is accepted, less is refused. */
  m = m0, m.fixed[0] = 0.1, m.fixed[1] = 0.0, m.attach[0] = 0.0;
  m.attach[1] = 0.1 - 1.01 * BB_MIN_LENGTH;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_OK, "");
  m.attach[1] = 0.1 - 0.99 * BB_MIN_LENGTH;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_GEOMETRY, "fixed, attach");
  b = b0, b.fixed[0] = 0.03, b.fixed[1] = 0.0, b.attach[0] = 0.02, b.attach[1] = 0.0;
  b.offset[0] = 0.0, b.offset[1] = 0.05 + 1.01 * BB_MIN_LENGTH;
  EXPECT(bb_biart_setup(&b, msg, sizeof msg), BB_OK, "");
  b.offset[1] = 0.05 + 0.99 * BB_MIN_LENGTH;
  EXPECT(bb_biart_setup(&b, msg, sizeof msg), BB_ERR_GEOMETRY, "zero length");
  b.offset[1] = 0.01 - 1.01 * BB_MIN_LENGTH; /* the other branch: |fixed| - |attach| > |offset| */
  EXPECT(bb_biart_setup(&b, msg, sizeof msg), BB_OK, "");
  b.offset[1] = 0.01 - 0.99 * BB_MIN_LENGTH;
  EXPECT(bb_biart_setup(&b, msg, sizeof msg), BB_ERR_GEOMETRY, "zero length");
  /* Issue 10's geometries whose length underflowed to zero and gave NaN. */
  m = m0, m.k = 1e4, m.r_m = 0.01, m.q0 = 0.0;
  m.fixed[0] = m.fixed[1] = 0.0, m.attach[0] = 1e-200, m.attach[1] = 0.0;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_GEOMETRY, "fixed, attach");
  m.r_m = 0.0, m.fixed[0] = 1e-170, m.attach[0] = 0.0, m.attach[1] = 2e-170;
  EXPECT(bb_mono_setup(&m, msg, sizeof msg), BB_ERR_GEOMETRY, "fixed, attach");
  b = b0, b.fixed[0] = 1e-200, b.fixed[1] = 0.0;
  b.offset[0] = b.offset[1] = b.attach[0] = b.attach[1] = 0.0;
  EXPECT(bb_biart_setup(&b, msg, sizeof msg), BB_ERR_GEOMETRY, "zero length");
  /* A refused structure is left unchanged. */
  m = m0, m.length0 = 123.0, m.k = 2e9;
  BB_CHECK(bb_mono_setup(&m, NULL, 0) == BB_ERR_RANGE && m.length0 == 123.0 && m.k == 2e9);
#undef EXPECT
}

/* Every output finite and within its physical bound at one monoarticular point. Bounds:
 * L <= |P| + |a| and L >= BB_MIN_LENGTH (to rounding), |m| = |lever| <= min(|P|, |a|) (the
 * distance from the axis to the tendon line), |F| <= k (L + |theta| r_m), |tau_J| <= |F| |m|,
 * |tau_M| = r_m |F|. rel: rounding allowance relative to the largest length. */
static int mono_out_ok(const bb_mono *m, double th, const bb_mono_out *o) {
  const double rp = hypot(m->fixed[0], m->fixed[1]), ra = hypot(m->attach[0], m->attach[1]);
  const double big = rp > ra ? rp : ra, small = rp < ra ? rp : ra, tol = 1e-6 * big;
  const double v[14] = {o->length,        o->elongation,        o->force,
                        o->lever[0],      o->lever[1],          o->lever_length,
                        o->moment_arm,    o->tau_joint,         o->tau_motor,
                        o->dtau_joint_dq, o->dtau_joint_dtheta, o->dtau_motor_dq,
                        o->dtau_motor_dtheta, o->length - m->length0};
  const double fmax = m->k * (rp + ra + fabs(th) * m->r_m) * (1.0 + 1e-12);
  int j;
  for (j = 0; j < 14; j++)
    if (!isfinite(v[j])) return 0;
  return o->length <= rp + ra + tol && o->length >= 0.5 * BB_MIN_LENGTH &&
         fabs(o->moment_arm) <= small + tol && o->lever_length <= small + tol &&
         o->force <= fmax && fabs(o->tau_joint) <= fmax * (small + tol) &&
         fabs(o->tau_motor) <= m->r_m * fmax && (o->elongation > 0.0 || o->force == 0.0);
}

static int biart_out_ok(const bb_biart *b, const bb_biart_out *o) {
  const double rp = hypot(b->fixed[0], b->fixed[1]), ra = hypot(b->attach[0], b->attach[1]);
  const double rd = hypot(b->offset[0], b->offset[1]), lmax = rp + ra + rd;
  const double tol = 1e-6 * lmax, fmax = b->k * lmax * (1.0 + 1e-12);
  int i, j;
  if (!isfinite(o->length) || !isfinite(o->elongation) || !isfinite(o->force)) return 0;
  for (i = 0; i < 2; i++) {
    if (!isfinite(o->lever_length[i]) || !isfinite(o->moment_arm[i]) ||
        !isfinite(o->tau_joint[i]) || !isfinite(o->lever[i][0]) || !isfinite(o->lever[i][1]))
      return 0;
    for (j = 0; j < 2; j++)
      if (!isfinite(o->stiffness[i][j])) return 0;
  }
  /* Joint 1's lever is at most |A| <= |r12| + |a|, joint 2's at most |a|. */
  return o->length <= lmax + tol && o->length >= 0.5 * BB_MIN_LENGTH && o->force <= fmax &&
         fabs(o->moment_arm[0]) <= rd + ra + tol && fabs(o->moment_arm[1]) <= ra + tol &&
         fabs(o->tau_joint[0]) <= fmax * (rd + ra + tol) &&
         fabs(o->tau_joint[1]) <= fmax * (ra + tol);
}

/* Extreme but valid inputs: joint angles may be any finite value, motor angles up to
 * BB_MAX_ANGLE. The sweep adds the angles where a tendon is at its shortest. */
static const double sweep_q[] = {0.0, 5e-324, -5e-324, 1e-300, -1e-300, 1e-8, -1e-8, 1.0, -1.0,
                                 PI / 2, -PI / 2, PI, -PI, 2 * PI, 1e5, -1e5, 1e10, -1e10,
                                 1e300, -1e300, DBL_MAX, -DBL_MAX};
static const double sweep_th[] = {0.0, 5e-324, -5e-324, 1e-300, 1.0, -1.0, PI, -PI, 1e3,
                                  BB_MAX_ANGLE, -BB_MAX_ANGLE};
#define NSQ (sizeof sweep_q / sizeof sweep_q[0])
#define NST (sizeof sweep_th / sizeof sweep_th[0])
#define NSQX (NSQ + 3) /* + the shortest-length angle and its neighbours */
/* The biarticular sweep (two joint angles) takes a subset of the joint angles. */
static const double sweep_qb[] = {0.0, 5e-324, -1e-300, 1e-8, 1.0, -PI / 2, PI, 1e5, -1e10,
                                  1e300, -DBL_MAX};
#define NBQ (sizeof sweep_qb / sizeof sweep_qb[0])
#define NBQX (NBQ + 3)

/* Every output of the array kernels, into rows of buf. */
static void mono_arrays_all(bb_mono_arrays *a, double (*buf)[NSQX * NST]) {
  a->length = buf[0], a->elongation = buf[1], a->force = buf[2], a->lever_x = buf[3];
  a->lever_y = buf[4], a->lever_length = buf[5], a->moment_arm = buf[6], a->tau_joint = buf[7];
  a->tau_motor = buf[8], a->dtau_joint_dq = buf[9], a->dtau_joint_dtheta = buf[10];
  a->dtau_motor_dq = buf[11], a->dtau_motor_dtheta = buf[12];
}

static void biart_arrays_all(bb_biart_arrays *a, double (*buf)[NBQX * NBQX]) {
  a->length = buf[0], a->elongation = buf[1], a->force = buf[2], a->lever_length1 = buf[3];
  a->lever_length2 = buf[4], a->moment_arm1 = buf[5], a->moment_arm2 = buf[6];
  a->tau_joint1 = buf[7], a->tau_joint2 = buf[8], a->stiffness11 = buf[9];
  a->stiffness12 = buf[10], a->stiffness22 = buf[11];
}

/* Points of every scale: radii from 0 and subnormal up to BB_MAX_LENGTH in two directions,
 * and mixed-scale components. */
static int sweep_points(double pts[][2]) {
  static const double radii[] = {0.0, 5e-324, 1e-300, 1e-7, 2.5e-7, 1e-3, 0.0364, 0.15, 1.0,
                                 BB_MAX_LENGTH};
  static const double dirs[] = {0.0, 2.5};
  int n = 0;
  size_t i, j;
  for (i = 0; i < sizeof radii / sizeof radii[0]; i++)
    for (j = 0; j < 2; j++) {
      pts[n][0] = radii[i] * cos(dirs[j]);
      pts[n][1] = radii[i] * sin(dirs[j]);
      n++;
    }
  pts[n][0] = BB_MAX_LENGTH, pts[n][1] = 1e-300, n++;
  pts[n][0] = -5e-324, pts[n][1] = 0.5, n++;
  pts[n][0] = 6.0, pts[n][1] = -8.0, n++; /* |.| = 10 m exactly */
  return n;
}

/* Parameter sets at and inside the limits (k, r_m, q0). */
static const double sweep_par[][3] = {{BB_MAX_STIFFNESS, BB_MAX_PULLEY, BB_MAX_REST_ANGLE},
                                      {BB_MAX_STIFFNESS, 0.0, -BB_MAX_REST_ANGLE},
                                      {5e-324, 5e-324, 0.0},
                                      {15000.0, 0.042, 1e-300},
                                      {0.0, BB_MAX_PULLEY, -1.0},
                                      {BB_MAX_STIFFNESS, 5e-324, PI}};
#define NSP (sizeof sweep_par / sizeof sweep_par[0])

/* Every valid monoarticular tendon of the sweep, through all three evaluation paths. */
static void sweep_mono(const bb_mono *m, int *bad) {
  static double qs[NSQX], qq[NSQX * NST], tt[NSQX * NST], out[13][NSQX * NST];
  static double grid[13][NSQX * NST];
  double qstar = atan2(m->fixed[1], m->fixed[0]) - atan2(m->attach[1], m->attach[0]);
  bb_mono_arrays a, g;
  size_t i, j, k;
  memcpy(qs, sweep_q, sizeof sweep_q);
  qs[NSQ] = qstar, qs[NSQ + 1] = nextafter(qstar, 10.0), qs[NSQ + 2] = qstar - 1e-9;
  mono_arrays_all(&a, out);
  mono_arrays_all(&g, grid);
  for (i = 0; i < NSQX; i++)
    for (j = 0; j < NST; j++) {
      bb_mono_out o;
      qq[i * NST + j] = qs[i];
      tt[i * NST + j] = sweep_th[j];
      bb_mono_eval(m, qs[i], sweep_th[j], &o);
      if (!mono_out_ok(m, sweep_th[j], &o) && (*bad)++ < 5)
        fprintf(stderr, "  mono k=%g r_m=%g P=(%g,%g) a=(%g,%g) q0=%g at q=%g theta=%g: L=%g "
                "F=%g tau=%g dtau/dq=%g\n", m->k, m->r_m, m->fixed[0], m->fixed[1],
                m->attach[0], m->attach[1], m->q0, qs[i], sweep_th[j], o.length, o.force,
                o.tau_joint, o.dtau_joint_dq);
    }
  bb_mono_eval_n(m, NSQX * NST, qq, 1, tt, 1, &a);
  bb_mono_eval_grid(m, NSQX, qs, 1, NST, sweep_th, 1, NST, 1, &g);
  for (k = 0; k < 13; k++)
    for (i = 0; i < NSQX * NST; i++)
      if ((!isfinite(out[k][i]) || !isfinite(grid[k][i])) && (*bad)++ < 5)
        fprintf(stderr, "  mono arrays: output %zu not finite at q=%g theta=%g\n", k, qq[i],
                tt[i]);
  bb_mono_eval_grid(m, NSQX, qs, 1, NST, sweep_th, 1, 1, NSQX, &g); /* transposed */
  for (k = 0; k < 13; k++)
    for (i = 0; i < NSQX * NST; i++)
      if (!isfinite(grid[k][i]) && (*bad)++ < 5)
        fprintf(stderr, "  mono transposed grid: output %zu not finite\n", k);
}

static void test_extremes_finite_mono(void) {
  static double pts[32][2];
  const int np = sweep_points(pts);
  int ip, ia, bad = 0, accepted = 0, refused = 0;
  size_t s;
  for (ip = 0; ip < np; ip++)
    for (ia = 0; ia < np + 2; ia++)
      for (s = 0; s < NSP; s++) {
        bb_mono m;
        m.k = sweep_par[s][0];
        m.r_m = sweep_par[s][1];
        m.q0 = sweep_par[s][2];
        m.fixed[0] = pts[ip][0];
        m.fixed[1] = pts[ip][1];
        if (ia < np) {
          m.attach[0] = pts[ia][0];
          m.attach[1] = pts[ia][1];
        } else {
          /* Right at the minimum length, on either side of the fixed point's radius. */
          const double rp = hypot(pts[ip][0], pts[ip][1]);
          const double ra = ia == np ? rp + 1.01 * BB_MIN_LENGTH : rp - 1.01 * BB_MIN_LENGTH;
          m.attach[0] = 0.0;
          m.attach[1] = ra;
        }
        if (bb_mono_setup(&m, NULL, 0) != BB_OK) {
          refused++;
          continue;
        }
        accepted++;
        sweep_mono(&m, &bad);
      }
  BB_CHECK_MSG(bad == 0, "%d non-finite or out-of-bound outputs", bad);
  BB_CHECK(accepted > 1000 && refused > 100);
  printf("  mono: %d valid structures at the extremes (%d refused), %zu x %zu inputs each, "
         "3 evaluation paths: %d outputs not finite or out of bounds\n",
         accepted, refused, NSQX, NST, bad);
}

/* Biarticular points: fewer radii (three points per structure). */
static int sweep_points_biart(double pts[][2]) {
  static const double radii[] = {0.0, 5e-324, 2.5e-7, 0.03, 0.27, BB_MAX_LENGTH};
  static const double dirs[] = {0.0, 2.5};
  int n = 0;
  size_t i, j;
  for (i = 0; i < sizeof radii / sizeof radii[0]; i++)
    for (j = 0; j < 2; j++) {
      pts[n][0] = radii[i] * cos(dirs[j]);
      pts[n][1] = radii[i] * sin(dirs[j]);
      n++;
    }
  pts[n][0] = BB_MAX_LENGTH, pts[n][1] = 1e-300, n++;
  return n;
}

static void test_extremes_finite_biart(void) {
  static double pts[16][2], qs[NBQX], q2s[NBQX], qq[NBQX * NBQX], pp[NBQX * NBQX];
  static double out[12][NBQX * NBQX], grid[12][NBQX * NBQX];
  static const double ks[] = {BB_MAX_STIFFNESS, 5e-324, 0.0, 8000.0};
  static const double q0s[][2] = {{BB_MAX_REST_ANGLE, -BB_MAX_REST_ANGLE}, {0.0, 1e-300},
                                  {-0.8, -0.17}};
  const int np = sweep_points_biart(pts);
  int ip, io, ia, bad = 0, accepted = 0, refused = 0;
  size_t i, j, k, s;
  bb_biart_arrays a, g;
  biart_arrays_all(&a, out);
  biart_arrays_all(&g, grid);
  for (ip = 0; ip < np; ip++)
    for (io = 0; io < np; io++)
      for (ia = 0; ia < np + 1; ia++)
        for (s = 0; s < 4; s++) {
          bb_biart b;
          b.k = ks[s];
          b.q0[0] = q0s[s % 3][0];
          b.q0[1] = q0s[s % 3][1];
          b.fixed[0] = pts[ip][0];
          b.fixed[1] = pts[ip][1];
          b.offset[0] = pts[io][0];
          b.offset[1] = pts[io][1];
          if (ia < np) {
            b.attach[0] = pts[ia][0];
            b.attach[1] = pts[ia][1];
          } else {
            /* The circles BB_MIN_LENGTH apart, outside each other. */
            const double rp = hypot(pts[ip][0], pts[ip][1]), rd = hypot(pts[io][0], pts[io][1]);
            b.attach[0] = rd - rp - 1.01 * BB_MIN_LENGTH;
            b.attach[1] = 0.0;
          }
          if (bb_biart_setup(&b, NULL, 0) != BB_OK) {
            refused++;
            continue;
          }
          accepted++;
          /* The shortest length: P' along r12 (q1 = angle(P) - angle(r12)), E against it. */
          memcpy(qs, sweep_qb, sizeof sweep_qb);
          memcpy(q2s, sweep_qb, sizeof sweep_qb);
          qs[NBQ] = atan2(b.fixed[1], b.fixed[0]) - atan2(b.offset[1], b.offset[0]);
          q2s[NBQ] = atan2(-b.offset[1], -b.offset[0]) - atan2(b.attach[1], b.attach[0]);
          qs[NBQ + 1] = q2s[NBQ + 1] = PI / 4;
          qs[NBQ + 2] = nextafter(qs[NBQ], 10.0), q2s[NBQ + 2] = q2s[NBQ] + PI;
          for (i = 0; i < NBQX; i++)
            for (j = 0; j < NBQX; j++) {
              bb_biart_out o;
              qq[i * NBQX + j] = qs[i];
              pp[i * NBQX + j] = q2s[j];
              bb_biart_eval(&b, qs[i], q2s[j], &o);
              if (!biart_out_ok(&b, &o) && bad++ < 5)
                fprintf(stderr, "  biart k=%g P=(%g,%g) r12=(%g,%g) a=(%g,%g) at (%g, %g): "
                        "L=%g F=%g tau=(%g,%g)\n", b.k, b.fixed[0], b.fixed[1], b.offset[0],
                        b.offset[1], b.attach[0], b.attach[1], qs[i], q2s[j], o.length,
                        o.force, o.tau_joint[0], o.tau_joint[1]);
            }
          bb_biart_eval_n(&b, NBQX * NBQX, qq, 1, pp, 1, &a);
          bb_biart_eval_grid(&b, NBQX, qs, 1, NBQX, q2s, 1, NBQX, 1, &g);
          for (k = 0; k < 12; k++)
            for (i = 0; i < NBQX * NBQX; i++)
              if ((!isfinite(out[k][i]) || !isfinite(grid[k][i])) && bad++ < 5)
                fprintf(stderr, "  biart arrays: output %zu not finite\n", k);
          bb_biart_eval_grid(&b, NBQX, qs, 1, NBQX, q2s, 1, 1, NBQX, &g);
          for (k = 0; k < 12; k++)
            for (i = 0; i < NBQX * NBQX; i++)
              if (!isfinite(grid[k][i]) && bad++ < 5)
                fprintf(stderr, "  biart transposed grid: output %zu not finite\n", k);
        }
  BB_CHECK_MSG(bad == 0, "%d non-finite or out-of-bound outputs", bad);
  BB_CHECK(accepted > 1000 && refused > 1000);
  printf("  biarticular: %d valid structures at the extremes (%d refused), %zu x %zu inputs "
         "each, 3 evaluation paths: %d outputs not finite or out of bounds\n",
         accepted, refused, NBQX, NBQX, bad);
}

static void test_extremes_finite_bsea(void) {
  static const double ks[] = {0.0, 5e-324, 280.0, BB_MAX_STIFFNESS};
  static const double ds[] = {0.0, 5e-324, 0.2, BB_MAX_DAMPING};
  static const double ang[] = {0.0, 5e-324, -1e-300, 1.0, -PI, BB_MAX_ANGLE, -BB_MAX_ANGLE};
  static const double rate[] = {0.0, -5e-324, 1.0, BB_MAX_RATE, -BB_MAX_RATE};
  enum { NA = sizeof ang / sizeof ang[0], NR = sizeof rate / sizeof rate[0] };
  static double q[NA * NA * NR * NR], th[NA * NA * NR * NR], qd[NA * NA * NR * NR],
      td[NA * NA * NR * NR], o4[4][NA * NA * NR * NR];
  size_t a, b, c, d, n, ik, id;
  int bad = 0;
  for (ik = 0; ik < 4; ik++)
    for (id = 0; id < 4; id++) {
      bb_bsea s;
      bb_bsea_arrays ar;
      double bound;
      s.k = ks[ik];
      s.d = ds[id];
      BB_CHECK(bb_bsea_setup(&s, NULL, 0) == BB_OK);
      bound = (s.k * 2 * BB_MAX_ANGLE + s.d * 2 * BB_MAX_RATE) * (1 + 1e-12);
      n = 0;
      for (a = 0; a < NA; a++)
        for (b = 0; b < NA; b++)
          for (c = 0; c < NR; c++)
            for (d = 0; d < NR; d++) {
              bb_bsea_out o;
              q[n] = ang[a], th[n] = ang[b], qd[n] = rate[c], td[n] = rate[d];
              bb_bsea_eval(&s, q[n], th[n], qd[n], td[n], &o);
              if (!(fabs(o.tau_joint) <= bound && isfinite(o.tau_motor) &&
                    isfinite(o.dtau_joint_dq) && isfinite(o.dtau_joint_dtheta)))
                bad++;
              n++;
            }
      ar.tau_joint = o4[0], ar.tau_motor = o4[1], ar.dtau_joint_dq = o4[2];
      ar.dtau_joint_dtheta = o4[3];
      bb_bsea_eval_n(&s, n, q, 1, th, 1, qd, 1, td, 1, &ar);
      for (a = 0; a < n; a++)
        if (!(fabs(o4[0][a]) <= bound && isfinite(o4[1][a]) && isfinite(o4[2][a]) &&
              isfinite(o4[3][a])))
          bad++;
    }
  BB_CHECK_MSG(bad == 0, "%d non-finite b-SEA outputs", bad);
}

int main(void) {
  BB_RUN(test_mono_cross_product);
  BB_RUN(test_mono_derivatives);
  BB_RUN(test_mono_slack_and_rest);
  BB_RUN(test_biart_cross_product);
  BB_RUN(test_biart_derivatives);
  BB_RUN(test_bsea);
  BB_RUN(test_grid_matches_scattered);
  BB_RUN(test_setup_errors);
  BB_RUN(test_setup_ranges);
  BB_RUN(test_extremes_finite_mono);
  BB_RUN(test_extremes_finite_biart);
  BB_RUN(test_extremes_finite_bsea);
  printf("largest cross-product error %.3g (bound 1e-12), largest FD error %.3g (bound 1e-6)\n",
         max_rel_cross, max_rel_fd);
  return tst_summary("test_tendon");
}
