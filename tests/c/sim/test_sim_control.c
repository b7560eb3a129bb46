/*
 * Tests of the simulator's control modes (csrc/sim/bb_sim_control.c), by identities:
 *  - the trajectory spline interpolates its knots, its derivative is the reference speed
 *    (central differences), it is C2 across knots and periodic across the wrap, clamped at
 *    rest at the ends of a non-periodic table;
 *  - the built-in reference given back as a table, or as interpolated points written every
 *    1 ms, reproduces the built-in run's energies (within 0.5 %); as held set-points it costs
 *    energy, the less the shorter the period;
 *  - constant set-points hold the robot standing: total vertical ground force = m g;
 *  - a voltage input and a control callback are held (zero-order hold), saturated at the
 *    supply, and their demand is recorded; a nonzero return interrupts the step.
 */
#include <stdlib.h>
#include <string.h>

#include "sim/bb_sim_internal.h"
#include "bb_test.h"
#include "bb_sim_test.h"

#define PI 3.14159265358979323846

static bb_sim_model model(int experiment) {
  bb_sim_model m;
  char msg[512];
  BB_CHECK(bb_sim_default(&m, experiment, NULL, msg, sizeof msg) == BB_OK);
  BB_CHECK_MSG(bb_sim_setup(&m, msg, sizeof msg) == BB_OK, "%s", msg);
  return m;
}

/* The same with the gear model `gear`. */
static bb_sim_model model_gear(int experiment, int gear) {
  bb_sim_model m;
  char msg[512];
  BB_CHECK(bb_sim_default(&m, experiment, NULL, msg, sizeof msg) == BB_OK);
  m.gear_model = gear;
  BB_CHECK_MSG(bb_sim_setup(&m, msg, sizeof msg) == BB_OK, "%s", msg);
  return m;
}

static double rel(double a, double b) { return fabs(a - b) / fmax(fabs(b), 1e-300); }

/* ---- the spline -------------------------------------------------------------------------- */

static double ref(const bb_sim_trajectory *tr, double t, int k, double *rate) {
  double th[BB_NLEG][BB_NJOINT], thd[BB_NLEG][BB_NJOINT];
  bb_sim_trajectory_eval(tr, t, th, thd);
  if (rate) *rate = thd[k / BB_NJOINT][k % BB_NJOINT];
  return th[k / BB_NJOINT][k % BB_NJOINT];
}

/* Irregular knots with a different smooth curve per motor. */
static bb_sim_trajectory *test_table(int n, double period, double *t, double *y) {
  char msg[256];
  bb_sim_trajectory *tr;
  int i, k;
  for (i = 0; i < n; i++) {
    t[i] = 0.1 + 0.4 * (i + 0.3 * sin(1.7 * i)) / n;
    for (k = 0; k < BB_NMOTOR; k++) y[i * BB_NMOTOR + k] = sin(2.0 * PI * t[i] / 0.4 + k) + 0.1 * k;
  }
  tr = bb_sim_trajectory_create(n, t, y, period, msg, sizeof msg);
  BB_CHECK_MSG(tr != NULL, "%s", msg);
  return tr;
}

