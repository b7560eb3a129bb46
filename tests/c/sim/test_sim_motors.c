/*
 * Tests of the motor modes (motor_mode, bbtMotor: sea, none, direct), by identities:
 *  - set-up takes the three names and refuses other values and a direct motor with its own
 *    series elastic structure still attached;
 *  - a direct motor's rotor is its joint's armature: the mass matrix is the links' (tested
 *    against finite differences of the kinetic energy in test_sim_planar.c) plus motor_inertia
 *    on the joint's diagonal, exactly; a passive direct-drive model (no voltage, no back-EMF,
 *    no friction) conserves its mechanical energy, armature included;
 *  - with voltages, a direct-drive model's electrical input equals copper + rotor friction +
 *    gear loss + the change of its mechanical energy (the balance integrated along the run);
 *  - a none motor's rotor states stay exactly constant, its power and energy are exactly 0;
 *  - BioBiped1 with no ankle motors, and the rigid baseline, on run 3's guide.
 */
#include <stdlib.h>
#include <string.h>

#include "sim/bb_sim_internal.h"
#include "bb_test.h"
#include "bb_sim_test.h"

/* Every motor of m direct, their structures (GLIL, VAS, SOL) detached. */
static void make_direct(bb_sim_model *m) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      m->motor_mode[l][j] = BB_MOTOR_DIRECT;
      m->legs[l].enabled &= ~BB_MASK(bb_motor_structure(j));
    }
}

static void test_names_and_refusals(void) {
  bb_sim_model m = tst_sim_model(3);
  char msg[512];
  int v = -1;
  BB_CHECK(bb_sim_option_value("motor_mode", "none", &v, msg, sizeof msg) == BB_OK &&
           v == BB_MOTOR_NONE);
  BB_CHECK(bb_sim_option_value("motor_mode", "direct", &v, msg, sizeof msg) == BB_OK &&
           v == BB_MOTOR_DIRECT);
  BB_CHECK(strcmp(bb_sim_option_name("motor_mode", BB_MOTOR_SEA), "sea") == 0);
  m.motor_mode[1][2] = 1.5;
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK_MSG(strstr(msg, "motor_mode[1][2]: must be 0 (sea), 1 (none) or 2 (direct), got 1.5"),
               "%s", msg);
  m.motor_mode[1][2] = 3.0;
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE);
  m.motor_mode[1][2] = BB_MOTOR_DIRECT; /* SOL still attached */
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK_MSG(strstr(msg, "motor_mode[1][2]: a direct motor drives the ankle itself") &&
               strstr(msg, "detach its u-SEA sol"), "%s", msg);
  m.legs[1].enabled &= ~BB_MASK(BB_SOL);
  tst_sim_setup_ok(&m);
  BB_CHECK(m.all_sea == 0 && m.motor_kind[1][2] == BB_MOTOR_DIRECT && !m.legs_identical);
  /* A direct motor's set-points are the postures. */
  BB_CHECK(m.theta_stretched[1][2] == m.posture_stretched[1][2] &&
           m.theta_bent[1][2] == m.posture_bent[1][2]);
  m = tst_sim_model(3);
  tst_sim_setup_ok(&m);
  BB_CHECK(m.all_sea == 1);
}

/* The links' mass matrix of x under model m. */
static void mass_at(const bb_sim_model *m, const double *x, double mass[BBS_MAXQ][BBS_MAXQ]) {
  bbs_tree t;
  double fext[BBS_NBODY][3], bias[BBS_MAXQ];
  memset(fext, 0, sizeof fext);
  bbs_tree_kinematics(m, x, BB_NLEG, &t);
  bbs_tree_dynamics(m, x, &t, fext, bias, mass);
}

