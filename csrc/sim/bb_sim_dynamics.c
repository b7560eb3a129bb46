/*
 * The simulator's dynamics: planar rigid-body tree, motors, control, ground contact.
 *
 * Links: a kinematic tree of seven bodies (trunk; thigh, shank, foot per leg) in planar
 * spatial algebra (Featherstone, Rigid Body Dynamics Algorithms, ch. 2 and 4, planar form):
 * motion vectors (omega, vx, vy) and force vectors (n, fx, fy) in body coordinates. The
 * recursive Newton-Euler algorithm gives the bias forces (gravity, velocity products and
 * contact forces), the composite-rigid-body algorithm the mass matrix; M qdd = tau - bias is
 * solved by the mass matrix's tree-structured LTDL factorisation (below). A trunk joint is
 * "fixed" (held in the air) or prismatic along y (the vertical guide); a planar floating
 * trunk is a chain x -> y -> rotation of the same joint types, with no change to the
 * algorithms.
 *
 * Structures act as generalized forces: every tendon's potential depends on joint and motor
 * angles only, so its torques from the core kernel (bb_leg_eval) enter the joint and rotor
 * equations directly.
 */
#include <math.h>
#include <string.h>

#include "core/bb_internal.h"
#include "core/bb_math.h"
#include "sim/bb_sim_internal.h"

#define PI 3.14159265358979323846

enum { J_FIXED = 0, J_PY = 1, J_RZ = 2 };

/* A planar coordinate transform: the child frame sits at (x, y) in the parent frame, rotated
 * by the angle whose cosine and sine are c, s (spatial_v2's plnr). */
typedef struct plnr {
  double c, s, x, y;
} plnr;

/* Body inertia in its own frame: mass, first moment h = m c, inertia about the origin. */
typedef struct inertia {
  double m, hx, hy, io;
} inertia;

/* X v: a motion vector from parent to child coordinates. */
static inline void x_motion(const plnr *X, const double *v, double *out) {
  const double w = v[0];
  out[0] = w;
  out[1] = (X->s * X->x - X->c * X->y) * w + X->c * v[1] + X->s * v[2];
  out[2] = (X->c * X->x + X->s * X->y) * w - X->s * v[1] + X->c * v[2];
}

/* X^T f: a force vector from child to parent coordinates, added to out. */
static inline void xt_force_add(const plnr *X, const double *f, double *out) {
  out[0] += f[0] + (X->s * X->x - X->c * X->y) * f[1] + (X->c * X->x + X->s * X->y) * f[2];
  out[1] += X->c * f[1] - X->s * f[2];
  out[2] += X->s * f[1] + X->c * f[2];
}

/* I v for a rigid-body inertia. */
static inline void i_mul(const inertia *I, const double *v, double *out) {
  out[0] = I->io * v[0] - I->hy * v[1] + I->hx * v[2];
  out[1] = -I->hy * v[0] + I->m * v[1];
  out[2] = I->hx * v[0] + I->m * v[2];
}

/* X^T I X: a child's (composite) inertia in parent coordinates, added to out. */
static inline void xt_inertia_add(const plnr *X, const inertia *I, inertia *out) {
  /* A point c of the child is R c + r in the parent. */
  const double hx = X->c * I->hx - X->s * I->hy, hy = X->s * I->hx + X->c * I->hy;
  out->m += I->m;
  out->hx += hx + I->m * X->x;
  out->hy += hy + I->m * X->y;
  out->io += I->io + 2.0 * (X->x * hx + X->y * hy) + I->m * (X->x * X->x + X->y * X->y);
}

static inline inertia body_inertia(double m, double cx, double cy, double ic) {
  inertia I;
  I.m = m;
  I.hx = m * cx;
  I.hy = m * cy;
  I.io = ic + m * (cx * cx + cy * cy);
  return I;
}

/* The tree of a model at one configuration. */
typedef struct tree {
  int parent[BBS_NBODY], type[BBS_NBODY], dof[BBS_NBODY];
  plnr X[BBS_NBODY];            /* parent -> body */
  inertia I[BBS_NBODY];
  double cphi[BBS_NBODY], sphi[BBS_NBODY]; /* cosine and sine of the world orientation */
  double o[BBS_NBODY][2];       /* world origin */
  double v[BBS_NBODY][3];       /* velocity, body coordinates */
} tree;