static void test_spline_identities(void) {
  double t[40], y[40 * BB_NMOTOR];
  int p, i, k;
  for (p = 0; p < 2; p++) {
    const double period = p ? 0.4 : 0.0;
    bb_sim_trajectory *tr = test_table(40, period, t, y);
    double worst_fit = 0.0, worst_d = 0.0, worst_c2 = 0.0, worst_sin = 0.0;
    for (k = 0; k < BB_NMOTOR; k++) {
      for (i = 0; i < 40; i++) worst_fit = fmax(worst_fit, fabs(ref(tr, t[i], k, NULL) - y[i * BB_NMOTOR + k]));
      for (i = 0; i < 200; i++) {
        const double tt = t[0] + 0.001 + (t[39] - t[0] - 0.002) * i / 199.0, h = 1e-6;
        double d;
        ref(tr, tt, k, &d);
        worst_d = fmax(worst_d, fabs((ref(tr, tt + h, k, NULL) - ref(tr, tt - h, k, NULL)) / (2 * h) - d));
        worst_sin = fmax(worst_sin, fabs(ref(tr, tt, k, NULL) - (sin(2.0 * PI * tt / 0.4 + k) + 0.1 * k)));
      }
      /* C2 at the inner knots: the speed's slope from the left equals the one from the
       * right, to O(h) of the third derivative's jump. */
      for (i = 1; i < 39; i++) {
        const double h = 1e-7;
        double dm, d0, dp;
        ref(tr, t[i] - h, k, &dm);
        ref(tr, t[i], k, &d0);
        ref(tr, t[i] + h, k, &dp);
        worst_c2 = fmax(worst_c2, fabs((dp - d0) / h - (d0 - dm) / h) / 250.0); /* |y''| <= 250 */
      }
    }
    BB_CHECK_MSG(worst_fit < 1e-14, "knots %g", worst_fit);
    BB_CHECK_MSG(worst_d < 1e-6, "derivative %g", worst_d);
    BB_CHECK_MSG(worst_c2 < 1e-3, "second derivative jump %g", worst_c2);
    /* The periodic spline of a periodic curve is accurate everywhere; the clamped one is
     * forced to rest at the ends, so only its inside is checked. */
    if (p) BB_CHECK_MSG(worst_sin < 2e-5, "sin %g", worst_sin);
    printf("  %s spline, 40 knots: knots %.1e, derivative vs central differences %.1e, "
           "second-derivative jump %.1e (relative), error on the curve %.1e\n",
           p ? "periodic" : "clamped", worst_fit, worst_d, worst_c2, worst_sin);
    if (p) {
      /* Across the wrap: value and speed continuous, one period apart equal. */
      double d0, d1;
      const double a = ref(tr, t[0] + 0.4 - 1e-9, 1, &d0), b = ref(tr, t[0] + 1e-9, 1, &d1);
      BB_CHECK(fabs(a - b) < 1e-6 && fabs(d0 - d1) < 1e-5);
      BB_CHECK(fabs(ref(tr, 0.137, 2, NULL) - ref(tr, 0.137 + 5 * 0.4, 2, NULL)) < 1e-12);
      BB_CHECK(fabs(ref(tr, 0.137, 2, NULL) - ref(tr, 0.137 - 3 * 0.4, 2, NULL)) < 1e-12);
    } else {
      /* Clamped: at rest at both ends, held beyond them. */
      double d0, d1, d2;
      ref(tr, t[0], 3, &d0);
      ref(tr, t[39] - 1e-12, 3, &d1);
      BB_CHECK(fabs(d0) < 1e-9 && fabs(d1) < 1e-6);
      BB_CHECK(ref(tr, -5.0, 3, &d2) == y[3] && d2 == 0.0);
      BB_CHECK(ref(tr, 7.0, 3, &d2) == y[39 * BB_NMOTOR + 3] && d2 == 0.0);
    }
    bb_sim_trajectory_free(tr);
  }
}

