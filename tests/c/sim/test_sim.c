/*
 * Tests of the simulator (csrc/bb_sim_*.c), by identities rather than stored numbers:
 *  - a passive, frictionless, contact-free, undamped model conserves its mechanical energy;
 *  - the integrators converge at their order; halving the tolerance or the step changes every
 *    Table V figure by less than 0.5 %; the integrators agree with each other;
 *  - a robot standing still on the ground carries its weight: total GRF = m g;
 *  - mirror-symmetric legs stay symmetric in synchronous hopping;
 *  - divergence, step limits and interruption stop a run with a code and a message.
 */
#include <stdlib.h>
#include <string.h>

#include "sim/bb_sim_internal.h"
#include "bb_test.h"
#include "bb_sim_test.h"

#define DEG (3.14159265358979323846 / 180.0)

static void test_fields_and_channels(void) {
  int i, j, n = bb_sim_nfield(), nc = bb_sim_nchannel();
  char a[64], b[64];
  BB_CHECK(n > 40);
  for (i = 0; i < n; i++) {
    const bb_sim_field *f = bb_sim_field_at(i);
    BB_CHECK(f != NULL && bb_sim_field_find(f->name) == f && strlen(f->doc) > 10);
  }
  BB_CHECK(bb_sim_field_at(n) == NULL && bb_sim_field_find("nope") == NULL);
  BB_CHECK(nc > 100);
  for (i = 0; i < nc; i++) {
    const char *unit = NULL;
    BB_CHECK(bb_sim_channel(i, a, sizeof a, &unit) == BB_OK && unit != NULL);
    for (j = i + 1; j < nc; j++) {
      bb_sim_channel(j, b, sizeof b, NULL);
      BB_CHECK_MSG(strcmp(a, b) != 0, "duplicate channel %s", a);
    }
  }
  BB_CHECK(bb_sim_channel(nc, a, sizeof a, NULL) == BB_ERR_RANGE);
}

/* Every double field of the model has a range: 1e300 in any element of any field is refused
 * with a message naming it, and so are the magnitudes the fuzzer found to overflow a run
 * (fuzzing/README.md, F5: a motor resistance of 1e-200 Ohm, a torque constant of 1e217). */
static void test_field_ranges(void) {
  int i, nd = 0;
  char msg[512];
  for (i = 0; i < bb_sim_nfield(); i++) {
    const bb_sim_field *f = bb_sim_field_at(i);
    bb_sim_model m = tst_sim_model(3);
    double *v;
    if (f->kind != 'd') continue;
    v = (double *)((char *)&m + f->offset);
    v[f->rows * f->cols - 1] = 1e300;
    nd++;
    BB_CHECK_MSG(bb_sim_setup(&m, msg, sizeof msg) != BB_OK && strstr(msg, f->name) == msg,
                 "%s = 1e300 accepted or misnamed: '%s'", f->name, msg);
  }
  BB_CHECK(nd > 40);
  {
    bb_sim_model m = tst_sim_model(3);
    m.motor_resistance[0][2] = 1e-200;
    BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE);
    BB_CHECK_MSG(strstr(msg, "motor_resistance[0][2]: must be >= ") == msg, "'%s'", msg);
    m = tst_sim_model(3);
    m.gravity = 4.9e-324; /* the body weight, a divisor of the ground-force metrics */
    BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE);
    BB_CHECK_MSG(strstr(msg, "gravity: must be 0 or >= ") == msg, "'%s'", msg);
    m = tst_sim_model(3);
    m.motor_kt[1][0] = 1e217;
    BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE);
    BB_CHECK_MSG(strstr(msg, "motor_kt[1][0]: must be <= ") == msg, "'%s'", msg);
  }
}

/* The per-state absolute tolerances: atol for positions, motor angles and deflections,
 * atol_rate atol for the speeds; and a looser speed tolerance lets run 4 take fewer steps. */
static void test_tolerances(void) {
  bb_sim_model m = tst_sim_model(4);
  double atol[BB_SIM_MAXSTATE];
  bb_sim_metrics a, b;
  char msg[512];
  int i, speeds = 0;
  m.atol = 2e-7;
  m.atol_rate = 37.0;
  tst_sim_setup_ok(&m);
  bbs_tolerances(&m, atol);
  for (i = 0; i < m.nstate; i++) {
    char name[64];
    const int speed = bbs_is_speed(&m, i);
    BB_CHECK(bb_sim_state_name(&m, i, name, sizeof name) == BB_OK);
    /* The speeds are the link and motor speeds: qdot... and thetadot... */
    BB_CHECK_MSG(speed == (strstr(name, "dot") != NULL), "%s", name);
    BB_CHECK_MSG(atol[i] == (speed ? 37.0 * 2e-7 : 2e-7), "%s: %g", name, atol[i]);
    speeds += speed;
  }
  BB_CHECK(speeds == m.nq + 6);
  m = tst_sim_model(4);
  tst_sim_setup_ok(&m);
  BB_CHECK(bb_sim_run(&m, NULL, 2.0, NULL, &a, NULL, NULL, NULL, msg, sizeof msg) == BB_OK);
  m.atol_rate = 1000.0;
  tst_sim_setup_ok(&m);
  BB_CHECK(bb_sim_run(&m, NULL, 2.0, NULL, &b, NULL, NULL, NULL, msg, sizeof msg) == BB_OK);
  printf("  run 4, 2 s: %ld steps at atol_rate 10 /s, %ld at 1000 /s\n", a.nsteps, b.nsteps);
  BB_CHECK(5 * b.nsteps < 4 * a.nsteps);
}

