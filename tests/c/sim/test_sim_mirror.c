/*
 * Tests of the simulator's shortcuts, which must change no result:
 *  - mirrored legs (mirror_legs, bbs_mirrored): while both legs, their states and their inputs
 *    are identical, leg 1 is copied from leg 0; every output and metric is bit for bit that
 *    of evaluating both, in synchronous hopping (on the guide, the planar root and the boom),
 *    and in a run whose inputs part the legs;
 *  - the legs count as identical only when every per-leg field is (each one perturbed);
 *  - the integrators' inner stages (bbs_derivative, the derivative alone) give bit for bit
 *    the derivative of the whole evaluation, mirrored or not; the leg's evaluation without
 *    Jacobians (bbu_leg_eval_forces) gives bit for bit the forces and torques of the one with;
 *  - the Rosenbrock-W matrix's rotor entries are the exact partial derivatives of the rotor's
 *    acceleration with respect to its own angle and speed (finite differences), the gear's
 *    switch at zero power included.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"
#include "bb_test.h"

static bb_sim_model model(int experiment) {
  bb_sim_model m;
  char msg[512];
  BB_CHECK(bb_sim_default(&m, experiment, NULL, msg, sizeof msg) == BB_OK);
  return m;
}

static int setup(bb_sim_model *m) {
  char msg[512];
  return bb_sim_setup(m, msg, sizeof msg);
}

/* Every per-leg field of the table perturbed in leg 1 alone makes the legs different; the
 * synchronous defaults are identical. */
static void test_identical_legs(void) {
  bb_sim_model m = model(3);
  int i, perturbed = 0;
  BB_CHECK(setup(&m) == BB_OK && m.legs_identical == 1);
  for (i = 0; i < bb_sim_nfield(); i++) {
    const bb_sim_field *f = bb_sim_field_at(i);
    double *v;
    if (f->kind != 'd' || !strcmp(f->name, "trunk_com")) continue;
    if (f->rows == BB_NLEG)
      v = (double *)((char *)&m + f->offset) + f->cols; /* leg 1's row, first entry */
    else if (f->rows == 1 && f->cols == BB_NLEG)
      v = (double *)((char *)&m + f->offset) + 1;
    else
      continue;
    {
      const bb_sim_model keep = m;
      *v = *v != 0.0 ? *v * (1.0 - 1e-9) : 1e-12;
      if (setup(&m) == BB_OK) {
        BB_CHECK_MSG(m.legs_identical == 0, "%s: leg 1 changed, legs still identical", f->name);
        perturbed++;
      }
      m = keep;
    }
  }
  printf("  %d per-leg fields perturbed one at a time: legs never identical\n", perturbed);
  BB_CHECK(perturbed >= 20);
  /* A structure of leg 1, and the phase of the alternate gait. */
  m.legs[1].gas.k *= 1.0 + 1e-9;
  BB_CHECK(setup(&m) == BB_OK && m.legs_identical == 0);
  m = model(3);
  m.phase[1] = 0.5;
  BB_CHECK(setup(&m) == BB_OK && m.legs_identical == 0);
}

/* One run's metrics and 500 Hz outputs (caller frees *buf). */
static bb_sim_metrics run(bb_sim_model m, double duration, double **buf, size_t *rows) {
  bb_sim_metrics me;
  bb_sim_output out;
  char msg[512];
  const size_t cap = (size_t)(duration * 500.0) + 2;
  *buf = calloc(cap * (size_t)bb_sim_nchannel(), sizeof(double));
  out.rate = 500.0;
  out.buffer = *buf;
  out.capacity = cap;
  out.nwritten = rows;
  BB_CHECK(setup(&m) == BB_OK);
  BB_CHECK_MSG(bb_sim_run(&m, NULL, duration, &out, &me, NULL, NULL, NULL, msg, sizeof msg) ==
                   BB_OK, "%s", msg);
  return me;
}

/* Mirrored and full evaluation give the same runs, bit for bit, in every experiment, and in
 * run 3 on the planar root (the pitch free: both legs still move alike) and on the boom. */