static void test_spline_small_and_refused(void) {
  const double t2[2] = {0.0, 0.2}, y2[2 * BB_NMOTOR] = {0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1};
  const double tbad[3] = {0.0, 0.2, 0.2}, y3[3 * BB_NMOTOR] = {0};
  double ynan[2 * BB_NMOTOR];
  char msg[256];
  bb_sim_trajectory *tr;
  double d;
  /* Two knots, periodic: a smooth swing between the two values through both segments. */
  tr = bb_sim_trajectory_create(2, t2, y2, 0.4, msg, sizeof msg);
  BB_CHECK(tr != NULL);
  BB_CHECK(fabs(ref(tr, 0.0, 0, NULL)) < 1e-15 && fabs(ref(tr, 0.2, 0, NULL) - 1.0) < 1e-15);
  ref(tr, 0.1, 0, &d);
  BB_CHECK(d > 0.0);
  ref(tr, 0.3, 0, &d);
  BB_CHECK(d < 0.0);
  bb_sim_trajectory_free(tr);
  /* Two knots, clamped: a smooth step at rest at both ends. */
  tr = bb_sim_trajectory_create(2, t2, y2, 0.0, msg, sizeof msg);
  BB_CHECK(tr != NULL && fabs(ref(tr, 0.1, 0, NULL) - 0.5) < 1e-15);
  bb_sim_trajectory_free(tr);
  BB_CHECK(bb_sim_trajectory_create(1, t2, y2, 0.0, msg, sizeof msg) == NULL && strstr(msg, "n: "));
  BB_CHECK(bb_sim_trajectory_create(3, tbad, y3, 0.0, msg, sizeof msg) == NULL &&
           strstr(msg, "t[2]: must be > t[1]"));
  BB_CHECK(bb_sim_trajectory_create(2, t2, y2, 0.2, msg, sizeof msg) == NULL &&
           strstr(msg, "period: must be > "));
  BB_CHECK(bb_sim_trajectory_create(2, t2, y2, -1.0, msg, sizeof msg) == NULL && strstr(msg, "period"));
  memcpy(ynan, y2, sizeof ynan);
  ynan[7] = NAN;
  BB_CHECK(bb_sim_trajectory_create(2, t2, ynan, 0.0, msg, sizeof msg) == NULL &&
           strstr(msg, "theta[1][0][1]: must be finite"));
  BB_CHECK(bb_sim_trajectory_create(2, NULL, y2, 0.0, msg, sizeof msg) == NULL);
}

/* Tables whose spline is not finite (found by fuzzing/fuzz_step.c): knots 1e300 s apart gave
 * NaN between them (h^2 overflows), knots 1e-300 s apart an infinite speed, and angles of
 * 1e308 rad were taken. Knot times beyond BB_SIM_MAX_TIME, angles beyond BB_MAX_ANGLE and
 * splines whose speed passes BB_MAX_RATE are refused with BB_ERR_RANGE; a steep but feasible
 * table is kept and finite. */
static void test_spline_ranges(void) {
  const double far[2] = {0.0, 1e300}, close[2] = {0.0, 1e-300}, steep[2] = {0.0, 1e-4};
  double y[2 * BB_NMOTOR], th[BB_NLEG][BB_NJOINT], thd[BB_NLEG][BB_NJOINT];
  char msg[256];
  bb_sim_trajectory *tr;
  int k, p;
  for (p = 0; p < 2; p++) {
    const double period = p ? 2e300 : 0.0;
    for (k = 0; k < 2 * BB_NMOTOR; k++) y[k] = k < BB_NMOTOR ? 0.0 : 1.0;
    tr = bb_sim_trajectory_create(2, far, y, period, msg, sizeof msg);
    BB_CHECK_MSG(tr == NULL && strstr(msg, p ? "period" : "t[1]"), "period %g: '%s'", period, msg);
    bb_sim_trajectory_free(tr);
    tr = bb_sim_trajectory_create(2, close, y, p ? 1.0 : 0.0, msg, sizeof msg);
    BB_CHECK_MSG(tr == NULL && strstr(msg, "speed"), "'%s'", msg);
    bb_sim_trajectory_free(tr);
    y[BB_NMOTOR + 4] = 1e308;
    tr = bb_sim_trajectory_create(2, steep, y, p ? 1.0 : 0.0, msg, sizeof msg);
    BB_CHECK_MSG(tr == NULL && strstr(msg, "theta[1][1][1]"), "'%s'", msg);
    bb_sim_trajectory_free(tr);
    y[BB_NMOTOR + 4] = 1.0;
    tr = bb_sim_trajectory_create(2, steep, y, p ? 1.0 : 0.0, msg, sizeof msg);
    BB_CHECK_MSG(tr != NULL, "%s", msg);
    bb_sim_trajectory_eval(tr, 0.5e-4, th, thd);
    BB_CHECK(isfinite(th[1][2]) && thd[1][2] > 1e3 && thd[1][2] <= BB_MAX_RATE);
    bb_sim_trajectory_free(tr);
  }
}

