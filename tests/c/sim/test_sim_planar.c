/*
 * Tests of the free trunk roots (trunk_mode planar and boom), by identities:
 *  - the tree's mass matrix and bias forces are those of the Lagrangian: the kinetic energy
 *    of every body's centre of mass, moved along a finite difference of the configuration,
 *    is qdot^T M qdot / 2; the bias forces at rest are the gradient of the gravitational
 *    potential, in motion M' qdot - dT/dq besides, and an external force on a foot enters as
 *    J^T F (finite differences of M and of the point's position), for every trunk mode;
 *  - a passive planar model dropped onto a frictionless, undamped ground conserves its
 *    mechanical energy to the integrator's tolerance (the drift shrinks with rtol), and its
 *    horizontal momentum (no horizontal force acts);
 *  - with both legs in the air and no gravity the links' momentum and angular momentum are
 *    conserved (the joint torques are internal);
 *  - on the boom the pitch is exactly 0 and the trunk's x obeys the momentum balance: on a
 *    frictionless ground the centre of mass does not move forward, with friction its momentum
 *    changes by the horizontal ground impulse;
 *  - BioBiped1 (run 3) standing on a planar root with constant set-points: what its pitch does
 *    over 5 s (a measurement: docs/simulator.md, "The trunk").
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/bb_sim_internal.h"
#include "bb_test.h"
#include "bb_sim_test.h"

#define DEG (3.14159265358979323846 / 180.0)

static bb_sim_model model(int experiment, int trunk_mode) {
  bb_sim_model m;
  char msg[512];
  BB_CHECK(bb_sim_default(&m, experiment, NULL, msg, sizeof msg) == BB_OK);
  m.trunk_mode = trunk_mode;
  return m;
}

/* A passive, frictionless, undamped model with every spring attached: no voltage, no
 * back-EMF, no friction in motors and joints, no joint limits, an elastic ground (alpha 0)
 * without friction (mu 0: no tangential force, the deflections stay 0). */
static bb_sim_model passive_model(int trunk_mode) {
  bb_sim_model m = model(0, trunk_mode);
  int l, j;
  m.limits_enabled = 0;
  m.ground_alpha = 0.0;
  m.ground_friction = 0.0;
  for (l = 0; l < BB_NLEG; l++) {
    m.legs[l].glil.d = 0.0;
    for (j = 0; j < BB_NJOINT; j++) {
      m.kp[l][j] = m.kd[l][j] = 0.0;
      m.motor_kv[l][j] = 0.0;
      m.motor_damping[l][j] = m.motor_coulomb[l][j] = 0.0;
      m.joint_damping[l][j] = m.joint_coulomb[l][j] = 0.0;
      m.motor_efficiency[l][j] = 1.0;
    }
  }
  m.gear_model = BB_GEAR_PAPER;
  return m;
}

/* World position of body b's centre of mass at configuration x (kinematics only). */
static void com_position(const bb_sim_model *m, const double *x, int b, double p[2]) {
  bbs_tree t;
  double c[2];
  bbs_tree_kinematics(m, x, BB_NLEG, &t);
  c[0] = t.I[b].hx / t.I[b].m;
  c[1] = t.I[b].hy / t.I[b].m;
  bbs_point_state(&t, b, c, p, NULL);
}

/* Inertia of body b about its centre of mass. */
static double com_inertia(const bb_sim_model *m, int b) {
  return b == 0 ? m->trunk_inertia : m->seg_inertia[(b - 1) / 3][(b - 1) % 3];
}

/* The links' world angles: the pitch (planar) plus the joint angles above each body. */
static double body_angle(const bb_sim_model *m, const double *x, int b) {
  double a = bbs_ntrunk(m) > BBS_TRUNK_PITCH ? x[BBS_TRUNK_PITCH] : 0.0;
  int j;
  if (b == 0) return a;
  for (j = 0; j <= (b - 1) % 3; j++) a += x[bbs_q(m, (b - 1) / 3, j)];
  return a;
}

/* The kinetic energy of the links at (q, qdot) from the bodies' centre-of-mass speeds and
 * rotation rates by central differences of the positions along qdot (independent of the tree's
 * velocity pass and of its mass matrix). */
