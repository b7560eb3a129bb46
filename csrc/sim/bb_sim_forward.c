/*
 * The simulator's model at one instant: everything the dynamics computes at (t, x) under the
 * control inputs (bbs_evaluate), the cheaper views the metrics and the energy need
 * (bbs_observe, bbs_power) and the mechanical energy.
 *
 * Structures act as generalized forces: every tendon's potential depends on joint and motor
 * angles only, so its torques from the core kernel (bb_leg_eval, the same code as the
 * characteristic curves) enter the joint and rotor equations directly.
 */
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

/* The joint and motor variables of leg l and the winding w(theta) the u-SEAs see for |theta|
 * (the hip b-SEA sees the angle itself), with its derivatives w1, w2. */
typedef struct leg_vars {
  double q[BB_NJOINT], qd[BB_NJOINT], th[BB_NJOINT], thd[BB_NJOINT];
  double wind[BB_NJOINT], w1[BB_NJOINT], w2[BB_NJOINT];
} leg_vars;

BB_INLINE void gather_leg(const bb_sim_model *m, int l, const double *x, leg_vars *v) {
  int j;
  for (j = 0; j < BB_NJOINT; j++) {
    v->q[j] = x[bbs_q(m, l, j)];
    v->qd[j] = x[bbs_qd(m, l, j)];
    v->th[j] = x[bbs_th(m, l, j)];
    v->thd[j] = x[bbs_thd(m, l, j)];
    if (j == BB_HIP) {
      v->wind[j] = v->th[j];
      v->w1[j] = 1.0;
      v->w2[j] = 0.0;
    } else {
      v->wind[j] = bbs_winding(v->th[j], m->winding_band, &v->w1[j], &v->w2[j]);
    }
  }
}

/* ---- mirrored legs ------------------------------------------------------------------------ */

/* Whether the legs may be mirrored at all: the option on, the legs the same model and their
 * inputs alike (NULL: the built-in control). */
static int may_mirror(const bb_sim_model *m, const bbs_inputs *in) {
  return m->mirror_legs && m->legs_identical && (in == NULL || in->legs_alike);
}

int bbs_mirrored(const bb_sim_model *m, const bbs_inputs *in, const double *x) {
  if (!may_mirror(m, in)) return 0;
  /* Each leg's joint angles, speeds, motor angles, speeds and deflections are contiguous. */
  return bbs_same(&x[bbs_q(m, 0, 0)], &x[bbs_q(m, 1, 0)], BB_NJOINT) &&
         bbs_same(&x[bbs_qd(m, 0, 0)], &x[bbs_qd(m, 1, 0)], BB_NJOINT) &&
         bbs_same(&x[bbs_th(m, 0, 0)], &x[bbs_th(m, 1, 0)], BB_NJOINT) &&
         bbs_same(&x[bbs_thd(m, 0, 0)], &x[bbs_thd(m, 1, 0)], BB_NJOINT) &&
         bbs_same(&x[bbs_slip(m, 0, 0)], &x[bbs_slip(m, 1, 0)], 2);
}

/* Leg 1's share of an evaluation, copied from leg 0's (bbs_evaluate with one leg): all of it
 * (full), or what the derivative needs. */
BB_INLINE void mirror_eval(const bb_sim_model *m, int full, bbs_eval *e, double *tau) {
#define COPY_ROW(field) memcpy(e->field[1], e->field[0], sizeof e->field[0])
  int j;
  COPY_ROW(thdd);
  for (j = 0; j < BB_NJOINT; j++) tau[bbs_q(m, 1, j)] = tau[bbs_q(m, 0, j)];
  if (!full) return;
  COPY_ROW(power);
  COPY_ROW(u);
  COPY_ROW(u_command);
  COPY_ROW(current);
  COPY_ROW(tau_m);
  COPY_ROW(theta_des);
  COPY_ROW(thetadot_des);
  COPY_ROW(saturated);
  COPY_ROW(law_kp);
  COPY_ROW(law_kd);
  COPY_ROW(rotor_a);
  COPY_ROW(rotor_b);
#undef COPY_ROW
  e->leg[1] = e->leg[0];
  for (j = 0; j < BB_NJOINT; j++) {
    const int d0 = bbs_q(m, 0, j), d1 = bbs_q(m, 1, j);
    e->link_damping[d1] = e->link_damping[d0];
    e->link_stiffness[d1] = e->link_stiffness[d0];
  }
}