/* ---- the built-in reference through the other modes -------------------------------------- */

static bb_sim_metrics run_builtin(const bb_sim_model *m, double duration) {
  bb_sim_metrics me;
  char msg[512];
  BB_CHECK_MSG(bb_sim_run(m, NULL, duration, NULL, &me, NULL, NULL, NULL, msg, sizeof msg) == BB_OK,
               "%s", msg);
  return me;
}

static double worst_energy(const bb_sim_metrics *a, const bb_sim_metrics *b) {
  double w = rel(a->energy_leg, b->energy_leg);
  int j;
  for (j = 0; j < BB_NJOINT; j++) w = fmax(w, rel(a->energy_joint[j], b->energy_joint[j]));
  return w;
}

static void set_all(bb_sim_ctrl *c, int mode) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) c->mode[l][j] = mode;
}

static void test_builtin_as_trajectory(void) {
  const int n = 100;
  int e;
  for (e = 3; e <= 4; e++) {
    bb_sim_model m = model(e);
    double t[100], y[100 * BB_NMOTOR];
    bb_sim_metrics a = run_builtin(&m, 5.0), b;
    bb_sim_trajectory *tr;
    bb_sim_data *d;
    int i, l, j;
    for (i = 0; i < n; i++) {
      t[i] = m.period * i / n;
      for (l = 0; l < BB_NLEG; l++) {
        double th[BB_NJOINT], thd[BB_NJOINT];
        bbs_builtin_reference(&m, l, t[i], th, thd);
        for (j = 0; j < BB_NJOINT; j++) y[i * BB_NMOTOR + BB_NJOINT * l + j] = th[j];
      }
    }
    tr = bb_sim_trajectory_create(n, t, y, m.period, NULL, 0);
    d = bb_sim_data_create(&m, NULL, 0);
    set_all(bb_sim_data_ctrl(d), BB_CTRL_TRAJECTORY);
    bb_sim_data_ctrl(d)->trajectory = tr;
    BB_CHECK(bb_sim_step(&m, d, 5.0) == BB_OK);
    bb_sim_data_metrics(&m, d, &b);
    BB_CHECK_MSG(worst_energy(&b, &a) < 0.005, "run %d: %g J vs %g J", e, b.energy_leg, a.energy_leg);
    printf("  run %d, 5 s, the built-in reference as a periodic table of %d knots: leg energy %.3f J "
           "vs %.3f J built-in (largest difference of a Table V energy %.2e)\n", e, n,
           b.energy_leg, a.energy_leg, worst_energy(&b, &a));
    bb_sim_data_free(d);
    bb_sim_trajectory_free(tr);
  }
}

/* The built-in reference (angle and speed) written before every step of dt, as held
 * set-points or as interpolated points (for the step's end); the energies' largest relative
 * difference from the built-in run, the steps into *steps. Eq. (2)'s gear: with the default
 * four-quadrant gear the hop on the ground is sensitive to any perturbation of the steps (its
 * switch at zero power; docs/simulator.md, "Numerics"), by 2-3 % in 5 s, which is not what this
 * test is about. */
#define POINTS_DURATION 5.0

