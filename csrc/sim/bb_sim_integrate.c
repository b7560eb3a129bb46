/*
 * Time integration of the simulator, dense output, sampling and the paper's metrics.
 *
 * The default integrator is the Rosenbrock-W method ROS34PW2 (Rang and Angermann 2005;
 * coefficients as in PETSc's TSROSWRA34PW2): order 3 with an embedded order-2 error estimate,
 * L-stable and stiffly accurate, linearly implicit in an approximate Jacobian J. A W-method
 * keeps its order with any J, so J holds only the stiff, cheap part of the dynamics: per rotor
 * the 2 x 2 block of the PD controller, back-EMF and elastic load (damping up to 1e4 /s with
 * Table IV's hip gains), per joint its own stiffness and damping over its own inertia. The
 * W-matrix I - h gamma J is then block diagonal with 2 x 2 blocks. The explicit
 * Dormand-Prince 5(4) and classical RK4 are there for cross-checks and convergence studies.
 *
 * Between accepted steps, outputs and metrics are sampled from the cubic Hermite interpolant
 * of the step's end points and derivatives (third order, free: the end derivative is the
 * next step's first stage).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

#define MAXS BB_SIM_MAXSTATE

/* ---- initial state ----------------------------------------------------------------------- */

int bb_sim_initial_state(const bb_sim_model *m, double *x, char *errbuf, size_t errlen) {
  int l, j, c;
  if (m == NULL || x == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  if (!m->ready)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "model: call bb_sim_setup first");
  memset(x, 0, (size_t)m->nstate * sizeof(double));
  for (l = 0; l < BB_NLEG; l++) {
    /* Each leg starts where its desired motion starts (phase offsets included). */
    const double s = 0.5 * (1.0 - cos(2.0 * 3.14159265358979323846 * m->phase[l]));
    double th[BB_NJOINT], thd[BB_NJOINT];
    bbs_desired_leg(m, l, 0.0, th, thd);
    for (j = 0; j < BB_NJOINT; j++) {
      x[bbs_q(m, l, j)] = m->posture_stretched[l][j] +
                          s * (m->posture_bent[l][j] - m->posture_stretched[l][j]);
      x[bbs_th(m, l, j)] = th[j];
      x[bbs_thd(m, l, j)] = thd[j];
    }
  }
  if (m->trunk_mode == BB_TRUNK_VERTICAL) {
    if (m->trunk_height > 0.0) {
      x[0] = m->trunk_height;
    } else {
      /* Lowest contact point on the ground. */
      double pos[BBS_NCONTACT][2], low = 1e300;
      x[0] = 0.0;
      bbs_contact_points(m, x, pos);
      for (c = 0; c < BBS_NCONTACT; c++)
        if (pos[c][1] < low) low = pos[c][1];
      x[0] = -low;
    }
  }
  return BB_OK;
}

/* ---- the W-matrix of ROS34PW2 ------------------------------------------------------------ */

/* The frozen Jacobian approximation J of one step: every second-order coordinate (a joint or
 * a rotor) with position index ip and speed index iv contributes the 2 x 2 block
 * [[0, 1], [-a, -b]] (a, b >= 0: the stiffness and damping of its own equation, divided by its
 * own inertia); everything else is 0. W = I - h gamma J is then solved block by block. */
typedef struct wmat {
  int n2;                       /* second-order coordinates */
  int ip[7 + BB_NMOTOR], iv[7 + BB_NMOTOR];
  double a[7 + BB_NMOTOR], b[7 + BB_NMOTOR];
  double hg;                    /* h gamma */
} wmat;

static void wmat_init(wmat *w, const bb_sim_model *m, const bbs_eval *e, double hg) {
  int i, l, j, k = 0;
  for (i = 0; i < m->nq; i++, k++) {
    w->ip[k] = i;
    w->iv[k] = m->nq + i;
    w->a[k] = e->link_stiffness[i] > 0.0 ? e->link_stiffness[i] / e->mass[i][i] : 0.0;
    w->b[k] = e->link_damping[i] / e->mass[i][i];
  }
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++, k++) {
      w->ip[k] = bbs_th(m, l, j);
      w->iv[k] = bbs_thd(m, l, j);
      w->a[k] = e->rotor_a[l][j];
      w->b[k] = e->rotor_b[l][j];
    }
  w->n2 = k;
  w->hg = hg;
}