/* The motors' angles and speeds of leg l of a model that is not all sea: a direct motor's are
 * its joint's (bbs_motor_angle). */
static void motor_vars(const bb_sim_model *m, int l, const leg_vars *v, double th[BB_NJOINT],
                       double thd[BB_NJOINT]) {
  int j;
  for (j = 0; j < BB_NJOINT; j++) {
    const int direct = m->motor_kind[l][j] == BB_MOTOR_DIRECT;
    th[j] = direct ? v->q[j] : v->th[j];
    thd[j] = direct ? v->qd[j] : v->thd[j];
  }
}

/* bbs_evaluate (full = 1) and bbs_derivative (0); modes = 0 for an all-sea model (the code it
 * ran before motor_mode existed), 1 for any (each motor by its mode). */
BB_INLINE int evaluate_impl(const bb_sim_model *m, const bbs_inputs *in, double t,
                            const double *x, int full, bbs_eval *e, double *dxdt,
                            const int modes) {
  const int nq = m->nq, nleg = bbs_mirrored(m, in, x) ? 1 : BB_NLEG;
  bbs_tree tr;
  double fext[BBS_NBODY][3], tau[BBS_MAXQ];
  int l, j, i, rc;
  memset(fext, 0, sizeof fext);
  bbs_tree_kinematics(m, x, nleg, &tr);
  e->hip_height = tr.o[0][1];
  bbs_contacts(m, &tr, x, nleg, e, fext);
  /* Structures, joint friction and limits, control, motors. */
  for (i = 0; i < nq; i++) {
    tau[i] = 0.0;
    e->link_damping[i] = 0.0;
    e->link_stiffness[i] = 0.0;
  }
  for (l = 0; l < nleg; l++) {
    leg_vars v;
    bbs_command cmd[BB_NJOINT];
    double cq[BB_NJOINT], sq[BB_NJOINT];
    gather_leg(m, l, x, &v);
    for (j = 0; j < BB_NJOINT; j++) {
      cq[j] = tr.X[1 + 3 * l + j].c; /* the joint transforms hold cos q and sin q */
      sq[j] = tr.X[1 + 3 * l + j].s;
    }
    /* The structures' Jacobians only for the W-matrix (full). */
    if (full)
      bbu_leg_eval_cs(&m->legs[l], v.q, cq, sq, v.wind, v.qd, v.thd, &e->leg[l]);
    else
      bbu_leg_eval_forces(&m->legs[l], v.q, cq, sq, v.wind, v.qd, v.thd, &e->leg[l]);
    bbs_joints(m, l, v.q, v.qd, full, e, tau);
    if (modes) {
      double th[BB_NJOINT], thd[BB_NJOINT];
      motor_vars(m, l, &v, th, thd);
      bbs_control_leg(m, in, l, t, th, thd, cmd);
      bbs_motors_by_mode(m, l, thd, v.w1, v.w2, cmd, full, e, tau);
    } else {
      bbs_control_leg(m, in, l, t, v.th, v.thd, cmd);
      bbs_motors(m, l, v.thd, v.w1, v.w2, cmd, full, e);
    }
  }
  if (nleg == 1) mirror_eval(m, full, e, tau);
  /* Everything an output sample needs is there: without dxdt, the link dynamics (bias
   * forces, mass matrix and its factorisation) are skipped. */
  if (dxdt == NULL) return BB_OK;
  if ((rc = bbs_link_accelerations(m, x, &tr, fext, tau, e->mass_diag, e->qdd)) != BB_OK) return rc;
  for (i = 0; i < nq; i++) {
    dxdt[i] = x[nq + i];
    dxdt[nq + i] = e->qdd[i];
  }
  for (l = 0; l < BB_NLEG; l++) {
    for (j = 0; j < BB_NJOINT; j++) {
      dxdt[bbs_th(m, l, j)] = x[bbs_thd(m, l, j)];
      dxdt[bbs_thd(m, l, j)] = e->thdd[l][j];
    }
    for (i = 0; i < 2; i++) dxdt[bbs_slip(m, l, i)] = e->slipd[2 * l + i];
  }
  /* The rotor states of a none or direct motor are constants (its thdd is 0 already). */
  if (modes)
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++)
        if (m->motor_kind[l][j] != BB_MOTOR_SEA) dxdt[bbs_th(m, l, j)] = 0.0;
  return BB_OK;
}

static BBS_NOINLINE int evaluate_modes(const bb_sim_model *m, const bbs_inputs *in, double t,
                                       const double *x, int full, bbs_eval *e, double *dxdt) {
  return evaluate_impl(m, in, t, x, full, e, dxdt, 1);
}

