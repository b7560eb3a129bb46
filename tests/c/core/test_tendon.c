/*
 * Tests of csrc/bb_tendon.c: the four actuator models checked against identities.
 *
 *  - the cross-product torque (A x F).e_z, computed here from the raw geometry, equals the
 *    kernel's virtual-work torque -k dl dL/dq at 10,000+ random configurations per type;
 *  - closed-form derivatives match central finite differences away from the slack boundary;
 *  - the slack region gives exact zeros and dl = 0 at the rest configuration;
 *  - |moment arm| equals the lever length; mixed partials of the biarticular torques agree;
 *  - grids and scattered evaluation give the same numbers; set-up rejects bad parameters.
 */
#include <stdlib.h>
#include <string.h>

#include "bb_test.h"
#include "biobiped/biobiped.h"
#include "bb_random.h"

#define NCONF 20000
#define PI 3.14159265358979323846

static double max_rel_cross = 0.0, max_rel_fd = 0.0;

/* Independent geometry of a monoarticular tendon, straight from MODEL.md. */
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

int main(void) {
  BB_RUN(test_mono_cross_product);
  BB_RUN(test_mono_derivatives);
  BB_RUN(test_mono_slack_and_rest);
  BB_RUN(test_biart_cross_product);
  BB_RUN(test_biart_derivatives);
  BB_RUN(test_bsea);
  BB_RUN(test_grid_matches_scattered);
  BB_RUN(test_setup_errors);
  printf("largest cross-product error %.3g (bound 1e-12), largest FD error %.3g (bound 1e-6)\n",
         max_rel_cross, max_rel_fd);
  return tst_summary("test_tendon");
}
