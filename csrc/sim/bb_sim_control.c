/*
 * Control of the simulator's motors: the reference each motor tracks, the law that turns it
 * into a voltage, and tabulated trajectories.
 *
 * The layer answers one question for the rest of the simulator: what voltage does motor (l, j)
 * demand at (t, theta, thetadot), and how does that demand change with the motor's own angle
 * and speed (bbs_command; the integrator's Jacobian needs the latter). The reference comes from
 * the mode (bbtControl): the built-in motion between the postures' set-points, a tabulated
 * trajectory, or a set-point written between steps; the law is the PD law, or no law at all
 * for a voltage input. Saturation happens in the motor (bb_sim_actuator.c), so every mode
 * honours the supply limit in the same place.
 *
 * The PD gains have two readings (gain_unit, bbtGainUnit): V/rad and V s/rad, the law's output
 * the voltage u = kp e + kd edot; or N m/rad and N m s/rad of a torque loop, its output the
 * motor torque tau = kp e + kd edot realised through the current, i = tau / k_t, by the voltage
 * u = R / k_t (kp e + kd edot) + k_v thetadot (eq. (1)). The integrator only sees u and its
 * partials -du/dtheta = R kp / k_t and -du/dthetadot = R kd / k_t - k_v: the rotor's block of
 * the W-matrix is then kp, kd (the back-EMF cancels while the loop is not saturated), and the
 * error norm's armature voltage (kp' err_theta + (kd' + k_v) err_thetadot) is R / k_t times
 * the torque error. Nothing else changes.
 *
 * The angle and speed a law reads are the motor's (bbs_motor_angle): the rotor's, or the
 * joint's for a direct motor, whose built-in set-points are then the postures themselves and
 * whose references (trajectories, set-points) are joint angles. A none motor has no control:
 * its command is 0 V with no reference.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/bb_internal.h"
#include "core/bb_math.h"
#include "sim/bb_sim_internal.h"

#define PI 3.14159265358979323846

/* ---- the built-in reference -------------------------------------------------------------- */

void bbs_builtin_reference(const bb_sim_model *m, int l, double t, double theta[BB_NJOINT],
                           double thetadot[BB_NJOINT]) {
  double s, c, w;
  int j;
  if (m->trajectory_skew == 0.5) {
    /* A raised cosine between the two set-points: stretched at phase 0, bent at phase 1/2. */
    w = 2.0 * PI / m->period;
    bbu_sincos_fast(w * t + 2.0 * PI * m->phase[l], &s, &c); /* bbu_sincos, inline */
  } else {
    bbs_skewed_phase(m->trajectory_skew, m->period, t / m->period + m->phase[l], &c, &s, &w);
  }
  for (j = 0; j < BB_NJOINT; j++)
    bbs_raised_cosine(m->theta_stretched[l][j], m->theta_bent[l][j], c, s, w, &theta[j],
                      &thetadot[j]);
}

int bb_sim_builtin_reference(const bb_sim_model *m, double t, double theta[BB_NLEG][BB_NJOINT],
                             double thetadot[BB_NLEG][BB_NJOINT]) {
  int l;
  if (m == NULL || theta == NULL || thetadot == NULL) return BB_ERR_NULL;
  if (!m->ready) return BB_ERR_INVALID;
  if (!bbu_finite(t)) return BB_ERR_NONFINITE;
  if (fabs(t) > bb_sim_max_duration(m)) return BB_ERR_RANGE;
  for (l = 0; l < BB_NLEG; l++) bbs_builtin_reference(m, l, t, theta[l], thetadot[l]);
  return BB_OK;
}

/* ---- tabulated trajectories -------------------------------------------------------------- */

/* Knots t[0..nk) (periodic: the closing knot t[0] + period appended, its values those of knot
 * 0), values y and second derivatives m2, nk x BB_NMOTOR each. */
struct bb_sim_trajectory {
  int nk;
  double period;
  double *t, *y, *m2;
};

/* Solve the tridiagonal system a[i] x[i-1] + b[i] x[i] + c[i] x[i+1] = d[i], i < n (a[0] and
 * c[n-1] unused) for the strided vector d (stride s) in place; cp: n doubles of work. The
 * systems here are diagonally dominant, so no pivoting is needed. */