/* Kinematics: transforms, world poses and velocities of every body. */
static void tree_kinematics(const bb_sim_model *m, const double *x, tree *t) {
  const double *q = x, *qd = x + m->nq;
  int l, b;
  /* Trunk. */
  t->parent[0] = -1;
  t->I[0] = body_inertia(m->trunk_mass, m->trunk_com[0], m->trunk_com[1], m->trunk_inertia);
  t->X[0].c = 1.0;
  t->X[0].s = 0.0;
  t->X[0].x = 0.0;
  if (m->trunk_mode == BB_TRUNK_VERTICAL) {
    t->type[0] = J_PY;
    t->dof[0] = 0;
    t->X[0].y = q[0];
    t->v[0][0] = 0.0;
    t->v[0][1] = 0.0;
    t->v[0][2] = qd[0];
  } else {
    t->type[0] = J_FIXED;
    t->dof[0] = -1;
    t->X[0].y = m->trunk_height;
    t->v[0][0] = t->v[0][1] = t->v[0][2] = 0.0;
  }
  t->cphi[0] = 1.0;
  t->sphi[0] = 0.0;
  t->o[0][0] = 0.0;
  t->o[0][1] = t->X[0].y;
  /* Legs: thigh at the hip, shank at the knee, foot at the ankle. */
  for (l = 0; l < BB_NLEG; l++) {
    for (b = 0; b < BB_NSEG; b++) {
      const int i = 1 + 3 * l + b, p = b == 0 ? 0 : i - 1, d = bbs_q(m, l, b);
      const double ry = b == 0 ? 0.0 : (b == 1 ? -m->thigh_length[l] : -m->shank_length[l]);
      const double cp = t->cphi[p], sp = t->sphi[p];
      double s, c, vj[3];
      bbu_sincos_fast(q[d], &s, &c);
      t->parent[i] = p;
      t->type[i] = J_RZ;
      t->dof[i] = d;
      t->X[i].c = c;
      t->X[i].s = s;
      t->X[i].x = 0.0;
      t->X[i].y = ry;
      t->I[i] = body_inertia(m->seg_mass[l][b], m->seg_com_x[l][b], m->seg_com_y[l][b],
                             m->seg_inertia[l][b]);
      t->cphi[i] = cp * c - sp * s; /* angle addition: no further trigonometry */
      t->sphi[i] = sp * c + cp * s;
      t->o[i][0] = t->o[p][0] - sp * ry;
      t->o[i][1] = t->o[p][1] + cp * ry;
      x_motion(&t->X[i], t->v[p], vj);
      vj[0] += qd[d];
      memcpy(t->v[i], vj, sizeof vj);
    }
  }
}

/* World position and velocity of point p (body coordinates) of body b. */
static void point_state(const tree *t, int b, const double p[2], double pos[2], double vel[2]) {
  const double c = t->cphi[b], s = t->sphi[b];
  const double vx = t->v[b][1] - t->v[b][0] * p[1], vy = t->v[b][2] + t->v[b][0] * p[0];
  pos[0] = t->o[b][0] + c * p[0] - s * p[1];
  pos[1] = t->o[b][1] + s * p[0] + c * p[1];
  if (vel) {
    vel[0] = c * vx - s * vy;
    vel[1] = s * vx + c * vy;
  }
}

void bbs_contact_points(const bb_sim_model *m, const double *x, double pos[BBS_NCONTACT][2]) {
  tree t;
  int l;
  tree_kinematics(m, x, &t);
  for (l = 0; l < BB_NLEG; l++) {
    point_state(&t, 3 + 3 * l, m->heel[l], pos[2 * l], NULL);
    point_state(&t, 3 + 3 * l, m->toe[l], pos[2 * l + 1], NULL);
  }
}

/* Motion subspace S of a joint, and S^T f. */
static inline double s_dot(int type, const double *f) {
  return type == J_RZ ? f[0] : type == J_PY ? f[2] : 0.0;
}