static void test_validation(void) {
  bb_sim_model m = tst_sim_model(3);
  char msg[512];
  m.motor_kt[1][2] = -1.0;
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK_MSG(strncmp(msg, "motor_kt[1][2]: must be > 0", 27) == 0, "got '%s'", msg);
  m = tst_sim_model(3);
  m.ground_friction = NAN;
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_NONFINITE);
  BB_CHECK(strstr(msg, "ground_friction") != NULL);
  m = tst_sim_model(3);
  m.motor_efficiency[0][0] = 1.5;
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE && strstr(msg, "(0, 1]"));
  m = tst_sim_model(4);
  m.shank_length[0] = 0.3; /* no longer matches the GAS offset */
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(strstr(msg, "legs[0].gas.offset") != NULL);
  m = tst_sim_model(3);
  m.legs[1].vas.k = -3.0;
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_NEGATIVE);
  BB_CHECK_MSG(strncmp(msg, "legs[1].vas.k", 13) == 0, "got '%s'", msg);
  m = tst_sim_model(3);
  m.integrator = 7;
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE);
  m = tst_sim_model(1);
  m.trunk_height = 0.0;
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK(bb_sim_default(&m, 5, NULL, msg, sizeof msg) == BB_ERR_RANGE);
  /* A run needs a set-up model. */
  m = tst_sim_model(3);
  BB_CHECK(bb_sim_run(&m, NULL, 1.0, NULL, NULL, NULL, NULL, NULL, msg, sizeof msg) ==
           BB_ERR_INVALID);
  tst_sim_setup_ok(&m);
  BB_CHECK(bb_sim_run(&m, NULL, -1.0, NULL, NULL, NULL, NULL, NULL, msg, sizeof msg) ==
           BB_ERR_RANGE);
}

/* The set-points under both rules (bbtSetpoint). "balance": each posture in tendon
 * equilibrium, zero torque on every joint, unless flagged as clamped (then the u-SEA tendon
 * is just unloaded). "own" (the default): each motor's own structure alone is at rest at the
 * posture (zero torque of that structure on its joint), so runs 1-4 get the same set-points. */
static void test_setpoints(void) {
  int e, l, j, p, rule;
  double first[2][BB_NJOINT];
  for (rule = BB_SETPOINT_BALANCE; rule <= BB_SETPOINT_OWN; rule++)
    for (e = 0; e <= 4; e++) {
      bb_sim_model m = tst_sim_model(e);
      m.setpoint_rule = rule;
      tst_sim_setup_ok(&m);
      for (l = 0; l < BB_NLEG; l++)
        for (p = 0; p < 2; p++) {
          const double *q = p ? m.posture_bent[l] : m.posture_stretched[l];
          const double *th = p ? m.theta_bent[l] : m.theta_stretched[l];
          const int *cl = p ? m.clamped_bent[l] : m.clamped_stretched[l];
          bb_leg_out o;
          for (j = 0; j < BB_NJOINT; j++) {
            bb_leg one = m.legs[l];
            if (rule == BB_SETPOINT_OWN) one.enabled = BB_MASK(bb_motor_structure(j));
            bb_leg_eval(&one, q, th, NULL, NULL, &o);
            if (cl[j])
              BB_CHECK(o.tau_struct_motor[j == 1 ? BB_VAS : BB_SOL] == 0.0);
            else
              BB_CHECK_MSG(fabs(o.tau_joint[j]) < 1e-9,
                           "rule %d exp %d leg %d posture %d joint %d: %g", rule, e, l, p, j,
                           o.tau_joint[j]);
          }
          /* The default postures keep the u-SEA motors wound: theta > 0. */
          BB_CHECK(th[BB_KNEE] > 0.0 && th[BB_ANKLE] >= 0.0);
          /* "own": the same set-points in the paper's runs 1-4. */
          if (rule == BB_SETPOINT_OWN && l == 0 && e >= 1) {
            for (j = 0; j < BB_NJOINT; j++) {
              if (e == 1)
                first[p][j] = th[j];
              else
                BB_CHECK_MSG(th[j] == first[p][j], "exp %d posture %d joint %d: %.17g vs "
                             "%.17g in run 1", e, p, j, th[j], first[p][j]);
            }
          }
        }
    }
}

/* setpoint_rule "stance": at each posture every motor's own structure holds the joint against
 * the stance load, by virtual work: its joint torque plus F dy/dq_j is zero, with F the load
 * (stance_load body weights, up) and y the height of the leg's lowest contact point, its
 * derivative by central differences of bb_sim_foot_points. */
