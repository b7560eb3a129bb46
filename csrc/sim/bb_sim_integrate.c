/*
 * Time integration of the simulator: the steppers, the error norm and the step-size control.
 *
 * The default integrator is the Rosenbrock-W method ROS34PW2 (Rang and Angermann 2005;
 * coefficients as in PETSc's TSROSWRA34PW2): order 3 with an embedded order-2 error estimate,
 * L-stable and stiffly accurate, linearly implicit in an approximate Jacobian J. A W-method
 * keeps its order with any J, so J holds only the stiff, cheap part of the dynamics: per rotor
 * the 2 x 2 block of the control law, back-EMF and elastic load (damping up to 1e4 /s with
 * Table IV's hip gains), per joint its own stiffness and damping over its own inertia. The
 * W-matrix I - h gamma J is then block diagonal with 2 x 2 blocks. The explicit
 * Dormand-Prince 5(4) and classical RK4 are there for cross-checks and convergence studies.
 *
 * Between accepted steps, outputs and metrics are sampled from the cubic Hermite interpolant
 * of the step's end points and derivatives (third order, free: the end derivative is the
 * next step's first stage).
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

#define MAXS BBS_MAXS

/* ---- the W-matrix of ROS34PW2 ------------------------------------------------------------ */

/* The frozen Jacobian approximation J of one step: every second-order coordinate (a joint or
 * a rotor) with position index ip and speed index iv contributes the 2 x 2 block
 * [[0, 1], [-a, -b]] (a, b >= 0: the stiffness and damping of its own equation, divided by its
 * own inertia); everything else is 0. W = I - h gamma J is then solved block by block. The
 * state's layout (bbs_q ... bbs_slip) puts the blocks in two contiguous runs: the nq links
 * (block k at ip = k, speed index ip + nq), then the BB_NMOTOR rotors (block k at ip = nq + k,
 * speed index ip + BB_NMOTOR); the tangential deflections after them are J's zero rows. */
typedef struct wmat {
  const bb_sim_model *m;        /* the state's layout */
  double a[BBS_MAXQ + BB_NMOTOR], b[BBS_MAXQ + BB_NMOTOR];
  double hg;                    /* h gamma */
  /* What every solve of the step shares, per block: hg a and the determinant
   * 1 + hg b + hg^2 a. */
  double hga[BBS_MAXQ + BB_NMOTOR], det[BBS_MAXQ + BB_NMOTOR];
} wmat;

static void wmat_init(wmat *w, const bb_sim_model *m, const bbs_eval *e, double hg) {
  int i, l, j, k = 0;
  for (i = 0; i < m->nq; i++, k++) {
    w->a[k] = e->link_stiffness[i] > 0.0 ? e->link_stiffness[i] / e->mass_diag[i] : 0.0;
    w->b[k] = e->link_damping[i] / e->mass_diag[i];
  }
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++, k++) {
      w->a[k] = e->rotor_a[l][j];
      w->b[k] = e->rotor_b[l][j];
    }
  w->m = m;
  w->hg = hg;
  for (k = 0; k < m->nq + BB_NMOTOR; k++) {
    w->hga[k] = hg * w->a[k];
    w->det[k] = 1.0 + hg * w->b[k] + hg * hg * w->a[k];
  }
}

/* The blocks [k0, k1) of one run (speed index ip + dv, block k at ip = k + dp) of a stage's
 * solve. */
static inline void wmat_run(const wmat *w, int k0, int k1, int dp, int dv, double h,
                            const double *restrict f, const double *restrict u,
                            double *restrict k) {
  const double hg = w->hg;
  int i;
  for (i = k0; i < k1; i++) {
    const int ip = i + dp, iv = ip + dv;
    const double rp = h * (f[ip] + u[iv]);
    const double rv = h * (f[iv] + (-w->a[i] * u[ip] - w->b[i] * u[iv]));
    const double kv = (rv - w->hga[i] * rp) / w->det[i];
    k[iv] = kv;
    k[ip] = rp + hg * kv;
  }
}

