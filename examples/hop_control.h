/*
 * An apex-height controller for the BioBiped1 hopper, through the simulator's control
 * callback: the controller of examples/hop_height.c and examples/alternate.c, and the C twin
 * of biobiped.control.ApexHeightController (the same arithmetic, so the two give the same
 * hops; tests/python/test_control.py compares them).
 *
 * Raibert-style: one thrust per stance, adjusted each flight from the last apex. From
 * touchdown the legs yield on their tendons; from the bottom of the stance (the hip starts to
 * rise) to liftoff the knee and ankle motors wind their tendons up to the push-off set-points
 * (the landing set-points plus a knee wind-up and the ankle's adjusted wind-up); in flight
 * they return to the landing set-points (the stretched posture's, read at t = 0). The knee
 * and ankle motors take voltages (BB_CTRL_VOLTAGE) from a PD law computed here every 1 ms;
 * the hips hold set-points (BB_CTRL_SETPOINT). At each touchdown the ankle wind-up of the leg
 * that pushed moves by `gain` times the apex error. With `alternate`, one leg hops at a time,
 * the other retracted (hip flexed, u-SEA motors unwound).
 */
#ifndef HOP_CONTROL_H
#define HOP_CONTROL_H

#include <stdio.h>
#include <stdlib.h>

#include <biobiped/biobiped.h>

#define HOP_MAXHOPS 256

/* Larger and smaller of two numbers (as Python's max and min), the magnitude: the examples
 * link libbiobiped only, not libm. */
static inline double hop_max(double a, double b) { return b > a ? b : a; }
static inline double hop_min(double a, double b) { return b < a ? b : a; }
static inline double hop_abs(double a) { return a < 0.0 ? -a : a; }

typedef struct hop_control {
  /* Settings. */
  int ntarget;
  double target_start[8], target_apex[8]; /* from target_start[i] on, apex target_apex[i] [m] */
  double gain;           /* [rad/m] */
  double knee_windup;    /* [rad] */
  double ankle[BB_NLEG]; /* the ankle wind-up of each leg, adjusted [rad] */
  double ankle_lo, ankle_hi;
  double kp, kd;         /* the knee and ankle PD law [V/rad, V s/rad] */
  double contact_force;  /* [N] */
  int alternate;
  double retract[3];     /* hip, knee, ankle offsets of the retracted leg [rad] */
  /* State. */
  int started, flight, thrust, leg;
  double land[BB_NLEG][BB_NJOINT], z0, zmax;
  /* Channels (found by name once). */
  int iz, izdot, igrf, igrf_y[BB_NLEG][2], itheta, ithetadot;
  double *row;
  /* What happened: every flight. */
  int nhops;
  double hop_t[HOP_MAXHOPS], hop_apex[HOP_MAXHOPS], hop_target[HOP_MAXHOPS];
  double hop_ankle[HOP_MAXHOPS];
  int hop_leg[HOP_MAXHOPS];
} hop_control;

/* The defaults of biobiped.control.ApexHeightController. */
static void hop_control_default(hop_control *c, int alternate) {
  static const char *const contacts[2] = {"heel", "toe"};
  int l, k;
  char name[64];
  c->ntarget = 0;
  c->gain = 2.0;
  c->knee_windup = 0.2;
  c->ankle[0] = c->ankle[1] = 0.3;
  c->ankle_lo = 0.15;
  c->ankle_hi = 0.6;
  c->kp = 100.0;
  c->kd = 2.0;
  c->contact_force = 1.0;
  c->alternate = alternate;
  c->retract[0] = 0.3;
  c->retract[1] = -0.8;
  c->retract[2] = -0.5;
  c->started = c->flight = c->thrust = c->leg = 0;
  c->nhops = 0;
  c->iz = bb_sim_channel_find("z");
  c->izdot = bb_sim_channel_find("zdot");
  c->igrf = bb_sim_channel_find("grf_total");
  c->itheta = bb_sim_channel_find("theta[0][hip]");
  c->ithetadot = bb_sim_channel_find("thetadot[0][hip]");
  for (l = 0; l < BB_NLEG; l++)
    for (k = 0; k < 2; k++) {
      snprintf(name, sizeof name, "grf_y[%d][%s]", l, contacts[k]);
      c->igrf_y[l][k] = bb_sim_channel_find(name);
    }
  c->row = malloc((size_t)bb_sim_nchannel() * sizeof(double));
}

static double hop_target(const hop_control *c, double t) {
  double h = c->target_apex[0];
  int i;
  for (i = 0; i < c->ntarget; i++)
    if (t >= c->target_start[i]) h = c->target_apex[i];
  return h;
}

/* The control callback (bb_sim_control_fn): hips in BB_CTRL_SETPOINT, knees and ankles in
 * BB_CTRL_VOLTAGE. */