static double kinetic_fd(const bb_sim_model *m, const double *x, double h) {
  double xp[BB_SIM_MAXSTATE], xm[BB_SIM_MAXSTATE], T = 0.0;
  int i, b;
  memcpy(xp, x, sizeof xp);
  memcpy(xm, x, sizeof xm);
  for (i = 0; i < m->nq; i++) {
    xp[i] += h * x[m->nq + i];
    xm[i] -= h * x[m->nq + i];
  }
  for (b = 0; b < BBS_NBODY; b++) {
    double pp[2], pm[2], v[2], w;
    const double mass = b == 0 ? m->trunk_mass : m->seg_mass[(b - 1) / 3][(b - 1) % 3];
    com_position(m, xp, b, pp);
    com_position(m, xm, b, pm);
    v[0] = (pp[0] - pm[0]) / (2 * h);
    v[1] = (pp[1] - pm[1]) / (2 * h);
    w = (body_angle(m, xp, b) - body_angle(m, xm, b)) / (2 * h);
    T += 0.5 * mass * (v[0] * v[0] + v[1] * v[1]) + 0.5 * com_inertia(m, b) * w * w;
  }
  return T;
}

/* Gravitational potential of the links. */
static double potential(const bb_sim_model *m, const double *x) {
  double V = 0.0, p[2];
  int b;
  for (b = 0; b < BBS_NBODY; b++) {
    const double mass = b == 0 ? m->trunk_mass : m->seg_mass[(b - 1) / 3][(b - 1) % 3];
    com_position(m, x, b, p);
    V += mass * m->gravity * p[1];
  }
  return V;
}

static void tree_at(const bb_sim_model *m, const double *x, double fext[BBS_NBODY][3],
                    double *bias, double mass[BBS_MAXQ][BBS_MAXQ]) {
  bbs_tree t;
  bbs_tree_kinematics(m, x, BB_NLEG, &t);
  bbs_tree_dynamics(m, x, &t, fext, bias, mass);
}

/* A configuration away from every symmetry: the trunk tilted and moving, the legs apart. */
static void some_state(const bb_sim_model *m, double *x, unsigned k) {
  char msg[256];
  int i;
  BB_CHECK(bb_sim_initial_state(m, x, msg, sizeof msg) == BB_OK);
  for (i = 0; i < m->nq; i++) {
    x[i] += 0.3 * sin(1.7 * i + 0.9 * k);
    x[m->nq + i] = 1.1 * cos(2.3 * i + 0.4 * k);
  }
}

/* The mass matrix against the kinetic energy, the bias forces against the Lagrangian's other
 * terms, the contact force against virtual work, in every trunk mode. */
