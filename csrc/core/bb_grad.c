/*
 * Derivatives of the structures' torques and stiffness with respect to their design parameters,
 * in closed form (docs/design.md, "Exact gradients").
 *
 * Both tendon types share one geometry, written in the proximal frame of joint 1: the fixed
 * point P, joint 2 at B = R(q1) r12, the attachment at C = R(q1 + q2) a, A = B + C, l = P - A,
 * L = |l|, E = P - B (a monoarticular tendon is r12 = 0, q2 = 0). Then (bb_tendon.c)
 *   L1 = dL/dq1 = g1 / L,  g1 = P x A;      L2 = dL/dq2 = g2 / L,  g2 = E x C;
 *   H11 = (P.A - L1^2) / L,  H12 = (P.C - L1 L2) / L,  H22 = (E.C - L2^2) / L.
 * Their gradients with respect to the world vectors P, B, C follow from dL = u . dl (u = l/L)
 * and the quotient rule,
 *   dLi = (dgi - Li dL) / L,   dHij = (dNij - dLi Lj - Li dLj - Hij dL) / L   (Nij the dot
 *   products above),
 * and those with respect to r12 and a from B = R(q1) r12, C = R(q1 + q2) a: d/dr12 = R(q1)^T d/dB,
 * d/da = R(q1 + q2)^T d/dC. The elongation dl = L(q) - L(q0) (+ |theta| r_m) brings in the
 * same gradient at the rest angles, and d L(q0) / d q0 = L1(q0) (or L2(q0)). With tau = -k dl L'
 * and S = -k (L' L' + dl L''), the chain rule gives every derivative below.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "core/bb_internal.h"
#include "biobiped/biobiped.h"

/* Geometric quantities and their gradient with respect to z = (Px, Py, r12x, r12y, ax, ay). */
enum { G_L, G_L1, G_L2, G_H11, G_H12, G_H22, G_N };
enum { Z_PX, Z_PY, Z_RX, Z_RY, Z_AX, Z_AY, Z_N };

typedef struct grad_geom {
  double v[G_N];
  double d[G_N][Z_N];
} grad_geom;

/* Turn a gradient with respect to a world vector (columns c, c + 1) into one with respect to
 * the frame vector it was rotated from by (cs, sn): d/dv = R^T d/dW. */
static void rotate_back(grad_geom *g, int c, double cs, double sn) {
  int k;
  for (k = 0; k < G_N; k++) {
    const double gx = g->d[k][c], gy = g->d[k][c + 1];
    g->d[k][c] = cs * gx + sn * gy;
    g->d[k][c + 1] = -sn * gx + cs * gy;
  }
}

static void geom_grad(const double P[2], const double r12[2], const double a[2], double q1,
                      double q2, grad_geom *g) {
  double c1, s1, c12, s12;
  double Bx, By, Cx, Cy, Ax, Ay, Ex, Ey, lx, ly, L, ux, uy, L1, L2, H11, H12, H22;
  int w;
  bbu_sincos(q1, &s1, &c1);
  bbu_sincos(q1 + q2, &s12, &c12);
  Bx = c1 * r12[0] - s1 * r12[1];
  By = s1 * r12[0] + c1 * r12[1];
  Cx = c12 * a[0] - s12 * a[1];
  Cy = s12 * a[0] + c12 * a[1];
  Ax = Bx + Cx;
  Ay = By + Cy;
  Ex = P[0] - Bx;
  Ey = P[1] - By;
  lx = P[0] - Ax;
  ly = P[1] - Ay;
  L = sqrt(lx * lx + ly * ly);
  ux = lx / L;
  uy = ly / L;
  L1 = bbu_cross(P[0], P[1], Ax, Ay) / L;
  L2 = bbu_cross(Ex, Ey, Cx, Cy) / L;
  H11 = ((P[0] * Ax + P[1] * Ay) - L1 * L1) / L;
  H12 = ((P[0] * Cx + P[1] * Cy) - L1 * L2) / L;
  H22 = ((Ex * Cx + Ey * Cy) - L2 * L2) / L;
  g->v[G_L] = L;
  g->v[G_L1] = L1;
  g->v[G_L2] = L2;
  g->v[G_H11] = H11;
  g->v[G_H12] = H12;
  g->v[G_H22] = H22;
  {
    /* Gradients of L, g1, g2, N11, N12, N22 with respect to w = (Px, Py, Bx, By, Cx, Cy). */
    const double dL[Z_N] = {ux, uy, -ux, -uy, -ux, -uy};
    const double dg1[Z_N] = {Ay, -Ax, -P[1], P[0], -P[1], P[0]};
    const double dg2[Z_N] = {Cy, -Cx, -Cy, Cx, -Ey, Ex};
    const double dN11[Z_N] = {Ax, Ay, P[0], P[1], P[0], P[1]};
    const double dN12[Z_N] = {Cx, Cy, 0.0, 0.0, P[0], P[1]};
    const double dN22[Z_N] = {Cx, Cy, -Cx, -Cy, Ex, Ey};
    for (w = 0; w < Z_N; w++) {
      const double d1 = (dg1[w] - L1 * dL[w]) / L, d2 = (dg2[w] - L2 * dL[w]) / L;
      g->d[G_L][w] = dL[w];
      g->d[G_L1][w] = d1;
      g->d[G_L2][w] = d2;
      g->d[G_H11][w] = (dN11[w] - 2.0 * L1 * d1 - H11 * dL[w]) / L;
      g->d[G_H12][w] = (dN12[w] - L1 * d2 - L2 * d1 - H12 * dL[w]) / L;
      g->d[G_H22][w] = (dN22[w] - 2.0 * L2 * d2 - H22 * dL[w]) / L;
    }
  }
  rotate_back(g, Z_RX, c1, s1);
  rotate_back(g, Z_AX, c12, s12);
}