static void test_mirror_is_exact(void) {
  int k;
  for (k = 0; k < 6; k++) {
    const int e = k < 4 ? k + 1 : 3;
    bb_sim_model m = model(e), full;
    double *a, *b, x[BB_SIM_MAXSTATE];
    size_t na = 0, nb = 0;
    bb_sim_metrics ma, mb;
    char msg[512];
    if (k >= 4) m.trunk_mode = k == 4 ? BB_TRUNK_PLANAR : BB_TRUNK_BOOM;
    full = m;
    full.mirror_legs = 0;
    BB_CHECK(setup(&m) == BB_OK && bb_sim_initial_state(&m, x, msg, sizeof msg) == BB_OK);
    BB_CHECK_MSG(bbs_mirrored(&m, NULL, x), "experiment %d starts unmirrored", e);
    ma = run(m, 3.0, &a, &na);
    mb = run(full, 3.0, &b, &nb);
    BB_CHECK(na == nb && na > 1000);
    /* On the planar root the trunk does pitch (the mirrored trunk chain is exercised). */
    if (k == 4)
      BB_CHECK(fabs(a[(na - 1) * (size_t)bb_sim_nchannel() + (size_t)bb_sim_channel_find("pitch")]) > 0.01);
    BB_CHECK_MSG(memcmp(a, b, na * (size_t)bb_sim_nchannel() * sizeof(double)) == 0,
                 "experiment %d: outputs differ", e);
    BB_CHECK_MSG(memcmp(ma.energy, mb.energy, sizeof ma.energy) == 0 &&
                     ma.nsteps == mb.nsteps && ma.nrhs == mb.nrhs &&
                     ma.duty_factor[0] == mb.duty_factor[0],
                 "experiment %d: metrics differ", e);
    free(a);
    free(b);
  }
}

/* Inputs that part the legs end the mirroring: a step-by-step run with equal set-points, then
 * different ones, equals the run that evaluates both legs throughout. */
static void run_parting(int mirror, double x_end[BB_SIM_MAXSTATE], bb_sim_metrics *me) {
  bb_sim_model m = model(3);
  bb_sim_data *d;
  bb_sim_ctrl *c;
  int l, j;
  m.mirror_legs = mirror;
  BB_CHECK(setup(&m) == BB_OK);
  d = bb_sim_data_create(&m, NULL, 0);
  c = bb_sim_data_ctrl(d);
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      c->mode[l][j] = BB_CTRL_SETPOINT;
      c->theta[l][j] = m.theta_bent[l][j];
    }
  BB_CHECK(bbs_mirrored(&m, NULL, bb_sim_data_state(d)) == mirror);
  BB_CHECK(bb_sim_step(&m, d, 0.4) == BB_OK);
  c->theta[1][BB_KNEE] = m.theta_stretched[1][BB_KNEE];
  BB_CHECK(bb_sim_step(&m, d, 0.6) == BB_OK);
  memcpy(x_end, bb_sim_data_state(d), (size_t)m.nstate * sizeof(double));
  bb_sim_data_metrics(&m, d, me);
  BB_CHECK(!bbs_mirrored(&m, NULL, x_end));
  bb_sim_data_free(d);
}

static void test_mirror_parts(void) {
  double xa[BB_SIM_MAXSTATE], xb[BB_SIM_MAXSTATE];
  bb_sim_metrics ma, mb;
  bb_sim_model m = model(3);
  BB_CHECK(setup(&m) == BB_OK);
  run_parting(1, xa, &ma);
  run_parting(0, xb, &mb);
  BB_CHECK(memcmp(xa, xb, (size_t)m.nstate * sizeof(double)) == 0);
  BB_CHECK(memcmp(ma.energy, mb.energy, sizeof ma.energy) == 0 && ma.nsteps == mb.nsteps);
  /* The legs did part. */
  BB_CHECK(fabs(xa[bbs_q(&m, 0, BB_KNEE)] - xa[bbs_q(&m, 1, BB_KNEE)]) > 1e-3);
}

/* The W-matrix's rotor entries: a = -d thetadd / d theta and b = -d thetadd / d thetadot of
 * the rotor's own angle and speed, against central differences, at states of a hop whose
 * motor speeds are set so that the gear's power lies in its switching band (and outside). */
/* -d thetadd[l][j] / d x[i] at (t, x) by central differences of step h. */
static double minus_fd(const bb_sim_model *m, double t, double *x, int i, double h, int l, int j) {
  double f[BB_SIM_MAXSTATE], xi = x[i];
  bbs_eval ep, em;
  x[i] = xi + h;
  bbs_evaluate(m, NULL, t, x, &ep, f);
  x[i] = xi - h;
  bbs_evaluate(m, NULL, t, x, &em, f);
  x[i] = xi;
  return -(ep.thdd[l][j] - em.thdd[l][j]) / (2 * h);
}