static void test_tree_is_lagrangian(void) {
  int mode, k, i, j;
  double worst_T = 0.0, worst_g = 0.0, worst_c = 0.0, worst_f = 0.0;
  for (mode = BB_TRUNK_FIXED; mode <= BB_TRUNK_BOOM; mode++)
    for (k = 0; k < 4; k++) {
      bb_sim_model m = model(mode == BB_TRUNK_FIXED ? 1 : 3, mode);
      double x[BB_SIM_MAXSTATE], xr[BB_SIM_MAXSTATE], bias[BBS_MAXQ], bias0[BBS_MAXQ];
      double mass[BBS_MAXQ][BBS_MAXQ], fext[BBS_NBODY][3], T = 0.0, Tfd;
      const int nq = (tst_sim_setup_ok(&m), m.nq);
      BB_CHECK(nq == 6 + (mode == BB_TRUNK_VERTICAL ? 1 : mode == BB_TRUNK_BOOM ? 2
                          : mode == BB_TRUNK_PLANAR ? 3 : 0));
      some_state(&m, x, (unsigned)k);
      memset(fext, 0, sizeof fext);
      tree_at(&m, x, fext, bias, mass);
      for (i = 0; i < nq; i++)
        for (j = 0; j < nq; j++) {
          BB_CHECK(mass[i][j] == mass[j][i]);
          T += 0.5 * x[nq + i] * mass[i][j] * x[nq + j];
        }
      Tfd = kinetic_fd(&m, x, 1e-5);
      worst_T = fmax(worst_T, fabs(T - Tfd) / T);
      BB_CHECK_MSG(fabs(T - Tfd) <= 1e-8 * T, "mode %d: T = %.12g, by differences %.12g", mode,
                   T, Tfd);
      /* At rest: bias = dV/dq. */
      memcpy(xr, x, sizeof xr);
      for (i = 0; i < nq; i++) xr[nq + i] = 0.0;
      tree_at(&m, xr, fext, bias0, mass);
      for (i = 0; i < nq; i++) {
        const double h = 1e-6;
        double g, vp, vm;
        xr[i] += h;
        vp = potential(&m, xr);
        xr[i] -= 2 * h;
        vm = potential(&m, xr);
        xr[i] += h;
        g = (vp - vm) / (2 * h);
        worst_g = fmax(worst_g, fabs(bias0[i] - g) / (1.0 + fabs(g)));
        BB_CHECK_MSG(fabs(bias0[i] - g) <= 1e-6 * (1.0 + fabs(g)),
                     "mode %d dof %d: gravity bias %.10g, dV/dq %.10g", mode, i, bias0[i], g);
      }
      /* In motion: bias - gravity = M' qdot - d(qdot^T M qdot / 2)/dq. */
      {
        double Mp[BBS_MAXQ][BBS_MAXQ], Mm[BBS_MAXQ][BBS_MAXQ], b1[BBS_MAXQ], b2[BBS_MAXQ];
        double xp[BB_SIM_MAXSTATE], xm[BB_SIM_MAXSTATE], cor[BBS_MAXQ] = {0};
        const double h = 1e-6;
        int a;
        memcpy(xp, x, sizeof xp);
        memcpy(xm, x, sizeof xm);
        for (a = 0; a < nq; a++) {
          xp[a] += h * x[nq + a];
          xm[a] -= h * x[nq + a];
        }
        tree_at(&m, xp, fext, b1, Mp);
        tree_at(&m, xm, fext, b2, Mm);
        for (i = 0; i < nq; i++)
          for (j = 0; j < nq; j++) cor[i] += (Mp[i][j] - Mm[i][j]) / (2 * h) * x[nq + j];
        for (a = 0; a < nq; a++) {
          double dT = 0.0;
          memcpy(xp, x, sizeof xp);
          memcpy(xm, x, sizeof xm);
          xp[a] += h;
          xm[a] -= h;
          tree_at(&m, xp, fext, b1, Mp);
          tree_at(&m, xm, fext, b2, Mm);
          for (i = 0; i < nq; i++)
            for (j = 0; j < nq; j++)
              dT += 0.5 * x[nq + i] * (Mp[i][j] - Mm[i][j]) / (2 * h) * x[nq + j];
          cor[a] -= dT;
        }
        for (i = 0; i < nq; i++) {
          const double got = bias[i] - bias0[i];
          worst_c = fmax(worst_c, fabs(got - cor[i]) / (1.0 + fabs(cor[i])));
          BB_CHECK_MSG(fabs(got - cor[i]) <= 1e-6 * (1.0 + fabs(cor[i])),
                       "mode %d dof %d: velocity bias %.10g, Lagrangian %.10g", mode, i, got,
                       cor[i]);
        }
      }
      /* A force F at a point of leg 1's foot: the bias changes by -J^T F. */
      {
        const double p[2] = {0.07, -0.03}, F[2] = {31.0, -57.0};
        const int b = 6;
        bbs_tree t;
        double b1[BBS_MAXQ], fb[2], pp[2], pm[2];
        bbs_tree_kinematics(&m, xr, BB_NLEG, &t);
        fb[0] = t.cphi[b] * F[0] + t.sphi[b] * F[1];
        fb[1] = -t.sphi[b] * F[0] + t.cphi[b] * F[1];
        fext[b][0] = p[0] * fb[1] - p[1] * fb[0];
        fext[b][1] = fb[0];
        fext[b][2] = fb[1];
        tree_at(&m, xr, fext, b1, mass);
        for (i = 0; i < nq; i++) {
          const double h = 1e-6;
          double Q;
          xr[i] += h;
          bbs_tree_kinematics(&m, xr, BB_NLEG, &t);
          bbs_point_state(&t, b, p, pp, NULL);
          xr[i] -= 2 * h;
          bbs_tree_kinematics(&m, xr, BB_NLEG, &t);
          bbs_point_state(&t, b, p, pm, NULL);
          xr[i] += h;
          Q = (F[0] * (pp[0] - pm[0]) + F[1] * (pp[1] - pm[1])) / (2 * h);
          worst_f = fmax(worst_f, fabs(bias0[i] - b1[i] - Q) / (1.0 + fabs(Q)));
          BB_CHECK_MSG(fabs(bias0[i] - b1[i] - Q) <= 1e-6 * (1.0 + fabs(Q)),
                       "mode %d dof %d: contact force %.10g, virtual work %.10g", mode, i,
                       bias0[i] - b1[i], Q);
        }
      }
    }
  printf("  4 trunk modes x 4 states: kinetic energy within %.1e, gravity %.1e, velocity "
         "terms %.1e, contact %.1e of the finite differences\n",
         worst_T, worst_g, worst_c, worst_f);
}