static int evaluate(const bb_sim_model *m, const bbs_inputs *in, double t, const double *x,
                    int full, bbs_eval *e, double *dxdt) {
  if (!m->all_sea) return evaluate_modes(m, in, t, x, full, e, dxdt);
  return evaluate_impl(m, in, t, x, full, e, dxdt, 0);
}

int bbs_evaluate(const bb_sim_model *m, const bbs_inputs *in, double t, const double *x,
                 bbs_eval *e, double *dxdt) {
  return evaluate(m, in, t, x, 1, e, dxdt);
}

int bbs_derivative(const bb_sim_model *m, const bbs_inputs *in, double t, const double *x,
                   bbs_eval *work, double *dxdt) {
  return evaluate(m, in, t, x, 0, work, dxdt);
}

int bb_sim_derivative(const bb_sim_model *m, double t, const double *x, double *dxdt) {
  bbs_eval e;
  if (m == NULL || x == NULL || dxdt == NULL) return BB_ERR_NULL;
  if (!m->ready) return BB_ERR_INVALID;
  return bbs_derivative(m, NULL, t, x, &e, dxdt);
}

/* The leg's motor angles and speeds from the state (a direct motor's: its joint's). */
static void leg_motors(const bb_sim_model *m, int l, const double *x, double th[BB_NJOINT],
                       double thd[BB_NJOINT]) {
  int j;
  for (j = 0; j < BB_NJOINT; j++) {
    th[j] = x[bbs_motor_angle(m, l, j)];
    thd[j] = x[bbs_motor_speed(m, l, j)];
  }
}

void bbs_observe(const bb_sim_model *m, const bbs_inputs *in, double t, const double *x,
                 bbs_obs *o) {
  const int nleg = bbs_mirrored(m, in, x) ? 1 : BB_NLEG;
  bbs_tree tr;
  int l, j, k;
  bbs_tree_kinematics(m, x, nleg, &tr);
  o->hip_height = tr.o[0][1];
  for (l = 0; l < nleg; l++) {
    double th[BB_NJOINT], thd[BB_NJOINT];
    bbs_command cmd[BB_NJOINT];
    for (k = 2 * l; k < 2 * l + 2; k++) {
      double pos[2], vel[2], f[2], sdot;
      bbs_point_state(&tr, 3 + 3 * l, k == 2 * l ? m->heel[l] : m->toe[l], pos, vel);
      bbs_contact_force(m, pos, vel, x[bbs_slip(m, l, k - 2 * l)], f, &sdot);
      o->fn[k] = f[1];
      o->height[k] = pos[1];
    }
    leg_motors(m, l, x, th, thd);
    bbs_control_leg(m, in, l, t, th, thd, cmd);
    for (j = 0; j < BB_NJOINT; j++) {
      o->u_command[l][j] = cmd[j].u;
      o->u[l][j] = bbs_saturate(cmd[j].u, m->voltage_limit, &o->saturated[l][j]);
    }
  }
  if (nleg == 1) { /* mirrored legs: leg 1's are leg 0's */
    memcpy(&o->fn[2], &o->fn[0], 2 * sizeof o->fn[0]);
    memcpy(&o->height[2], &o->height[0], 2 * sizeof o->height[0]);
    memcpy(o->u_command[1], o->u_command[0], sizeof o->u_command[0]);
    memcpy(o->u[1], o->u[0], sizeof o->u[0]);
    memcpy(o->saturated[1], o->saturated[0], sizeof o->saturated[0]);
  }
}

void bbs_power(const bb_sim_model *m, const bbs_inputs *in, double t, const double *mot,
               double power[BB_NLEG][BB_NJOINT]) {
  /* The power reads the motors' states, the inputs and the legs' models only, so equal motor
   * states of identical legs under alike inputs give equal powers (bbs_mirrored on the
   * motors). */
  const double *th = mot, *thd = mot + BB_NLEG * BB_NJOINT;
  const int nleg = may_mirror(m, in) && bbs_same(th, th + BB_NJOINT, BB_NJOINT) &&
                           bbs_same(thd, thd + BB_NJOINT, BB_NJOINT)
                       ? 1
                       : BB_NLEG;
  int l, j, sat;
  for (l = 0; l < nleg; l++) {
    bbs_command cmd[BB_NJOINT];
    bbs_control_leg(m, in, l, t, th + BB_NJOINT * l, thd + BB_NJOINT * l, cmd);
    for (j = 0; j < BB_NJOINT; j++) {
      const double u = bbs_saturate(cmd[j].u, m->voltage_limit, &sat);
      power[l][j] = u * (u - m->motor_kv[l][j] * thd[BB_NJOINT * l + j]) /
                    m->motor_resistance[l][j];
    }
    if (!m->all_sea) /* a none motor's is 0 exactly (not -0 from its rotor's speed) */
      for (j = 0; j < BB_NJOINT; j++)
        if (m->motor_kind[l][j] == BB_MOTOR_NONE) power[l][j] = 0.0;
  }
  if (nleg == 1) memcpy(power[1], power[0], sizeof power[0]);
}