static void test_armature(void) {
  int mode;
  for (mode = BB_TRUNK_FIXED; mode <= BB_TRUNK_BOOM; mode++) {
    bb_sim_model s = tst_sim_model(mode == BB_TRUNK_FIXED ? 1 : 3), d;
    double x[BB_SIM_MAXSTATE], ms[BBS_MAXQ][BBS_MAXQ], md[BBS_MAXQ][BBS_MAXQ], T = 0.0, Ts = 0.0;
    char msg[256];
    int i, k, l, j;
    s.trunk_mode = mode;
    d = s;
    make_direct(&d);
    d.motor_mode[1][0] = BB_MOTOR_SEA; /* one left as it was: its diagonal unchanged */
    d.legs[1].enabled |= BB_MASK(BB_GLIL);
    tst_sim_setup_ok(&s);
    tst_sim_setup_ok(&d);
    BB_CHECK(bb_sim_initial_state(&d, x, msg, sizeof msg) == BB_OK);
    for (i = 0; i < d.nq; i++) {
      x[i] += 0.2 * sin(1.3 * i);
      x[d.nq + i] = cos(0.7 * i);
    }
    mass_at(&s, x, ms);
    mass_at(&d, x, md);
    for (i = 0; i < d.nq; i++)
      for (k = 0; k < d.nq; k++) {
        double want = ms[i][k];
        for (l = 0; l < BB_NLEG; l++)
          for (j = 0; j < BB_NJOINT; j++)
            if (i == k && i == bbs_q(&d, l, j) && d.motor_kind[l][j] == BB_MOTOR_DIRECT)
              want += d.motor_inertia[l][j];
        BB_CHECK_MSG(md[i][k] == want, "mode %d: M[%d][%d] = %.17g, want %.17g", mode, i, k,
                     md[i][k], want);
        T += 0.5 * x[d.nq + i] * md[i][k] * x[d.nq + k];
        Ts += 0.5 * x[d.nq + i] * ms[i][k] * x[d.nq + k];
      }
    BB_CHECK(T > Ts && Ts > 0.0);
  }
}

/* A passive direct-drive model: no voltage (kp = kd = 0), no back-EMF, no friction, efficiency
 * 1, held in the air with PL and TA: mechanical energy, armature included, is conserved. */
static void test_direct_passive_conserves_energy(void) {
  bb_sim_model m = tst_sim_model(2);
  double x0[BB_SIM_MAXSTATE], x1[BB_SIM_MAXSTATE], e0, e1;
  char msg[512];
  int l, j, i, rc;
  make_direct(&m);
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      m.kp[l][j] = m.kd[l][j] = m.motor_kv[l][j] = 0.0;
      m.motor_damping[l][j] = m.motor_coulomb[l][j] = 0.0;
      m.joint_damping[l][j] = m.joint_coulomb[l][j] = 0.0;
      m.motor_efficiency[l][j] = 1.0;
    }
  m.rtol = 1e-10;
  m.atol = 1e-12;
  tst_sim_setup_ok(&m);
  BB_CHECK(bb_sim_initial_state(&m, x0, msg, sizeof msg) == BB_OK);
  for (i = 0; i < m.nq; i++) x0[m.nq + i] = 0.8 * sin(1.0 + i);
  e0 = bb_sim_mechanical_energy(&m, x0);
  rc = bb_sim_run(&m, x0, 2.0, NULL, NULL, x1, NULL, NULL, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_OK, "%s", msg);
  e1 = bb_sim_mechanical_energy(&m, x1);
  BB_CHECK_MSG(fabs(e1 - e0) <= 1e-6 * fabs(e0), "E %.12g -> %.12g", e0, e1);
  BB_CHECK(fabs(x1[bbs_q(&m, 0, 1)] - x0[bbs_q(&m, 0, 1)]) > 1e-3);
  printf("  passive direct drive: energy %.9f J -> %.9f J over 2 s (relative drift %.2e)\n", e0,
         e1, fabs(e1 - e0) / fabs(e0));
}

/* The energy balance of a direct-drive model under constant voltages, integrated along a
 * classical RK4 run of the state together with the balance's terms: electrical input u i,
 * copper loss R i^2, rotor friction (d_m w + c_m tanh(w / v_s)) w and the power k_t i w - that
 * friction, the drive, which the gear hands on (all at w = the joint speed). gear_model paper
 * (the gear's factor mu both ways): the joint gets mu times the drive's power, the gear loses
 * (1 - mu) of it, and E_el = copper + friction + gear + dE_mech. physical: the gear loss is
 * what is left, >= 0 and at most (1/mu - 1) of the drive's |power|. */
