/*
 * The structures' point evaluations (bb_tendon.c) as inline functions, with the geometry and the
 * formulas the array kernels share; internal. A caller that reads only some of a point's
 * outputs (the leg, bb_leg.c, for the simulator) inlines them and has only those computed:
 * the same arithmetic, so the same bits, without the unused lever arms and their square
 * roots.
 */
#ifndef BIOBIPED_TENDON_POINT_H
#define BIOBIPED_TENDON_POINT_H

#include <math.h>

#include "biobiped/biobiped.h"
#include "core/bb_internal.h"

/* v when the tendon is taut (dl > 0), else +0.0 exactly. A function, so that v's operands
 * are loaded unconditionally and the select vectorises. */
BB_INLINE double taut(double dl, double v) { return dl > 0.0 ? v : 0.0; }

/* ---- b-SEA -------------------------------------------------------------------------------- */

/* The b-SEA at joint angle q, motor angle theta and their rates (bb_bsea_eval). */
BB_INLINE void bbu_bsea_point(const bb_bsea *s, double q, double theta, double qdot,
                              double thetadot, bb_bsea_out *out) {
  out->tau_joint = s->k * (theta - q) + s->d * (thetadot - qdot);
  out->tau_motor = out->tau_joint;
  out->dtau_joint_dq = -s->k;
  out->dtau_joint_dtheta = s->k;
}

/* ---- Monoarticular tendon ----------------------------------------------------------------- */

/* What depends on q only, for one angle: the tendon's length, its first two derivatives and
 * the lever-arm vector (8) in the distal frame. */
typedef struct mono_geom {
  double L, dL, d2L, px, py;
} mono_geom;

BB_INLINE void mono_geom_eval(const bb_mono *s, double c, double sn, mono_geom *g) {
  const double ax = s->attach[0], ay = s->attach[1], px = s->fixed[0], py = s->fixed[1];
  const double Ax = c * ax - sn * ay, Ay = sn * ax + c * ay;
  const double lx = px - Ax, ly = py - Ay;
  const double L2 = lx * lx + ly * ly;
  const double L = sqrt(L2), inv = 1.0 / L;
  const double dL = bbu_cross(px, py, Ax, Ay) * inv;
  /* Lever arm: the component of a normal to the tendon; l in the distal frame is R(-q) l. */
  const double ldx = c * lx + sn * ly, ldy = -sn * lx + c * ly;
  const double t = (Ax * lx + Ay * ly) / L2;
  g->L = L;
  g->dL = dL;
  g->d2L = ((px * Ax + py * Ay) - dL * dL) * inv;
  g->px = ax - t * ldx;
  g->py = ay - t * ldy;
}

/* The outputs of a monoarticular tendon (the members of bb_mono_arrays), written once: X(field,
 * expression) in terms of the geometry (L, dL = dL/dq, d2L, the lever vector PX, PY), the
 * elongation DL and sign(theta) SG, with k and rm (r_m) in scope. The point evaluation and
 * every array kernel expand this one list. Force, torques and derivatives are +0.0 exactly
 * when slack (taut). */
#define MONO_FORMULAS(X, L, dL, d2L, PX, PY, DL, SG)                                         \
  X(length, L)                                                                               \
  X(elongation, DL)                                                                          \
  X(force, taut(DL, k * (DL)))                                                               \
  X(lever_x, PX)                                                                             \
  X(lever_y, PY)                                                                             \
  X(lever_length, sqrt((PX) * (PX) + (PY) * (PY)))                                           \
  X(moment_arm, -(dL))                                                                       \
  X(tau_joint, taut(DL, -k * (DL) * (dL)))                                                   \
  X(tau_motor, taut(DL, -rm * k * (DL)))                                                     \
  X(dtau_joint_dq, taut(DL, -k * ((dL) * (dL) + (DL) * (d2L))))                              \
  X(dtau_joint_dtheta, taut(DL, -k * (SG) * rm * (dL)))                                      \
  X(dtau_motor_dq, taut(DL, -rm * k * (dL)))                                                 \
  X(dtau_motor_dtheta, taut(DL, -k * rm * rm * (SG)))