static void test_stance_setpoints(void) {
  const double loads[3] = {0.0, 0.5, 1.0};
  int e, l, j, p, i, checked = 0, loaded = 0;
  double worst = 0.0;
  for (i = 0; i < 3; i++)
    for (e = 3; e <= 5; e++) {
      bb_sim_model m = tst_sim_model(e == 5 ? 3 : e);
      double weight = m.trunk_mass;
      m.setpoint_rule = BB_SETPOINT_STANCE;
      m.stance_load = loads[i];
      if (e == 5) /* the hips flexed: the toe ahead of the hip axis, so the hip is loaded too */
        for (l = 0; l < BB_NLEG; l++) {
          m.posture_stretched[l][BB_HIP] += 0.3;
          m.posture_bent[l][BB_HIP] += 0.3;
        }
      tst_sim_setup_ok(&m);
      for (l = 0; l < BB_NLEG; l++)
        for (j = 0; j < BB_NSEG; j++) weight += m.seg_mass[l][j];
      for (l = 0; l < BB_NLEG; l++)
        for (p = 0; p < 2; p++) {
          const double *q = p ? m.posture_bent[l] : m.posture_stretched[l];
          const double *th = p ? m.theta_bent[l] : m.theta_stretched[l];
          const int *cl = p ? m.clamped_bent[l] : m.clamped_stretched[l];
          double x[2], y[2];
          int low;
          BB_CHECK(bb_sim_foot_points(&m, l, q, x, y) == BB_OK);
          low = y[1] <= y[0] ? 1 : 0; /* toe or heel */
          for (j = 0; j < BB_NJOINT; j++) {
            const double h = 1e-6, F = m.stance_load * weight * m.gravity;
            double qp[BB_NJOINT], qm[BB_NJOINT], yp[2], ym[2], dy, balance;
            bb_leg one = m.legs[l];
            bb_leg_out o;
            if (cl[j]) continue;
            memcpy(qp, q, sizeof qp);
            memcpy(qm, q, sizeof qm);
            qp[j] += h;
            qm[j] -= h;
            bb_sim_foot_points(&m, l, qp, x, yp);
            bb_sim_foot_points(&m, l, qm, x, ym);
            dy = (yp[low] - ym[low]) / (2 * h);
            one.enabled = BB_MASK(bb_motor_structure(j));
            bb_leg_eval(&one, q, th, NULL, NULL, &o);
            balance = o.tau_joint[j] + F * dy;
            BB_CHECK_MSG(fabs(balance) <= 1e-6 * (1.0 + fabs(F * dy)),
                         "load %g exp %d leg %d posture %d joint %d: own torque %.10g, load's "
                         "%.10g", loads[i], e, l, p, j, o.tau_joint[j], F * dy);
            worst = fmax(worst, fabs(balance) / (1.0 + fabs(F * dy)));
            checked++;
            loaded += fabs(F * dy) > 1.0; /* N m */
          }
        }
    }
  printf("  stance set-points: %d joints (%d of them loaded by more than 1 N m) hold the load "
         "by virtual work to %.1e\n", checked, loaded, worst);
  BB_CHECK(checked >= 60 && loaded >= 20);
}

/* The default postures fit the vertical guide: the toe, the foot's lowest point, is
 * straight under the hip axis in both, and bb_sim_guide_ankle solves the constraint for other
 * knee angles too; a knee that puts the ankle out of the toe's reach is refused. */
static void test_guide_postures(void) {
  bb_sim_model m = tst_sim_model(3);
  double x[2], y[2], q[BB_NJOINT], ankle;
  char msg[256];
  int l, p, k;
  for (l = 0; l < BB_NLEG; l++)
    for (p = 0; p < 2; p++) {
      const double *qp = p ? m.posture_bent[l] : m.posture_stretched[l];
      BB_CHECK(bb_sim_foot_points(&m, l, qp, x, y) == BB_OK);
      BB_CHECK_MSG(fabs(x[1]) < 1e-12, "leg %d posture %d: toe %g m from the hip", l, p, x[1]);
      BB_CHECK_MSG(y[0] > y[1], "leg %d posture %d: the heel is not above the toe", l, p);
    }
  /* The feasible family (docs/parameters.md): knee -27..-4 deg at the stretched hip 3 deg,
   * -58..-38 deg at the bent hip 20 deg. */
  for (k = 0; k <= 20; k++) {
    q[0] = k <= 10 ? 3.0 * DEG : 20.0 * DEG;
    q[1] = (k <= 10 ? -5.0 - 2.0 * k : -38.0 - 1.9 * (k - 11)) * DEG;
    BB_CHECK(bb_sim_guide_ankle(&m, 0, q[0], q[1], &ankle, msg, sizeof msg) == BB_OK);
    q[2] = ankle;
    bb_sim_foot_points(&m, 0, q, x, y);
    BB_CHECK_MSG(fabs(x[1]) < 1e-12 && y[0] > y[1], "knee %g deg: toe x %g", q[1] / DEG, x[1]);
  }
  BB_CHECK(bb_sim_guide_ankle(&m, 0, 60.0 * DEG, -5.0 * DEG, &ankle, msg, sizeof msg) ==
           BB_ERR_NOSOLUTION);
  BB_CHECK(strstr(msg, "under the hip") != NULL);
  BB_CHECK(bb_sim_guide_ankle(&m, 2, 0.0, 0.0, &ankle, msg, sizeof msg) == BB_ERR_RANGE);
}

/* A u-SEA without a pulley (r_m = 0) produces no torque at any motor angle: the set-up fails
 * and names the leg and the structure, instead of falling back to the "just taut" angle
 * -elongation / r_m (not finite). A u-SEA without stiffness still falls back (to a finite
 * angle), as before. */
