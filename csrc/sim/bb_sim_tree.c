/*
 * The planar rigid-body tree of the simulator: kinematics, bias forces, mass matrix and its
 * factorisation.
 *
 * Links: a kinematic tree of seven bodies (trunk; thigh, shank, foot per leg) in planar
 * spatial algebra (Featherstone, Rigid Body Dynamics Algorithms, ch. 2 and 4, planar form):
 * motion vectors (omega, vx, vy) and force vectors (n, fx, fy) in body coordinates. The
 * recursive Newton-Euler algorithm gives the bias forces (gravity, velocity products and
 * contact forces), the composite-rigid-body algorithm the mass matrix; M qdd = tau - bias is
 * solved by the mass matrix's tree-structured LTDL factorisation (below). The trunk is
 * "fixed" (held in the air), prismatic along y (the vertical guide), or on a chain of joints
 * in front of it: prismatic along y (z), prismatic along x (x) and, planar, revolute (the
 * pitch), with massless bodies between them. The passes are written for this topology
 * (revolute leg joints, the trunk's joints the only ones of other types) rather than driven
 * by tables of parents and joint types: the same arithmetic in the same order without the
 * tables' loads and branches (6 % fewer instructions per hop, bit for bit the same results,
 * December 2026). The chain's massless bodies are not bodies of the passes: both prismatic
 * joints keep the world's orientation, so the bodies between them have zero velocity
 * products and the base's acceleration (gravity), and the trunk's force reaches them
 * unchanged but for the pitch's rotation. So the trunk's bias forces and mass-matrix entries
 * are the world components of its force (and composite inertia), and the pitch's its moment
 * about the hip axis (trunk_force, trunk_coupling).
 */
#include <string.h>

#include "core/bb_internal.h"
#include "core/bb_math.h"
#include "sim/bb_sim_internal.h"

/* X v: a motion vector from parent to child coordinates. */
static inline void x_motion(const bbs_plnr *X, const double *v, double *out) {
  const double w = v[0];
  out[0] = w;
  out[1] = -(X->c * X->y) * w + X->c * v[1] + X->s * v[2];
  out[2] = (X->s * X->y) * w - X->s * v[1] + X->c * v[2];
}

/* X^T f: a force vector from child to parent coordinates, added to out. */
static inline void xt_force_add(const bbs_plnr *X, const double *f, double *out) {
  out[0] += f[0] + -(X->c * X->y) * f[1] + (X->s * X->y) * f[2];
  out[1] += X->c * f[1] - X->s * f[2];
  out[2] += X->s * f[1] + X->c * f[2];
}

/* I v for a rigid-body inertia. */
static inline void i_mul(const bbs_inertia *I, const double *v, double *out) {
  out[0] = I->io * v[0] - I->hy * v[1] + I->hx * v[2];
  out[1] = -I->hy * v[0] + I->m * v[1];
  out[2] = I->hx * v[0] + I->m * v[2];
}

/* X^T I X: a child's (composite) bbs_inertia in parent coordinates, added to out. */
static inline void xt_inertia_add(const bbs_plnr *X, const bbs_inertia *I, bbs_inertia *out) {
  /* A point c of the child is R c + (0, y) in the parent. */
  const double hx = X->c * I->hx - X->s * I->hy, hy = X->s * I->hx + X->c * I->hy;
  out->m += I->m;
  out->hx += hx;
  out->hy += hy + I->m * X->y;
  out->io += I->io + 2.0 * (X->y * hy) + I->m * (X->y * X->y);
}

static inline bbs_inertia body_inertia(double m, double cx, double cy, double ic) {
  bbs_inertia I;
  I.m = m;
  I.hx = m * cx;
  I.hy = m * cy;
  I.io = ic + m * (cx * cx + cy * cy);
  return I;
}

/* The tree's topology is fixed, so the passes below are written for it rather than read
 * from tables: body 0 is the trunk, on the vertical guide (a prismatic joint along y, degree
 * of freedom 0), fixed (none), on the boom (z, x: degrees of freedom 0, 1) or planar (z, x,
 * pitch: 0, 1, 2); body 1 + 3 l + b is segment b of leg l, on a revolute joint (degree of
 * freedom bbs_q(m, l, b)) to the trunk (b = 0) or to the segment above it. */