/* The links' linear momentum (p[0], p[1]) and angular momentum about the world origin. */
static void momentum(const bb_sim_model *m, const double *x, double p[3]) {
  bbs_tree t;
  int b;
  bbs_tree_kinematics(m, x, BB_NLEG, &t);
  p[0] = p[1] = p[2] = 0.0;
  for (b = 0; b < BBS_NBODY; b++) {
    const double mass = t.I[b].m, c[2] = {t.I[b].hx / mass, t.I[b].hy / mass};
    double r[2], v[2];
    bbs_point_state(&t, b, c, r, v);
    p[0] += mass * v[0];
    p[1] += mass * v[1];
    p[2] += mass * (r[0] * v[1] - r[1] * v[0]) + com_inertia(m, b) * t.v[b][0];
  }
}

/* Dropped from 5 cm above the ground (it lands after 0.1 s), tilted and spinning, every joint and rotor moving: the
 * energy drift at rtol 1e-6, 1e-8 and 1e-10 (it shrinks), and the horizontal momentum. */
static void test_planar_drop_conserves_energy(void) {
  static const double rtols[3] = {1e-5, 1e-7, 1e-9};
  double drift[3];
  int r;
  for (r = 0; r < 3; r++) {
    bb_sim_model m = passive_model(BB_TRUNK_PLANAR);
    double x0[BB_SIM_MAXSTATE], x1[BB_SIM_MAXSTATE], p0[3], p1[3], e0, e1, scale;
    bb_sim_metrics me;
    char msg[512];
    int i, rc;
    m.rtol = rtols[r];
    m.atol = rtols[r] * 1e-2;
    tst_sim_setup_ok(&m);
    BB_CHECK(bb_sim_initial_state(&m, x0, msg, sizeof msg) == BB_OK);
    x0[BBS_TRUNK_Z] += 0.05;
    x0[BBS_TRUNK_PITCH] = 0.05;
    for (i = 0; i < m.nq; i++) x0[m.nq + i] = 0.5 * sin(1.0 + i);
    for (i = 0; i < BB_NMOTOR; i++) {
      x0[2 * m.nq + i] += i % 3 ? 0.4 : 0.2 * cos(2.0 + i);
      x0[2 * m.nq + 6 + i] = 0.5 * sin(3.0 + i);
    }
    e0 = bb_sim_mechanical_energy(&m, x0);
    momentum(&m, x0, p0);
    /* The scale of the energy that moves: the kinetic energy put in at the start, links'
     * and rotors'. */
    memcpy(x1, x0, sizeof x1);
    for (i = 0; i < m.nq; i++) x1[m.nq + i] = 0.0;
    for (i = 0; i < BB_NMOTOR; i++) x1[2 * m.nq + 6 + i] = 0.0;
    scale = e0 - bb_sim_mechanical_energy(&m, x1);
    rc = bb_sim_run(&m, x0, 0.5, NULL, &me, x1, NULL, NULL, msg, sizeof msg);
    BB_CHECK_MSG(rc == BB_OK, "%s", msg);
    e1 = bb_sim_mechanical_energy(&m, x1);
    momentum(&m, x1, p1);
    drift[r] = fabs(e1 - e0) / scale;
    printf("  rtol %.0e: energy %.9f J -> %.9f J over 0.5 s (drift %.2e of the %.3f J kinetic "
           "energy put in; %ld steps); momentum x %.3e -> %.3e N s\n",
           rtols[r], e0, e1, drift[r], scale, me.nsteps, p0[0], p1[0]);
    BB_CHECK_MSG(drift[r] <= 1e3 * rtols[r], "rtol %g: drift %.3g", rtols[r], drift[r]);
    BB_CHECK_MSG(fabs(p1[0] - p0[0]) <= 1e3 * rtols[r] * (1.0 + fabs(p0[0])),
                 "rtol %g: horizontal momentum %.10g -> %.10g", rtols[r], p0[0], p1[0]);
    BB_CHECK(me.peak_grf > 0.0); /* it landed */
  }
  BB_CHECK_MSG(drift[2] < drift[1] && drift[1] < drift[0], "drift %.3g, %.3g, %.3g",
               drift[0], drift[1], drift[2]);
}