static void test_setpoint_without_pulley(void) {
  static const int js[2] = {BB_KNEE, BB_ANKLE};
  static const char *const names[2] = {"vas", "sol"};
  bb_sim_model m;
  double x[BB_SIM_MAXSTATE];
  char msg[512], where[64];
  int i, l, j, rc;
  for (i = 0; i < 2; i++) {
    m = tst_sim_model(4);
    for (l = 0; l < BB_NLEG; l++) {
      if (js[i] == BB_KNEE)
        m.legs[l].vas.r_m = 0.0;
      else
        m.legs[l].sol.r_m = 0.0;
    }
    rc = bb_sim_setup(&m, msg, sizeof msg);
    BB_CHECK_MSG(rc == BB_ERR_INVALID, "%s.r_m = 0: rc %d", names[i], rc);
    snprintf(where, sizeof where, "posture_stretched[0][%d]", js[i]);
    BB_CHECK_MSG(strncmp(msg, where, strlen(where)) == 0, "got '%s'", msg);
    snprintf(where, sizeof where, ": %s: ", names[i]);
    BB_CHECK_MSG(strstr(msg, where) != NULL && strstr(msg, "produces no torque") != NULL,
                 "got '%s'", msg);
    BB_CHECK(!m.ready && bb_sim_nstate(&m) == 0);
    BB_CHECK(bb_sim_initial_state(&m, x, msg, sizeof msg) == BB_ERR_INVALID);
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++)
        BB_CHECK(isfinite(m.theta_stretched[l][j]) && isfinite(m.theta_bent[l][j]));
  }
  m = tst_sim_model(4);
  for (l = 0; l < BB_NLEG; l++) m.legs[l].vas.k = 0.0;
  tst_sim_setup_ok(&m);
  BB_CHECK(m.clamped_stretched[0][BB_KNEE] && m.clamped_bent[1][BB_KNEE]);
  BB_CHECK(bb_sim_initial_state(&m, x, msg, sizeof msg) == BB_OK);
  for (i = 0; i < m.nstate; i++) BB_CHECK_MSG(isfinite(x[i]), "x[%d] = %g", i, x[i]);
}

/* A passive, frictionless, contact-free, undamped model with every spring attached. */
static bb_sim_model passive_model(void) {
  bb_sim_model m = tst_sim_model(0);
  int l, j;
  m.trunk_mode = BB_TRUNK_FIXED;
  m.trunk_height = 0.8;
  m.ground_enabled = 0;
  for (l = 0; l < BB_NLEG; l++) {
    m.legs[l].glil.d = 0.0;
    for (j = 0; j < BB_NJOINT; j++) {
      m.kp[l][j] = m.kd[l][j] = 0.0;    /* no voltage */
      m.motor_kv[l][j] = 0.0;           /* and no back-EMF: the winding carries no current */
      m.motor_damping[l][j] = m.motor_coulomb[l][j] = 0.0;
      m.joint_damping[l][j] = m.joint_coulomb[l][j] = 0.0;
      m.motor_efficiency[l][j] = 1.0;
    }
  }
  m.gear_model = BB_GEAR_PAPER;
  return m;
}

static void test_energy_conservation(void) {
  int integ;
  for (integ = 0; integ < 2; integ++) {
    bb_sim_model m = passive_model();
    double x0[BB_SIM_MAXSTATE], x1[BB_SIM_MAXSTATE], e0, e1;
    char msg[512];
    int rc;
    m.integrator = integ == 0 ? BB_INT_DP5 : BB_INT_ROSW;
    m.rtol = 1e-10;
    m.atol = 1e-12;
    tst_sim_setup_ok(&m);
    BB_CHECK(bb_sim_initial_state(&m, x0, msg, sizeof msg) == BB_OK);
    tst_sim_perturb(&m, x0); /* away from equilibrium, every spring and rotor moving */
    e0 = bb_sim_mechanical_energy(&m, x0);
    rc = bb_sim_run(&m, x0, 2.0, NULL, NULL, x1, NULL, NULL, msg, sizeof msg);
    BB_CHECK_MSG(rc == BB_OK, "%s", msg);
    e1 = bb_sim_mechanical_energy(&m, x1);
    BB_CHECK_MSG(fabs(e1 - e0) <= 1e-6 * fabs(e0), "%s: E %.12g -> %.12g (%.3g relative)",
                 integ ? "ROSW" : "DP5", e0, e1, fabs(e1 - e0) / fabs(e0));
    printf("  %s: energy %.9f J -> %.9f J over 2 s (relative drift %.2e)\n",
           integ ? "ROS34PW2" : "DP5", e0, e1, fabs(e1 - e0) / fabs(e0));
    /* It is not a trivial motion: the joints moved. */
    BB_CHECK(fabs(x1[bbs_q(&m, 0, 1)] - x0[bbs_q(&m, 0, 1)]) > 1e-3);
  }
}

/* The winding w(theta) that stands for eq. (4)'s |theta|: |theta| outside the band, and C2
 * (value, slope and curvature continuous) at its edges; its derivatives match central
 * differences inside. */
static void test_winding_function(void) {
  const double b = 0.005, hs[2] = {1e-9, 1e-6};
  double d1, d2, e1, e2, v;
  int i, k;
  for (k = -1; k <= 1; k += 2) {
    const double edge = k * b;
    const double in = bbs_winding(edge * (1.0 - 1e-12), b, &d1, &d2);
    const double out = bbs_winding(edge * (1.0 + 1e-12), b, &e1, &e2);
    BB_CHECK_MSG(fabs(in - out) < 1e-13 && fabs(d1 - e1) < 1e-9 && fabs(d2 - e2) < 1e-6,
                 "edge %g: w %g/%g, w' %g/%g, w'' %g/%g", edge, in, out, d1, e1, d2, e2);
  }
  for (i = 0; i <= 40; i++) {
    const double th = -2.0 * b + 4.0 * b * i / 40.0;
    double a1, a2, c1, c2;
    v = bbs_winding(th, b, &d1, &d2);
    BB_CHECK(v >= fabs(th) - 1e-18 && v > 0.0);
    {
      const double wp = bbs_winding(th + hs[0], b, &a1, &a2), wm = bbs_winding(th - hs[0], b, &c1, &c2);
      BB_CHECK_MSG(fabs((wp - wm) / (2 * hs[0]) - d1) < 1e-6, "w' at %g", th);
    }
    {
      double p1, m1, q2;
      bbs_winding(th + hs[1], b, &p1, &q2);
      bbs_winding(th - hs[1], b, &m1, &q2);
      /* w''' jumps at the edges: allow the central difference its O(h w''') error there. */
      BB_CHECK_MSG(fabs((p1 - m1) / (2 * hs[1]) - d2) < 1e-3 * fabs(d2) + hs[1] * 3.0 / (b * b),
                   "w'' at %g", th);
    }
  }
  v = bbs_winding(-0.3, 0.0, &d1, &d2); /* band 0: |theta| itself */
  BB_CHECK(v == 0.3 && d1 == -1.0 && d2 == 0.0);
}