/* y = J u. */
static void wmat_jmul(const wmat *w, int n, const double *u, double *y) {
  int i, k;
  for (i = 0; i < n; i++) y[i] = 0.0;
  for (k = 0; k < w->n2; k++) {
    y[w->ip[k]] = u[w->iv[k]];
    y[w->iv[k]] = -w->a[k] * u[w->ip[k]] - w->b[k] * u[w->iv[k]];
  }
}

/* r = W^-1 r: per block [[1, -hg], [hg a, 1 + hg b]]. */
static void wmat_solve(const wmat *w, double *r) {
  const double hg = w->hg;
  int k;
  for (k = 0; k < w->n2; k++) {
    const int ip = w->ip[k], iv = w->iv[k];
    const double kv = (r[iv] - hg * w->a[k] * r[ip]) / (1.0 + hg * w->b[k] + hg * hg * w->a[k]);
    r[iv] = kv;
    r[ip] += hg * kv;
  }
}

/* ---- steppers ---------------------------------------------------------------------------- */

/* ROS34PW2 (PETSc TSROSWRA34PW2). */
static const double RW_G = 4.3586652150845900e-01;
static const double RW_A[4][3] = {{0, 0, 0},
                                  {8.7173304301691801e-01, 0, 0},
                                  {8.4457060015369423e-01, -1.1299064236484185e-01, 0},
                                  {0, 0, 1.0}};
static const double RW_GAM[4][3] = {{0, 0, 0},
                                    {-8.7173304301691801e-01, 0, 0},
                                    {-9.0338057013044082e-01, 5.4180672388095326e-02, 0},
                                    {2.4212380706095346e-01, -1.2232505839045147e+00,
                                     5.4526025533510214e-01}};
static const double RW_B[4] = {2.4212380706095346e-01, -1.2232505839045147e+00,
                               1.5452602553351020e+00, 4.3586652150845900e-01};
static const double RW_BH[4] = {3.7810903145819369e-01, -9.6042292212423178e-02, 0.5,
                                2.1793326075422950e-01};

/* Integrator state shared by the steppers. */
typedef struct stepper {
  const bb_sim_model *m;
  int n;
  double t, h;
  double x[MAXS], f[MAXS]; /* state and derivative at t */
  bbs_eval e;              /* evaluation at (t, x) */
  double x1[MAXS], f1[MAXS], err[MAXS];
  bbs_eval e1;
  long nrhs;
} stepper;

static int rhs(stepper *s, double t, const double *x, bbs_eval *e, double *f) {
  s->nrhs++;
  return bbs_evaluate(s->m, t, x, e, f);
}

/* One ROS34PW2 step of size s->h from (t, x): x1, err; f1/e1 at the end. */
static int step_rosw(stepper *s, int want_err) {
  const int n = s->n;
  const double h = s->h;
  double k[4][MAXS], y[MAXS], u[MAXS], ju[MAXS], fy[MAXS];
  bbs_eval etmp;
  wmat w;
  int i, st, j, rc;
  wmat_init(&w, s->m, &s->e, h * RW_G);
  for (st = 0; st < 4; st++) {
    double c = 0.0;
    for (i = 0; i < n; i++) {
      y[i] = s->x[i];
      u[i] = 0.0;
    }
    for (j = 0; j < st; j++) {
      c += RW_A[st][j];
      for (i = 0; i < n; i++) {
        y[i] += RW_A[st][j] * k[j][i];
        u[i] += RW_GAM[st][j] * k[j][i];
      }
    }
    if (st == 0) {
      memcpy(fy, s->f, (size_t)n * sizeof(double));
    } else if ((rc = rhs(s, s->t + c * h, y, &etmp, fy))) {
      return rc;
    }
    wmat_jmul(&w, n, u, ju);
    for (i = 0; i < n; i++) k[st][i] = h * (fy[i] + ju[i]);
    wmat_solve(&w, k[st]);
  }
  for (i = 0; i < n; i++) {
    double xi = s->x[i], ei = 0.0;
    for (st = 0; st < 4; st++) {
      xi += RW_B[st] * k[st][i];
      ei += (RW_B[st] - RW_BH[st]) * k[st][i];
    }
    s->x1[i] = xi;
    s->err[i] = want_err ? ei : 0.0;
  }
  return rhs(s, s->t + h, s->x1, &s->e1, s->f1);
}