/* Both legs in the air, no gravity: the links' momentum and angular momentum are conserved
 * (every joint and tendon torque acts between two links; the rotors' own angular momentum is
 * outside the reduced model) while everything moves. */
static void test_free_flight_momentum(void) {
  bb_sim_model m = passive_model(BB_TRUNK_PLANAR);
  double x0[BB_SIM_MAXSTATE], x1[BB_SIM_MAXSTATE], p0[3], p1[3];
  char msg[512];
  int k;
  m.gravity = 0.0;
  m.ground_enabled = 0;
  m.rtol = 1e-10;
  m.atol = 1e-12;
  tst_sim_setup_ok(&m);
  BB_CHECK(bb_sim_initial_state(&m, x0, msg, sizeof msg) == BB_OK);
  tst_sim_perturb(&m, x0);
  momentum(&m, x0, p0);
  BB_CHECK_MSG(bb_sim_run(&m, x0, 1.0, NULL, NULL, x1, NULL, NULL, msg, sizeof msg) == BB_OK,
               "%s", msg);
  momentum(&m, x1, p1);
  for (k = 0; k < 3; k++)
    BB_CHECK_MSG(fabs(p1[k] - p0[k]) <= 1e-7 * (1.0 + fabs(p0[k])),
                 "component %d: %.12g -> %.12g", k, p0[k], p1[k]);
  /* The motion was not trivial: the trunk turned and the legs moved. */
  BB_CHECK(fabs(x1[BBS_TRUNK_PITCH] - x0[BBS_TRUNK_PITCH]) > 0.01);
  BB_CHECK(fabs(x1[bbs_q(&m, 0, BB_KNEE)] - x0[bbs_q(&m, 0, BB_KNEE)]) > 1e-2);
  printf("  free flight 1 s: momentum (%.9f, %.9f) N s -> (%.9f, %.9f), angular %.9f -> "
         "%.9f N m s; pitch %.3f -> %.3f rad\n",
         p0[0], p0[1], p1[0], p1[1], p0[2], p1[2], x0[BBS_TRUNK_PITCH], x1[BBS_TRUNK_PITCH]);
}

/* Outputs of a run at `rate` (caller frees). */
static double *run_out(const bb_sim_model *m, const double *x0, double duration, double rate,
                       size_t *rows, bb_sim_metrics *me, double *x_end) {
  const size_t cap = (size_t)(duration * rate) + 2;
  double *buf = calloc(cap * (size_t)bb_sim_nchannel(), sizeof(double));
  bb_sim_output out;
  char msg[512];
  out.rate = rate;
  out.buffer = buf;
  out.capacity = cap;
  out.nwritten = rows;
  *rows = 0;
  BB_CHECK_MSG(bb_sim_run(m, x0, duration, &out, me, x_end, NULL, NULL, msg, sizeof msg) ==
                   BB_OK, "%s", msg);
  return buf;
}