static double builtin_as_points(int e, int mode, double dt, const bb_sim_metrics *a,
                                long *steps) {
  bb_sim_model m = model_gear(e, BB_GEAR_PAPER);
  bb_sim_metrics b;
  bb_sim_data *d = bb_sim_data_create(&m, NULL, 0);
  bb_sim_ctrl *c = bb_sim_data_ctrl(d);
  const int n = (int)(POINTS_DURATION / dt + 0.5);
  const double ahead = mode == BB_CTRL_INTERPOLATED ? dt : 0.0;
  int k, l;
  set_all(c, mode);
  for (k = 0; k < n; k++) {
    const double t = bb_sim_data_time(d);
    for (l = 0; l < BB_NLEG; l++) bbs_builtin_reference(&m, l, t + ahead, c->theta[l], c->thetadot[l]);
    BB_CHECK(bb_sim_step(&m, d, (k + 1) * dt - t) == BB_OK);
  }
  bb_sim_data_metrics(&m, d, &b);
  *steps = b.nsteps;
  bb_sim_data_free(d);
  return worst_energy(&b, a);
}

static void test_builtin_as_points(void) {
  int e;
  for (e = 3; e <= 4; e++) {
    bb_sim_model m = model_gear(e, BB_GEAR_PAPER);
    const bb_sim_metrics a = run_builtin(&m, POINTS_DURATION);
    long s_int, s_held, s_half;
    const double interp = builtin_as_points(e, BB_CTRL_INTERPOLATED, 1e-3, &a, &s_int);
    BB_CHECK_MSG(interp < 0.005, "run %d: interpolated %g", e, interp);
    printf("  run %d, %g s, the built-in reference written every 1 ms as interpolated points: "
           "%.3f %% off the built-in Table V energies (%ld steps; built-in %ld)\n", e,
           POINTS_DURATION, 100 * interp, s_int, a.nsteps);
    if (e == 3) {
      /* Held set-points pay for their steps in the reference (current spikes), the less the
       * shorter the period. */
      const double held = builtin_as_points(e, BB_CTRL_SETPOINT, 1e-3, &a, &s_held);
      const double half = builtin_as_points(e, BB_CTRL_SETPOINT, 5e-4, &a, &s_half);
      BB_CHECK_MSG(held > 0.005 && half < held, "run %d: held %g, at 0.5 ms %g", e, held, half);
      printf("  run %d, as held set-points: %.2f %% (%ld steps), every 0.5 ms: %.2f %%\n", e,
             100 * held, s_held, 100 * half);
    }
  }
}

/* Constant set-points (the stretched posture's) hold the robot standing on the ground: the
 * feet carry its weight. */
static void test_standing_on_setpoints(void) {
  bb_sim_model m = model(3);
  bb_sim_data *d = bb_sim_data_create(&m, NULL, 0);
  bb_sim_ctrl *c = bb_sim_data_ctrl(d);
  double row[512], weight = m.trunk_mass, grf, zdot;
  int l, s;
  for (l = 0; l < BB_NLEG; l++)
    for (s = 0; s < BB_NSEG; s++) weight += m.seg_mass[l][s];
  weight *= m.gravity;
  set_all(c, BB_CTRL_SETPOINT);
  memcpy(c->theta, m.theta_stretched, sizeof c->theta);
  BB_CHECK(bb_sim_step(&m, d, 5.0) == BB_OK);
  bb_sim_read(&m, d, row);
  grf = row[bb_sim_channel_find("grf_total")];
  zdot = row[bb_sim_channel_find("zdot")];
  BB_CHECK_MSG(rel(grf, weight) < 0.005 && fabs(zdot) < 1e-3, "GRF %g N, weight %g N, zdot %g",
               grf, weight, zdot);
  printf("  constant set-points, after 5 s: total GRF %.4f N, weight %.4f N (%.1e relative)\n",
         grf, weight, rel(grf, weight));
  bb_sim_data_free(d);
}

/* ---- held inputs: voltages and the callback ---------------------------------------------- */