static void thomas(int n, const double *a, const double *b, const double *c, double *cp,
                   double *d, int s) {
  int i;
  cp[0] = c[0] / b[0];
  d[0] /= b[0];
  for (i = 1; i < n; i++) {
    const double den = b[i] - a[i] * cp[i - 1];
    cp[i] = i < n - 1 ? c[i] / den : 0.0;
    d[i * s] = (d[i * s] - a[i] * d[(i - 1) * s]) / den;
  }
  for (i = n - 2; i >= 0; i--) d[i * s] -= cp[i] * d[(i + 1) * s];
}

/* The spline's second derivatives, column by column: with zero end slopes (clamped) or
 * periodic over n distinct knots (the cyclic system by Sherman-Morrison; two knots directly).
 * h[i] = t[i + 1] - t[i] for i < n - 1, and for the periodic spline h[n - 1] closes the loop.
 * work: 5 n doubles. */
static void spline_solve(int n, int periodic, const double *h, const double *y, double *m2,
                         double *work) {
  double *a = work, *b = work + n, *c = work + 2 * n, *cp = work + 3 * n, *z = work + 4 * n;
  int i, k;
  for (i = 0; i < n; i++) {
    const double hp = i > 0 ? h[i - 1] : (periodic ? h[n - 1] : 0.0);
    const double hn = i < n - 1 || periodic ? h[i] : 0.0;
    a[i] = hp;
    b[i] = 2.0 * (hp + hn);
    c[i] = hn;
  }
  for (k = 0; k < BB_NMOTOR; k++)
    for (i = 0; i < n; i++) {
      const int ip = i > 0 ? i - 1 : n - 1, in = i < n - 1 ? i + 1 : 0;
      const double yi = y[i * BB_NMOTOR + k];
      const double sn = (i < n - 1 || periodic) ? (y[in * BB_NMOTOR + k] - yi) / h[i] : 0.0;
      const double sp = (i > 0 || periodic) ? (yi - y[ip * BB_NMOTOR + k]) / h[ip] : 0.0;
      m2[i * BB_NMOTOR + k] = 6.0 * (sn - sp);
    }
  if (!periodic) {
    for (k = 0; k < BB_NMOTOR; k++) thomas(n, a, b, c, cp, m2 + k, BB_NMOTOR);
    return;
  }
  if (n == 2) {
    /* Both rows couple the two knots through both segments: a 2 x 2 system. */
    const double hs = h[0] + h[1];
    for (k = 0; k < BB_NMOTOR; k++) {
      const double r0 = m2[k], r1 = m2[BB_NMOTOR + k];
      m2[k] = (2.0 * r0 - r1) / (3.0 * hs);
      m2[BB_NMOTOR + k] = (2.0 * r1 - r0) / (3.0 * hs);
    }
    return;
  }
  {
    /* Cyclic: corners alpha (row n-1, column 0) = c[n-1] and beta (row 0, column n-1) = a[0];
     * solve the tridiagonal part with b[0] - gamma and b[n-1] - alpha beta / gamma for the
     * right-hand side and for u = (gamma, 0, ..., 0, alpha), then correct. */
    const double alpha = c[n - 1], beta = a[0], gamma = -b[0];
    double fz;
    b[0] -= gamma;
    b[n - 1] -= alpha * beta / gamma;
    for (i = 0; i < n; i++) z[i] = 0.0;
    z[0] = gamma;
    z[n - 1] = alpha;
    thomas(n, a, b, c, cp, z, 1);
    fz = 1.0 + z[0] + beta * z[n - 1] / gamma;
    for (k = 0; k < BB_NMOTOR; k++) {
      double *xk = m2 + k, f;
      thomas(n, a, b, c, cp, xk, BB_NMOTOR);
      f = (xk[0] + beta * xk[(n - 1) * BB_NMOTOR] / gamma) / fz;
      for (i = 0; i < n; i++) xk[i * BB_NMOTOR] -= f * z[i];
    }
  }
}