/* A stage's increment k = W^-1 h (f + J u), block by block: r = h (f + J u) on the block's
 * two rows, then r = W^-1 r with W's block [[1, -hg], [hg a, 1 + hg b]]; on J's zero rows
 * k = h (f + 0). */
static void wmat_stage(const wmat *w, double h, const double *f, const double *u, double *k) {
  const bb_sim_model *m = w->m;
  const int nq = m->nq, th = bbs_th(m, 0, 0);
  int i;
  wmat_run(w, 0, nq, 0, nq, h, f, u, k);
  wmat_run(w, nq, nq + BB_NMOTOR, th - nq, bbs_thd(m, 0, 0) - th, h, f, u, k);
  for (i = bbs_slip(m, 0, 0); i < m->nstate; i++) k[i] = h * (f[i] + 0.0);
}

/* ---- steppers ---------------------------------------------------------------------------- */

/* One step's input and output, shared by the steppers. */
typedef struct trial {
  const bb_sim_model *m;
  const bbs_inputs *in;
  int n;
  double t, h;
  const double *x, *f; /* state and derivative at t */
  const bbs_eval *e;   /* evaluation at (t, x) */
  double *x1, *f1, *err;
  bbs_eval *e1;
  long *nrhs;
} trial;

int bbs_integrator_end(const bb_sim_model *m, const bbs_inputs *in, double t1, const double *x1,
                       double *f1, bbs_eval *e1, long *nrhs) {
  ++*nrhs;
  return bbs_evaluate(m, in, t1, x1, e1, f1);
}

int bbs_integrator_defers_end(const bb_sim_model *m) { return m->integrator == BB_INT_ROSW; }

/* The step's end x1: its subnormal entries (below DBL_MIN, 2.2e-308, in any unit) set to zero,
 * then the derivative f1 there with the whole evaluation e1 (the next step's W-matrix and
 * error norm, the outputs), unless the integrator defers that to its caller. A decaying
 * state reaches the subnormals in finite time: an airborne contact's tangential spring
 * relaxes at 400 /s, and run 3's heel, in the air from 2.7 s on, held a deflection of
 * 5e-324 m from 4.5 s to the end. Every operation on a subnormal costs about a hundred cycles
 * (microcode assists): run 3 ran 1.4 times slower for it. The library may not switch the FPU
 * to flush-to-zero (that is the caller's thread state), so the state is flushed here
 * (tests/c/sim/test_sim_step.c). Measured on run 3: every metric and output channel stays bit
 * for bit what it was; only the heels' final deflections differ, by 5e-324 m. */
static int rhs_end(const trial *s, double t) {
  int i;
  for (i = 0; i < s->n; i++)
    if (fabs(s->x1[i]) < DBL_MIN) s->x1[i] = 0.0;
  if (bbs_integrator_defers_end(s->m)) return BB_OK; /* the caller's, once it accepts */
  return bbs_integrator_end(s->m, s->in, t, s->x1, s->f1, s->e1, s->nrhs);
}

static int rhs_stage(const trial *s, double t, const double *x, bbs_eval *work, double *f) {
  ++*s->nrhs;
  return bbs_derivative(s->m, s->in, t, x, work, f);
}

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

/* One ROS34PW2 step of size s->h from (t, x): x1, err; f1/e1 at the end, unless the adaptive
 * method leaves them to bbs_integrator_end (bbs_integrator_defers_end). */