static void test_voltage_input(void) {
  bb_sim_model m = model(1);
  bb_sim_data *d = bb_sim_data_create(&m, NULL, 0);
  bb_sim_ctrl *c = bb_sim_data_ctrl(d);
  bb_sim_metrics me;
  double row[512];
  const int iu = bb_sim_channel_find("u[0][knee]"), ic = bb_sim_channel_find("u_command[0][knee]");
  const int ith = bb_sim_channel_find("theta_des[0][knee]");
  set_all(c, BB_CTRL_VOLTAGE);
  c->voltage[0][BB_KNEE] = 30.0; /* beyond the 24 V supply */
  c->voltage[0][BB_HIP] = -5.0;
  BB_CHECK(bb_sim_step(&m, d, 1.5) == BB_OK);
  bb_sim_read(&m, d, row);
  BB_CHECK(row[iu] == 24.0 && row[ic] == 30.0 && isnan(row[ith]));
  BB_CHECK(row[bb_sim_channel_find("u[0][hip]")] == -5.0 && row[bb_sim_channel_find("u[1][ankle]")] == 0.0);
  bb_sim_data_metrics(&m, d, &me);
  BB_CHECK(me.max_command_voltage == 30.0 && me.max_abs_voltage == 24.0);
  /* At the limit all the time after the metrics' first 0.8 s. */
  BB_CHECK_MSG(fabs(me.time_at_limit[0][BB_KNEE] - 0.7) < 2e-3 && me.time_at_limit[0][BB_HIP] == 0.0,
               "%g", me.time_at_limit[0][BB_KNEE]);
  /* Bad inputs are refused when the step starts, naming the entry. */
  c->voltage[1][2] = NAN;
  BB_CHECK(bb_sim_step(&m, d, 0.1) == BB_ERR_NONFINITE &&
           strstr(bb_sim_data_error(d), "ctrl.voltage[1][2]: must be finite"));
  c->voltage[1][2] = 0.0;
  c->mode[0][1] = 7;
  BB_CHECK(bb_sim_step(&m, d, 0.1) == BB_ERR_RANGE && strstr(bb_sim_data_error(d), "ctrl.mode[0][1]"));
  c->mode[0][1] = BB_CTRL_TRAJECTORY;
  BB_CHECK(bb_sim_step(&m, d, 0.1) == BB_ERR_INVALID && strstr(bb_sim_data_error(d), "ctrl.trajectory"));
  BB_CHECK(fabs(bb_sim_data_time(d) - 1.5) < 1e-15);
  bb_sim_data_free(d);
}

typedef struct cb_log {
  int calls, bad_time, bad_prefill, stop_after;
} cb_log;

/* +6 V and -6 V on the left knee, switching every 10 ms; checks it is called at k * 1 ms and
 * sees its last output. */
static int square(const bb_sim_model *m, const bb_sim_data *d, double u[BB_NLEG][BB_NJOINT],
                  void *user) {
  cb_log *g = (cb_log *)user;
  const double k = bb_sim_data_time(d) / m->control_period;
  const long ik = (long)floor(k + 0.5);
  if (fabs(k - (double)ik) > 1e-9 || ik != g->calls) g->bad_time++;
  if (g->calls > 0 && fabs(u[0][BB_KNEE]) != 6.0) g->bad_prefill++;
  g->calls++;
  u[0][BB_KNEE] = (ik / 10) % 2 ? -6.0 : 6.0;
  return g->stop_after > 0 && g->calls >= g->stop_after;
}