/* The generalized force of a u-SEA's tendon on its rotor is -dV/dtheta of the same potential
 * that bb_sim_mechanical_energy sums, inside the band, outside it and at theta = 0. */
static void test_winding_force_is_potential(void) {
  bb_sim_model m = passive_model();
  bbs_eval e;
  double x[BB_SIM_MAXSTATE], f[BB_SIM_MAXSTATE];
  const double ths[6] = {-0.3, -0.004, -1e-4, 0.0, 0.0021, 0.2};
  char msg[512];
  int l = 1, j, i;
  tst_sim_setup_ok(&m);
  BB_CHECK(bb_sim_initial_state(&m, x, msg, sizeof msg) == BB_OK);
  for (i = 0; i < m.nstate; i++)
    if (i >= m.nq && i < 2 * m.nq) x[i] = 0.0;
  /* Stretch the tendons: the knee flexed beyond VAS's rest angle, the ankle dorsiflexed beyond
   * SOL's, so that both are taut at theta = 0. */
  x[bbs_q(&m, l, BB_KNEE)] = -80.0 * DEG;
  x[bbs_q(&m, l, BB_ANKLE)] = 20.0 * DEG;
  for (j = BB_KNEE; j <= BB_ANKLE; j++)
    for (i = 0; i < 6; i++) {
      const int it = bbs_th(&m, l, j), s = j == BB_KNEE ? BB_VAS : BB_SOL;
      const double h = 1e-7;
      double ep, em, fd;
      x[it] = ths[i];
      bbs_evaluate(&m, NULL, 0.0, x, &e, f);
      BB_CHECK_MSG(e.leg[l].force_struct[s] > 0.0, "joint %d theta %g: slack", j, ths[i]);
      x[it] = ths[i] + h;
      ep = bb_sim_mechanical_energy(&m, x);
      x[it] = ths[i] - h;
      em = bb_sim_mechanical_energy(&m, x);
      x[it] = ths[i];
      fd = -(ep - em) / (2 * h);
      BB_CHECK_MSG(fabs(e.thdd[l][j] * m.motor_inertia[l][j] - fd) <= 1e-6 * (1.0 + fabs(fd)),
                   "joint %d theta %g: I thetadd = %.10g, -dE/dtheta = %.10g", j, ths[i],
                   e.thdd[l][j] * m.motor_inertia[l][j], fd);
    }
}

/* Energy is conserved by the passive model while the u-SEA motors swing through theta = 0
 * with their tendons taut, back and forth across the winding reversal. */
static void test_energy_conservation_through_the_reversal(void) {
  bb_sim_model m = passive_model();
  double x0[BB_SIM_MAXSTATE], x[BB_SIM_MAXSTATE], e0, e1;
  char msg[512];
  int l, i, rc, crossings = 0;
  double prev;
  m.rtol = 1e-10;
  m.atol = 1e-12;
  tst_sim_setup_ok(&m);
  BB_CHECK(bb_sim_initial_state(&m, x0, msg, sizeof msg) == BB_OK);
  for (l = 0; l < BB_NLEG; l++) {
    x0[bbs_q(&m, l, BB_KNEE)] = -80.0 * DEG;
    x0[bbs_th(&m, l, BB_KNEE)] = 0.001;
    x0[bbs_thd(&m, l, BB_KNEE)] = -0.5;
    x0[bbs_q(&m, l, BB_ANKLE)] = 20.0 * DEG;
    x0[bbs_th(&m, l, BB_ANKLE)] = -0.002;
    x0[bbs_thd(&m, l, BB_ANKLE)] = 0.3;
  }
  e0 = bb_sim_mechanical_energy(&m, x0);
  memcpy(x, x0, sizeof x);
  prev = x[bbs_th(&m, 0, BB_KNEE)];
  for (i = 0; i < 100; i++) {
    rc = bb_sim_run(&m, x, 0.01, NULL, NULL, x, NULL, NULL, msg, sizeof msg);
    BB_CHECK_MSG(rc == BB_OK, "%s", msg);
    if ((x[bbs_th(&m, 0, BB_KNEE)] > 0.0) != (prev > 0.0)) {
      bbs_eval e;
      bbs_evaluate(&m, NULL, 0.0, x, &e, NULL);
      if (e.leg[0].force_struct[BB_VAS] > 0.0) crossings++; /* taut through the reversal */
    }
    prev = x[bbs_th(&m, 0, BB_KNEE)];
  }
  e1 = bb_sim_mechanical_energy(&m, x);
  BB_CHECK_MSG(fabs(e1 - e0) <= 1e-6 * fabs(e0), "E %.12g -> %.12g", e0, e1);
  BB_CHECK_MSG(crossings >= 2, "the knee motor crossed theta = 0 with its tendon taut %d times", crossings);
  printf("  through the winding reversal: %d taut crossings, relative energy drift %.2e over 1 s\n",
         crossings, fabs(e1 - e0) / fabs(e0));
}