static int check_table(int n, const double *t, const double *theta, double period,
                       char *errbuf, size_t errlen) {
  int i, k;
  if (t == NULL || theta == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "t, theta: NULL");
  if (n < 2)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "n: a trajectory needs at least 2 knots (got %d)",
                     n);
  if (!bbu_finite(period) || period < 0.0 || period > BB_SIM_MAX_TIME)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "period: must be finite, >= 0 and <= %g s (got %g)", BB_SIM_MAX_TIME, period);
  for (i = 0; i < n; i++) {
    if (!bbu_finite(t[i]))
      return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "t[%d]: must be finite (got %g)", i, t[i]);
    /* Far apart knots overflow the spline's h^2 (NaN between them). */
    if (fabs(t[i]) > BB_SIM_MAX_TIME)
      return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                       "t[%d]: must be within +-%g s (BB_SIM_MAX_TIME; got %g)", i,
                       BB_SIM_MAX_TIME, t[i]);
    if (i > 0 && !(t[i] > t[i - 1]))
      return bbu_error(BB_ERR_RANGE, errbuf, errlen, "t[%d]: must be > t[%d] (%g <= %g)", i,
                       i - 1, t[i], t[i - 1]);
    for (k = 0; k < BB_NMOTOR; k++)
      if (!bbu_finite(theta[i * BB_NMOTOR + k]))
        return bbu_error(BB_ERR_NONFINITE, errbuf, errlen,
                         "theta[%d][%d][%d]: must be finite (got %g)", i, k / BB_NJOINT,
                         k % BB_NJOINT, theta[i * BB_NMOTOR + k]);
      else if (fabs(theta[i * BB_NMOTOR + k]) > BB_MAX_ANGLE)
        return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                         "theta[%d][%d][%d]: must be within +-%g rad (BB_MAX_ANGLE; got %g)", i,
                         k / BB_NJOINT, k % BB_NJOINT, BB_MAX_ANGLE, theta[i * BB_NMOTOR + k]);
  }
  if (period > 0.0 && !(t[n - 1] - t[0] < period))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "period: must be > t[n-1] - t[0] = %g for a periodic trajectory (got %g)",
                     t[n - 1] - t[0], period);
  return BB_OK;
}

/* The largest |speed| of the spline's motor k on segment i (t[i], t[i + 1]): at its ends and
 * where the acceleration, linear in between, changes sign. NaN or inf when not finite. */
static double segment_speed(const bb_sim_trajectory *tr, int i, int k) {
  const double h = tr->t[i + 1] - tr->t[i];
  const double y0 = tr->y[i * BB_NMOTOR + k], y1 = tr->y[(i + 1) * BB_NMOTOR + k];
  const double m0 = tr->m2[i * BB_NMOTOR + k], m1 = tr->m2[(i + 1) * BB_NMOTOR + k];
  const double slope = (y1 - y0) / h;
  double v = fmax(fabs(slope - h * m0 / 3.0 - h * m1 / 6.0),
                  fabs(slope + h * m0 / 6.0 + h * m1 / 3.0));
  /* With A = (t[i+1] - t) / h the acceleration A m0 + (1 - A) m1 vanishes at m1 / (m1 - m0). */
  if (m0 != m1) {
    const double A = m1 / (m1 - m0), B = 1.0 - A;
    if (A > 0.0 && A < 1.0)
      v = fmax(v, fabs(slope - (3.0 * A * A - 1.0) / 6.0 * h * m0 +
                       (3.0 * B * B - 1.0) / 6.0 * h * m1));
  }
  return bbu_finite(v) ? v : INFINITY;
}

bb_sim_trajectory *bb_sim_trajectory_create(int n, const double *t, const double *theta,
                                            double period, char *errbuf, size_t errlen) {
  bb_sim_trajectory *tr;
  double *work, *h;
  int i, nk;
  if (check_table(n, t, theta, period, errbuf, errlen) != BB_OK) return NULL;
  nk = period > 0.0 ? n + 1 : n;
  tr = malloc(sizeof *tr + (size_t)nk * (1 + 2 * BB_NMOTOR) * sizeof(double));
  work = malloc(6 * (size_t)nk * sizeof(double));
  if (tr == NULL || work == NULL) {
    free(tr);
    free(work);
    bbu_error(BB_ERR_NOMEM, errbuf, errlen, "trajectory: out of memory (%d knots)", n);
    return NULL;
  }
  tr->nk = nk;
  tr->period = period;
  tr->t = (double *)(tr + 1);
  tr->y = tr->t + nk;
  tr->m2 = tr->y + (size_t)nk * BB_NMOTOR;
  memcpy(tr->t, t, (size_t)n * sizeof(double));
  memcpy(tr->y, theta, (size_t)n * BB_NMOTOR * sizeof(double));
  if (period > 0.0) { /* the closing knot */
    tr->t[n] = t[0] + period;
    memcpy(tr->y + (size_t)n * BB_NMOTOR, theta, BB_NMOTOR * sizeof(double));
  }
  h = work + 5 * nk;
  for (i = 0; i < nk - 1; i++) h[i] = tr->t[i + 1] - tr->t[i];
  spline_solve(n, period > 0.0, h, tr->y, tr->m2, work);
  if (period > 0.0) memcpy(tr->m2 + (size_t)n * BB_NMOTOR, tr->m2, BB_NMOTOR * sizeof(double));
  free(work);
  /* Knots too close for their angles give a speed beyond the structures' range (1e-300 s
   * apart: infinite), and the PD law an overflowing demand. */
  for (i = 0; i < nk - 1; i++) {
    int k;
    for (k = 0; k < BB_NMOTOR; k++) {
      const double v = segment_speed(tr, i, k);
      if (!(v <= BB_MAX_RATE)) {
        bbu_error(BB_ERR_RANGE, errbuf, errlen,
                  "theta: the spline of motor [%d][%d] reaches a speed of %g rad/s between "
                  "t = %g and %g s, beyond BB_MAX_RATE = %g rad/s (knots too close for their "
                  "angles)", k / BB_NJOINT, k % BB_NJOINT, v, tr->t[i], tr->t[i + 1],
                  BB_MAX_RATE);
        free(tr);
        return NULL;
      }
    }
  }
  if (errbuf && errlen) errbuf[0] = '\0';
  return tr;
}