/* Dormand-Prince 5(4), FSAL. */
static const double DP_C[7] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
static const double DP_A[7][6] = {
    {0, 0, 0, 0, 0, 0},
    {1.0 / 5, 0, 0, 0, 0, 0},
    {3.0 / 40, 9.0 / 40, 0, 0, 0, 0},
    {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0, 0},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0, 0},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656, 0},
    {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
static const double DP_E[7] = {71.0 / 57600, 0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200,
                               22.0 / 525, -1.0 / 40};

static int step_dp5(stepper *s) {
  const int n = s->n;
  const double h = s->h;
  double k[7][MAXS], y[MAXS];
  bbs_eval etmp;
  int i, st, j, rc;
  memcpy(k[0], s->f, (size_t)n * sizeof(double));
  for (st = 1; st < 7; st++) {
    for (i = 0; i < n; i++) {
      double yi = s->x[i];
      for (j = 0; j < st; j++) yi += h * DP_A[st][j] * k[j][i];
      y[i] = yi;
    }
    if (st == 6) {
      memcpy(s->x1, y, (size_t)n * sizeof(double));
      if ((rc = rhs(s, s->t + h, s->x1, &s->e1, s->f1))) return rc;
      memcpy(k[6], s->f1, (size_t)n * sizeof(double));
    } else if ((rc = rhs(s, s->t + DP_C[st] * h, y, &etmp, k[st]))) {
      return rc;
    }
  }
  for (i = 0; i < n; i++) {
    double ei = 0.0;
    for (st = 0; st < 7; st++) ei += DP_E[st] * k[st][i];
    s->err[i] = h * ei;
  }
  return BB_OK;
}

static int step_rk4(stepper *s) {
  const int n = s->n;
  const double h = s->h;
  double k2[MAXS], k3[MAXS], k4[MAXS], y[MAXS];
  bbs_eval etmp;
  int i, rc;
  for (i = 0; i < n; i++) y[i] = s->x[i] + 0.5 * h * s->f[i];
  if ((rc = rhs(s, s->t + 0.5 * h, y, &etmp, k2))) return rc;
  for (i = 0; i < n; i++) y[i] = s->x[i] + 0.5 * h * k2[i];
  if ((rc = rhs(s, s->t + 0.5 * h, y, &etmp, k3))) return rc;
  for (i = 0; i < n; i++) y[i] = s->x[i] + h * k3[i];
  if ((rc = rhs(s, s->t + h, y, &etmp, k4))) return rc;
  for (i = 0; i < n; i++) {
    s->x1[i] = s->x[i] + h / 6.0 * (s->f[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    s->err[i] = 0.0;
  }
  return rhs(s, s->t + h, s->x1, &s->e1, s->f1);
}

/* Weighted RMS norm of the error estimate over the states, and the largest error of the
 * motors' armature voltages u - k_v thetadot relative to rtol of the supply voltage. The
 * latter matters: near its no-load speed a motor's current is the small difference of two
 * large voltages, so errors of the rotor speed that rtol allows become large errors of the
 * current and the consumed energy (and the PD controller amplifies them by kd). */
static double error_norm(const stepper *s, const double *atol) {
  const bb_sim_model *m = s->m;
  double sum = 0.0, worst = 0.0;
  int i, l, j;
  for (i = 0; i < s->n; i++) {
    const double sc = atol[i] + m->rtol * fmax(fabs(s->x[i]), fabs(s->x1[i]));
    const double r = s->err[i] / sc;
    sum += r * r;
  }
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const double d = m->kp[l][j] * s->err[bbs_th(m, l, j)] +
                       (m->kd[l][j] + m->motor_kv[l][j]) * s->err[bbs_thd(m, l, j)];
      const double r = fabs(d) / (m->rtol * m->voltage_limit);
      if (r > worst) worst = r;
    }
  return fmax(sqrt(sum / s->n), worst);
}

/* ---- metrics ----------------------------------------------------------------------------- */

typedef struct meter {
  double dt, skip, weight;
  long nsamp, contact[BB_NLEG];
  int airborne[BB_NLEG], counting[BB_NLEG];
  double foot_max[BB_NLEG], clear_sum[BB_NLEG], hip_max, apex_sum;
  int nclear[BB_NLEG], nflight;
  int in_contact, counting_contact;
  double grf_peak_cur, grf_peak_sum;
  int ngrf;
} meter;

static void meter_sample(meter *mt, bb_sim_metrics *out, double t, const bbs_obs *o) {
  double grf = 0.0;
  int l, j, c, any = 0;
  for (c = 0; c < BBS_NCONTACT; c++) grf += o->fn[c];
  grf /= mt->weight;
  if (grf > out->peak_grf) out->peak_grf = grf;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const double au = fabs(o->u[l][j]);
      if (au > out->max_voltage[l][j]) out->max_voltage[l][j] = au;
      if (au > out->max_abs_voltage) out->max_abs_voltage = au;
      if (fabs(o->u_command[l][j]) > out->max_command_voltage)
        out->max_command_voltage = fabs(o->u_command[l][j]);
    }
  if (t < mt->skip) return;
  mt->nsamp++;
  for (l = 0; l < BB_NLEG; l++) {
    const int touch = o->fn[2 * l] > 0.0 || o->fn[2 * l + 1] > 0.0;
    const double foot = fmin(o->height[2 * l], o->height[2 * l + 1]);
    any |= touch;
    for (j = 0; j < BB_NJOINT; j++)
      if (o->saturated[l][j]) out->time_at_limit[l][j] += mt->dt;
    if (touch) mt->contact[l]++;
    /* A flight phase counts once it has begun after the transient and when it ends. */
    if (!touch) {
      if (!mt->airborne[l]) {
        mt->airborne[l] = 1;
        mt->counting[l] = t > mt->skip + 0.5 * mt->dt;
        mt->foot_max[l] = foot;
        if (l == 0) mt->hip_max = o->hip_height;
      }
      if (foot > mt->foot_max[l]) mt->foot_max[l] = foot;
      if (l == 0 && o->hip_height > mt->hip_max) mt->hip_max = o->hip_height;
    } else if (mt->airborne[l]) {
      mt->airborne[l] = 0;
      if (mt->counting[l]) {
        mt->clear_sum[l] += mt->foot_max[l];
        mt->nclear[l]++;
        if (l == 0) {
          mt->apex_sum += mt->hip_max;
          mt->nflight++;
        }
      }
    }
  }
  /* Contact phases of the robot: their peak vertical force. */
  if (any) {
    if (!mt->in_contact) {
      mt->in_contact = 1;
      mt->counting_contact = t > mt->skip + 0.5 * mt->dt;
      mt->grf_peak_cur = 0.0;
    }
    if (grf > mt->grf_peak_cur) mt->grf_peak_cur = grf;
  } else if (mt->in_contact) {
    mt->in_contact = 0;
    if (mt->counting_contact) {
      mt->grf_peak_sum += mt->grf_peak_cur;
      mt->ngrf++;
    }
  }
}

static void meter_finish(const meter *mt, bb_sim_metrics *out) {
  int l;
  for (l = 0; l < BB_NLEG; l++) {
    out->duty_factor[l] = mt->nsamp ? (double)mt->contact[l] / (double)mt->nsamp : 0.0;
    out->ground_clearance[l] = mt->nclear[l] ? mt->clear_sum[l] / mt->nclear[l] : 0.0;
  }
  out->nflights = mt->nflight;
  out->hop_height = mt->nflight ? mt->apex_sum / mt->nflight - out->standing_height : 0.0;
  out->mean_peak_grf = mt->ngrf ? mt->grf_peak_sum / mt->ngrf : 0.0;
}

/* ---- the run ----------------------------------------------------------------------------- */

static void hermite(int n, double h, double s, const double *x0, const double *f0,
                    const double *x1, const double *f1, double *y) {
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  int i;
  for (i = 0; i < n; i++) y[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
}

/* Consumed energy, eq. (27) with positive power only, over the fractions [sa, sb] of a step
 * that starts at t0 with size h, by 2-point Gauss-Legendre quadrature (order 4, like the
 * interpolant) on its interpolant. */
static void energy_add(const stepper *s, double t0, double h, double sa, double sb,
                       double energy[BB_NLEG][BB_NJOINT]) {
  static const double node[2] = {0.5 - 0.28867513459481287, 0.5 + 0.28867513459481287};
  double xs[MAXS];
  int g, l, j;
  for (g = 0; g < 2; g++) {
    const double sg = sa + (sb - sa) * node[g];
    double power[BB_NLEG][BB_NJOINT];
    hermite(s->n, h, sg, s->x, s->f, s->x1, s->f1, xs);
    bbs_power(s->m, t0 + sg * h, xs, power);
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++)
        if (power[l][j] > 0.0) energy[l][j] += 0.5 * (sb - sa) * h * power[l][j];
  }
}

/* Whether state i is a speed: a link velocity or a motor speed (layout: bb_sim_internal.h). */
static int is_speed(const bb_sim_model *m, int i) {
  return (i >= m->nq && i < 2 * m->nq) || (i >= 2 * m->nq + 6 && i < 2 * m->nq + 12);
}

/* Per-state absolute tolerances: atol for angles and lengths (positions, motor angles and
 * tangential deflections: 1 um is 0.02 N of friction force), scaled for the speeds. */
static void tolerances(const bb_sim_model *m, double *atol) {
  int i;
  for (i = 0; i < m->nstate; i++) atol[i] = is_speed(m, i) ? 10.0 * m->atol : m->atol;
}

static int diverged(const bb_sim_model *m, double t, const double *x, char *errbuf,
                    size_t errlen) {
  int i;
  for (i = 0; i < m->nstate; i++) {
    const int speed = is_speed(m, i);
    if (!bbu_finite(x[i]) || (speed && fabs(x[i]) > m->max_speed)) {
      char name[64];
      bb_sim_state_name(m, i, name, sizeof name);
      return bbu_error(BB_ERR_DIVERGED, errbuf, errlen,
                       "diverged at t = %.6f s: %s = %g%s", t, name, x[i],
                       speed && bbu_finite(x[i]) ? " (beyond max_speed)" : "");
    }
  }
  if (m->trunk_mode == BB_TRUNK_VERTICAL && (x[0] < -1.0 || x[0] > 100.0))
    return bbu_error(BB_ERR_DIVERGED, errbuf, errlen,
                     "diverged at t = %.6f s: hip height %g m is out of [-1, 100] m", t, x[0]);
  return BB_OK;
}

/* Samples of one stream (outputs or metrics) that fall into (t, t + h] of an accepted step. */
typedef struct sampler {
  double rate;
  long next, last; /* next sample index; last index to take */
} sampler;

static int sample_due(const sampler *sp, double t_end_step, double *tau) {
  if (sp->rate <= 0.0 || sp->next > sp->last) return 0;
  *tau = (double)sp->next / sp->rate;
  return *tau <= t_end_step * (1.0 + 1e-12) + 1e-15;
}

int bb_sim_run(const bb_sim_model *m, const double *x0, double duration,
               const bb_sim_output *out, bb_sim_metrics *metrics, double *x_end,
               bb_sim_progress_fn progress, void *ctx, char *errbuf, size_t errlen) {
  const int adaptive = m && (m->integrator == BB_INT_ROSW || m->integrator == BB_INT_DP5);
  const double expo = m && m->integrator == BB_INT_DP5 ? 0.2 : 1.0 / 3.0;
  stepper s;
  meter mt;
  sampler so, sm;
  bb_sim_metrics local;
  double atol[MAXS], xs[MAXS], errn = 1.0, err_prev = 1.0, next_progress = 0.0;
  long npass = 0;
  int last_rejected = 0;
  double energy[BB_NLEG][BB_NJOINT], s_done;
  int rc = BB_OK, ncol = bb_sim_nchannel(), i, l, j;
  size_t nout = 0;

  if (m == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "model: NULL");
  if (!m->ready) return bbu_error(BB_ERR_INVALID, errbuf, errlen, "model: call bb_sim_setup first");
  if (!(duration > 0.0) || !bbu_finite(duration))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "duration: must be finite and > 0 (got %g)",
                     duration);
  if (out && (!(out->rate >= 0.0) || !bbu_finite(out->rate) ||
              (out->rate > 0.0 && (out->buffer == NULL || out->nwritten == NULL))))
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "out: rate must be >= 0 and a buffer and nwritten given when rate > 0");
  if (metrics == NULL) metrics = &local;
  memset(metrics, 0, sizeof(*metrics));
  memset(&mt, 0, sizeof mt);
  memset(&s, 0, sizeof s);
  memset(energy, 0, sizeof energy);
  s.m = m;
  s.n = m->nstate;
  if (x0) {
    memcpy(s.x, x0, (size_t)s.n * sizeof(double));
  } else if ((rc = bb_sim_initial_state(m, s.x, errbuf, errlen))) {
    return rc;
  }
  if ((rc = diverged(m, 0.0, s.x, errbuf, errlen))) return rc;
  /* Reference of the hop height: standing in the stretched posture, lowest point on the
   * ground (with the trunk on the guide). */
  if (m->trunk_mode == BB_TRUNK_VERTICAL) {
    bb_sim_model stand = *m;
    stand.trunk_height = 0.0;
    for (l = 0; l < BB_NLEG; l++) stand.phase[l] = 0.0;
    if (bb_sim_initial_state(&stand, xs, NULL, 0) == BB_OK) metrics->standing_height = xs[0];
  }
  tolerances(m, atol);
  mt.dt = 1.0 / m->metrics_rate;
  mt.skip = m->metrics_skip;
  mt.weight = m->trunk_mass;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NSEG; j++) mt.weight += m->seg_mass[l][j];
  mt.weight *= m->gravity > 0.0 ? m->gravity : 9.81;
  so.rate = out ? out->rate : 0.0;
  so.next = 0;
  so.last = so.rate > 0.0 ? (long)floor(duration * so.rate + 1e-9) : -1;
  if (so.rate > 0.0 && so.last >= (long)out->capacity) so.last = (long)out->capacity - 1;
  sm.rate = m->metrics_rate;
  sm.next = 0;
  sm.last = (long)floor(duration * sm.rate + 1e-9);
  if (out && out->nwritten) *out->nwritten = 0;

  s.t = 0.0;
  if ((rc = rhs(&s, 0.0, s.x, &s.e, s.f))) goto singular;
  s.h = adaptive ? fmin(m->h_max, 1e-4) : m->h_fixed;
  /* Samples at t = 0. */
  if (sample_due(&so, 0.0, &xs[0])) {
    bbs_output_row(m, 0.0, s.x, &s.e, energy, out->buffer);
    so.next++;
    nout++;
  }
  {
    bbs_obs o;
    bbs_observe(m, 0.0, s.x, &o);
    meter_sample(&mt, metrics, 0.0, &o);
    sm.next++;
  }

  while (s.t < duration * (1.0 - 1e-14)) {
    const double hstep = fmin(s.h, duration - s.t);
    const double hsave = s.h;
    double tau;
    /* Every pass is an accepted or a rejected step and counts toward max_steps; the progress
     * callback (Ctrl-C in Python) also runs every 256 passes, so a run whose steps shrink
     * without advancing time can still be stopped. */
    if (progress && (s.t >= next_progress || (++npass & 255) == 0)) {
      next_progress = s.t + 0.02;
      if (progress(ctx, s.t, duration)) {
        rc = bbu_error(BB_ERR_INTERRUPTED, errbuf, errlen, "interrupted at t = %.6f s", s.t);
        break;
      }
    }
    if (metrics->nsteps + metrics->nrejected >= m->max_steps) {
      rc = bbu_error(BB_ERR_STEPSIZE, errbuf, errlen,
                     "stopped at t = %.6f s after max_steps = %d steps", s.t, m->max_steps);
      break;
    }
    s.h = hstep;
    switch (m->integrator) {
    case BB_INT_ROSW: rc = step_rosw(&s, 1); break;
    case BB_INT_ROSW_FIXED: rc = step_rosw(&s, 0); break;
    case BB_INT_DP5: rc = step_dp5(&s); break;
    default: rc = step_rk4(&s); break;
    }
    if (rc == BB_OK) rc = diverged(m, s.t + hstep, s.x1, NULL, 0) ? BB_ERR_DIVERGED : BB_OK;
    if (adaptive) {
      errn = rc == BB_OK ? error_norm(&s, atol) : 1e10;

      if (!(errn <= 1.0)) {
        /* Reject: a smaller step (a failed or diverging trial step is retried too). */
        metrics->nrejected++;
        last_rejected = 1;
        s.h = hstep * fmax(0.1, 0.9 * pow(errn, -expo));
        if (s.h < m->h_min) {
          char name[64] = "?";
          double worst = 0.0;
          for (i = 0; i < s.n; i++) {
            const double r = fabs(s.err[i]) / (atol[i] + m->rtol * fabs(s.x[i]));
            if (r > worst) {
              worst = r;
              bb_sim_state_name(m, i, name, sizeof name);
            }
          }
          rc = bbu_error(BB_ERR_STEPSIZE, errbuf, errlen,
                         "step size %g s below h_min = %g s at t = %.6f s (largest error in "
                         "%s)", s.h, m->h_min, s.t, name);
          break;
        }
        rc = BB_OK;
        continue;
      }
    } else if (rc != BB_OK) {
      if (rc == BB_ERR_DIVERGED) rc = diverged(m, s.t + hstep, s.x1, errbuf, errlen);
      if (rc == BB_OK) rc = bbu_error(BB_ERR_DIVERGED, errbuf, errlen,
                                      "diverged at t = %.6f s: singular mass matrix", s.t);
      break;
    }
    metrics->nsteps++;
    /* Outputs and metrics sampled inside the step; the energy integrates up to each output
     * sample and on to the end of the step, piece by piece, so that it never decreases. */
    s_done = 0.0;
    while (sample_due(&so, s.t + hstep, &tau)) {
      const double frac = fmin(1.0, (tau - s.t) / hstep);
      bbs_eval es;
      energy_add(&s, s.t, hstep, s_done, frac, energy);
      s_done = frac;
      hermite(s.n, hstep, frac, s.x, s.f, s.x1, s.f1, xs);
      bbs_evaluate(m, tau, xs, &es, NULL);
      bbs_output_row(m, tau, xs, &es, energy, out->buffer + (size_t)nout * (size_t)ncol);
      nout++;
      so.next++;
    }
    while (sample_due(&sm, s.t + hstep, &tau)) {
      bbs_obs o;
      hermite(s.n, hstep, (tau - s.t) / hstep, s.x, s.f, s.x1, s.f1, xs);
      bbs_observe(m, tau, xs, &o);
      meter_sample(&mt, metrics, tau, &o);
      sm.next++;
    }
    energy_add(&s, s.t, hstep, s_done, 1.0, energy);
    /* Advance. */
    s.t += hstep;
    memcpy(s.x, s.x1, (size_t)s.n * sizeof(double));
    memcpy(s.f, s.f1, (size_t)s.n * sizeof(double));
    s.e = s.e1;
    if (adaptive) {
      /* PI step-size control (Gustafsson; Hairer and Wanner IV.8): the previous error damps
       * the step changes, so that fewer steps are rejected. No growth right after a
       * rejection. */
      const double e1 = fmax(errn, 1e-10);
      double fac = 0.9 * pow(e1, -0.7 * expo) * pow(fmax(err_prev, 1e-4), 0.4 * expo);
      fac = fmin(5.0, fmax(0.2, fac));
      if (last_rejected) fac = fmin(fac, 1.0);
      s.h = fmin(m->h_max, hstep * fac);
      if (hstep < hsave) s.h = fmax(s.h, hsave); /* a step cut short by the end keeps h */
      err_prev = e1;
      last_rejected = 0;
    } else {
      s.h = m->h_fixed;
    }
  }
  goto done;
singular:
  rc = bbu_error(BB_ERR_DIVERGED, errbuf, errlen, "diverged at t = 0: singular mass matrix");
done:
  if (out && out->nwritten) *out->nwritten = nout;
  if (x_end) memcpy(x_end, s.x, (size_t)s.n * sizeof(double));
  metrics->t_end = s.t;
  metrics->nrhs = s.nrhs;
  meter_finish(&mt, metrics);
  for (j = 0; j < BB_NJOINT; j++) {
    metrics->energy_joint[j] = 0.0;
    for (l = 0; l < BB_NLEG; l++) {
      metrics->energy[l][j] = energy[l][j];
      metrics->energy_joint[j] += metrics->energy[l][j] / BB_NLEG;
    }
    metrics->energy_leg += metrics->energy_joint[j];
  }
  return rc;
}