static int count_calls(void *ctx, double t, double t_end) {
  (void)t;
  (void)t_end;
  ++*(long *)ctx;
  return 0;
}

/* Issue 10, defect 1: a posture that pushes a u-SEA motor against theta = 0 from both sides
 * once made bb_sim_run spin for ever (a flip of the winding direction at the start of every
 * step, never counted). Every pass now counts toward max_steps, the progress callback runs at
 * least every 256 passes, and the run ends: with the default winding band it completes, with
 * the exact |theta| (band 0) it may stop at its step budget, but never spins. */
static void test_winding_reversal_never_spins(void) {
  int band;
  for (band = 0; band < 2; band++) {
    bb_sim_model m = tst_sim_model(3);
    bb_sim_metrics me;
    char msg[512];
    long calls = 0;
    int rc;
    m.posture_stretched[0][BB_KNEE] = -1.4;
    m.max_steps = 3000;
    if (band == 0) m.winding_band = 0.0;
    tst_sim_setup_ok(&m);
    rc = bb_sim_run(&m, NULL, 0.5, NULL, &me, NULL, count_calls, &calls, msg, sizeof msg);
    BB_CHECK(me.nsteps + me.nrejected <= m.max_steps);
    BB_CHECK_MSG(calls >= (me.nsteps + me.nrejected) / 256, "%ld progress calls, %ld passes",
                 calls, me.nsteps + me.nrejected);
    if (band == 1) {
      BB_CHECK_MSG(rc == BB_OK && me.t_end == 0.5, "band %g: %s", m.winding_band, msg);
    } else {
      BB_CHECK_MSG(rc == BB_OK || (rc == BB_ERR_STEPSIZE && strstr(msg, "max_steps")), "%s", msg);
    }
    printf("  knee at -80 deg, band %g rad: %s after %ld steps, %ld rejected, t = %g s\n",
           m.winding_band, bb_result_name(rc), me.nsteps, me.nrejected, me.t_end);
  }
}

/* Observed order of a fixed-step integrator on a smooth model: the passive model with only
 * the hip b-SEAs (tendons going slack would make the dynamics only piecewise smooth). */
static double observed_order(int integrator, double h) {
  bb_sim_model m = passive_model();
  m.legs[0].enabled = m.legs[1].enabled = BB_MASK(BB_GLIL);
  double x0[BB_SIM_MAXSTATE], xa[BB_SIM_MAXSTATE], xb[BB_SIM_MAXSTATE], xr[BB_SIM_MAXSTATE];
  double ea = 0, eb = 0;
  char msg[512];
  int i;
  m.integrator = integrator;
  tst_sim_setup_ok(&m);
  bb_sim_initial_state(&m, x0, msg, sizeof msg);
  for (i = 0; i < m.nq; i++) x0[m.nq + i] = 0.5 * sin(1.0 + i);
  m.h_fixed = h / 8;
  bb_sim_run(&m, x0, 0.2, NULL, NULL, xr, NULL, NULL, msg, sizeof msg);
  m.h_fixed = h;
  bb_sim_run(&m, x0, 0.2, NULL, NULL, xa, NULL, NULL, msg, sizeof msg);
  m.h_fixed = h / 2;
  bb_sim_run(&m, x0, 0.2, NULL, NULL, xb, NULL, NULL, msg, sizeof msg);
  for (i = 0; i < 2 * m.nq; i++) {
    ea = fmax(ea, fabs(xa[i] - xr[i]));
    eb = fmax(eb, fabs(xb[i] - xr[i]));
  }
  return log2(ea / eb);
}

static void test_integrator_order(void) {
  const double p_rosw = observed_order(BB_INT_ROSW_FIXED, 2e-3);
  const double p_rk4 = observed_order(BB_INT_RK4, 1e-3);
  printf("  observed order: ROS34PW2 %.2f (3), RK4 %.2f (4)\n", p_rosw, p_rk4);
  BB_CHECK(p_rosw > 2.6 && p_rosw < 3.6);
  BB_CHECK(p_rk4 > 3.6 && p_rk4 < 4.6);
}

static bb_sim_metrics run(bb_sim_model m, double duration) {
  bb_sim_metrics me;
  char msg[512];
  int rc;
  tst_sim_setup_ok(&m);
  rc = bb_sim_run(&m, NULL, duration, NULL, &me, NULL, NULL, NULL, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_OK, "%s", msg);
  return me;
}

static double rel(double a, double b) { return fabs(a - b) / fmax(fabs(b), 1e-9); }

/* The defaults are converged: halving the tolerance (adaptive) or the step (fixed) changes
 * each Table V figure by less than 0.5 %, and the two integrators agree. This holds for
 * eq. (2)'s gear (gear_model paper) in runs 1-4 and for the default four-quadrant gear in
 * runs 1-2. On the ground the four-quadrant gear's switch between load / mu and mu load at
 * zero power (smoothed over 0.1 W) makes the hop sensitive: at the former default rtol 1e-3
 * halving it moved a joint's energy by up to 3.6 % and run 4's clearance by 8 %; at the
 * default 1e-4, halving moves run 4's hip by 0.8 %; its fixed step must be 0.25 ms or less
 * (docs/simulator.md, "Numerics"), so there the bounds are 2 % (halving) and 3.5 % (adaptive
 * against fixed: run 4's hip energy differs by 2.97-3.00 %, and changes of the arithmetic at the
 * level of rounding move it by 0.03 %, measured 2026-12-16), and the duty factor 2 %. */