static int step_rosw(const trial *s, int want_err) {
  const int n = s->n;
  const double h = s->h, *x = s->x;
  /* The stages' times and the error weights b - bhat, as the general loops computed them. */
  const double c1 = 0.0 + RW_A[1][0], c2 = 0.0 + RW_A[2][0] + RW_A[2][1];
  const double e0 = RW_B[0] - RW_BH[0], e1 = RW_B[1] - RW_BH[1], e2 = RW_B[2] - RW_BH[2],
               e3 = RW_B[3] - RW_BH[3];
  double k0[MAXS], k1[MAXS], k2[MAXS], k3[MAXS], y[MAXS], u[MAXS] = {0}, fy[MAXS];
  bbs_eval etmp;
  wmat w;
  int i, rc;
  wmat_init(&w, s->m, s->e, h * RW_G);
  /* Each stage's argument y = x + sum_j a_ij k_j and u = sum_j gamma_ij k_j in one pass, the
   * terms in the order of j (the last stage's y is x + k2: its a_30 = a_31 = 0); then
   * k_i = W^-1 h (f(y) + J u). */
  wmat_stage(&w, h, s->f, u, k0); /* u = 0 */
  for (i = 0; i < n; i++) {
    y[i] = x[i] + RW_A[1][0] * k0[i];
    u[i] = 0.0 + RW_GAM[1][0] * k0[i];
  }
  if ((rc = rhs_stage(s, s->t + c1 * h, y, &etmp, fy))) return rc;
  wmat_stage(&w, h, fy, u, k1);
  for (i = 0; i < n; i++) {
    y[i] = x[i] + RW_A[2][0] * k0[i] + RW_A[2][1] * k1[i];
    u[i] = 0.0 + RW_GAM[2][0] * k0[i] + RW_GAM[2][1] * k1[i];
  }
  if ((rc = rhs_stage(s, s->t + c2 * h, y, &etmp, fy))) return rc;
  wmat_stage(&w, h, fy, u, k2);
  for (i = 0; i < n; i++) {
    y[i] = x[i] + RW_A[3][2] * k2[i];
    u[i] = 0.0 + RW_GAM[3][0] * k0[i] + RW_GAM[3][1] * k1[i] + RW_GAM[3][2] * k2[i];
  }
  if ((rc = rhs_stage(s, s->t + 1.0 * h, y, &etmp, fy))) return rc;
  wmat_stage(&w, h, fy, u, k3);
  for (i = 0; i < n; i++) {
    s->x1[i] = x[i] + RW_B[0] * k0[i] + RW_B[1] * k1[i] + RW_B[2] * k2[i] + RW_B[3] * k3[i];
    s->err[i] = want_err ? 0.0 + e0 * k0[i] + e1 * k1[i] + e2 * k2[i] + e3 * k3[i] : 0.0;
  }
  return rhs_end(s, s->t + h);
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

static int step_dp5(const trial *s) {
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
      if ((rc = rhs_end(s, s->t + h))) return rc;
      memcpy(k[6], s->f1, (size_t)n * sizeof(double));
    } else if ((rc = rhs_stage(s, s->t + DP_C[st] * h, y, &etmp, k[st]))) {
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

static int step_rk4(const trial *s) {
  const int n = s->n;
  const double h = s->h;
  double k2[MAXS], k3[MAXS], k4[MAXS], y[MAXS] = {0}; /* (n > 0: GCC -O1 cannot tell) */
  bbs_eval etmp;
  int i, rc;
  for (i = 0; i < n; i++) y[i] = s->x[i] + 0.5 * h * s->f[i];
  if ((rc = rhs_stage(s, s->t + 0.5 * h, y, &etmp, k2))) return rc;
  for (i = 0; i < n; i++) y[i] = s->x[i] + 0.5 * h * k2[i];
  if ((rc = rhs_stage(s, s->t + 0.5 * h, y, &etmp, k3))) return rc;
  for (i = 0; i < n; i++) y[i] = s->x[i] + h * k3[i];
  if ((rc = rhs_stage(s, s->t + h, y, &etmp, k4))) return rc;
  for (i = 0; i < n; i++) {
    s->x1[i] = s->x[i] + h / 6.0 * (s->f[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    s->err[i] = 0.0;
  }
  return rhs_end(s, s->t + h);
}

int bbs_integrator_step(const bb_sim_model *m, const bbs_inputs *in, double t, double h,
                        const double *x, const double *f, const bbs_eval *e, double *x1,
                        double *f1, bbs_eval *e1, double *err, long *nrhs) {
  trial s;
  s.m = m;
  s.in = in;
  s.n = m->nstate;
  s.t = t;
  s.h = h;
  s.x = x;
  s.f = f;
  s.e = e;
  s.x1 = x1;
  s.f1 = f1;
  s.err = err;
  s.e1 = e1;
  s.nrhs = nrhs;
  switch (m->integrator) {
  case BB_INT_ROSW: return step_rosw(&s, 1);
  case BB_INT_ROSW_FIXED: return step_rosw(&s, 0);
  case BB_INT_DP5: return step_dp5(&s);
  default: return step_rk4(&s);
  }
}

int bbs_integrator_adaptive(const bb_sim_model *m) {
  return m->integrator == BB_INT_ROSW || m->integrator == BB_INT_DP5;
}

double bbs_integrator_exponent(const bb_sim_model *m) {
  return m->integrator == BB_INT_DP5 ? 0.2 : 1.0 / 3.0;
}

/* ---- error and step size ----------------------------------------------------------------- */

/* Per-state absolute tolerances: atol for angles and lengths (positions, motor angles and
 * tangential deflections: 1 um is 0.02 N of friction force), atol_rate atol for the speeds. */
void bbs_tolerances(const bb_sim_model *m, double *atol) {
  int i;
  for (i = 0; i < m->nstate; i++)
    atol[i] = bbs_is_speed(m, i) ? m->atol_rate * m->atol : m->atol;
}

/* Weighted RMS norm of the error estimate over the states, and the largest error of the
 * motors' armature voltages u - k_v thetadot relative to rtol of the supply voltage. The
 * latter matters: near its no-load speed a motor's current is the small difference of two
 * large voltages, so errors of the rotor speed that rtol allows become large errors of the
 * current and the consumed energy (and a PD law amplifies them by its gains: those of the law
 * in force, none for a voltage input, which the state does not change within a step). */
/* The largest armature-voltage error of bbs_error_norm for a model that is not all sea: a
 * direct motor's angle and speed are its joint's (bbs_motor_angle). */
static BBS_NOINLINE double voltage_error_modes(const bb_sim_model *m, const bbs_eval *e,
                                               const double *err) {
  double worst = 0.0;
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const double d = e->law_kp[l][j] * err[bbs_motor_angle(m, l, j)] +
                       (e->law_kd[l][j] + m->motor_kv[l][j]) * err[bbs_motor_speed(m, l, j)];
      const double r = fabs(d) / (m->rtol * m->voltage_limit);
      if (r > worst) worst = r;
    }
  return worst;
}

double bbs_error_norm(const bb_sim_model *m, const bbs_eval *e, const double *atol,
                      const double *x, const double *x1, const double *err) {
  double sum = 0.0, worst = 0.0;
  int i, l, j;
  for (i = 0; i < m->nstate; i++) {
    /* fmax(|x|, |x1|) for the accepted (finite) state x, written out: a call per state
     * keeps the loop from being vectorised. */
    const double ax = fabs(x[i]), ax1 = fabs(x1[i]);
    const double sc = atol[i] + m->rtol * (ax1 > ax ? ax1 : ax);
    const double r = err[i] / sc;
    sum += r * r;
  }
  if (!m->all_sea) return fmax(sqrt(sum / m->nstate), voltage_error_modes(m, e, err));
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const double d = e->law_kp[l][j] * err[bbs_th(m, l, j)] +
                       (e->law_kd[l][j] + m->motor_kv[l][j]) * err[bbs_thd(m, l, j)];
      const double r = fabs(d) / (m->rtol * m->voltage_limit);
      if (r > worst) worst = r;
    }
  return fmax(sqrt(sum / m->nstate), worst);
}

int bbs_worst_state(const bb_sim_model *m, const double *atol, const double *x, const double *err) {
  double worst = 0.0;
  int i, at = -1;
  for (i = 0; i < m->nstate; i++) {
    const double r = fabs(err[i]) / (atol[i] + m->rtol * fabs(x[i]));
    if (r > worst) {
      worst = r;
      at = i;
    }
  }
  return at;
}

double bbs_step_after_reject(const bb_sim_model *m, double hstep, double errn) {
  return hstep * fmax(0.1, 0.9 * pow(errn, -bbs_integrator_exponent(m)));
}

void bbs_step_after_accept(const bb_sim_model *m, bbs_stepsize *s, double hstep, double hsave,
                           double errn) {
  if (bbs_integrator_adaptive(m)) {
    /* PI step-size control (Gustafsson; Hairer and Wanner IV.8): the previous error damps
     * the step changes, so that fewer steps are rejected. No growth right after a
     * rejection. */
    const double expo = bbs_integrator_exponent(m), e1 = fmax(errn, 1e-10);
    /* 0.9 e1^(-0.7 expo) e_prev^(0.4 expo), by two logarithms and one exponential: cheaper
     * than the two pow calls (which took 2 % of a hop's time). */
    double fac = 0.9 * exp(expo * (0.4 * log(fmax(s->err_prev, 1e-4)) - 0.7 * log(e1)));
    fac = fmin(5.0, fmax(0.2, fac));
    if (s->last_rejected) fac = fmin(fac, 1.0);
    s->h = fmin(m->h_max, hstep * fac);
    if (hstep < hsave) s->h = fmax(s->h, hsave); /* a step cut short by the end keeps h */
    s->err_prev = e1;
    s->last_rejected = 0;
  } else {
    s->h = m->h_fixed;
  }
}

/* Whether every state of the range [a, b) has |x| <= limit (false for a NaN). */
static int within(const double *x, int a, int b, double limit) {
  int i, ok = 1;
  for (i = a; i < b; i++) ok &= fabs(x[i]) <= limit;
  return ok;
}

int bbs_diverged(const bb_sim_model *m, double t, const double *x, char *errbuf, size_t errlen) {
  const int nq = m->nq, th = bbs_th(m, 0, 0), thd = bbs_thd(m, 0, 0), slip = bbs_slip(m, 0, 0);
  int i;
  /* The state's blocks (bbs_is_speed): positions, speeds, motor angles, motor speeds,
   * deflections; the search below runs only to name the culprit. */
  /* Joint and motor angles within the structures' range (tendon.h: BB_MAX_ANGLE; beyond it
   * a b-SEA's torque may overflow: a reset to 1e306 rad gave -inf), speeds within max_speed. */
  if (within(x, 0, nq, BB_MAX_ANGLE) && within(x, nq, 2 * nq, m->max_speed) &&
      within(x, th, th + BB_NMOTOR, BB_MAX_ANGLE) &&
      within(x, thd, thd + BB_NMOTOR, m->max_speed) && within(x, slip, m->nstate, DBL_MAX) &&
      (m->trunk_mode == BB_TRUNK_FIXED || (x[0] >= -1.0 && x[0] <= 100.0)))
    return BB_OK;
  for (i = 0; i < m->nstate; i++) {
    const int height = i == 0 && m->trunk_mode != BB_TRUNK_FIXED;
    const int speed = bbs_is_speed(m, i);
    const int angle = (i < nq && !height) || (i >= th && i < th + BB_NMOTOR);
    if (!bbu_finite(x[i]) || (speed && fabs(x[i]) > m->max_speed) ||
        (angle && fabs(x[i]) > BB_MAX_ANGLE)) {
      char name[64];
      bb_sim_state_name(m, i, name, sizeof name);
      return bbu_error(BB_ERR_DIVERGED, errbuf, errlen,
                       "diverged at t = %.6f s: %s = %g%s", t, name, x[i],
                       !bbu_finite(x[i]) ? ""
                       : speed           ? " (beyond max_speed)"
                                         : " (beyond BB_MAX_ANGLE)");
    }
  }
  if (m->trunk_mode != BB_TRUNK_FIXED && (x[0] < -1.0 || x[0] > 100.0))
    return bbu_error(BB_ERR_DIVERGED, errbuf, errlen,
                     "diverged at t = %.6f s: hip height %g m is out of [-1, 100] m", t, x[0]);
  return BB_OK;
}