static void test_rotor_jacobian(void) {
  static const double powers[3] = {0.0, 0.03, 5.0}; /* W: the middle of the band, in, out */
  static const double times[3] = {0.83, 1.37, 2.11};
  bb_sim_model m = model(3);
  double xk[BB_SIM_MAXSTATE], x[BB_SIM_MAXSTATE], f[BB_SIM_MAXSTATE];
  char msg[512];
  int l = 0, j, p, k, checked = 0;
  double worst = 0.0;
  /* A supply that never saturates the PD law at the speeds set below. */
  m.voltage_limit = 1e4;
  BB_CHECK(setup(&m) == BB_OK);
  for (k = 0; k < 3; k++) {
    const double t = times[k];
    BB_CHECK_MSG(bb_sim_run(&m, NULL, t, NULL, NULL, xk, NULL, NULL, msg, sizeof msg) == BB_OK,
                 "%s", msg);
    for (j = 0; j < BB_NJOINT; j++)
      for (p = 0; p < 3; p++) {
        const int ith = bbs_th(&m, l, j), ithd = bbs_thd(&m, l, j);
        bbs_eval e;
        double load, da, db, a_fd, b_fd;
        memcpy(x, xk, sizeof x);
        bbs_evaluate(&m, NULL, t, x, &e, f);
        /* The elastic load on the rotor (motor_load in bb_sim_actuator.c, outside the winding
         * band) and the speed that makes the gear's power load * speed the one wanted. */
        load = e.leg[l].tau_struct_motor[bb_motor_structure(j)] *
               (j == BB_HIP ? -1.0 : x[ith] >= 0.0 ? 1.0 : -1.0);
        if (fabs(load) < 1e-3 || fabs(x[ith]) < 2 * m.winding_band) continue;
        x[ithd] = powers[p] / load;
        bbs_evaluate(&m, NULL, t, x, &e, f);
        BB_CHECK(!e.saturated[l][j]);
        a_fd = minus_fd(&m, t, x, ith, 1e-7, l, j);
        b_fd = minus_fd(&m, t, x, ithd, 1e-7, l, j);
        da = fabs(e.rotor_a[l][j] - fmax(a_fd, 0.0)) / (1.0 + fabs(a_fd));
        db = fabs(e.rotor_b[l][j] - b_fd) / (1.0 + fabs(b_fd));
        BB_CHECK_MSG(da < 1e-5 && db < 1e-5,
                     "motor %d at %g W: a %.8g vs FD %.8g, b %.8g vs FD %.8g", j, powers[p],
                     e.rotor_a[l][j], a_fd, e.rotor_b[l][j], b_fd);
        worst = fmax(worst, fmax(da, db));
        checked++;
      }
  }
  printf("  %d rotor entries against finite differences: largest relative difference %.1e\n",
         checked, worst);
  BB_CHECK(checked >= 12);
}

/* bbs_derivative against bbs_evaluate's derivative, bit for bit: in a hop of every
 * experiment (legs mirrored, and not: mirror_legs 0, or leg 1's knee speed nudged), under the
 * built-in control and under set-points. */
static void test_derivative_alone(void) {
  static const double times[3] = {0.41, 1.13, 2.07};
  int e, k, v, checked = 0;
  for (e = 0; e <= 6; e++) /* 5, 6: run 3 on the planar root and on the boom */
    for (k = 0; k < 3; k++)
      for (v = 0; v < 3; v++) {
        bb_sim_model m = model(e <= 4 ? e : 3);
        bbs_inputs in;
        bb_sim_ctrl c;
        bbs_eval full, work;
        double x[BB_SIM_MAXSTATE], f[BB_SIM_MAXSTATE], g[BB_SIM_MAXSTATE];
        char msg[512];
        int l, j;
        m.mirror_legs = v != 1;
        if (e > 4) m.trunk_mode = e == 5 ? BB_TRUNK_PLANAR : BB_TRUNK_BOOM;
        BB_CHECK(setup(&m) == BB_OK);
        BB_CHECK_MSG(bb_sim_run(&m, NULL, times[k], NULL, NULL, x, NULL, NULL, msg,
                                sizeof msg) == BB_OK, "%s", msg);
        if (v == 2) x[bbs_qd(&m, 1, BB_KNEE)] += 1e-3;
        BB_CHECK(bbs_mirrored(&m, NULL, x) == (v == 0));
        /* Set-points of the bent posture (the inputs in: a held reference). */
        memset(&in, 0, sizeof in);
        bbs_control_builtin(&c);
        for (l = 0; l < BB_NLEG; l++)
          for (j = 0; j < BB_NJOINT; j++) {
            c.mode[l][j] = BB_CTRL_SETPOINT;
            c.theta[l][j] = m.theta_bent[l][j];
          }
        bbs_inputs_update(&m, &in, &c, times[k], times[k] + 1e-3, x);
        BB_CHECK(bbs_evaluate(&m, NULL, times[k], x, &full, f) == BB_OK);
        BB_CHECK(bbs_derivative(&m, NULL, times[k], x, &work, g) == BB_OK);
        BB_CHECK_MSG(memcmp(f, g, (size_t)m.nstate * sizeof(double)) == 0,
                     "experiment %d at %g s, variant %d: built-in control", e, times[k], v);
        BB_CHECK(bbs_evaluate(&m, &in, times[k], x, &full, f) == BB_OK);
        BB_CHECK(bbs_derivative(&m, &in, times[k], x, &work, g) == BB_OK);
        BB_CHECK_MSG(memcmp(f, g, (size_t)m.nstate * sizeof(double)) == 0,
                     "experiment %d at %g s, variant %d: set-points", e, times[k], v);
        checked += 2;
      }
  printf("  %d states: bbs_derivative equals bbs_evaluate's derivative bit for bit\n", checked);
}