static void test_callback_is_held(void) {
  bb_sim_model m = model(1);
  bb_sim_data *d = bb_sim_data_create(&m, NULL, 0);
  const int nc = bb_sim_nchannel(), iu = bb_sim_channel_find("u[0][knee]");
  cb_log g = {0, 0, 0, 0};
  size_t nw = 0, r, changes = 0, off_grid = 0;
  double *buf = malloc(2001 * (size_t)nc * sizeof(double));
  bb_sim_output out;
  out.rate = 10000.0; /* ten samples per control period */
  out.buffer = buf;
  out.capacity = 2001;
  out.nwritten = &nw;
  bb_sim_data_ctrl(d)->mode[0][BB_KNEE] = BB_CTRL_VOLTAGE;
  BB_CHECK(bb_sim_set_control(d, square, &g) == BB_OK && bb_sim_set_output(d, &out) == BB_OK);
  BB_CHECK(bb_sim_step(&m, d, 0.2) == BB_OK);
  BB_CHECK_MSG(g.calls == 200 && g.bad_time == 0 && g.bad_prefill == 0, "%d calls, %d off time",
               g.calls, g.bad_time);
  BB_CHECK(nw == 2001);
  /* The voltage changes only at the switching instants, every 100th sample: the sample at
   * an instant still shows the value held up to it, the next one the new value. */
  for (r = 1; r < nw; r++)
    if (buf[r * (size_t)nc + (size_t)iu] != buf[(r - 1) * (size_t)nc + (size_t)iu]) {
      changes++;
      if (r % 100 != 1) off_grid++;
    }
  BB_CHECK_MSG(changes == 19 && off_grid == 0, "%zu changes, %zu off the instants", changes,
               off_grid);
  /* A nonzero return stops the step there. */
  g.stop_after = g.calls + 50;
  BB_CHECK(bb_sim_step(&m, d, 1.0) == BB_ERR_INTERRUPTED);
  BB_CHECK_MSG(strstr(bb_sim_data_error(d), "control callback at t = 0.249000") != NULL, "%s",
               bb_sim_data_error(d));
  BB_CHECK(fabs(bb_sim_data_time(d) - 0.249) < 1e-12);
  printf("  callback: %d calls at k * 1 ms, the voltage changed %zu times, only at its instants\n",
         g.calls, changes);
  free(buf);
  bb_sim_data_free(d);
}

/* Issue 19: bb_sim_builtin_reference(nan) returned BB_OK with NaN arrays, and so did a finite
 * time whose phase overflows (1.7e308 s). A time that is not finite is BB_ERR_NONFINITE, one
 * beyond bb_sim_max_duration BB_ERR_RANGE, the arrays left as they were; up to it the
 * reference is finite. */
static void test_builtin_reference_time(void) {
  const bb_sim_model m = model(3);
  bb_sim_model skew = model(3);
  const double tmax = bb_sim_max_duration(&m);
  const double bad[] = {NAN, INFINITY, -INFINITY, 1.7e308, -1.7e308, 1.0000001 * tmax};
  const double good[] = {0.0, 0.3, -5.0, 1e3, tmax, -tmax};
  double th[BB_NLEG][BB_NJOINT], thd[BB_NLEG][BB_NJOINT];
  char msg[256];
  size_t i;
  int k;
  skew.trajectory_skew = 0.3;
  BB_CHECK_MSG(bb_sim_setup(&skew, msg, sizeof msg) == BB_OK, "%s", msg);
  for (k = 0; k < 2; k++) {
    const bb_sim_model *mk = k ? &skew : &m;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
      int rc;
      th[1][2] = thd[0][0] = 7.0;
      rc = bb_sim_builtin_reference(mk, bad[i], th, thd);
      BB_CHECK_MSG(rc == (isfinite(bad[i]) ? BB_ERR_RANGE : BB_ERR_NONFINITE),
                   "t = %g: code %d", bad[i], rc);
      BB_CHECK(th[1][2] == 7.0 && thd[0][0] == 7.0);
    }
    for (i = 0; i < sizeof good / sizeof good[0]; i++) {
      int l, j, finite = 1;
      BB_CHECK(bb_sim_builtin_reference(mk, good[i], th, thd) == BB_OK);
      for (l = 0; l < BB_NLEG; l++)
        for (j = 0; j < BB_NJOINT; j++) finite &= isfinite(th[l][j]) && isfinite(thd[l][j]);
      BB_CHECK_MSG(finite, "t = %g (skew %g): not finite", good[i], mk->trajectory_skew);
    }
  }
}