void bb_sim_trajectory_free(bb_sim_trajectory *tr) { free(tr); }

/* The reference of the motors k0 .. k0 + nmot - 1 at time t. */
static void trajectory_eval(const bb_sim_trajectory *tr, double t, int k0, int nmot,
                            double *theta, double *thetadot) {
  const int nk = tr->nk;
  int lo = 0, hi = nk - 1, k;
  double h, A, B;
  if (tr->period > 0.0) {
    t = tr->t[0] + fmod(t - tr->t[0], tr->period);
    if (t < tr->t[0]) t += tr->period;
    if (t >= tr->t[nk - 1]) t = tr->t[0]; /* fmod rounding at the period's end */
  } else if (t <= tr->t[0] || t >= tr->t[nk - 1]) {
    const double *y = tr->y + (size_t)(t <= tr->t[0] ? 0 : nk - 1) * BB_NMOTOR;
    for (k = 0; k < nmot; k++) {
      theta[k] = y[k0 + k];
      thetadot[k] = 0.0;
    }
    return;
  }
  while (hi - lo > 1) { /* t[lo] <= t < t[hi] */
    const int mid = (lo + hi) / 2;
    if (tr->t[mid] <= t)
      lo = mid;
    else
      hi = mid;
  }
  h = tr->t[hi] - tr->t[lo];
  A = (tr->t[hi] - t) / h;
  B = 1.0 - A;
  for (k = 0; k < nmot; k++) {
    const double y0 = tr->y[lo * BB_NMOTOR + k0 + k], y1 = tr->y[hi * BB_NMOTOR + k0 + k];
    const double m0 = tr->m2[lo * BB_NMOTOR + k0 + k], m1 = tr->m2[hi * BB_NMOTOR + k0 + k];
    theta[k] = A * y0 + B * y1 + ((A * A * A - A) * m0 + (B * B * B - B) * m1) * (h * h) / 6.0;
    thetadot[k] = (y1 - y0) / h - (3.0 * A * A - 1.0) / 6.0 * h * m0 +
                  (3.0 * B * B - 1.0) / 6.0 * h * m1;
  }
}

void bb_sim_trajectory_eval(const bb_sim_trajectory *tr, double t,
                            double theta[BB_NLEG][BB_NJOINT], double thetadot[BB_NLEG][BB_NJOINT]) {
  double th[BB_NMOTOR], thd[BB_NMOTOR];
  int l, j;
  if (tr == NULL) return;
  trajectory_eval(tr, t, 0, BB_NMOTOR, th, thd);
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      if (theta) theta[l][j] = th[BB_NJOINT * l + j];
      if (thetadot) thetadot[l][j] = thd[BB_NJOINT * l + j];
    }
}

/* ---- control inputs and laws ------------------------------------------------------------- */

void bbs_control_builtin(bb_sim_ctrl *c) {
  memset(c, 0, sizeof *c);
  c->trajectory = NULL;
}

int bbs_control_held(const bbs_inputs *in) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      if (in->ctrl.mode[l][j] >= BB_CTRL_SETPOINT) return 1;
  return 0;
}