/* ---- parameter tables ------------------------------------------------------------------------ */

static const char *const mono_names[BB_MONO_NPARAM] = {"k",       "attach_x", "attach_y", "fixed_x",
                                                       "fixed_y", "q0",       "r_m"};
static const char *const biart_names[BB_BIART_NPARAM] = {
    "k", "fixed_x", "fixed_y", "offset_x", "offset_y", "attach_x", "attach_y", "q0_1", "q0_2"};

/* The geometry column of each parameter; -1 for those outside the geometry. */
static const int mono_col[BB_MONO_NPARAM] = {-1, Z_AX, Z_AY, Z_PX, Z_PY, -1, -1};
static const int biart_col[BB_BIART_NPARAM] = {-1, Z_PX, Z_PY, Z_RX, Z_RY, Z_AX, Z_AY, -1, -1};

const char *bb_mono_param_name(int p) {
  return p >= 0 && p < BB_MONO_NPARAM ? mono_names[p] : NULL;
}

const char *bb_biart_param_name(int p) {
  return p >= 0 && p < BB_BIART_NPARAM ? biart_names[p] : NULL;
}

static int find_name(const char *const *names, int n, const char *name) {
  int i;
  if (name == NULL) return -1;
  for (i = 0; i < n; i++)
    if (strcmp(names[i], name) == 0) return i;
  return -1;
}

int bb_mono_param_index(const char *name) { return find_name(mono_names, BB_MONO_NPARAM, name); }

int bb_biart_param_index(const char *name) {
  return find_name(biart_names, BB_BIART_NPARAM, name);
}

/* Where each parameter lives inside its structure (byte offsets of doubles). */
#define D1 sizeof(double)
static const size_t mono_off[BB_MONO_NPARAM] = {
    offsetof(bb_mono, k),          offsetof(bb_mono, attach), offsetof(bb_mono, attach) + D1,
    offsetof(bb_mono, fixed),      offsetof(bb_mono, fixed) + D1, offsetof(bb_mono, q0),
    offsetof(bb_mono, r_m)};
static const size_t biart_off[BB_BIART_NPARAM] = {
    offsetof(bb_biart, k),           offsetof(bb_biart, fixed),  offsetof(bb_biart, fixed) + D1,
    offsetof(bb_biart, offset),      offsetof(bb_biart, offset) + D1, offsetof(bb_biart, attach),
    offsetof(bb_biart, attach) + D1, offsetof(bb_biart, q0),     offsetof(bb_biart, q0) + D1};
#undef D1

double bb_mono_param(const bb_mono *s, int p) {
  return *(const double *)(const void *)((const char *)s + mono_off[p]);
}
void bb_mono_set_param(bb_mono *s, int p, double value) {
  *(double *)(void *)((char *)s + mono_off[p]) = value;
}
double bb_biart_param(const bb_biart *s, int p) {
  return *(const double *)(const void *)((const char *)s + biart_off[p]);
}
void bb_biart_set_param(bb_biart *s, int p, double value) {
  *(double *)(void *)((char *)s + biart_off[p]) = value;
}

/* ---- kernels --------------------------------------------------------------------------------- */