/* Bias forces (gravity, velocity products, the external forces fext on the bodies in body
 * coordinates) by Newton-Euler with zero joint accelerations, and the mass matrix by the
 * composite-rigid-body algorithm. bias and mass are indexed by degree of freedom. */
static void tree_dynamics(const bb_sim_model *m, const double *x, const tree *t,
                          double fext[BBS_NBODY][3], double *bias, double mass[7][7]) {
  const double *qd = x + m->nq;
  const double a0[3] = {0.0, 0.0, m->gravity}; /* gravity as an upward base acceleration */
  double a[BBS_NBODY][3], f[BBS_NBODY][3];
  inertia Ic[BBS_NBODY];
  int i, j;
  for (i = 0; i < BBS_NBODY; i++) {
    const double *v = t->v[i];
    const double rate = t->dof[i] >= 0 ? qd[t->dof[i]] : 0.0;
    double Iv[3];
    x_motion(&t->X[i], t->parent[i] < 0 ? a0 : a[t->parent[i]], a[i]);
    /* a += v x (S qdot) */
    if (t->type[i] == J_RZ) {
      a[i][1] += v[2] * rate;
      a[i][2] -= v[1] * rate;
    } else if (t->type[i] == J_PY) {
      a[i][1] -= v[0] * rate;
    }
    /* f = I a + v x* (I v) - f_ext, with v x* g = (-vy gx + vx gy, -w gy, w gx). */
    i_mul(&t->I[i], v, Iv);
    i_mul(&t->I[i], a[i], f[i]);
    f[i][0] += -v[2] * Iv[1] + v[1] * Iv[2] - fext[i][0];
    f[i][1] += -v[0] * Iv[2] - fext[i][1];
    f[i][2] += v[0] * Iv[1] - fext[i][2];
    Ic[i] = t->I[i];
  }
  for (i = BBS_NBODY - 1; i >= 0; i--) {
    if (t->dof[i] >= 0) bias[t->dof[i]] = s_dot(t->type[i], f[i]);
    if (t->parent[i] >= 0) {
      xt_force_add(&t->X[i], f[i], f[t->parent[i]]);
      xt_inertia_add(&t->X[i], &Ic[i], &Ic[t->parent[i]]);
    }
  }
  /* Mass matrix: entries of unrelated branches (left and right leg) are zero. */
  for (i = 0; i < m->nq; i++)
    for (j = 0; j < m->nq; j++) mass[i][j] = 0.0;
  for (i = 0; i < BBS_NBODY; i++) {
    double F[3], G[3];
    const int di = t->dof[i];
    if (di < 0) continue;
    /* F = Ic S */
    if (t->type[i] == J_RZ) {
      F[0] = Ic[i].io;
      F[1] = -Ic[i].hy;
      F[2] = Ic[i].hx;
    } else {
      F[0] = Ic[i].hx;
      F[1] = 0.0;
      F[2] = Ic[i].m;
    }
    mass[di][di] = s_dot(t->type[i], F);
    for (j = i; t->parent[j] >= 0;) {
      G[0] = G[1] = G[2] = 0.0;
      xt_force_add(&t->X[j], F, G);
      memcpy(F, G, sizeof F);
      j = t->parent[j];
      if (t->dof[j] >= 0) mass[di][t->dof[j]] = mass[t->dof[j]][di] = s_dot(t->type[j], F);
    }
  }
}

/* ---- the mass matrix's tree-structured factorisation ------------------------------------- */

/* Featherstone's LTDL factorisation (RBDA section 6.5): with every degree of freedom numbered
 * after its parent (lambda), H = L^T D L with L unit lower triangular and no fill-in; only
 * ancestors interact, so the factorisation and the solves cost O(n d) for a tree of depth d,
 * and no square roots are needed. H is overwritten by L below the diagonal and by 1/D on it. */
int bbs_ltdl_factor(double h[7][7], int n, const int *lambda) {
  int k, i, j;
  for (k = n - 1; k >= 0; k--) {
    double inv;
    if (!(h[k][k] > 0.0)) return -1;
    inv = 1.0 / h[k][k];
    for (i = lambda[k]; i >= 0; i = lambda[i]) {
      const double a = h[k][i] * inv;
      for (j = i; j >= 0; j = lambda[j]) h[i][j] -= a * h[k][j];
      h[k][i] = a;
    }
    h[k][k] = inv;
  }
  return 0;
}