static void test_direct_energy_balance(void) {
  int gear;
  for (gear = 0; gear < 2; gear++) {
    bb_sim_model m = tst_sim_model(2);
    bbs_inputs in;
    bbs_eval e;
    double x[BB_SIM_MAXSTATE], y[BB_SIM_MAXSTATE], k[4][BB_SIM_MAXSTATE + 5], acc[5] = {0};
    const double h = 2e-5, T = 0.3, volt[BB_NJOINT] = {2.0, -3.0, 1.5};
    double e0, e1, dE, rest;
    char msg[256];
    int l, j, i, s, n;
    make_direct(&m);
    m.gear_model = gear == 0 ? BB_GEAR_PAPER : BB_GEAR_PHYSICAL;
    m.friction_speed = 0.5;
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++) {
        m.joint_damping[l][j] = m.joint_coulomb[l][j] = 0.0; /* (only the motors lose) */
        m.motor_damping[l][j] = 0.02;
        m.motor_coulomb[l][j] = 0.05;
        /* In SI units k_v = k_t, so that u i = R i^2 + k_t i w (BioBiped1's data sheet values
         * differ by 0.08 %: its motors would make (k_t - k_v) i w out of nothing). */
        m.motor_kv[l][j] = m.motor_kt[l][j];
      }
    tst_sim_setup_ok(&m);
    bbs_control_builtin(&in.ctrl);
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++) {
        in.ctrl.mode[l][j] = BB_CTRL_VOLTAGE;
        in.ctrl.voltage[l][j] = (l ? -0.5 : 1.0) * volt[j];
      }
    in.ta = in.tb = 0.0;
    in.legs_alike = 0;
    BB_CHECK(bb_sim_initial_state(&m, x, msg, sizeof msg) == BB_OK);
    e0 = bb_sim_mechanical_energy(&m, x);
    n = m.nstate;
    for (i = 0; i < (int)(T / h + 0.5); i++) {
      const double t = i * h;
      for (s = 0; s < 4; s++) {
        const double c = s == 0 ? 0.0 : (s == 3 ? 1.0 : 0.5);
        int q;
        for (q = 0; q < n; q++) y[q] = x[q] + (s ? c * h * k[s - 1][q] : 0.0);
        BB_CHECK(bbs_evaluate(&m, &in, t + c * h, y, &e, k[s]) == BB_OK);
        for (q = 0; q < 5; q++) k[s][n + q] = 0.0;
        for (l = 0; l < BB_NLEG; l++)
          for (j = 0; j < BB_NJOINT; j++) {
            const double w = y[bbs_qd(&m, l, j)], cur = e.current[l][j];
            const double fr = (m.motor_damping[l][j] * w +
                               m.motor_coulomb[l][j] * tanh(w / m.friction_speed)) * w;
            const double drive = e.tau_m[l][j] * w - fr;
            k[s][n + 0] += e.power[l][j];
            k[s][n + 1] += m.motor_resistance[l][j] * cur * cur;
            k[s][n + 2] += fr;
            k[s][n + 3] += drive;
            k[s][n + 4] += fabs(drive);
          }
      }
      for (j = 0; j < n; j++)
        x[j] += h / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
      for (j = 0; j < 5; j++)
        acc[j] += h / 6.0 * (k[0][n + j] + 2.0 * k[1][n + j] + 2.0 * k[2][n + j] + k[3][n + j]);
    }
    e1 = bb_sim_mechanical_energy(&m, x);
    dE = e1 - e0;
    /* The rotor states of direct motors stayed what they were. */
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++) BB_CHECK(x[bbs_thd(&m, l, j)] == 0.0);
    rest = acc[0] - acc[1] - acc[2] - dE; /* the gear's loss */
    printf("  %s gear: E_el %.6f J = copper %.6f + friction %.6f + gear %.6f + dE_mech %.6f\n",
           gear ? "physical" : "paper", acc[0], acc[1], acc[2], rest, dE);
    if (gear == 0) {
      const double mu = m.motor_efficiency[0][0], gl = (1.0 - mu) * acc[3];
      BB_CHECK_MSG(fabs(rest - gl) <= 1e-9 * acc[1], "gear loss %.12g, (1 - mu) drive %.12g",
                   rest, gl);
    } else {
      const double mu = m.motor_efficiency[0][0];
      BB_CHECK_MSG(rest >= -1e-9 * acc[1] && rest <= (1.0 / mu - 1.0) * acc[4],
                   "gear loss %.12g, drive |power| %.12g", rest, acc[4]);
      BB_CHECK(rest > 0.05 * (1.0 - mu) * acc[4]); /* it loses something */
    }
    BB_CHECK(fabs(acc[0]) > 0.05 && acc[1] > 1.0 && fabs(dE) > 1e-3); /* not a trivial run */
  }
}

/* BioBiped1 of run 3 with no motor at both ankles: SOL anchored at the stretched posture's
 * set-point, the rotors' states constant bit for bit, zero power and energy. */