/* ---- mechanical energy ------------------------------------------------------------------- */

/* Add the structures' springs of leg l to *E: tendons F^2 / 2k, the b-SEA (k (theta - q))^2 / 2k. */
static void spring_energy(const bb_sim_model *m, int l, const double *x, double *E) {
  double ql[BB_NJOINT], tl[BB_NJOINT];
  bb_leg_out o;
  int j, k;
  for (j = 0; j < BB_NJOINT; j++) {
    double d1, d2;
    ql[j] = x[bbs_q(m, l, j)];
    tl[j] = x[bbs_th(m, l, j)];
    if (j != BB_HIP) tl[j] = bbs_winding(tl[j], m->winding_band, &d1, &d2);
  }
  bb_leg_eval(&m->legs[l], ql, tl, NULL, NULL, &o);
  /* Tendons (every kind but the b-SEA, table order: leg.h's BB_STRUCTURES): F^2 / 2k. */
  for (k = 0; k < BB_NSTRUCT; k++) {
    const bb_mono *mono = bbu_leg_mono_const(&m->legs[l], k);
    const bb_biart *bi = bbu_leg_biart_const(&m->legs[l], k);
    const double kk = mono ? mono->k : bi ? bi->k : 0.0;
    if ((m->legs[l].enabled & BB_MASK(k)) && kk > 0.0)
      *E += o.force_struct[k] * o.force_struct[k] / (2.0 * kk);
  }
  if ((m->legs[l].enabled & BB_MASK(BB_GLIL)) && m->legs[l].glil.k > 0.0) {
    const double d = tl[BB_HIP] - ql[BB_HIP];
    *E += 0.5 * m->legs[l].glil.k * d * d;
  }
}

double bb_sim_mechanical_energy(const bb_sim_model *m, const double *x) {
  bbs_tree tr;
  double fext[BBS_NBODY][3], bias[BBS_MAXQ], mass[BBS_MAXQ][BBS_MAXQ], E = 0.0;
  int i, k, l, j, c;
  if (m == NULL || x == NULL || !m->ready) return NAN;
  memset(fext, 0, sizeof fext);
  bbs_tree_kinematics(m, x, BB_NLEG, &tr);
  bbs_tree_dynamics(m, x, &tr, fext, bias, mass);
  for (i = 0; i < m->nq; i++)
    for (k = 0; k < m->nq; k++) E += 0.5 * x[m->nq + i] * mass[i][k] * x[m->nq + k];
  /* Gravity: the height of every body's centre of mass. */
  for (i = 0; i < BBS_NBODY; i++) {
    const double s = tr.sphi[i], cph = tr.cphi[i];
    const double cy = tr.o[i][1] + (s * tr.I[i].hx + cph * tr.I[i].hy) / tr.I[i].m;
    E += tr.I[i].m * m->gravity * cy;
  }
  for (l = 0; l < BB_NLEG; l++) {
    /* The rotors of sea motors (a direct motor's is its joint's armature, in the mass
     * matrix; a none motor has none). */
    for (j = 0; j < BB_NJOINT; j++)
      if (m->motor_kind[l][j] == BB_MOTOR_SEA)
        E += 0.5 * m->motor_inertia[l][j] * x[bbs_thd(m, l, j)] * x[bbs_thd(m, l, j)];
    spring_energy(m, l, x, &E);
    /* Ground springs. */
    for (c = 0; c < 2; c++) {
      double pos[2];
      const double s = x[bbs_slip(m, l, c)];
      bbs_point_state(&tr, 3 + 3 * l, c == 0 ? m->heel[l] : m->toe[l], pos, NULL);
      E += bbs_ground_elastic(m, pos[1]);
      E += 0.5 * m->ground_tangent_stiffness * s * s;
    }
  }
  return E;
}