void bbs_ltdl_solve(double l[7][7], int n, const int *lambda, double *x) {
  int i, j;
  for (i = n - 1; i >= 0; i--) /* L^T y = b */
    for (j = lambda[i]; j >= 0; j = lambda[j]) x[j] -= l[i][j] * x[i];
  for (i = 0; i < n; i++) x[i] *= l[i][i]; /* D z = y */
  for (i = 0; i < n; i++)                  /* L x = z */
    for (j = lambda[i]; j >= 0; j = lambda[j]) x[i] -= l[i][j] * x[j];
}

/* ---- control ----------------------------------------------------------------------------- */

/* The PD controller's command voltage on motor j of leg l, before saturation, from the desired
 * motor angle and speed and the actual ones (every caller saturates it itself). */
static inline double pd_command(const bb_sim_model *m, int l, int j, double theta_des,
                                double thetadot_des, double theta, double thetadot) {
  return m->kp[l][j] * (theta_des - theta) + m->kd[l][j] * (thetadot_des - thetadot);
}

void bbs_desired_leg(const bb_sim_model *m, int l, double t, double theta[BB_NJOINT],
                     double thetadot[BB_NJOINT]) {
  /* A raised cosine between the two set-points: stretched at phase 0, bent at phase 1/2. */
  const double w = 2.0 * PI / m->period;
  double s, c;
  int j;
  bbu_sincos(w * t + 2.0 * PI * m->phase[l], &s, &c);
  for (j = 0; j < BB_NJOINT; j++) {
    const double d = m->theta_bent[l][j] - m->theta_stretched[l][j];
    theta[j] = m->theta_stretched[l][j] + 0.5 * d * (1.0 - c);
    thetadot[j] = 0.5 * d * w * s;
  }
}

/* ---- ground contact ---------------------------------------------------------------------- */

/* Force of the ground on a contact point at height pos[1] with velocity vel, and the rate of
 * its tangential deflection s: Hunt-Crossley normal force, never pulling, and a
 * spring-damper in series with a Coulomb slider (no events, no switching of the state). */
static void contact_force(const bb_sim_model *m, const double pos[2], const double vel[2],
                          double s, double f[2], double *sdot) {
  double fn = 0.0, ft;
  if (m->ground_enabled && pos[1] < 0.0) {
    const double z = -pos[1], zdot = -vel[1];
    const double zn = m->ground_exponent == 1.5 ? z * sqrt(z) : pow(z, m->ground_exponent);
    fn = m->ground_stiffness * zn * (1.0 + 1.5 * m->ground_alpha * zdot);
    if (fn < 0.0) fn = 0.0;
  }
  ft = -m->ground_tangent_stiffness * s - m->ground_tangent_damping * vel[0];
  if (fn > 0.0 && fabs(ft) <= m->ground_friction * fn) {
    *sdot = vel[0]; /* sticking: the spring follows the point */
  } else {
    /* sliding (or airborne, fn = 0): the force sits on the cone and the spring relaxes */
    ft = ft > 0.0 ? m->ground_friction * fn : -m->ground_friction * fn;
    *sdot = -(ft + m->ground_tangent_stiffness * s) / m->ground_tangent_damping;
  }
  f[0] = ft;
  f[1] = fn;
}

/* ---- the whole model at (t, x) ----------------------------------------------------------- */


