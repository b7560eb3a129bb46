/*
 * A standing-balance controller for BioBiped1 on the planar root, through the simulator's
 * control callback: the controller of examples/balance.c and the C twin of
 * biobiped.control.BalanceController (the same arithmetic, so the two give the same run;
 * tests/python/test_locomotion.py compares them).
 *
 * The robot stands flat-footed (hip -1, knee -2, ankle 3 deg: the sole level at pitch 0, the
 * centre of mass 1.8 cm in front of the ankle) with set-points that balance every structure
 * at each joint (BB_SETPOINT_BALANCE). Every motor follows interpolated reference angles
 * (BB_CTRL_INTERPOLATED) with the model's PD law, written every control period:
 *   hip   theta = q_hip + kpitch pitch + kpitchd pitchdot       (pitch servo through the b-SEA)
 *   knee  theta = theta_set + kknee (q_set - q) - kkneed qdot   (VAS extends the knee)
 *   ankle theta = max(theta_set + kx e + kxd xdot, floor)       (SOL pulls the body back)
 * with e the hip's forward offset from where it stood over the feet at the first call.
 * docs/locomotion.md, "Balance", has the figures and why this posture.
 */
#ifndef BALANCE_CONTROL_H
#define BALANCE_CONTROL_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <biobiped/biobiped.h>

typedef struct balance_control {
  /* Settings (the defaults of biobiped.control.BalanceController). */
  double kpitch, kpitchd, kknee, kkneed, kx, kxd, floor;
  /* Set-up: the stretched set-points and posture. */
  double theta_set[BB_NLEG][BB_NJOINT], q_set[BB_NLEG][BB_NJOINT];
  /* State. */
  int started;
  double x_ref;
  /* Channels (found by name once). */
  int ix, ixdot, ipitch, ipitchdot, iq, iqdot, ifoot;
  double *row;
} balance_control;

static void balance_control_default(balance_control *c) {
  c->kpitch = 2.0;
  c->kpitchd = 0.3;
  c->kknee = 5.0;
  c->kkneed = 0.1;
  c->kx = 10.0;
  c->kxd = 5.0;
  c->floor = 0.01;
  c->started = 0;
  c->x_ref = 0.0;
  c->ix = bb_sim_channel_find("x");
  c->ixdot = bb_sim_channel_find("xdot");
  c->ipitch = bb_sim_channel_find("pitch");
  c->ipitchdot = bb_sim_channel_find("pitchdot");
  c->iq = bb_sim_channel_find("q[0][hip]");
  c->iqdot = bb_sim_channel_find("qdot[0][hip]");
  c->ifoot = bb_sim_channel_find("foot_x[0][heel]");
  c->row = malloc((size_t)bb_sim_nchannel() * sizeof(double));
}

/* The control callback (bb_sim_control_fn): every motor in BB_CTRL_INTERPOLATED. */
static int balance_control_step(const bb_sim_model *m, const bb_sim_data *d,
                                double u[BB_NLEG][BB_NJOINT], void *user) {
  balance_control *c = (balance_control *)user;
  const double *q, *qd;
  double e, pitch, pitchdot, xdot;
  int l;
  if (c->row == NULL) return 1;
  bb_sim_read(m, d, c->row);
  q = c->row + c->iq;
  qd = c->row + c->iqdot;
  /* the mean of the four contact points, in the order Python's np.mean sums them */
  e = c->row[c->ix] - (c->row[c->ifoot] + c->row[c->ifoot + 1] + c->row[c->ifoot + 2] +
                       c->row[c->ifoot + 3]) / 4.0;
  if (!c->started) {
    c->x_ref = e;
    c->started = 1;
  }
  e -= c->x_ref;
  pitch = c->row[c->ipitch];
  pitchdot = c->row[c->ipitchdot];
  xdot = c->row[c->ixdot];
  for (l = 0; l < BB_NLEG; l++) {
    const double a = c->theta_set[l][BB_ANKLE] + c->kx * e + c->kxd * xdot;
    u[l][BB_HIP] = q[BB_NJOINT * l + BB_HIP] + c->kpitch * pitch + c->kpitchd * pitchdot;
    u[l][BB_KNEE] = c->theta_set[l][BB_KNEE] +
                    c->kknee * (c->q_set[l][BB_KNEE] - q[BB_NJOINT * l + BB_KNEE]) -
                    c->kkneed * qd[BB_NJOINT * l + BB_KNEE];
    u[l][BB_ANKLE] = a > c->floor ? a : c->floor;
  }
  return 0;
}

/* Experiment 3 on the planar root in the balance posture and a data block under this
 * controller, started after a horizontal push of `impulse` [N s] at the trunk (the trunk's
 * forward speed changed by impulse / total mass); 0 or -1 with a message. */
static int balance_control_setup(bb_sim_model *m, bb_sim_data **d, balance_control *c,
                                 double impulse) {
  static const double posture[BB_NJOINT] = {-1.0, -2.0, 3.0};
  char msg[512], name[64];
  double *x0, mass;
  bb_sim_ctrl *ctrl;
  int l, j, i, n;
  if (bb_sim_default(m, 3, NULL, msg, sizeof msg) != BB_OK) {
    fprintf(stderr, "balance_control: %s\n", msg);
    return -1;
  }
  m->trunk_mode = BB_TRUNK_PLANAR;
  m->setpoint_rule = BB_SETPOINT_BALANCE;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      m->posture_stretched[l][j] = m->posture_bent[l][j] =
          posture[j] * 3.14159265358979323846 / 180.0;
  if (bb_sim_setup(m, msg, sizeof msg) != BB_OK ||
      (*d = bb_sim_data_create(m, msg, sizeof msg)) == NULL) {
    fprintf(stderr, "balance_control: %s\n", msg);
    return -1;
  }
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      c->theta_set[l][j] = m->theta_stretched[l][j];
      c->q_set[l][j] = m->posture_stretched[l][j];
    }
  /* The push: the trunk's forward speed, every other entry of the initial state as it is. */
  n = bb_sim_nstate(m);
  x0 = malloc((size_t)n * sizeof(double));
  if (x0 == NULL || bb_sim_initial_state(m, x0, msg, sizeof msg) != BB_OK) {
    fprintf(stderr, "balance_control: initial state: %s\n", x0 ? msg : "out of memory");
    free(x0);
    return -1;
  }
  mass = m->trunk_mass;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) mass += m->seg_mass[l][j];
  for (i = 0; i < n; i++) {
    bb_sim_state_name(m, i, name, sizeof name);
    if (strncmp(name, "xdot ", 5) == 0) x0[i] += impulse / mass; /* "xdot (hip forward speed)" */
  }
  ctrl = bb_sim_data_ctrl(*d);
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      ctrl->mode[l][j] = BB_CTRL_INTERPOLATED;
      ctrl->theta[l][j] = c->theta_set[l][j];
      ctrl->thetadot[l][j] = 0.0;
    }
  if (bb_sim_reset(m, *d, x0) != BB_OK) {
    fprintf(stderr, "balance_control: reset: %s\n", bb_sim_data_error(*d));
    free(x0);
    return -1;
  }
  free(x0);
  bb_sim_set_control(*d, balance_control_step, c);
  return 0;
}

#endif /* BALANCE_CONTROL_H */