/* The centre of mass's x of the links. */
static double com_x(const bb_sim_model *m, const double *x) {
  double sum = 0.0, mass = 0.0, p[2];
  int b;
  for (b = 0; b < BBS_NBODY; b++) {
    const double mb = b == 0 ? m->trunk_mass : m->seg_mass[(b - 1) / 3][(b - 1) % 3];
    com_position(m, x, b, p);
    sum += mb * p[0];
    mass += mb;
  }
  return sum / mass;
}

/* On the boom, run 3's hops: the pitch channel is 0.0 throughout, bit for bit (there is no
 * pitch coordinate), and x obeys the momentum balance. */
static void test_boom(void) {
  const int ch_pitch = bb_sim_channel_find("pitch"), ch_x = bb_sim_channel_find("x");
  const int ch_t = bb_sim_channel_find("t");
  int fric;
  BB_CHECK(ch_pitch >= 0 && ch_x >= 0 && bb_sim_channel_find("pitchdot") == ch_pitch + 1 &&
           bb_sim_channel_find("xdot") == ch_x + 1);
  for (fric = 0; fric < 2; fric++) {
    bb_sim_model m = model(3, BB_TRUNK_BOOM);
    bb_sim_metrics me;
    double x0[BB_SIM_MAXSTATE], x1[BB_SIM_MAXSTATE], *buf, p0[3], p1[3], impulse = 0.0,
           total = 0.0, xmin = 1e9, xmax = -1e9;
    const int nc = bb_sim_nchannel();
    char msg[512];
    size_t rows, r;
    int k, c;
    /* Legs that push backwards and forwards: the alternate gait. */
    m.phase[1] = 0.5;
    if (!fric) m.ground_friction = 0.0;
    tst_sim_setup_ok(&m);
    BB_CHECK(m.nq == 8 && bb_sim_initial_state(&m, x0, msg, sizeof msg) == BB_OK);
    buf = run_out(&m, x0, 2.0, 20000.0, &rows, &me, x1);
    BB_CHECK(rows > 1000 && me.nflights > 0);
    for (r = 0; r < rows; r++) {
      const double *row = buf + r * (size_t)nc;
      double fx = 0.0;
      BB_CHECK(row[ch_pitch] == 0.0 && row[ch_pitch + 1] == 0.0);
      for (k = 0; k < BB_NLEG; k++)
        for (c = 0; c < 2; c++) {
          char name[32];
          snprintf(name, sizeof name, "grf_x[%d][%s]", k, c ? "toe" : "heel");
          fx += row[bb_sim_channel_find(name)];
        }
      if (r > 0) {
        const double dt = row[ch_t] - row[ch_t - nc];
        const double *prev = row - nc;
        double fprev = 0.0;
        for (k = 0; k < BB_NLEG; k++)
          for (c = 0; c < 2; c++) {
            char name[32];
            snprintf(name, sizeof name, "grf_x[%d][%s]", k, c ? "toe" : "heel");
            fprev += prev[bb_sim_channel_find(name)];
          }
        impulse += 0.5 * dt * (fx + fprev);
        total += 0.5 * dt * (fabs(fx) + fabs(fprev));
      }
      xmin = fmin(xmin, row[ch_x]);
      xmax = fmax(xmax, row[ch_x]);
    }
    momentum(&m, x0, p0);
    momentum(&m, x1, p1);
    if (!fric) {
      /* No horizontal force: the centre of mass stays where it was while the hip moves. */
      const double c0 = com_x(&m, x0), c1 = com_x(&m, x1);
      printf("  boom, no friction, 2 s: hip x in [%.4f, %.4f] m, centre of mass x %.3e -> "
             "%.3e m, pitch 0 in all %zu samples\n", xmin, xmax, c0, c1, rows);
      /* (to the integrator's tolerance: the momentum is not a linear invariant of the state) */
      BB_CHECK(impulse == 0.0 && p0[0] == 0.0);
      BB_CHECK_MSG(fabs(c1 - c0) <= 1e-3 * (xmax - xmin) && fabs(p1[0]) <= 1e-3,
                   "centre of mass x %.9g -> %.9g, momentum %.3g", c0, c1, p1[0]);
      BB_CHECK(xmax - xmin > 1e-2);
    } else {
      printf("  boom, friction, 2 s: momentum x %.6f N s, ground impulse %.6f N s (of %.3f "
             "N s in all), hip x in [%.4f, %.4f] m\n", p1[0] - p0[0], impulse, total, xmin,
             xmax);
      BB_CHECK_MSG(fabs(p1[0] - p0[0] - impulse) <= 1e-2 * total, "%.6g vs %.6g",
                   p1[0] - p0[0], impulse);
      BB_CHECK(total > 1.0);
    }
    free(buf);
  }
}