int bbs_evaluate(const bb_sim_model *m, double t, const double *x, bbs_eval *e, double *dxdt) {
  const int nq = m->nq;
  const double *q = x, *qd = x + nq;
  tree tr;
  double fext[BBS_NBODY][3], tau[7], bias[7], ltdl[7][7];
  int lambda[7], l, j, c, i;
  memset(fext, 0, sizeof fext);
  tree_kinematics(m, x, &tr);
  e->hip_height = tr.o[0][1];
  /* Ground contact at heel and toe. */
  for (l = 0; l < BB_NLEG; l++) {
    const int b = 3 + 3 * l;
    const double cb = tr.cphi[b], sb = tr.sphi[b];
    for (c = 0; c < 2; c++) {
      const int k = 2 * l + c;
      const double *p = c == 0 ? m->heel[l] : m->toe[l];
      double vel[2], fb[2];
      point_state(&tr, b, p, e->contact_pos[k], vel);
      contact_force(m, e->contact_pos[k], vel, x[bbs_slip(m, l, c)], e->contact_force[k],
                    &e->slipd[k]);
      /* The force as a spatial force on the foot, in foot coordinates. */
      fb[0] = cb * e->contact_force[k][0] + sb * e->contact_force[k][1];
      fb[1] = -sb * e->contact_force[k][0] + cb * e->contact_force[k][1];
      fext[b][0] += p[0] * fb[1] - p[1] * fb[0];
      fext[b][1] += fb[0];
      fext[b][2] += fb[1];
    }
  }
  /* Structures, joint friction and limits, motors. */
  for (i = 0; i < nq; i++) {
    tau[i] = 0.0;
    e->link_damping[i] = 0.0;
    e->link_stiffness[i] = 0.0;
  }
  for (l = 0; l < BB_NLEG; l++) {
    double ql[3], tl[3], qdl[3], tdl[3], des[3], desd[3];
    double w1[BB_NJOINT], w2[BB_NJOINT], te[BB_NJOINT];
    bbs_desired_leg(m, l, t, des, desd);
    for (j = 0; j < BB_NJOINT; j++) {
      ql[j] = q[bbs_q(m, l, j)];
      qdl[j] = qd[bbs_q(m, l, j)];
      tl[j] = x[bbs_th(m, l, j)];
      tdl[j] = x[bbs_thd(m, l, j)];
      /* The u-SEAs see the winding w(theta) for |theta| (the hip b-SEA the angle itself). */
      if (j == BB_HIP) {
        te[j] = tl[j];
        w1[j] = 1.0;
        w2[j] = 0.0;
      } else {
        te[j] = bbs_winding(tl[j], m->winding_band, &w1[j], &w2[j]);
      }
    }
    {
      double cq[BB_NJOINT], sq[BB_NJOINT];
      for (j = 0; j < BB_NJOINT; j++) {
        cq[j] = tr.X[1 + 3 * l + j].c; /* the joint transforms hold cos q and sin q */
        sq[j] = tr.X[1 + 3 * l + j].s;
      }
      bbu_leg_eval_cs(&m->legs[l], ql, cq, sq, te, qdl, tdl, &e->leg[l]);
    }
    for (j = 0; j < BB_NJOINT; j++) {
      const int d = bbs_q(m, l, j), s = bbu_motor_structure(j);
      const double v = qdl[j], vs = m->friction_speed;
      const double tv = m->joint_coulomb[l][j] > 0.0 ? tanh(v / vs) : 0.0;
      const double R = m->motor_resistance[l][j], kt = m->motor_kt[l][j];
      const double Im = m->motor_inertia[l][j], w = tdl[j];
      const double tw = m->motor_coulomb[l][j] > 0.0 ? tanh(w / vs) : 0.0;
      double tj = e->leg[l].tau_joint[j], damp = m->joint_damping[l][j];
      const double th_des = des[j], thd_des = desd[j];
      double uraw, u, load, dload, factor = 1.0, a_el = 0.0, b_el = 0.0;
      /* Joint friction (the paper: u-SEA joints only, by default) and optional limits. */
      tj -= m->joint_damping[l][j] * v + m->joint_coulomb[l][j] * tv;
      damp += m->joint_coulomb[l][j] / vs * (1.0 - tv * tv);
      if (j == BB_HIP && (m->legs[l].enabled & BB_MASK(BB_GLIL))) damp += m->legs[l].glil.d;
      if (m->limits_enabled) {
        if (ql[j] > m->limit_hi[l][j]) {
          tj -= m->limit_stiffness * (ql[j] - m->limit_hi[l][j]) + m->limit_damping * v;
          damp += m->limit_damping;
        } else if (ql[j] < m->limit_lo[l][j]) {
          tj -= m->limit_stiffness * (ql[j] - m->limit_lo[l][j]) + m->limit_damping * v;
          damp += m->limit_damping;
        }
      }
      tau[d] = tj;
      e->link_damping[d] = damp;
      e->link_stiffness[d] = -e->leg[l].dtau_joint[j][j] +
                             (m->limits_enabled && (ql[j] > m->limit_hi[l][j] || ql[j] < m->limit_lo[l][j])
                                  ? m->limit_stiffness : 0.0);
      /* PD control of the motor angle, saturated voltage, eq. (1). */
      e->theta_des[l][j] = th_des;
      uraw = pd_command(m, l, j, th_des, thd_des, tl[j], w);
      u = uraw > m->voltage_limit ? m->voltage_limit
                                  : (uraw < -m->voltage_limit ? -m->voltage_limit : uraw);
      e->saturated[l][j] = u != uraw;
      e->u[l][j] = u;
      e->current[l][j] = (u - m->motor_kv[l][j] * w) / R;
      e->tau_m[l][j] = kt * e->current[l][j];
      e->power[l][j] = u * e->current[l][j];
      /* Elastic load on the rotor: the generalized force -dV/dtheta (docs/conventions.md). */
      load = 0.0;
      dload = 0.0;
      if (m->legs[l].enabled & BB_MASK(s)) {
        const double tm = e->leg[l].tau_struct_motor[s], dtm = e->leg[l].dtau_motor[j][3 + j];
        if (j == BB_HIP) {
          load = -tm;
          dload = dtm;
        } else {
          /* tau_M is the generalized force on the winding w: on theta it is w' tau_M. */
          load = tm * w1[j];
          dload = -(dtm * w1[j] * w1[j] + tm * w2[j]);
        }
      }
      /* Gearhead efficiency: eq. (2) scales the load by mu; the dissipative gear loses
       * (1 - mu) of the power in the direction it flows (smoothed over 0.1 W). */
      if (m->gear_model == BB_GEAR_PAPER) {
        factor = m->motor_efficiency[l][j];
      } else {
        const double mu = m->motor_efficiency[l][j], p = load * w;
        factor = 0.5 * (mu + 1.0 / mu) + 0.5 * (mu - 1.0 / mu) * tanh(p / 0.1);
      }
      /* Rotor, eq. (2). */
      e->thdd[l][j] = (e->tau_m[l][j] - m->motor_damping[l][j] * w - m->motor_coulomb[l][j] * tw +
                       factor * load) / Im;
      /* Its stiff diagonal part, for the Rosenbrock-W step. */
      a_el = factor * dload;
      if (j == BB_HIP && (m->legs[l].enabled & BB_MASK(BB_GLIL))) b_el = factor * m->legs[l].glil.d;
      e->rotor_a[l][j] = ((e->saturated[l][j] ? 0.0 : kt / R * m->kp[l][j]) + a_el) / Im;
      e->rotor_b[l][j] = (kt / R * ((e->saturated[l][j] ? 0.0 : m->kd[l][j]) + m->motor_kv[l][j]) +
                          m->motor_damping[l][j] + m->motor_coulomb[l][j] / vs * (1.0 - tw * tw) +
                          b_el) / Im;
      if (e->rotor_a[l][j] < 0.0) e->rotor_a[l][j] = 0.0;
    }
  }
  /* Everything an output sample needs is there: without dxdt, the link dynamics (bias
   * forces, mass matrix and its factorisation) are skipped. */
  if (dxdt == NULL) return BB_OK;
  /* Links: M qdd = tau - bias. */
  tree_dynamics(m, x, &tr, fext, bias, e->mass);
  for (i = 0; i < nq; i++) {
    e->qdd[i] = tau[i] - bias[i];
    memcpy(ltdl[i], e->mass[i], (size_t)nq * sizeof(double));
  }
  /* The parent degree of freedom of each one, from the tree (-1 for a root). */
  for (i = 0; i < BBS_NBODY; i++)
    if (tr.dof[i] >= 0) lambda[tr.dof[i]] = tr.parent[i] >= 0 ? tr.dof[tr.parent[i]] : -1;
  if (bbs_ltdl_factor(ltdl, nq, lambda) != 0) return BB_ERR_DIVERGED;
  bbs_ltdl_solve(ltdl, nq, lambda, e->qdd);
  for (i = 0; i < nq; i++) {
    dxdt[i] = qd[i];
    dxdt[nq + i] = e->qdd[i];
  }
  for (l = 0; l < BB_NLEG; l++) {
    for (j = 0; j < BB_NJOINT; j++) {
      dxdt[bbs_th(m, l, j)] = x[bbs_thd(m, l, j)];
      dxdt[bbs_thd(m, l, j)] = e->thdd[l][j];
    }
    for (c = 0; c < 2; c++) dxdt[bbs_slip(m, l, c)] = e->slipd[2 * l + c];
  }
  return BB_OK;
}