/* The formulas' values into a bb_mono_out (its lever is the vector). */
#define MONO_POINT(out, g, dl, sg)                                                             \
  {                                                                                            \
    MONO_FORMULAS(POINT_, (g).L, (g).dL, (g).d2L, (g).px, (g).py, dl, sg)                      \
    (out)->length = length;                                                                    \
    (out)->elongation = elongation;                                                            \
    (out)->force = force;                                                                      \
    (out)->lever[0] = lever_x;                                                                 \
    (out)->lever[1] = lever_y;                                                                 \
    (out)->lever_length = lever_length;                                                        \
    (out)->moment_arm = moment_arm;                                                            \
    (out)->tau_joint = tau_joint;                                                              \
    (out)->tau_motor = tau_motor;                                                              \
    (out)->dtau_joint_dq = dtau_joint_dq;                                                      \
    (out)->dtau_joint_dtheta = dtau_joint_dtheta;                                              \
    (out)->dtau_motor_dq = dtau_motor_dq;                                                      \
    (out)->dtau_motor_dtheta = dtau_motor_dtheta;                                              \
  }
#define POINT_(field, expr) const double field = expr;

/* A monoarticular tendon at the joint angle whose cosine and sine are c, sn and motor angle
 * theta (bb_mono_eval). */
BB_INLINE void bbu_mono_point(const bb_mono *s, double c, double sn, double theta,
                              bb_mono_out *out) {
  const double k = s->k, rm = s->r_m;
  mono_geom g;
  double dl, sg;
  mono_geom_eval(s, c, sn, &g);
  dl = g.L - s->length0 + fabs(theta) * rm;
  sg = bbu_sign(theta);
  /* The same formulas on both sides of the branch: in each the compiler knows whether the
   * tendon is taut and folds taut() away, so a slack tendon costs no arithmetic. */
  if (dl > 0.0)
    MONO_POINT(out, g, dl, sg)
  else
    MONO_POINT(out, g, dl, sg)
}

/* ---- Biarticular tendon ------------------------------------------------------------------- */

/* Point geometry from the row part (P' = R(-q1) P, D = P' - r12) and the column part
 * (E = R(q2) a), all in the middle segment's frame. */
typedef struct biart_pt {
  double L, L1, L2, H11, H12, H22;
  double p1x, p1y, p2x, p2y; /* lever vectors in the middle frame */
} biart_pt;

BB_INLINE void biart_pt_eval(const bb_biart *s, double ppx, double ppy, double ex, double ey,
                                 biart_pt *p) {
  const double dx = ppx - s->offset[0], dy = ppy - s->offset[1];
  const double ax = s->offset[0] + ex, ay = s->offset[1] + ey; /* A' = r12 + E */
  const double lx = dx - ex, ly = dy - ey;                      /* l' = D - E */
  const double LL = lx * lx + ly * ly;
  const double L = sqrt(LL), inv = 1.0 / L;
  const double L1 = bbu_cross(ppx, ppy, ax, ay) * inv;
  const double L2 = bbu_cross(dx, dy, ex, ey) * inv;
  const double t1 = (ax * lx + ay * ly) / LL, t2 = (ex * lx + ey * ly) / LL;
  p->L = L;
  p->L1 = L1;
  p->L2 = L2;
  p->H11 = ((ppx * ax + ppy * ay) - L1 * L1) * inv;
  p->H12 = ((ppx * ex + ppy * ey) - L1 * L2) * inv;
  p->H22 = ((dx * ex + dy * ey) - L2 * L2) * inv;
  p->p1x = ax - t1 * lx;
  p->p1y = ay - t1 * ly;
  p->p2x = ex - t2 * lx;
  p->p2y = ey - t2 * ly;
}

BB_INLINE void biart_row(const bb_biart *s, double c1, double s1, double *ppx, double *ppy) {
  *ppx = c1 * s->fixed[0] + s1 * s->fixed[1];
  *ppy = -s1 * s->fixed[0] + c1 * s->fixed[1];
}