int bbs_control_check(const bb_sim_ctrl *c, char *errbuf, size_t errlen) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const int mode = c->mode[l][j];
      const int point = mode == BB_CTRL_SETPOINT || mode == BB_CTRL_INTERPOLATED;
      if (mode < BB_CTRL_BUILTIN || mode > BB_CTRL_VOLTAGE)
        return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                         "ctrl.mode[%d][%d]: must be 0 (built-in), 1 (trajectory), 2 (set-point), "
                         "3 (interpolated) or 4 (voltage), got %d", l, j, mode);
      if (mode == BB_CTRL_TRAJECTORY && c->trajectory == NULL)
        return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                         "ctrl.trajectory: motor [%d][%d] follows a trajectory, but none is set",
                         l, j);
      if (point && !bbu_finite(c->theta[l][j]))
        return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "ctrl.theta[%d][%d]: must be finite "
                         "(got %g)", l, j, c->theta[l][j]);
      if (point && !bbu_finite(c->thetadot[l][j]))
        return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "ctrl.thetadot[%d][%d]: must be "
                         "finite (got %g)", l, j, c->thetadot[l][j]);
      /* Within the motor's documented range, so that the PD law's demand stays finite (a
       * set-point of 1e308 rad demanded an infinite voltage). */
      if (point && fabs(c->theta[l][j]) > BB_MAX_ANGLE)
        return bbu_error(BB_ERR_RANGE, errbuf, errlen, "ctrl.theta[%d][%d]: must lie within "
                         "+-%g rad (BB_MAX_ANGLE; got %g)", l, j, BB_MAX_ANGLE, c->theta[l][j]);
      if (point && fabs(c->thetadot[l][j]) > BB_MAX_RATE)
        return bbu_error(BB_ERR_RANGE, errbuf, errlen, "ctrl.thetadot[%d][%d]: must lie within "
                         "+-%g rad/s (BB_MAX_RATE; got %g)", l, j, BB_MAX_RATE,
                         c->thetadot[l][j]);
      if (mode == BB_CTRL_VOLTAGE && !bbu_finite(c->voltage[l][j]))
        return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "ctrl.voltage[%d][%d]: must be "
                         "finite (got %g)", l, j, c->voltage[l][j]);
    }
  return BB_OK;
}

/* The interpolated reference of motor (l, j) at time t: on its Hermite segment, or on at the
 * written speed after it. */
#define BBS_MIN_SEGMENT 1e-12 /* s */

static void interpolated(const bbs_inputs *in, int l, int j, double t, double *theta,
                         double *thetadot) {
  const double b = in->ctrl.theta[l][j], bd = in->ctrl.thetadot[l][j];
  /* A segment shorter than BBS_MIN_SEGMENT (a step of 5e-324 s) is reached at once: its cubic
   * would need speeds beyond any double. */
  if (!(t < in->tb) || !(in->tb - in->ta > BBS_MIN_SEGMENT)) {
    *theta = b + bd * (t - in->tb);
    *thetadot = bd;
    return;
  }
  {
    const double H = in->tb - in->ta, s = (t - in->ta) / H, s2 = s * s, s3 = s2 * s;
    const double a = in->a[l][j], ad = in->adot[l][j];
    *theta = (2 * s3 - 3 * s2 + 1) * a + (s3 - 2 * s2 + s) * H * ad + (3 * s2 - 2 * s3) * b +
             (s3 - s2) * H * bd;
    *thetadot = ((6 * s2 - 6 * s) * (a - b)) / H + (3 * s2 - 4 * s + 1) * ad +
                (3 * s2 - 2 * s) * bd;
  }
}

/* A none motor has nothing to control: 0 V, no reference. */
static BBS_NOINLINE void control_absent(const bb_sim_model *m, int l, bbs_command cmd[BB_NJOINT]) {
  int j;
  for (j = 0; j < BB_NJOINT; j++)
    if (m->motor_kind[l][j] == BB_MOTOR_NONE) {
      cmd[j].u = cmd[j].kp = cmd[j].kd = 0.0;
      cmd[j].theta_ref = cmd[j].thetadot_ref = NAN;
    }
}