/* bbu_leg_eval_forces against bbu_leg_eval_cs: every force and torque bit for bit, the
 * Jacobians 0, for every structure on its own and all together, slack and taut, at 2000 random
 * joint and motor angles (the simulator's stages use it). */
static void test_leg_forces_alone(void) {
  bb_sim_model m = model(3);
  unsigned seed = 12345u;
  int k, s, taut = 0, slack = 0;
  BB_CHECK(setup(&m) == BB_OK);
  for (k = 0; k < 2000; k++) {
    bb_leg leg = m.legs[0];
    bb_leg_out a, b;
    double q[BB_NJOINT], cq[BB_NJOINT], sq[BB_NJOINT], th[BB_NJOINT], qd[BB_NJOINT],
        thd[BB_NJOINT];
    int j;
    if (k % 4 != 3) leg.enabled &= BB_MASK((k / 4) % BB_NSTRUCT); /* one structure, or all */
    for (j = 0; j < BB_NJOINT; j++) {
      seed = seed * 1103515245u + 12345u;
      q[j] = -2.0 + 4.0 * (double)(seed >> 8) / 16777216.0;
      seed = seed * 1103515245u + 12345u;
      th[j] = -1.5 + 3.0 * (double)(seed >> 8) / 16777216.0;
      qd[j] = 0.3 * q[j];
      thd[j] = -0.7 * th[j];
      cq[j] = cos(q[j]);
      sq[j] = sin(q[j]);
    }
    bbu_leg_eval_cs(&leg, q, cq, sq, th, qd, thd, &a);
    bbu_leg_eval_forces(&leg, q, cq, sq, th, qd, thd, &b);
    BB_CHECK(memcmp(a.tau_joint, b.tau_joint, sizeof a.tau_joint) == 0);
    BB_CHECK(memcmp(a.tau_motor, b.tau_motor, sizeof a.tau_motor) == 0);
    BB_CHECK(memcmp(a.tau_struct, b.tau_struct, sizeof a.tau_struct) == 0);
    BB_CHECK(memcmp(a.tau_struct_motor, b.tau_struct_motor, sizeof a.tau_struct_motor) == 0);
    BB_CHECK(memcmp(a.force_struct, b.force_struct, sizeof a.force_struct) == 0);
    for (j = 0; j < BB_NJOINT; j++) {
      for (s = 0; s < 2 * BB_NJOINT; s++)
        BB_CHECK(b.dtau_joint[j][s] == 0.0 && b.dtau_motor[j][s] == 0.0);
      BB_CHECK(b.stiffness_sum[j] == 0.0);
    }
    for (s = 0; s < BB_NSTRUCT; s++) {
      taut += a.force_struct[s] > 0.0;
      slack += (leg.enabled & BB_MASK(s)) && a.force_struct[s] == 0.0 && s != BB_GLIL;
    }
  }
  printf("  2000 leg states (%d taut and %d slack tendons): the same forces and torques\n", taut,
         slack);
  BB_CHECK(taut > 1000 && slack > 500);
}

int main(void) {
  BB_RUN(test_identical_legs);
  BB_RUN(test_derivative_alone);
  BB_RUN(test_leg_forces_alone);
  BB_RUN(test_mirror_is_exact);
  BB_RUN(test_mirror_parts);
  BB_RUN(test_rotor_jacobian);
  return tst_summary("test_sim_mirror");
}