void bb_mono_param_grad(const bb_mono *s, double q, double theta, bb_mono_out *out,
                        bb_mono_grad *g) {
  static const double none[2] = {0.0, 0.0};
  bb_mono_out o;
  grad_geom at, rest;
  double dl, k, rm, Lp, Lpp;
  int p;
  bb_mono_eval(s, q, theta, &o);
  if (out) *out = o;
  memset(g, 0, sizeof *g);
  /* Slack: the torque is 0 in a neighbourhood (or on one side), and so are its derivatives. */
  if (!(o.elongation > 0.0)) return;
  geom_grad(s->fixed, none, s->attach, q, 0.0, &at);
  geom_grad(s->fixed, none, s->attach, s->q0, 0.0, &rest);
  dl = o.elongation;
  k = s->k;
  rm = s->r_m;
  Lp = at.v[G_L1];
  Lpp = at.v[G_H11];
  for (p = 0; p < BB_MONO_NPARAM; p++) {
    /* Derivatives of dl, L' and L'' with respect to parameter p. */
    double ddl = 0.0, dLp = 0.0, dLpp = 0.0;
    const int w = mono_col[p];
    if (p == BB_MONO_K) {
      g->tau_joint[p] = -dl * Lp;
      g->tau_motor[p] = -rm * dl;
      g->dtau_joint_dq[p] = -(Lp * Lp + dl * Lpp);
      continue;
    }
    if (w >= 0) {
      ddl = at.d[G_L][w] - rest.d[G_L][w];
      dLp = at.d[G_L1][w];
      dLpp = at.d[G_H11][w];
    } else if (p == BB_MONO_Q0) {
      ddl = -rest.v[G_L1];
    } else { /* r_m */
      ddl = fabs(theta);
    }
    g->tau_joint[p] = -k * (ddl * Lp + dl * dLp);
    g->tau_motor[p] = -rm * k * ddl;
    g->dtau_joint_dq[p] = -k * (2.0 * Lp * dLp + ddl * Lpp + dl * dLpp);
  }
  g->tau_motor[BB_MONO_R_M] -= k * dl;
}

void bb_biart_param_grad(const bb_biart *s, double q1, double q2, bb_biart_out *out,
                         bb_biart_grad *g) {
  /* The three stiffness entries as (i, j) pairs of joints and their geometry index. */
  static const int si[3] = {0, 0, 1}, sj[3] = {0, 1, 1}, sh[3] = {G_H11, G_H12, G_H22};
  bb_biart_out o;
  grad_geom at, rest;
  double dl, k, Li[2];
  int p, i;
  bb_biart_eval(s, q1, q2, &o);
  if (out) *out = o;
  memset(g, 0, sizeof *g);
  if (!(o.elongation > 0.0)) return;
  geom_grad(s->fixed, s->offset, s->attach, q1, q2, &at);
  geom_grad(s->fixed, s->offset, s->attach, s->q0[0], s->q0[1], &rest);
  dl = o.elongation;
  k = s->k;
  Li[0] = at.v[G_L1];
  Li[1] = at.v[G_L2];
  for (p = 0; p < BB_BIART_NPARAM; p++) {
    double ddl = 0.0, dLi[2] = {0.0, 0.0}, dH[3] = {0.0, 0.0, 0.0};
    const int w = biart_col[p];
    if (p == BB_BIART_K) {
      for (i = 0; i < 2; i++) g->tau_joint[i][p] = -dl * Li[i];
      for (i = 0; i < 3; i++) g->stiffness[i][p] = -(Li[si[i]] * Li[sj[i]] + dl * at.v[sh[i]]);
      continue;
    }
    if (w >= 0) {
      ddl = at.d[G_L][w] - rest.d[G_L][w];
      dLi[0] = at.d[G_L1][w];
      dLi[1] = at.d[G_L2][w];
      for (i = 0; i < 3; i++) dH[i] = at.d[sh[i]][w];
    } else {
      ddl = -rest.v[p == BB_BIART_Q0_1 ? G_L1 : G_L2];
    }
    for (i = 0; i < 2; i++) g->tau_joint[i][p] = -k * (ddl * Li[i] + dl * dLi[i]);
    for (i = 0; i < 3; i++) {
      const int a = si[i], b = sj[i];
      g->stiffness[i][p] =
          -k * (dLi[a] * Li[b] + Li[a] * dLi[b] + ddl * at.v[sh[i]] + dl * dH[i]);
    }
  }
}