static int hop_control_step(const bb_sim_model *m, const bb_sim_data *d,
                            double u[BB_NLEG][BB_NJOINT], void *user) {
  hop_control *c = (hop_control *)user;
  const double t = bb_sim_data_time(d);
  double goal[BB_NLEG][BB_NJOINT], z, zdot, grf;
  const double *th, *thd;
  int l, j;
  if (c->row == NULL) return 1;
  bb_sim_read(m, d, c->row);
  z = c->row[c->iz];
  zdot = c->row[c->izdot];
  grf = c->row[c->igrf];
  th = c->row + c->itheta;
  thd = c->row + c->ithetadot;
  if (!c->started) {
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++) c->land[l][j] = th[BB_NJOINT * l + j];
    c->z0 = c->zmax = z;
    c->started = 1;
  }
  if (c->flight) {
    const double f = c->alternate ? c->row[c->igrf_y[c->leg][0]] + c->row[c->igrf_y[c->leg][1]] : grf;
    c->zmax = hop_max(c->zmax, z);
    if (f > c->contact_force) {
      const int pushed = c->alternate ? 1 - c->leg : 0;
      const double apex = c->zmax - c->z0, h = hop_target(c, t);
      const double a =
          hop_min(c->ankle_hi, hop_max(c->ankle_lo, c->ankle[pushed] + c->gain * (h - apex)));
      if (c->nhops < HOP_MAXHOPS) {
        c->hop_t[c->nhops] = t;
        c->hop_apex[c->nhops] = apex;
        c->hop_target[c->nhops] = h;
        c->hop_ankle[c->nhops] = c->ankle[pushed];
        c->hop_leg[c->nhops] = pushed;
        c->nhops++;
      }
      if (c->alternate)
        c->ankle[pushed] = a;
      else
        c->ankle[0] = c->ankle[1] = a;
      c->flight = 0;
      c->thrust = 0;
    }
  } else {
    if (!c->thrust && zdot > 0.0 && t > 0.05) c->thrust = 1; /* the bottom of the stance */
    if (!(grf > c->contact_force) && t > 0.05) {
      c->flight = 1;
      c->zmax = z;
      if (c->alternate) c->leg = 1 - c->leg;
    }
  }
  /* The set-points: landing, push-off in the stance's thrust, the other leg retracted. */
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) goal[l][j] = c->land[l][j];
  for (l = 0; l < BB_NLEG; l++) {
    const int hopping = !c->alternate || l == c->leg;
    u[l][BB_HIP] = c->land[l][BB_HIP];
    if (!c->flight && c->thrust && hopping) {
      goal[l][BB_KNEE] += c->knee_windup;
      goal[l][BB_ANKLE] += c->ankle[l];
    }
    if (c->alternate && l != c->leg) {
      u[l][BB_HIP] += c->retract[0];
      goal[l][BB_KNEE] += c->retract[1];
      goal[l][BB_ANKLE] += c->retract[2];
    }
    for (j = BB_KNEE; j <= BB_ANKLE; j++)
      u[l][j] = c->kp * (goal[l][j] - th[BB_NJOINT * l + j]) - c->kd * thd[BB_NJOINT * l + j];
  }
  return 0;
}

/* A model of experiment 3 and a data block under this controller; 0 or -1 with a message. */
static int hop_control_setup(bb_sim_model *m, bb_sim_data **d, hop_control *c) {
  char msg[512];
  bb_sim_ctrl *ctrl;
  int l;
  if (bb_sim_default(m, 3, NULL, msg, sizeof msg) != BB_OK) {
    fprintf(stderr, "hop_control: %s\n", msg);
    return -1;
  }
  /* The model the controller was tuned on (biobiped.control.controller_model): eq. (2)'s
   * gear, balanced set-points, the postures (3, -10, -20) / (20, -50, -2) deg and the
   * tolerance of the time, rtol = 1e-3. */
  m->gear_model = BB_GEAR_PAPER;
  m->rtol = 1e-3;
  m->setpoint_rule = BB_SETPOINT_BALANCE;
  for (l = 0; l < BB_NLEG; l++) {
    static const double s[BB_NJOINT] = {3.0, -10.0, -20.0}, b[BB_NJOINT] = {20.0, -50.0, -2.0};
    int j;
    for (j = 0; j < BB_NJOINT; j++) {
      m->posture_stretched[l][j] = s[j] * 3.14159265358979323846 / 180.0;
      m->posture_bent[l][j] = b[j] * 3.14159265358979323846 / 180.0;
    }
  }
  if (bb_sim_setup(m, msg, sizeof msg) != BB_OK ||
      (*d = bb_sim_data_create(m, msg, sizeof msg)) == NULL) {
    fprintf(stderr, "hop_control: %s\n", msg);
    return -1;
  }
  ctrl = bb_sim_data_ctrl(*d);
  for (l = 0; l < BB_NLEG; l++) {
    ctrl->mode[l][BB_HIP] = BB_CTRL_SETPOINT;
    ctrl->theta[l][BB_HIP] = m->theta_stretched[l][BB_HIP];
    ctrl->mode[l][BB_KNEE] = ctrl->mode[l][BB_ANKLE] = BB_CTRL_VOLTAGE;
  }
  bb_sim_set_control(*d, hop_control_step, c);
  return 0;
}

#endif /* HOP_CONTROL_H */