BB_INLINE void biart_col(const bb_biart *s, double c2, double s2, double *ex, double *ey) {
  *ex = c2 * s->attach[0] - s2 * s->attach[1];
  *ey = s2 * s->attach[0] + c2 * s->attach[1];
}

/* The outputs of a biarticular tendon (the members of bb_biart_arrays), written once: X(field,
 * expression) of the geometry (L, L1 = dL/dq1, L2, the second derivatives H11, H12, H22, the
 * lever vectors P1, P2 in the middle frame) and the elongation DL, with k in scope. */
#define BIART_FORMULAS(X, L, L1, L2, H11, H12, H22, P1X, P1Y, P2X, P2Y, DL)                  \
  X(length, L)                                                                               \
  X(elongation, DL)                                                                          \
  X(force, taut(DL, k * (DL)))                                                               \
  X(lever_length1, sqrt((P1X) * (P1X) + (P1Y) * (P1Y)))                                      \
  X(lever_length2, sqrt((P2X) * (P2X) + (P2Y) * (P2Y)))                                      \
  X(moment_arm1, -(L1))                                                                      \
  X(moment_arm2, -(L2))                                                                      \
  X(tau_joint1, taut(DL, -k * (DL) * (L1)))                                                  \
  X(tau_joint2, taut(DL, -k * (DL) * (L2)))                                                  \
  X(stiffness11, taut(DL, -k * ((L1) * (L1) + (DL) * (H11))))                                \
  X(stiffness12, taut(DL, -k * ((L1) * (L2) + (DL) * (H12))))                                \
  X(stiffness22, taut(DL, -k * ((L2) * (L2) + (DL) * (H22))))

#define BIART_POINT(out, p, dl)                                                                \
  {                                                                                            \
    BIART_FORMULAS(POINT_, (p).L, (p).L1, (p).L2, (p).H11, (p).H12, (p).H22, (p).p1x, (p).p1y, \
                   (p).p2x, (p).p2y, dl)                                                       \
    (out)->length = length;                                                                    \
    (out)->elongation = elongation;                                                            \
    (out)->force = force;                                                                      \
    (out)->lever_length[0] = lever_length1;                                                    \
    (out)->lever_length[1] = lever_length2;                                                    \
    (out)->moment_arm[0] = moment_arm1;                                                        \
    (out)->moment_arm[1] = moment_arm2;                                                        \
    (out)->tau_joint[0] = tau_joint1;                                                          \
    (out)->tau_joint[1] = tau_joint2;                                                          \
    (out)->stiffness[0][0] = stiffness11;                                                      \
    (out)->stiffness[0][1] = stiffness12;                                                      \
    (out)->stiffness[1][1] = stiffness22;                                                      \
  }

/* A biarticular tendon at the joint angles whose cosines and sines are c1, s1 and c2, s2
 * (bb_biart_eval). */
BB_INLINE void bbu_biart_point(const bb_biart *s, double c1, double s1, double c2, double s2,
                               bb_biart_out *out) {
  const double k = s->k;
  double ppx, ppy, ex, ey, dl;
  biart_pt p;
  biart_row(s, c1, s1, &ppx, &ppy);
  biart_col(s, c2, s2, &ex, &ey);
  biart_pt_eval(s, ppx, ppy, ex, ey, &p);
  dl = p.L - s->length0;
  /* Both sides of the branch expand the same formulas (see bbu_mono_point). */
  if (dl > 0.0)
    BIART_POINT(out, p, dl)
  else
    BIART_POINT(out, p, dl)
  /* The lever vectors in the joints' own frames (the arrays give only their lengths).
   * Joint 1's back to the joint-1 frame: rotate by +q1; joint 2's to the distal frame: by -q2. */
  out->lever[0][0] = c1 * p.p1x - s1 * p.p1y;
  out->lever[0][1] = s1 * p.p1x + c1 * p.p1y;
  out->lever[1][0] = c2 * p.p2x + s2 * p.p2y;
  out->lever[1][1] = -s2 * p.p2x + c2 * p.p2y;
  out->stiffness[1][0] = out->stiffness[0][1];
}

#endif /* BIOBIPED_TENDON_POINT_H */