/* Issue 19: set-points of 1e308 rad (or rad/s) were accepted and recorded an infinite demand
 * (u_command and max_command_voltage = inf); thetadot = 1e308 ended in BB_ERR_STEPSIZE later
 * without its cause. A reference beyond the structures' range (|theta| <= BB_MAX_ANGLE,
 * |thetadot| <= BB_MAX_RATE, tendon.h) is refused with BB_ERR_RANGE naming it, before the
 * block moves; at the range's edge the demand is finite. */
static void test_demand_finite(void) {
  const bb_sim_model m = model(3);
  const struct {
    int mode;
    double theta, thetadot;
    int ok;
  } cases[] = {
      {BB_CTRL_SETPOINT, 1e308, 0.0, 0},
      {BB_CTRL_SETPOINT, 0.0, 1e308, 0},
      {BB_CTRL_INTERPOLATED, -1e308, 0.0, 0},
      {BB_CTRL_INTERPOLATED, 0.0, -1e308, 0},
      {BB_CTRL_SETPOINT, 1.0000001 * BB_MAX_ANGLE, 0.0, 0},
      {BB_CTRL_SETPOINT, 0.0, -1.0000001 * BB_MAX_RATE, 0},
      {BB_CTRL_SETPOINT, BB_MAX_ANGLE, 0.0, 1},
      {BB_CTRL_INTERPOLATED, -BB_MAX_ANGLE, BB_MAX_RATE, 1},
  };
  size_t i;
  char msg[256];
  for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    bb_sim_data *d = bb_sim_data_create(&m, msg, sizeof msg);
    bb_sim_ctrl *c = bb_sim_data_ctrl(d);
    bb_sim_metrics me;
    double row[1024];
    int l, j, rc, finite;
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++) {
        c->mode[l][j] = cases[i].mode;
        c->theta[l][j] = cases[i].theta;
        c->thetadot[l][j] = cases[i].thetadot;
      }
    rc = bb_sim_step(&m, d, 1e-3);
    BB_CHECK(bb_sim_data_metrics(&m, d, &me) == BB_OK && bb_sim_read(&m, d, row) == BB_OK);
    finite = tst_row_finite(row); /* the budget's channels are NaN while it is off */
    if (cases[i].ok) {
      BB_CHECK_MSG(rc == BB_OK, "case %zu: code %d (%s)", i, rc, bb_sim_data_error(d));
    } else {
      BB_CHECK_MSG(rc == BB_ERR_RANGE && bb_sim_data_time(d) == 0.0 &&
                       strstr(bb_sim_data_error(d), cases[i].theta != 0.0 ? "ctrl.theta[0][0]"
                                                                           : "ctrl.thetadot[0][0]"),
                   "case %zu: code %d at t = %g: '%s'", i, rc, bb_sim_data_time(d),
                   bb_sim_data_error(d));
      BB_CHECK(bb_sim_forward(&m, d) == BB_ERR_RANGE);
    }
    BB_CHECK_MSG(finite && isfinite(me.max_command_voltage),
                 "case %zu: max_command_voltage %g, a channel not finite: %d", i,
                 me.max_command_voltage, !finite);
    bb_sim_data_free(d);
  }
}

int main(void) {
  BB_RUN(test_spline_identities);
  BB_RUN(test_spline_small_and_refused);
  BB_RUN(test_spline_ranges);
  BB_RUN(test_builtin_as_trajectory);
  BB_RUN(test_builtin_as_points);
  BB_RUN(test_standing_on_setpoints);
  BB_RUN(test_voltage_input);
  BB_RUN(test_callback_is_held);
  BB_RUN(test_builtin_reference_time);
  BB_RUN(test_demand_finite);
  return tst_summary("test_sim_control");
}