int bb_sim_derivative(const bb_sim_model *m, double t, const double *x, double *dxdt) {
  bbs_eval e;
  if (m == NULL || !m->ready || x == NULL || dxdt == NULL) return BB_ERR_NULL;
  return bbs_evaluate(m, t, x, &e, dxdt);
}

void bbs_observe(const bb_sim_model *m, double t, const double *x, bbs_obs *o) {
  tree tr;
  int l, j, c;
  tree_kinematics(m, x, &tr);
  o->hip_height = tr.o[0][1];
  for (l = 0; l < BB_NLEG; l++) {
    for (c = 0; c < 2; c++) {
      const int k = 2 * l + c;
      double pos[2], vel[2], f[2], sdot;
      point_state(&tr, 3 + 3 * l, c == 0 ? m->heel[l] : m->toe[l], pos, vel);
      contact_force(m, pos, vel, x[bbs_slip(m, l, c)], f, &sdot);
      o->fn[k] = f[1];
      o->height[k] = pos[1];
    }
    double th[BB_NJOINT], thd[BB_NJOINT];
    bbs_desired_leg(m, l, t, th, thd);
    for (j = 0; j < BB_NJOINT; j++) {
      double u = pd_command(m, l, j, th[j], thd[j], x[bbs_th(m, l, j)], x[bbs_thd(m, l, j)]);
      o->u_command[l][j] = u;
      o->saturated[l][j] = fabs(u) >= m->voltage_limit;
      o->u[l][j] = o->saturated[l][j] ? (u > 0 ? m->voltage_limit : -m->voltage_limit) : u;
    }
  }
}