static void test_convergence(void) {
  int e, j, g;
  double worst_a = 0, worst_f = 0, worst_x = 0;
  for (g = 0; g < 2; g++)
  for (e = 1; e <= 4; e++) {
    bb_sim_model m = tst_sim_model(e), half;
    const int loose = g == BB_GEAR_PHYSICAL && e >= 3;
    const double tol = loose ? 0.02 : 0.005, tolx = loose ? 0.035 : 0.01;
    m.gear_model = g;
    bb_sim_metrics a, a2, f, f2;
    double fa[4], fa2[4], ff[4], ff2[4];
    a = run(m, 10.0);
    half = m;
    half.rtol = m.rtol / 2;
    a2 = run(half, 10.0);
    m.integrator = BB_INT_ROSW_FIXED;
    /* 1 ms moves run 4's energies by 1.6 % with the guide postures; with the four-quadrant
     * gear, 0.5 ms still lets run 4 settle into another hopping pattern (3.8 % off 0.25 ms,
     * which 0.125 ms confirms to 0.06 %). */
    m.h_fixed = loose ? 2.5e-4 : 5e-4;
    f = run(m, 10.0);
    half = m;
    half.h_fixed = m.h_fixed / 2;
    f2 = run(half, 10.0);
    for (j = 0; j < 3; j++) {
      fa[j] = a.energy_joint[j];
      fa2[j] = a2.energy_joint[j];
      ff[j] = f.energy_joint[j];
      ff2[j] = f2.energy_joint[j];
    }
    fa[3] = a.energy_leg;
    fa2[3] = a2.energy_leg;
    ff[3] = f.energy_leg;
    ff2[3] = f2.energy_leg;
    for (j = 0; j < 4; j++) {
      BB_CHECK_MSG(rel(fa[j], fa2[j]) < tol, "gear %d exp %d figure %d adaptive %g vs %g", g, e,
                   j, fa[j], fa2[j]);
      BB_CHECK_MSG(rel(ff[j], ff2[j]) < tol, "gear %d exp %d figure %d fixed %g vs %g", g, e, j,
                   ff[j], ff2[j]);
      BB_CHECK_MSG(rel(fa[j], ff2[j]) < tolx, "gear %d exp %d figure %d adaptive %g vs fixed %g",
                   g, e, j, fa[j], ff2[j]);
      if (!loose) {
        worst_a = fmax(worst_a, rel(fa[j], fa2[j]));
        worst_f = fmax(worst_f, rel(ff[j], ff2[j]));
        worst_x = fmax(worst_x, rel(fa[j], ff2[j]));
      } else {
        printf("  physical gear, run %d, figure %d: halving rtol %.2f %%, halving h %.2f %%, "
               "adaptive against fixed %.2f %%\n",
               e, j, 100 * rel(fa[j], fa2[j]), 100 * rel(ff[j], ff2[j]), 100 * rel(fa[j], ff2[j]));
      }
    }
    if (e >= 3) {
      BB_CHECK(rel(a.duty_factor[0], a2.duty_factor[0]) < (loose ? 0.02 : 0.005));
      if (!loose) BB_CHECK(rel(a.ground_clearance[0], a2.ground_clearance[0]) < 0.005);
    }
  }
  printf("  largest change of a Table V figure: halving rtol %.3f %%, halving h %.3f %%; "
         "adaptive vs fixed %.3f %%\n", 100 * worst_a, 100 * worst_f, 100 * worst_x);
}

/* Standing still (no motion asked for) on the ground, the feet carry the weight. */
static void test_standing(void) {
  bb_sim_model m = tst_sim_model(3);
  bb_sim_output out;
  double buf[4 * 400];
  double *row, grf, weight;
  size_t nw = 0, rows;
  double *all;
  char msg[512];
  int rc, l, s, ig = -1, i, nc = bb_sim_nchannel();
  (void)buf;
  m.period = 1e9; /* the desired motion stays at the stretched posture */
  tst_sim_setup_ok(&m);
  rows = 11;
  all = malloc(rows * (size_t)nc * sizeof(double));
  out.rate = 1.0;
  out.buffer = all;
  out.capacity = rows;
  out.nwritten = &nw;
  rc = bb_sim_run(&m, NULL, 10.0, &out, NULL, NULL, NULL, NULL, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_OK, "%s", msg);
  BB_CHECK(nw == rows);
  for (i = 0; i < nc; i++) {
    char name[64];
    bb_sim_channel(i, name, sizeof name, NULL);
    if (!strcmp(name, "grf_total")) ig = i;
  }
  weight = m.trunk_mass;
  for (l = 0; l < BB_NLEG; l++)
    for (s = 0; s < BB_NSEG; s++) weight += m.seg_mass[l][s];
  weight *= m.gravity;
  row = all + (rows - 1) * (size_t)nc;
  grf = row[ig];
  BB_CHECK_MSG(fabs(grf - weight) <= 1e-3 * weight, "GRF %g N vs weight %g N", grf, weight);
  printf("  standing: total GRF %.4f N, weight %.4f N (%.2e relative)\n", grf, weight,
         fabs(grf - weight) / weight);
  free(all);
}