static void test_none_ankles(void) {
  bb_sim_model m = tst_sim_model(3);
  double x0[BB_SIM_MAXSTATE], x1[BB_SIM_MAXSTATE], row[512];
  bb_sim_metrics met;
  bb_sim_output out;
  size_t nw = 0, r;
  const double rate = 500.0, dur = 3.0;
  double *buf;
  char msg[512];
  int l, rc, nc = bb_sim_nchannel();
  const int pw0 = bb_sim_channel_find("power[0][ankle]"),
            pw1 = bb_sim_channel_find("power[1][ankle]"), th = bb_sim_channel_find("theta[0][ankle]");
  for (l = 0; l < BB_NLEG; l++) m.motor_mode[l][BB_ANKLE] = BB_MOTOR_NONE;
  tst_sim_setup_ok(&m);
  BB_CHECK(m.legs_identical && !m.all_sea);
  BB_CHECK(bb_sim_initial_state(&m, x0, msg, sizeof msg) == BB_OK);
  for (l = 0; l < BB_NLEG; l++) {
    BB_CHECK(x0[bbs_th(&m, l, BB_ANKLE)] == m.theta_stretched[l][BB_ANKLE]);
    BB_CHECK(x0[bbs_thd(&m, l, BB_ANKLE)] == 0.0);
  }
  buf = malloc((size_t)(rate * dur + 2) * (size_t)nc * sizeof(double));
  out.rate = rate;
  out.buffer = buf;
  out.capacity = (size_t)(rate * dur + 2);
  out.nwritten = &nw;
  rc = bb_sim_run(&m, NULL, dur, &out, &met, x1, NULL, NULL, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_OK, "%s", msg);
  for (l = 0; l < BB_NLEG; l++) {
    BB_CHECK(memcmp(&x1[bbs_th(&m, l, BB_ANKLE)], &x0[bbs_th(&m, l, BB_ANKLE)], sizeof(double)) == 0);
    BB_CHECK(memcmp(&x1[bbs_thd(&m, l, BB_ANKLE)], &x0[bbs_thd(&m, l, BB_ANKLE)], sizeof(double)) == 0);
    BB_CHECK(met.energy[l][BB_ANKLE] == 0.0 && met.energy_whole[l][BB_ANKLE] == 0.0 &&
             met.max_voltage[l][BB_ANKLE] == 0.0);
    BB_CHECK(met.energy[l][BB_KNEE] > 0.0);
  }
  BB_CHECK(pw0 >= 0 && pw1 >= 0 && th >= 0 && nw > 100);
  {
    size_t bad = 0;
    for (r = 0; r < nw && pw0 >= 0; r++) {
      const double *rw = buf + r * (size_t)nc;
      bad += !(rw[pw0] == 0.0 && rw[pw1] == 0.0 && rw[th] == x0[bbs_th(&m, 0, BB_ANKLE)]);
    }
    BB_CHECK_MSG(bad == 0, "%zu of %zu samples: ankle power %g, %g, motor angle %.17g (%.17g)",
                 bad, nw, buf[pw0], buf[pw1], buf[th], x0[bbs_th(&m, 0, BB_ANKLE)]);
  }
  printf("  run 3 without ankle motors, %g s: hop height %.4f m over %d flights, energy per leg "
         "%.3f J (hip %.3f, knee %.3f, ankle %.3f), duty factor %.3f, peak GRF %.2f mg\n",
         dur, met.hop_height, met.nflights, met.energy_leg, met.energy_joint[0],
         met.energy_joint[1], met.energy_joint[2], met.duty_factor[0], met.peak_grf);
  (void)row;
  free(buf);
}

/* The rigid baseline: every motor direct, run 3's passive structures (PL, TA). */
static void test_rigid_runs(void) {
  bb_sim_model m = tst_sim_model(3);
  bb_sim_metrics met;
  char msg[512];
  int rc, l;
  make_direct(&m);
  tst_sim_setup_ok(&m);
  rc = bb_sim_run(&m, NULL, 3.0, NULL, &met, NULL, NULL, NULL, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_OK, "%s", msg);
  for (l = 0; l < BB_NLEG; l++) BB_CHECK(met.energy[l][BB_KNEE] > 0.0);
  printf("  run 3 rigid (every motor direct), 3 s: hop height %.4f m over %d flights, energy "
         "per leg %.3f J (hip %.3f, knee %.3f, ankle %.3f), duty factor %.3f, peak GRF %.2f mg, "
         "%ld steps\n", met.hop_height, met.nflights, met.energy_leg, met.energy_joint[0],
         met.energy_joint[1], met.energy_joint[2], met.duty_factor[0], met.peak_grf, met.nsteps);
}

int main(void) {
  BB_RUN(test_names_and_refusals);
  BB_RUN(test_armature);
  BB_RUN(test_direct_passive_conserves_energy);
  BB_RUN(test_direct_energy_balance);
  BB_RUN(test_none_ankles);
  BB_RUN(test_rigid_runs);
  return tst_summary("test_sim_motors");
}