void bbs_power(const bb_sim_model *m, double t, const double *x,
               double power[BB_NLEG][BB_NJOINT]) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++) {
    double th[BB_NJOINT], thd[BB_NJOINT];
    bbs_desired_leg(m, l, t, th, thd);
    for (j = 0; j < BB_NJOINT; j++) {
      const double w = x[bbs_thd(m, l, j)];
      double u = pd_command(m, l, j, th[j], thd[j], x[bbs_th(m, l, j)], w);
      if (fabs(u) >= m->voltage_limit) u = u > 0 ? m->voltage_limit : -m->voltage_limit;
      power[l][j] = u * (u - m->motor_kv[l][j] * w) / m->motor_resistance[l][j];
    }
  }
}

/* ---- energy and outputs ------------------------------------------------------------------ */

double bb_sim_mechanical_energy(const bb_sim_model *m, const double *x) {
  const int nq = m->nq;
  const double *qd = x + nq;
  tree tr;
  double fext[BBS_NBODY][3], bias[7], mass[7][7], E = 0.0;
  int i, k, l, j, c;
  memset(fext, 0, sizeof fext);
  tree_kinematics(m, x, &tr);
  tree_dynamics(m, x, &tr, fext, bias, mass);
  for (i = 0; i < nq; i++)
    for (k = 0; k < nq; k++) E += 0.5 * qd[i] * mass[i][k] * qd[k];
  /* Gravity: the height of every body's centre of mass. */
  for (i = 0; i < BBS_NBODY; i++) {
    const double s = tr.sphi[i], cph = tr.cphi[i];
    const double cy = tr.o[i][1] + (s * tr.I[i].hx + cph * tr.I[i].hy) / tr.I[i].m;
    E += tr.I[i].m * m->gravity * cy;
  }
  for (l = 0; l < BB_NLEG; l++) {
    double ql[3], tl[3];
    bb_leg_out o;
    for (j = 0; j < BB_NJOINT; j++) {
      double d1, d2;
      ql[j] = x[bbs_q(m, l, j)];
      tl[j] = x[bbs_th(m, l, j)];
      if (j != BB_HIP) tl[j] = bbs_winding(tl[j], m->winding_band, &d1, &d2);
      E += 0.5 * m->motor_inertia[l][j] * x[bbs_thd(m, l, j)] * x[bbs_thd(m, l, j)];
    }
    bb_leg_eval(&m->legs[l], ql, tl, NULL, NULL, &o);
    /* Springs: tendons F^2 / 2k, the b-SEA (k (theta - q))^2 / 2k. */
    for (k = BB_VAS; k < BB_NSTRUCT; k++) {
      const bb_mono *mono = bbu_leg_mono_const(&m->legs[l], k);
      const double kk = mono ? mono->k : bbu_leg_biart_const(&m->legs[l], k)->k;
      if ((m->legs[l].enabled & BB_MASK(k)) && kk > 0.0)
        E += o.force_struct[k] * o.force_struct[k] / (2.0 * kk);
    }
    if ((m->legs[l].enabled & BB_MASK(BB_GLIL)) && m->legs[l].glil.k > 0.0) {
      const double d = tl[BB_HIP] - ql[BB_HIP];
      E += 0.5 * m->legs[l].glil.k * d * d;
    }
    /* Ground springs. */
    for (c = 0; c < 2; c++) {
      double pos[2];
      const double s = x[bbs_slip(m, l, c)];
      point_state(&tr, 3 + 3 * l, c == 0 ? m->heel[l] : m->toe[l], pos, NULL);
      if (m->ground_enabled && pos[1] < 0.0)
        E += m->ground_stiffness * pow(-pos[1], m->ground_exponent + 1.0) /
             (m->ground_exponent + 1.0);
      E += 0.5 * m->ground_tangent_stiffness * s * s;
    }
  }
  return E;
}