/* Synchronous hopping with identical legs: the legs stay identical. */
static void test_symmetry(void) {
  bb_sim_model m = tst_sim_model(4);
  double x[BB_SIM_MAXSTATE];
  char msg[512];
  int j, rc;
  double worst = 0.0;
  tst_sim_setup_ok(&m);
  rc = bb_sim_run(&m, NULL, 3.0, NULL, NULL, x, NULL, NULL, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_OK, "%s", msg);
  for (j = 0; j < BB_NJOINT; j++) {
    worst = fmax(worst, fabs(x[bbs_q(&m, 0, j)] - x[bbs_q(&m, 1, j)]));
    worst = fmax(worst, fabs(x[bbs_thd(&m, 0, j)] - x[bbs_thd(&m, 1, j)]));
  }
  BB_CHECK_MSG(worst <= 1e-12, "legs differ by %g", worst);
  /* With a phase offset they do not. */
  m.phase[1] = 0.5;
  tst_sim_setup_ok(&m);
  rc = bb_sim_run(&m, NULL, 1.0, NULL, NULL, x, NULL, NULL, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_OK, "%s", msg);
  BB_CHECK(fabs(x[bbs_q(&m, 0, 1)] - x[bbs_q(&m, 1, 1)]) > 1e-3);
}

static int stop_at_half(void *ctx, double t, double t_end) {
  (void)ctx;
  return t > 0.5 * t_end;
}

static void test_failures(void) {
  bb_sim_model m = tst_sim_model(3);
  bb_sim_metrics me;
  double x[BB_SIM_MAXSTATE];
  char msg[512];
  int rc;
  /* An explicit step far beyond stability diverges, with when and where. */
  m.integrator = BB_INT_RK4;
  m.h_fixed = 0.02;
  tst_sim_setup_ok(&m);
  rc = bb_sim_run(&m, NULL, 5.0, NULL, &me, x, NULL, NULL, msg, sizeof msg);
  BB_CHECK(rc == BB_ERR_DIVERGED);
  BB_CHECK_MSG(strstr(msg, "diverged at t = ") != NULL && strstr(msg, "[") != NULL, "'%s'", msg);
  BB_CHECK(me.t_end < 5.0);
  /* A step budget. */
  m = tst_sim_model(3);
  m.max_steps = 100;
  tst_sim_setup_ok(&m);
  rc = bb_sim_run(&m, NULL, 5.0, NULL, &me, NULL, NULL, NULL, msg, sizeof msg);
  BB_CHECK(rc == BB_ERR_STEPSIZE && strstr(msg, "max_steps") != NULL);
  /* A smallest step the problem needs to go below. */
  m = tst_sim_model(3);
  m.h_min = 4e-3;
  m.h_max = 5e-3;
  tst_sim_setup_ok(&m);
  rc = bb_sim_run(&m, NULL, 5.0, NULL, &me, NULL, NULL, NULL, msg, sizeof msg);
  BB_CHECK(rc == BB_ERR_STEPSIZE && strstr(msg, "h_min") != NULL);
  /* Interruption by the progress callback. */
  m = tst_sim_model(1);
  tst_sim_setup_ok(&m);
  rc = bb_sim_run(&m, NULL, 2.0, NULL, &me, x, stop_at_half, NULL, msg, sizeof msg);
  BB_CHECK(rc == BB_ERR_INTERRUPTED && me.t_end > 0.9 && me.t_end < 1.2);
  BB_CHECK(strstr(msg, "interrupted at t = ") != NULL);
}

/* Outputs: the sampled time series line up with the metrics, and capacity is respected. */
static void test_outputs(void) {
  bb_sim_model m = tst_sim_model(3);
  bb_sim_metrics me;
  const int nc = bb_sim_nchannel();
  double *buf = malloc(2001 * (size_t)nc * sizeof(double));
  size_t nw = 0;
  bb_sim_output out;
  char msg[512], name[64];
  int rc, i, ie = -1, it = -1;
  tst_sim_setup_ok(&m);
  out.rate = 1000.0;
  out.buffer = buf;
  out.capacity = 2001;
  out.nwritten = &nw;
  rc = bb_sim_run(&m, NULL, 2.0, &out, &me, NULL, NULL, NULL, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_OK, "%s", msg);
  BB_CHECK(nw == 2001);
  for (i = 0; i < nc; i++) {
    bb_sim_channel(i, name, sizeof name, NULL);
    if (!strcmp(name, "energy[0][knee]")) ie = i;
    if (!strcmp(name, "t")) it = i;
  }
  BB_CHECK(buf[it] == 0.0 && fabs(buf[2000 * (size_t)nc + (size_t)it] - 2.0) < 1e-12);
  BB_CHECK_CLOSE(buf[2000 * (size_t)nc + (size_t)ie], me.energy[0][BB_KNEE], 1e-9, me.energy[0][1]);
  /* A short buffer is filled, not overrun. */
  out.capacity = 10;
  rc = bb_sim_run(&m, NULL, 2.0, &out, &me, NULL, NULL, NULL, msg, sizeof msg);
  BB_CHECK(rc == BB_OK && nw == 10);
  free(buf);
}

int main(void) {
  BB_RUN(test_fields_and_channels);
  BB_RUN(test_validation);
  BB_RUN(test_field_ranges);
  BB_RUN(test_tolerances);
  BB_RUN(test_setpoints);
  BB_RUN(test_stance_setpoints);
  BB_RUN(test_guide_postures);
  BB_RUN(test_setpoint_without_pulley);
  BB_RUN_LONG(test_energy_conservation);
  BB_RUN(test_winding_function);
  BB_RUN(test_winding_force_is_potential);
  BB_RUN(test_energy_conservation_through_the_reversal);
  BB_RUN(test_winding_reversal_never_spins);
  BB_RUN_LONG(test_integrator_order);
  BB_RUN_LONG(test_convergence);
  BB_RUN(test_standing);
  BB_RUN(test_symmetry);
  BB_RUN(test_failures);
  BB_RUN(test_outputs);
  return tst_summary("test_sim");
}