void bbs_control_leg(const bb_sim_model *m, const bbs_inputs *in, int l, double t,
                     const double theta[BB_NJOINT], const double thetadot[BB_NJOINT],
                     bbs_command cmd[BB_NJOINT]) {
  static const int builtin[BB_NJOINT] = {BB_CTRL_BUILTIN, BB_CTRL_BUILTIN, BB_CTRL_BUILTIN};
  const bb_sim_ctrl *c = in ? &in->ctrl : NULL;
  const int *mode = c ? c->mode[l] : builtin;
  double ref[BB_NJOINT], refd[BB_NJOINT];
  int j;
  /* The references of the leg, once per source. */
  if (mode[0] == BB_CTRL_BUILTIN || mode[1] == BB_CTRL_BUILTIN || mode[2] == BB_CTRL_BUILTIN)
    bbs_builtin_reference(m, l, t, ref, refd);
  if (mode[0] == BB_CTRL_TRAJECTORY || mode[1] == BB_CTRL_TRAJECTORY ||
      mode[2] == BB_CTRL_TRAJECTORY) {
    double tref[BB_NJOINT], trefd[BB_NJOINT];
    trajectory_eval(c->trajectory, t, BB_NJOINT * l, BB_NJOINT, tref, trefd);
    for (j = 0; j < BB_NJOINT; j++)
      if (mode[j] == BB_CTRL_TRAJECTORY) {
        ref[j] = tref[j];
        refd[j] = trefd[j];
      }
  }
  for (j = 0; j < BB_NJOINT; j++) {
    if (mode[j] == BB_CTRL_VOLTAGE) {
      cmd[j].u = c->voltage[l][j];
      cmd[j].kp = cmd[j].kd = 0.0;
      cmd[j].theta_ref = cmd[j].thetadot_ref = NAN;
      continue;
    }
    if (mode[j] == BB_CTRL_SETPOINT) {
      ref[j] = c->theta[l][j];
      refd[j] = c->thetadot[l][j];
    } else if (mode[j] == BB_CTRL_INTERPOLATED) {
      interpolated(in, l, j, t, &ref[j], &refd[j]);
    }
    /* The PD law on the motor angle (Table IV's gains). */
    cmd[j].u = m->kp[l][j] * (ref[j] - theta[j]) + m->kd[l][j] * (refd[j] - thetadot[j]);
    cmd[j].kp = m->kp[l][j];
    cmd[j].kd = m->kd[l][j];
    if (m->gain_unit == BB_GAIN_TORQUE) {
      /* Its output is the motor torque: the voltage that drives the current tau / k_t. */
      const double g = m->motor_resistance[l][j] / m->motor_kt[l][j];
      cmd[j].u = g * cmd[j].u + m->motor_kv[l][j] * thetadot[j];
      cmd[j].kp = g * m->kp[l][j];
      cmd[j].kd = g * m->kd[l][j] - m->motor_kv[l][j];
    }
    cmd[j].theta_ref = ref[j];
    cmd[j].thetadot_ref = refd[j];
  }
  if (!m->all_sea) control_absent(m, l, cmd);
}

/* Whether both legs' inputs are equal bit for bit (bbs_inputs.legs_alike). */
static int legs_alike(const bbs_inputs *in) {
  int j;
  for (j = 0; j < BB_NJOINT; j++)
    if (in->ctrl.mode[0][j] != in->ctrl.mode[1][j] || in->ctrl.mode[0][j] == BB_CTRL_TRAJECTORY)
      return 0;
  return bbs_same(in->ctrl.theta[0], in->ctrl.theta[1], BB_NJOINT) &&
         bbs_same(in->ctrl.thetadot[0], in->ctrl.thetadot[1], BB_NJOINT) &&
         bbs_same(in->ctrl.voltage[0], in->ctrl.voltage[1], BB_NJOINT) &&
         bbs_same(in->a[0], in->a[1], BB_NJOINT) &&
         bbs_same(in->adot[0], in->adot[1], BB_NJOINT);
}

void bbs_inputs_update(const bb_sim_model *m, bbs_inputs *in, const bb_sim_ctrl *c, double t,
                       double t_next, const double *x) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++) {
    double th[BB_NJOINT], thd[BB_NJOINT];
    bbs_command cmd[BB_NJOINT];
    for (j = 0; j < BB_NJOINT; j++) {
      th[j] = x[bbs_motor_angle(m, l, j)];
      thd[j] = x[bbs_motor_speed(m, l, j)];
    }
    /* Where the references are now, under the inputs so far. */
    bbs_control_leg(m, in, l, t, th, thd, cmd);
    for (j = 0; j < BB_NJOINT; j++) {
      const int voltage = isnan(cmd[j].theta_ref);
      in->a[l][j] = voltage ? th[j] : cmd[j].theta_ref;
      in->adot[l][j] = voltage ? thd[j] : cmd[j].thetadot_ref;
    }
  }
  in->ta = t;
  in->tb = t_next;
  in->ctrl = *c;
  in->legs_alike = legs_alike(in);
}