/* Hold every motor at the stretched posture's set-points, at rest. */
static void hold_stretched(const bb_sim_model *m, bb_sim_data *d) {
  bb_sim_ctrl *c = bb_sim_data_ctrl(d);
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      c->mode[l][j] = BB_CTRL_SETPOINT;
      c->theta[l][j] = m->theta_stretched[l][j];
      c->thetadot[l][j] = 0.0;
    }
}

/* Run d for `duration` in 5 ms steps: the first times |pitch| passes 1, 2 and 10 degrees
 * (-1: never) and the largest |pitch| [rad]. */
static void watch_pitch(const bb_sim_model *m, bb_sim_data *d, double duration,
                        double t_pass[3], double *worst) {
  static const double limits[3] = {1.0 * DEG, 2.0 * DEG, 10.0 * DEG};
  double t = bb_sim_data_time(d);
  int k, rc = BB_OK;
  *worst = 0.0;
  for (k = 0; k < 3; k++) t_pass[k] = -1.0;
  while (t < duration - 1e-9 && rc == BB_OK) {
    double p;
    rc = bb_sim_step(m, d, 0.005);
    BB_CHECK_MSG(rc == BB_OK, "%s", bb_sim_data_error(d));
    t = bb_sim_data_time(d);
    p = fabs(bb_sim_data_state(d)[BBS_TRUNK_PITCH]);
    *worst = fmax(*worst, p);
    for (k = 0; k < 3; k++)
      if (t_pass[k] < 0.0 && p > limits[k]) t_pass[k] = t;
  }
}

/* BioBiped1 with run 3's legs on a planar root, standing in the stretched posture with the
 * motors held at its set-points: it does not keep its pitch within 1 degree for 5 s, and this
 * test records why. The stretched posture stands on the toes (the guide's postures put the
 * toe under the hip and the heel 15 cm above the ground), so the robot rests on two points in
 * line, an inverted pendulum, with a trunk (its centre of mass 0.2 m above the hip) held by
 * the hip b-SEAs, whose motors hold angles relative to the thigh: nothing senses or corrects
 * the pitch. (a) From the initial state the stance settles as on the guide (the knee sinks
 * from -10 to -23 deg, the robot bounces off its toes once), and the trunk's reaction passes
 * 1 degree within 0.1 s; it falls. (b) From the stance settled on the guide for 3 s, moved to
 * the planar root at rest, it still falls: the guide carried a horizontal force at the toes
 * (7 N each) and a moment, which nothing carries now. Its fall from 2 to 10 degrees grows at
 * the rate of a rigid inverted pendulum on the toes, sqrt(m g L / I_toe), within a factor of
 * 2: the tipping is that of the whole robot over its toes. */