static inline int body(int l, int b) { return 1 + BB_NSEG * l + b; }

/* The boom's and the planar trunk's passes are kept out of line (BBS_NOINLINE), so that the
 * fixed trunk's and the guide's keep the code they had before those existed (bit for bit
 * their results, and their instruction count: docs/simulator.md, "The trunk"); so is the
 * armature of direct motors (motor_mode). */
static inline int parent_body(int i) { return (i - 1) % BB_NSEG == 0 ? 0 : i - 1; }

/* The legs' kinematics below the trunk's pose and velocity. */
BB_INLINE void legs_kinematics(const bb_sim_model *m, const double *x, int nleg, bbs_tree *t) {
  const double *q = x, *qd = x + m->nq;
  int l, b;
  /* Legs: thigh at the hip, shank at the knee, foot at the ankle. */
  for (l = 0; l < nleg; l++) {
    for (b = 0; b < BB_NSEG; b++) {
      const int i = body(l, b), p = parent_body(i), d = bbs_q(m, l, b);
      const double ry = b == 0 ? 0.0 : (b == 1 ? -m->thigh_length[l] : -m->shank_length[l]);
      const double cp = t->cphi[p], sp = t->sphi[p];
      double s, c, vj[3];
      bbu_sincos_fast(q[d], &s, &c);
      t->X[i].c = c;
      t->X[i].s = s;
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

/* The trunk's pose and velocity, shared by bbs_tree_kinematics and bbs_foot_kinematics: its
 * transform X0 (the joint's rotation and height), its world origin o and orientation (X0->c,
 * X0->s), and its velocity v in its own coordinates. Returns the trunk's dof (-1: fixed).
 * On the boom or planar the origin is the hip axis at (x, z), rotated by the pitch, and the
 * velocity the world velocity (xdot, zdot) of the hip axis rotated into the trunk frame; X0
 * is the pitch's rotation (on the boom the identity at height z, as on the guide: the leg
 * passes read X[0] only as the trunk's joint). */
BB_INLINE int trunk_pose(const bb_sim_model *m, const double *xs, bbs_plnr *X0, double o[2],
                         double v[3]) {
  const double *q = xs, *qd = xs + m->nq;
  X0->c = 1.0;
  X0->s = 0.0;
  if (m->trunk_mode >= BB_TRUNK_PLANAR) {
    const double z = q[BBS_TRUNK_Z], x = q[BBS_TRUNK_X];
    const double zd = qd[BBS_TRUNK_Z], xd = qd[BBS_TRUNK_X];
    o[0] = x;
    o[1] = z;
    if (m->trunk_mode == BB_TRUNK_PLANAR) {
      double s, c;
      bbu_sincos_fast(q[BBS_TRUNK_PITCH], &s, &c);
      X0->c = c;
      X0->s = s;
      X0->y = 0.0;
      v[0] = qd[BBS_TRUNK_PITCH];
      v[1] = c * xd + s * zd;
      v[2] = -s * xd + c * zd;
      return BBS_TRUNK_PITCH;
    }
    X0->y = z;
    v[0] = 0.0;
    v[1] = xd;
    v[2] = zd;
    return BBS_TRUNK_X;
  }
  o[0] = 0.0;
  v[0] = v[1] = 0.0;
  if (m->trunk_mode == BB_TRUNK_VERTICAL) {
    X0->y = o[1] = q[0];
    v[2] = qd[0];
    return 0;
  }
  X0->y = o[1] = m->trunk_height;
  v[2] = 0.0;
  return -1;
}

/* The tree's trunk (trunk_pose) and then its legs. */
BB_INLINE void tree_kinematics(const bb_sim_model *m, const double *x, int nleg, bbs_tree *t) {
  t->nleg = nleg;
  t->I[0] = body_inertia(m->trunk_mass, m->trunk_com[0], m->trunk_com[1], m->trunk_inertia);
  t->trunk_dof = trunk_pose(m, x, &t->X[0], t->o[0], t->v[0]);
  t->cphi[0] = t->X[0].c;
  t->sphi[0] = t->X[0].s;
  legs_kinematics(m, x, nleg, t);
}

/* The boom or planar, apart: see tree_dynamics. */
static BBS_NOINLINE void kinematics_free_root(const bb_sim_model *m, const double *xs, int nleg,
                                              bbs_tree *t) {
  tree_kinematics(m, xs, nleg, t);
}

void bbs_tree_kinematics(const bb_sim_model *m, const double *x, int nleg, bbs_tree *t) {
  if (m->trunk_mode >= BB_TRUNK_PLANAR) {
    kinematics_free_root(m, x, nleg, t);
    return;
  }
  tree_kinematics(m, x, nleg, t);
}

void bbs_foot_kinematics(const bb_sim_model *m, const double *x, int l, bbs_foot *f) {
  const double *q = x, *qd = x + m->nq;
  bbs_plnr X0;
  double cp, sp, o[2], v[3];
  int b;
  /* bbs_tree_kinematics' trunk and the leg's bodies, in the same arithmetic. */
  (void)trunk_pose(m, x, &X0, o, v);
  cp = X0.c;
  sp = X0.s;
  for (b = 0; b < BB_NSEG; b++) {
    const int d = bbs_q(m, l, b);
    const double ry = b == 0 ? 0.0 : (b == 1 ? -m->thigh_length[l] : -m->shank_length[l]);
    bbs_plnr X;
    double s, c, vj[3];
    bbu_sincos_fast(q[d], &s, &c);
    X.c = f->cq[b] = c;
    X.s = f->sq[b] = s;
    X.y = ry;
    o[0] = o[0] - sp * ry;
    o[1] = o[1] + cp * ry;
    {
      const double cn = cp * c - sp * s, sn = sp * c + cp * s;
      cp = cn;
      sp = sn;
    }
    x_motion(&X, v, vj);
    vj[0] += qd[d];
    memcpy(v, vj, sizeof vj);
  }
  f->c = cp;
  f->s = sp;
  memcpy(f->o, o, sizeof o);
  memcpy(f->v, v, sizeof v);
}

void bbs_contact_points(const bb_sim_model *m, const double *x, double pos[BBS_NCONTACT][2]) {
  bbs_tree t;
  int l;
  bbs_tree_kinematics(m, x, BB_NLEG, &t);
  for (l = 0; l < BB_NLEG; l++) {
    bbs_point_state(&t, 3 + 3 * l, m->heel[l], pos[2 * l], NULL);
    bbs_point_state(&t, 3 + 3 * l, m->toe[l], pos[2 * l + 1], NULL);
  }
}

/* The Newton-Euler forward pass of body i, whose parent's acceleration is ap: its
 * acceleration a[i] with zero joint accelerations, and its force
 * f[i] = I a + v x* (I v) - f_ext. rate: its joint's speed; revolute: whether the joint is
 * revolute (else prismatic along y, or fixed with rate 0). */
static inline void forward(const bbs_tree *t, int i, const double *ap, double rate,
                           int revolute, double a[BBS_NBODY][3], double f[BBS_NBODY][3],
                           double fext[BBS_NBODY][3]) {
  const double *v = t->v[i];
  double Iv[3], ai[3]; /* a[i] in a local: read back just after its stores, it would stall */
  x_motion(&t->X[i], ap, ai);
  /* a += v x (S qdot) */
  if (revolute) {
    ai[1] += v[2] * rate;
    ai[2] -= v[1] * rate;
  } else {
    ai[1] -= v[0] * rate;
  }
  memcpy(a[i], ai, sizeof ai);
  /* v x* g = (-vy gx + vx gy, -w gy, w gx). */
  i_mul(&t->I[i], v, Iv);
  i_mul(&t->I[i], ai, f[i]);
  f[i][0] += -v[2] * Iv[1] + v[1] * Iv[2] - fext[i][0];
  f[i][1] += -v[0] * Iv[2] - fext[i][1];
  f[i][2] += v[0] * Iv[1] - fext[i][2];
}

/* The backward pass of leg body i (parent p): its bias force on its own (revolute) degree of
 * freedom d, its force and composite inertia added to its parent's. */
static inline void backward(const bbs_tree *t, int i, int p, int d, double f[BBS_NBODY][3],
                            bbs_inertia *Ic, double *bias) {
  bias[d] = f[i][0];
  xt_force_add(&t->X[i], f[i], f[p]);
  xt_inertia_add(&t->X[i], &Ic[i], &Ic[p]);
}

/* Leg 1's diagonal of the mass matrix from leg 0's: all of leg 1's block a mirrored
 * evaluation reads (bbs_link_accelerations' mass_diag; the mirrored factorisation works leg 0's
 * rows only). */
static void mirror_mass(const bb_sim_model *m, double mass[BBS_MAXQ][BBS_MAXQ]) {
  int a;
  for (a = 0; a < BB_NJOINT; a++) {
    const int a0 = bbs_q(m, 0, a), a1 = bbs_q(m, 1, a);
    mass[a1][a1] = mass[a0][a0];
  }
}

/* The trunk's bias forces on the boom or planar from its force f (trunk coordinates): the
 * force's world components on the prismatic joints, the moment about the hip axis on the
 * pitch (S^T X^T f, X the pitch's rotation). */
static inline void trunk_force(const bbs_tree *t, const double f[3], double *bias) {
  if (t->trunk_dof == BBS_TRUNK_PITCH) {
    const double c = t->X[0].c, s = t->X[0].s;
    bias[BBS_TRUNK_Z] = s * f[1] + c * f[2];
    bias[BBS_TRUNK_X] = c * f[1] - s * f[2];
    bias[BBS_TRUNK_PITCH] = f[0];
  } else {
    bias[BBS_TRUNK_Z] = f[2];
    bias[BBS_TRUNK_X] = f[1];
  }
}

/* The mass matrix's entries between degree of freedom d and the trunk's on the boom or planar,
 * from F = Ic S_d in trunk coordinates: S^T X^T F for each of the trunk's joints. */
static inline void trunk_coupling(const bbs_tree *t, const double F[3], int d,
                                  double mass[BBS_MAXQ][BBS_MAXQ]) {
  double fz, fx;
  if (t->trunk_dof == BBS_TRUNK_PITCH) {
    const double c = t->X[0].c, s = t->X[0].s;
    fz = s * F[1] + c * F[2];
    fx = c * F[1] - s * F[2];
    mass[d][BBS_TRUNK_PITCH] = mass[BBS_TRUNK_PITCH][d] = F[0];
  } else {
    fz = F[2];
    fx = F[1];
  }
  mass[d][BBS_TRUNK_Z] = mass[BBS_TRUNK_Z][d] = fz;
  mass[d][BBS_TRUNK_X] = mass[BBS_TRUNK_X][d] = fx;
}

/* The trunk's own block of the mass matrix on the boom or planar from the whole tree's
 * composite inertia Ic (trunk coordinates): the total mass on both translations (which do not
 * couple), and the pitch's S^T Ic S and coupling (minus the first moment's world y, and its x). */
static inline void trunk_block(const bbs_tree *t, const bbs_inertia *Ic,
                               double mass[BBS_MAXQ][BBS_MAXQ]) {
  mass[BBS_TRUNK_Z][BBS_TRUNK_Z] = mass[BBS_TRUNK_X][BBS_TRUNK_X] = Ic->m;
  mass[BBS_TRUNK_Z][BBS_TRUNK_X] = mass[BBS_TRUNK_X][BBS_TRUNK_Z] = 0.0;
  if (t->trunk_dof == BBS_TRUNK_PITCH) {
    const double F[3] = {Ic->io, -Ic->hy, Ic->hx};
    trunk_coupling(t, F, BBS_TRUNK_PITCH, mass);
  }
}

/* bbs_tree_dynamics for a trunk fixed or on the guide (free_root 0: one degree of freedom at
 * most, prismatic along y) or on the boom or planar (1): inlined for each, so that the former
 * runs the arithmetic it ran before the free roots existed, with no test of theirs. */
BB_INLINE void tree_dynamics(const bb_sim_model *m, const double *x, const bbs_tree *t,
                             double fext[BBS_NBODY][3], double *bias,
                             double mass[BBS_MAXQ][BBS_MAXQ], const int free_root) {
  const double *qd = x + m->nq;
  const double a0[3] = {0.0, 0.0, m->gravity}; /* gravity as an upward base acceleration */
  const int trunk = t->trunk_dof, nleg = t->nleg;
  double a[BBS_NBODY][3], f[BBS_NBODY][3];
  bbs_inertia Ic[BBS_NBODY];
  int i, j, l, b;
  /* Parents before children; the trunk's joint is the pitch (planar) or prismatic. */
  if (free_root && trunk == BBS_TRUNK_PITCH)
    forward(t, 0, a0, qd[BBS_TRUNK_PITCH], 1, a, f, fext);
  else
    forward(t, 0, a0, trunk >= 0 ? qd[trunk] : 0.0, 0, a, f, fext);
  Ic[0] = t->I[0];
  for (l = 0; l < nleg; l++)
    for (b = 0; b < BB_NSEG; b++) {
      i = body(l, b);
      forward(t, i, a[parent_body(i)], qd[bbs_q(m, l, b)], 1, a, f, fext);
      Ic[i] = t->I[i];
    }
  /* Children before parents. */
  if (nleg == BB_NLEG) {
    for (l = BB_NLEG - 1; l >= 0; l--)
      for (b = BB_NSEG - 1; b >= 0; b--) {
        i = body(l, b);
        backward(t, i, parent_body(i), bbs_q(m, l, b), f, Ic, bias);
      }
  } else {
    /* Leg 0's foot and shank, whose bias forces leg 1 copies; then the thighs into the trunk,
     * leg 1's first as above, leg 0's thigh standing in for it (its finished force and
     * composite inertia are what leg 1's would be). */
    for (b = BB_NSEG - 1; b > 0; b--)
      backward(t, body(0, b), body(0, b - 1), bbs_q(m, 0, b), f, Ic, bias);
    for (b = 1; b < BB_NSEG; b++) bias[bbs_q(m, 1, b)] = bias[bbs_q(m, 0, b)];
    backward(t, body(0, 0), 0, bbs_q(m, 1, 0), f, Ic, bias);
    backward(t, body(0, 0), 0, bbs_q(m, 0, 0), f, Ic, bias);
  }
  if (free_root)
    trunk_force(t, f[0], bias);
  else if (trunk >= 0)
    bias[trunk] = f[0][2]; /* S^T f of the prismatic joint along y */
  /* Mass matrix: the entries of unrelated branches (left and right leg) are zero; every
   * other entry of the nq x nq matrix is written below (of a mirrored tree's: leg 0's block,
   * the trunk's diagonal and its coupling to leg 0, leg 1's diagonal). */
  if (nleg == BB_NLEG)
    for (i = 0; i < BB_NJOINT; i++)
      for (j = 0; j < BB_NJOINT; j++)
        mass[bbs_q(m, 0, i)][bbs_q(m, 1, j)] = mass[bbs_q(m, 1, j)][bbs_q(m, 0, i)] = 0.0;
  if (free_root)
    trunk_block(t, &Ic[0], mass);
  else if (trunk >= 0)
    mass[trunk][trunk] = Ic[0].m; /* S^T Ic S of the prismatic joint */
  for (l = 0; l < nleg; l++)
    for (b = 0; b < BB_NSEG; b++) {
      const int di = bbs_q(m, l, b);
      double F[3], G[3];
      int k;
      i = body(l, b);
      F[0] = Ic[i].io; /* F = Ic S */
      F[1] = -Ic[i].hy;
      F[2] = Ic[i].hx;
      mass[di][di] = F[0];
      /* Up the leg to the thigh, then into the trunk: the ancestors' entries S^T F. */
      for (k = b; k >= 0; k--) {
        G[0] = G[1] = G[2] = 0.0;
        xt_force_add(&t->X[body(l, k)], F, G);
        memcpy(F, G, sizeof F);
        if (k > 0) {
          const int dj = bbs_q(m, l, k - 1);
          mass[di][dj] = mass[dj][di] = F[0];
        } else if (free_root) {
          trunk_coupling(t, F, di, mass);
        } else if (trunk >= 0) {
          mass[di][trunk] = mass[trunk][di] = F[2];
        }
      }
    }
  if (nleg == 1) mirror_mass(m, mass);
}

static BBS_NOINLINE void dynamics_free_root(const bb_sim_model *m, const double *x,
                                            const bbs_tree *t, double fext[BBS_NBODY][3],
                                            double *bias, double mass[BBS_MAXQ][BBS_MAXQ]) {
  tree_dynamics(m, x, t, fext, bias, mass, 1);
}

/* The rotors of direct motors on their joints' diagonal (armature): a rotor geared rigidly to
 * its joint adds its reflected inertia motor_inertia to the joint's own (every leg's: a
 * mirrored tree's leg 1 diagonal is leg 0's, and so are the identical legs' motors). */
static BBS_NOINLINE void add_armature(const bb_sim_model *m, double mass[BBS_MAXQ][BBS_MAXQ]) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      if (m->motor_kind[l][j] == BB_MOTOR_DIRECT)
        mass[bbs_q(m, l, j)][bbs_q(m, l, j)] += m->motor_inertia[l][j];
}

/* The same with the armature of direct motors (a model that is not all sea). */
static BBS_NOINLINE void dynamics_armature(const bb_sim_model *m, const double *x,
                                           const bbs_tree *t, double fext[BBS_NBODY][3],
                                           double *bias, double mass[BBS_MAXQ][BBS_MAXQ]) {
  if (t->trunk_dof > 0)
    dynamics_free_root(m, x, t, fext, bias, mass);
  else
    tree_dynamics(m, x, t, fext, bias, mass, 0);
  add_armature(m, mass);
}

void bbs_tree_dynamics(const bb_sim_model *m, const double *x, const bbs_tree *t,
                       double fext[BBS_NBODY][3], double *bias, double mass[BBS_MAXQ][BBS_MAXQ]) {
  if (!m->all_sea) {
    dynamics_armature(m, x, t, fext, bias, mass);
    return;
  }
  if (t->trunk_dof > 0) {
    dynamics_free_root(m, x, t, fext, bias, mass);
    return;
  }
  tree_dynamics(m, x, t, fext, bias, mass, 0);
}

/* ---- the mass matrix's tree-structured factorisation ------------------------------------- */

/* Featherstone's LTDL factorisation (RBDA section 6.5): with every degree of freedom numbered
 * after its parent (lambda), H = L^T D L with L unit lower triangular and no fill-in; only
 * ancestors interact, so the factorisation and the solves cost O(n d) for a tree of depth d,
 * and no square roots are needed. H is overwritten by L below the diagonal and by 1/D on it. */
int bbs_ltdl_factor(double h[BBS_MAXQ][BBS_MAXQ], int n, const int *lambda) {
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

void bbs_ltdl_solve(double l[BBS_MAXQ][BBS_MAXQ], int n, const int *lambda, double *x) {
  int i, j;
  for (i = n - 1; i >= 0; i--) /* L^T y = b */
    for (j = lambda[i]; j >= 0; j = lambda[j]) x[j] -= l[i][j] * x[i];
  for (i = 0; i < n; i++) x[i] *= l[i][i]; /* D z = y */
  for (i = 0; i < n; i++)                  /* L x = z */
    for (j = lambda[i]; j >= 0; j = lambda[j]) x[i] -= l[i][j] * x[j];
}

/* The factorisation and solve of a mirrored tree (bbs_tree_kinematics with nleg = 1): leg 1's
 * block of H and of the right-hand side equal leg 0's, the trunk (degree of freedom trunk, -1
 * when fixed) is their only common ancestor, and a leg's entries never read the trunk's
 * diagonal (only update it). So leg 0's rows are worked as in bbs_ltdl_factor and
 * bbs_ltdl_solve (leg 1's rows of H are not read, and leg 1's factor is not kept), leg 1's
 * solution is leg 0's (which would give the same bits), and the trunk's entry takes both legs'
 * updates in the order those functions apply them: leg 1's rows first (foot, shank, thigh),
 * then leg 0's, the same values twice. */
static int ltdl_factor_mirrored(double h[BBS_MAXQ][BBS_MAXQ], int leg0, int trunk) {
  double dtrunk[BB_NJOINT];
  int kk, ii, j, r;
  /* Leg 0 is a chain: the ancestors of joint leg0 + kk are the joints above it, nearest
   * first, then the trunk. */
  for (kk = BB_NJOINT - 1; kk >= 0; kk--) {
    const int k = leg0 + kk;
    double inv;
    if (!(h[k][k] > 0.0)) return -1;
    inv = 1.0 / h[k][k];
    for (ii = kk - 1; ii >= 0; ii--) {
      const int i = leg0 + ii;
      const double a = h[k][i] * inv;
      for (j = i; j >= leg0; j--) h[i][j] -= a * h[k][j];
      if (trunk >= 0) h[i][trunk] -= a * h[k][trunk];
      h[k][i] = a;
    }
    if (trunk >= 0) {
      const double a = h[k][trunk] * inv;
      dtrunk[BB_NJOINT - 1 - kk] = a * h[k][trunk];
      h[k][trunk] = a;
    }
    h[k][k] = inv;
  }
  if (trunk < 0) return 0;
  for (ii = 0; ii < 2; ii++)
    for (r = 0; r < BB_NJOINT; r++) h[trunk][trunk] -= dtrunk[r];
  if (!(h[trunk][trunk] > 0.0)) return -1;
  h[trunk][trunk] = 1.0 / h[trunk][trunk];
  return 0;
}

static void ltdl_solve_mirrored(double l[BBS_MAXQ][BBS_MAXQ], int leg0, int leg1, int trunk,
                                double *x) {
  double dtrunk[BB_NJOINT];
  int ii, jj, r;
  for (ii = BB_NJOINT - 1; ii >= 0; ii--) { /* L^T y = b */
    const int i = leg0 + ii;
    for (jj = ii - 1; jj >= 0; jj--) x[leg0 + jj] -= l[i][leg0 + jj] * x[i];
    if (trunk >= 0) dtrunk[BB_NJOINT - 1 - ii] = l[i][trunk] * x[i];
  }
  if (trunk >= 0) {
    for (ii = 0; ii < 2; ii++)
      for (r = 0; r < BB_NJOINT; r++) x[trunk] -= dtrunk[r];
    x[trunk] *= l[trunk][trunk];
  }
  for (ii = 0; ii < BB_NJOINT; ii++) x[leg0 + ii] *= l[leg0 + ii][leg0 + ii]; /* D z = y */
  for (ii = 0; ii < BB_NJOINT; ii++) {                                        /* L x = z */
    const int i = leg0 + ii;
    for (jj = ii - 1; jj >= 0; jj--) x[i] -= l[i][leg0 + jj] * x[leg0 + jj];
    if (trunk >= 0) x[i] -= l[i][trunk] * x[trunk];
  }
  memcpy(x + leg1, x + leg0, BB_NJOINT * sizeof(double));
}

/* The same for a trunk of nt >= 2 degrees of freedom (the boom, planar), a chain 0 <- 1 <- ...
 * <- nt - 1 above both legs: leg 0's rows are worked as bbs_ltdl_factor works them, their
 * updates of the trunk's block recorded (row r = foot, shank, thigh) and applied twice, as
 * leg 1's rows and then leg 0's would apply them; then the trunk's rows. */
static int ltdl_factor_mirrored_chain(double h[BBS_MAXQ][BBS_MAXQ], int leg0, int nt) {
  double d[BB_NJOINT][BBS_MAXTRUNK][BBS_MAXTRUNK];
  int kk, ii, i, j, r, k;
  for (kk = BB_NJOINT - 1; kk >= 0; kk--) {
    double inv;
    r = BB_NJOINT - 1 - kk;
    k = leg0 + kk;
    if (!(h[k][k] > 0.0)) return -1;
    inv = 1.0 / h[k][k];
    for (ii = kk - 1; ii >= 0; ii--) { /* the joints above, nearest first */
      const double a = h[k][leg0 + ii] * inv;
      i = leg0 + ii;
      for (j = i; j >= leg0; j--) h[i][j] -= a * h[k][j];
      for (j = nt - 1; j >= 0; j--) h[i][j] -= a * h[k][j];
      h[k][i] = a;
    }
    for (i = nt - 1; i >= 0; i--) { /* then the trunk's, nearest first */
      const double a = h[k][i] * inv;
      for (j = i; j >= 0; j--) d[r][i][j] = a * h[k][j];
      h[k][i] = a;
    }
    h[k][k] = inv;
  }
  for (ii = 0; ii < 2; ii++)
    for (r = 0; r < BB_NJOINT; r++)
      for (i = nt - 1; i >= 0; i--)
        for (j = i; j >= 0; j--) h[i][j] -= d[r][i][j];
  for (k = nt - 1; k >= 0; k--) { /* the trunk's chain, as bbs_ltdl_factor */
    double inv;
    if (!(h[k][k] > 0.0)) return -1;
    inv = 1.0 / h[k][k];
    for (i = k - 1; i >= 0; i--) {
      const double a = h[k][i] * inv;
      for (j = i; j >= 0; j--) h[i][j] -= a * h[k][j];
      h[k][i] = a;
    }
    h[k][k] = inv;
  }
  return 0;
}

static void ltdl_solve_mirrored_chain(double l[BBS_MAXQ][BBS_MAXQ], int leg0, int leg1, int nt,
                                      double *x) {
  double d[BB_NJOINT][BBS_MAXTRUNK];
  int ii, jj, i, j, r;
  for (ii = BB_NJOINT - 1; ii >= 0; ii--) { /* L^T y = b */
    i = leg0 + ii;
    for (jj = ii - 1; jj >= 0; jj--) x[leg0 + jj] -= l[i][leg0 + jj] * x[i];
    for (j = nt - 1; j >= 0; j--) d[BB_NJOINT - 1 - ii][j] = l[i][j] * x[i];
  }
  for (ii = 0; ii < 2; ii++)
    for (r = 0; r < BB_NJOINT; r++)
      for (j = nt - 1; j >= 0; j--) x[j] -= d[r][j];
  for (i = nt - 1; i >= 0; i--)
    for (j = i - 1; j >= 0; j--) x[j] -= l[i][j] * x[i];
  for (i = 0; i < nt; i++) x[i] *= l[i][i]; /* D z = y */
  for (ii = 0; ii < BB_NJOINT; ii++) x[leg0 + ii] *= l[leg0 + ii][leg0 + ii];
  for (i = 0; i < nt; i++) /* L x = z */
    for (j = i - 1; j >= 0; j--) x[i] -= l[i][j] * x[j];
  for (ii = 0; ii < BB_NJOINT; ii++) {
    i = leg0 + ii;
    for (jj = ii - 1; jj >= 0; jj--) x[i] -= l[i][leg0 + jj] * x[leg0 + jj];
    for (j = nt - 1; j >= 0; j--) x[i] -= l[i][j] * x[j];
  }
  memcpy(x + leg1, x + leg0, BB_NJOINT * sizeof(double));
}

int bbs_link_accelerations(const bb_sim_model *m, const double *x, const bbs_tree *t,
                           double fext[BBS_NBODY][3], const double *tau, double *mass_diag,
                           double *qdd) {
  const int nq = m->nq;
  double bias[BBS_MAXQ], ltdl[BBS_MAXQ][BBS_MAXQ];
  int lambda[BBS_MAXQ], i;
  bbs_tree_dynamics(m, x, t, fext, bias, ltdl); /* M, factorised in place below */
  for (i = 0; i < nq; i++) {
    qdd[i] = tau[i] - bias[i];
    mass_diag[i] = ltdl[i][i];
  }
  if (t->nleg == 1) {
    const int leg0 = bbs_q(m, 0, 0), leg1 = bbs_q(m, 1, 0);
    if (t->trunk_dof > 0) {
      const int nt = t->trunk_dof + 1;
      if (ltdl_factor_mirrored_chain(ltdl, leg0, nt) != 0) return BB_ERR_DIVERGED;
      ltdl_solve_mirrored_chain(ltdl, leg0, leg1, nt, qdd);
      return BB_OK;
    }
    if (ltdl_factor_mirrored(ltdl, leg0, t->trunk_dof) != 0) return BB_ERR_DIVERGED;
    ltdl_solve_mirrored(ltdl, leg0, leg1, t->trunk_dof, qdd);
    return BB_OK;
  }
  /* The parent degree of freedom of each one (-1 for a root): the trunk's chain (each joint
   * the one before it), the trunk's last joint for a thigh, or the joint above. */
  if (t->trunk_dof >= 0) lambda[t->trunk_dof] = t->trunk_dof - 1;
  for (i = 0; i < t->trunk_dof; i++) lambda[i] = i - 1;
  for (i = 0; i < BB_NLEG * BB_NJOINT; i++) /* the legs' joints, leg by leg */
    lambda[bbs_q(m, 0, 0) + i] = i % BB_NJOINT == 0 ? t->trunk_dof : bbs_q(m, 0, 0) + i - 1;
  if (bbs_ltdl_factor(ltdl, nq, lambda) != 0) return BB_ERR_DIVERGED;
  bbs_ltdl_solve(ltdl, nq, lambda, qdd);
  return BB_OK;
}