void bbs_output_row(const bb_sim_model *m, double t, const double *x, const bbs_eval *e,
                    double energy[BB_NLEG][BB_NJOINT], double *row) {
  int l, j, s, c, k = 0;
  double total = 0.0;
  row[k++] = t;
  row[k++] = e->hip_height;
  row[k++] = m->trunk_mode == BB_TRUNK_VERTICAL ? x[m->nq] : 0.0;
#define PER_JOINT(expr)                                                                            \
  for (l = 0; l < BB_NLEG; l++)                                                                    \
    for (j = 0; j < BB_NJOINT; j++) row[k++] = (expr);
  PER_JOINT(x[bbs_q(m, l, j)])
  PER_JOINT(x[bbs_qd(m, l, j)])
  PER_JOINT(x[bbs_th(m, l, j)])
  PER_JOINT(x[bbs_thd(m, l, j)])
  PER_JOINT(e->theta_des[l][j])
  PER_JOINT(e->leg[l].tau_joint[j])
  PER_JOINT(e->tau_m[l][j])
  PER_JOINT(e->u[l][j])
  PER_JOINT(e->current[l][j])
  PER_JOINT(e->power[l][j])
  PER_JOINT(energy[l][j])
#undef PER_JOINT
#define PER_STRUCT(expr)                                                                           \
  for (l = 0; l < BB_NLEG; l++)                                                                    \
    for (s = 0; s < BB_NSTRUCT; s++) row[k++] = (expr);
  PER_STRUCT(e->leg[l].tau_struct[s][0])
  PER_STRUCT(e->leg[l].tau_struct[s][1])
  PER_STRUCT(e->leg[l].tau_struct_motor[s])
  PER_STRUCT(e->leg[l].force_struct[s])
#undef PER_STRUCT
#define PER_CONTACT(expr)                                                                          \
  for (l = 0; l < BB_NLEG; l++)                                                                    \
    for (c = 0; c < 2; c++) row[k++] = (expr);
  PER_CONTACT(e->contact_force[2 * l + c][0])
  PER_CONTACT(e->contact_force[2 * l + c][1])
  PER_CONTACT(e->contact_pos[2 * l + c][0])
  PER_CONTACT(e->contact_pos[2 * l + c][1])
#undef PER_CONTACT
  for (c = 0; c < BBS_NCONTACT; c++) total += e->contact_force[c][1];
  row[k++] = total;
}