static void test_planar_standing(void) {
  bb_sim_model guide = model(3, BB_TRUNK_VERTICAL), m = model(3, BB_TRUNK_PLANAR);
  bb_sim_data *d, *dg;
  double t_pass[3], worst, x0[BB_SIM_MAXSTATE], tau, tau_rigid;
  char msg[512];
  int i;
  tst_sim_setup_ok(&guide);
  tst_sim_setup_ok(&m);
  /* (a) From the initial state. */
  d = bb_sim_data_create(&m, msg, sizeof msg);
  BB_CHECK_MSG(d != NULL, "%s", msg);
  hold_stretched(&m, d);
  BB_CHECK(bb_sim_forward(&m, d) == BB_OK);
  BB_CHECK(bb_sim_data_state(d)[BBS_TRUNK_PITCH] == 0.0 &&
           bb_sim_data_state(d)[BBS_TRUNK_X] == 0.0 &&
           bb_sim_data_state(d)[m.nq + BBS_TRUNK_PITCH] == 0.0);
  watch_pitch(&m, d, 5.0, t_pass, &worst);
  printf("  (a) standing from the initial state: |pitch| beyond 1 deg at %.3f s, 10 deg at %.3f "
         "s, largest %.1f deg in 5 s\n", t_pass[0], t_pass[2], worst / DEG);
  BB_CHECK(t_pass[0] > 0.0 && t_pass[0] < 0.1 && worst > 45.0 * DEG);
  /* (b) From the stance settled on the guide. */
  dg = bb_sim_data_create(&guide, msg, sizeof msg);
  BB_CHECK_MSG(dg != NULL, "%s", msg);
  hold_stretched(&guide, dg);
  BB_CHECK(bb_sim_step(&guide, dg, 3.0) == BB_OK);
  {
    const double *xg = bb_sim_data_state(dg);
    BB_CHECK(fabs(xg[guide.nq]) < 1e-3); /* at rest: the hip's speed */
    memset(x0, 0, sizeof x0);
    x0[BBS_TRUNK_Z] = xg[0];
    for (i = 0; i < 6; i++) {
      x0[3 + i] = xg[1 + i];
      x0[m.nq + 3 + i] = xg[guide.nq + 1 + i];
    }
    for (i = 0; i < BB_NMOTOR * 2 + 4; i++) x0[2 * m.nq + i] = xg[2 * guide.nq + i];
  }
  BB_CHECK(bb_sim_reset(&m, d, x0) == BB_OK);
  watch_pitch(&m, d, 5.0, t_pass, &worst);
  /* The rigid inverted pendulum on the toes at the settled stance. */
  {
    bbs_tree t;
    double toe[2], com[2] = {0, 0}, mass = 0.0, I = 0.0, L;
    int b;
    bbs_tree_kinematics(&m, x0, BB_NLEG, &t);
    bbs_point_state(&t, 3, m.toe[0], toe, NULL);
    for (b = 0; b < BBS_NBODY; b++) {
      double p[2], r2;
      com_position(&m, x0, b, p);
      r2 = (p[0] - toe[0]) * (p[0] - toe[0]) + (p[1] - toe[1]) * (p[1] - toe[1]);
      com[0] += t.I[b].m * p[0];
      com[1] += t.I[b].m * p[1];
      mass += t.I[b].m;
      I += t.I[b].m * r2 + com_inertia(&m, b);
    }
    L = hypot(com[0] / mass - toe[0], com[1] / mass - toe[1]);
    tau_rigid = sqrt(I / (mass * m.gravity * L));
    tau = (t_pass[2] - t_pass[1]) / log(5.0);
    printf("  (b) from the stance settled on the guide: |pitch| beyond 1 deg at %.3f s, 2 deg at "
           "%.3f s, 10 deg at %.3f s, largest %.1f deg; growth time (2 to 10 deg) %.3f s, a rigid "
           "pendulum on the toes %.3f s (centre of mass %.3f m above them)\n",
           t_pass[0], t_pass[1], t_pass[2], worst / DEG, tau, tau_rigid, L);
  }
  BB_CHECK(t_pass[0] > 0.0 && t_pass[0] < 0.5 && t_pass[2] > t_pass[1] && t_pass[1] > 0.0);
  BB_CHECK_MSG(tau > 0.5 * tau_rigid && tau < 2.0 * tau_rigid, "tau %.3f, rigid %.3f", tau,
               tau_rigid);
  bb_sim_data_free(dg);
  bb_sim_data_free(d);
}

int main(void) {
  BB_RUN(test_tree_is_lagrangian);
  BB_RUN(test_planar_drop_conserves_energy);
  BB_RUN(test_free_flight_momentum);
  BB_RUN(test_boom);
  BB_RUN(test_planar_standing);
  return tst_summary("test_sim_planar");
}
