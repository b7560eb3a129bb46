/*
 * The four actuator models (paper Section III, MODEL.md): set-up and closed-form evaluation.
 *
 * Notation for a monoarticular tendon at joint angle q (c = cos q, s = sin q):
 *   A = R(q) a, l = P - A, L = |l|,
 *   L'  = dL/dq   = (P x A) / L,
 *   L'' = d2L/dq2 = (P . A - L'^2) / L,
 * which follow from L^2 = |P|^2 + |a|^2 - 2 P.A and d(P x A)/dq = P.A. The joint torque is
 * tau = -k dl L' (virtual work), which equals (A x F).e_z for F = k dl l / L.
 *
 * For a biarticular tendon everything is computed in the middle segment's frame (rotated by
 * -q1), where P' = R(-q1) P, E = R(q2) a, D = P' - r12, l' = D - E; then
 *   g1 = P' x (r12 + E) (= P x A),   g2 = D x E (= (P - B) x C),   dL/dq_i = g_i / L,
 *   d2L/dq1^2 = (P'.(r12 + E) - L1^2)/L, d2L/dq1dq2 = (P'.E - L1 L2)/L, d2L/dq2^2 = (D.E - L2^2)/L.
 */
#include <math.h>
#include <string.h>

#include "core/bb_internal.h"
#include "core/bb_math.h"
#include "biobiped/biobiped.h"

/* Defined with the kernels below; set-up uses the same arithmetic so that dl(q0) == 0 exactly. */
static double biart_length(const bb_biart *s, double q1, double q2);
static double mono_length(const bb_mono *s, double q);

/* ------------------------------------------------------------------------------------------ */
/* Set-up                                                                                     */
/* ------------------------------------------------------------------------------------------ */

static int check_finite(const char *name, double v, char *errbuf, size_t errlen) {
  if (!bbu_finite(v))
    return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "%s: must be finite (got %g)", name, v);
  return BB_OK;
}

static int check_nonneg(const char *name, double v, char *errbuf, size_t errlen) {
  int rc = check_finite(name, v, errbuf, errlen);
  if (rc) return rc;
  if (v < 0.0)
    return bbu_error(BB_ERR_NEGATIVE, errbuf, errlen, "%s: must be >= 0 (got %g)", name, v);
  return BB_OK;
}

static int check_vec(const char *name, const double v[2], char *errbuf, size_t errlen) {
  if (!bbu_finite(v[0]) || !bbu_finite(v[1]))
    return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "%s: both components must be finite",
                     name);
  return BB_OK;
}

int bb_bsea_setup(bb_bsea *s, char *errbuf, size_t errlen) {
  int rc;
  if (s == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "bsea: NULL structure");
  if ((rc = check_nonneg("k", s->k, errbuf, errlen))) return rc;
  if ((rc = check_nonneg("d", s->d, errbuf, errlen))) return rc;
  return BB_OK;
}

/* Relative margin below which two radii count as equal: the tendon would pass within
 * 1e-9 of a radius of the joint axis and its length would vanish. */
#define BB_GEOM_EPS 1e-9

int bb_mono_setup(bb_mono *s, char *errbuf, size_t errlen) {
  int rc;
  double rp, ra;
  if (s == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "mono: NULL structure");
  if ((rc = check_nonneg("k", s->k, errbuf, errlen))) return rc;
  if ((rc = check_nonneg("r_m", s->r_m, errbuf, errlen))) return rc;
  if ((rc = check_vec("fixed", s->fixed, errbuf, errlen))) return rc;
  if ((rc = check_vec("attach", s->attach, errbuf, errlen))) return rc;
  if ((rc = check_finite("q0", s->q0, errbuf, errlen))) return rc;
  /* The shortest possible tendon length is ||P| - |a||: demand it be positive. */
  rp = hypot(s->fixed[0], s->fixed[1]);
  ra = hypot(s->attach[0], s->attach[1]);
  if (fabs(rp - ra) <= BB_GEOM_EPS * (rp + ra) || rp + ra == 0.0)
    return bbu_error(BB_ERR_GEOMETRY, errbuf, errlen,
                     "fixed, attach: |fixed| (%g m) and |attach| (%g m) must differ, or the "
                     "tendon reaches zero length at some joint angle",
                     rp, ra);
  s->length0 = mono_length(s, s->q0);
  return BB_OK;
}

int bb_biart_setup(bb_biart *s, char *errbuf, size_t errlen) {
  int rc;
  double rp, ra, d, gap;
  if (s == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "biart: NULL structure");
  if ((rc = check_nonneg("k", s->k, errbuf, errlen))) return rc;
  if ((rc = check_vec("fixed", s->fixed, errbuf, errlen))) return rc;
  if ((rc = check_vec("offset", s->offset, errbuf, errlen))) return rc;
  if ((rc = check_vec("attach", s->attach, errbuf, errlen))) return rc;
  if ((rc = check_vec("q0", s->q0, errbuf, errlen))) return rc;
  /* In the middle frame P' runs on a circle of radius |P| about joint 1 and r12 + E on a
   * circle of radius |a| about joint 2: the tendon length is the distance between two points
   * of these circles and vanishes somewhere iff the circles touch or intersect. */
  rp = hypot(s->fixed[0], s->fixed[1]);
  ra = hypot(s->attach[0], s->attach[1]);
  d = hypot(s->offset[0], s->offset[1]);
  gap = d - rp - ra;
  if (fabs(rp - ra) - d > gap) gap = fabs(rp - ra) - d;
  if (gap <= BB_GEOM_EPS * (rp + ra + d))
    return bbu_error(BB_ERR_GEOMETRY, errbuf, errlen,
                     "fixed, offset, attach: the tendon can reach zero length (|fixed| = %g m, "
                     "|offset| = %g m, |attach| = %g m); need |offset| > |fixed| + |attach| or "
                     "||fixed| - |attach|| > |offset|",
                     rp, d, ra);
  s->length0 = biart_length(s, s->q0[0], s->q0[1]);
  return BB_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* b-SEA                                                                                      */
/* ------------------------------------------------------------------------------------------ */

void bb_bsea_eval(const bb_bsea *s, double q, double theta, double qdot, double thetadot,
                  bb_bsea_out *out) {
  out->tau_joint = s->k * (theta - q) + s->d * (thetadot - qdot);
  out->tau_motor = out->tau_joint;
  out->dtau_joint_dq = -s->k;
  out->dtau_joint_dtheta = s->k;
}

void bb_bsea_eval_n(const bb_bsea *s, size_t n, const double *q, ptrdiff_t qs,
                    const double *theta, ptrdiff_t ts, const double *qdot, ptrdiff_t qds,
                    const double *thetadot, ptrdiff_t tds, const bb_bsea_arrays *out) {
  size_t i;
  for (i = 0; i < n; i++) {
    const ptrdiff_t k = (ptrdiff_t)i;
    const double qd = qdot ? qdot[k * qds] : 0.0, td = thetadot ? thetadot[k * tds] : 0.0;
    const double tau = s->k * (theta[k * ts] - q[k * qs]) + s->d * (td - qd);
    if (out->tau_joint) out->tau_joint[i] = tau;
    if (out->tau_motor) out->tau_motor[i] = tau;
    if (out->dtau_joint_dq) out->dtau_joint_dq[i] = -s->k;
    if (out->dtau_joint_dtheta) out->dtau_joint_dtheta[i] = s->k;
  }
}

/* ------------------------------------------------------------------------------------------ */
/* Kernels over arrays: blocks of structure-of-arrays                                         */
/* ------------------------------------------------------------------------------------------ */

/* The vectorised kernels work on blocks of BB_BLOCK points kept on the stack: sines and
 * cosines of a block (bbu_sincos_n), then the geometry as one loop over the block, then one
 * short loop per requested output. Every loop is free of branches and calls, so compilers
 * vectorise it; no allocation happens anywhere. */
#define BB_BLOCK 256

/* Fill a block buffer from a strided input (stride 0 repeats one value). */
BB_INLINE void gather(size_t n, const double *x, ptrdiff_t stride, double *restrict dst) {
  size_t j;
  if (stride == 1)
    for (j = 0; j < n; j++) dst[j] = x[j];
  else
    for (j = 0; j < n; j++) dst[j] = x[(ptrdiff_t)j * stride];
}

/* v when the tendon is taut (dl > 0), else +0.0 exactly. A function, so that v's operands
 * are loaded unconditionally and the select vectorises. */
BB_INLINE double taut(double dl, double v) { return dl > 0.0 ? v : 0.0; }

/* One output loop, contiguous or strided. */
#define BB_STORE(ptr, expr)                                                                  \
  if (ptr) {                                                                                 \
    double *restrict o_ = (ptr);                                                             \
    if (os == 1)                                                                             \
      for (j = 0; j < n; j++) o_[j] = (expr);                                                \
    else                                                                                     \
      for (j = 0; j < n; j++) o_[(ptrdiff_t)j * os] = (expr);                                \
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

static double mono_length(const bb_mono *s, double q) {
  double c, sn;
  mono_geom g;
  bbu_sincos(q, &sn, &c);
  mono_geom_eval(s, c, sn, &g);
  return g.L;
}

void bb_mono_eval(const bb_mono *s, double q, double theta, bb_mono_out *out) {
  double c, sn;
  bbu_sincos(q, &sn, &c);
  bbu_mono_eval_cs(s, c, sn, theta, out);
}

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

void bbu_mono_eval_cs(const bb_mono *s, double c, double sn, double theta, bb_mono_out *out) {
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

/* A block of geometries (structure of arrays). */
typedef struct mono_blk {
  double L[BB_BLOCK], dL[BB_BLOCK], d2L[BB_BLOCK], px[BB_BLOCK], py[BB_BLOCK];
} mono_blk;

BB_INLINE void mono_blk_geom(const bb_mono *s, size_t n, const double *restrict q, mono_blk *b) {
  double c[BB_BLOCK], sn[BB_BLOCK];
  size_t j;
  bbu_sincos_n(n, q, sn, c);
  for (j = 0; j < n; j++) {
    mono_geom g;
    mono_geom_eval(s, c[j], sn[j], &g);
    b->L[j] = g.L;
    b->dL[j] = g.dL;
    b->d2L[j] = g.d2L;
    b->px[j] = g.px;
    b->py[j] = g.py;
  }
}

/* The thirteen output loops of a monoarticular tendon, written in terms of per-point
 * expressions for the geometry (L, dL, d2L, PX, PY), the elongation DL and sign(theta) SG, so
 * that each caller broadcasts whichever of them is constant along its run. */
#define STORE_(field, expr) BB_STORE(O(field), expr)
#define MONO_STORES(L, dL, d2L, PX, PY, DL, SG) MONO_FORMULAS(STORE_, L, dL, d2L, PX, PY, DL, SG)
#define O(field) (out->field ? out->field + off : NULL)

/* Scattered points: geometry b and motor angles th per point; element j goes to
 * out->x[off + j * os]. */
BB_INLINE void mono_blk_store(const bb_mono *s, size_t n, const mono_blk *b, const double *th,
                              const bb_mono_arrays *out, ptrdiff_t off, ptrdiff_t os) {
  const double k = s->k, rm = s->r_m, L0 = s->length0;
  const double *restrict L = b->L, *restrict dL = b->dL, *restrict d2L = b->d2L;
  const double *restrict px = b->px, *restrict py = b->py;
  double dlb[BB_BLOCK], sgb[BB_BLOCK];
  const double *restrict dl = dlb, *restrict sg = sgb;
  size_t j;
  for (j = 0; j < n; j++) {
    dlb[j] = L[j] - L0 + fabs(th[j]) * rm;
    sgb[j] = bbu_sign(th[j]);
  }
  MONO_STORES(L[j], dL[j], d2L[j], px[j], py[j], dl[j], sg[j])
}

/* A grid row: one geometry g and n motor angles th[j * ts]. The elongation is formed inline
 * in each output loop, which keeps the row a pure stream of writes. */
BB_INLINE void mono_row_store(const bb_mono *s, size_t n, const mono_geom *g, const double *th,
                              ptrdiff_t ts, const bb_mono_arrays *out, ptrdiff_t off,
                              ptrdiff_t os) {
  const double k = s->k, rm = s->r_m, base = g->L - s->length0;
  const double L = g->L, dL = g->dL, d2L = g->d2L, px = g->px, py = g->py;
  size_t j;
  if (ts == 1) {
    const double *restrict t = th;
    MONO_STORES(L, dL, d2L, px, py, base + fabs(t[j]) * rm, bbu_sign(t[j]))
  } else {
    MONO_STORES(L, dL, d2L, px, py, base + fabs(th[(ptrdiff_t)j * ts]) * rm,
                bbu_sign(th[(ptrdiff_t)j * ts]))
  }
}

/* A grid column: geometry per point, one motor angle (|theta| r_m = thr, sign sg). */
BB_INLINE void mono_col_store(const bb_mono *s, size_t n, const mono_blk *b, double thr,
                              double sg, const bb_mono_arrays *out, ptrdiff_t off, ptrdiff_t os) {
  const double k = s->k, rm = s->r_m, L0 = s->length0;
  const double *restrict L = b->L, *restrict dL = b->dL, *restrict d2L = b->d2L;
  const double *restrict px = b->px, *restrict py = b->py;
  size_t j;
  /* The same arithmetic as the scattered path, so that slack is decided identically. */
  MONO_STORES(L[j], dL[j], d2L[j], px[j], py[j], L[j] - L0 + thr, sg)
}
#undef O

BB_CLONES
void bb_mono_eval_n(const bb_mono *s, size_t n, const double *q, ptrdiff_t qs,
                    const double *theta, ptrdiff_t ts, const bb_mono_arrays *out) {
  size_t i0;
  for (i0 = 0; i0 < n; i0 += BB_BLOCK) {
    const size_t nb = n - i0 < BB_BLOCK ? n - i0 : BB_BLOCK;
    double qb[BB_BLOCK], tb[BB_BLOCK];
    mono_blk b;
    gather(nb, q + (ptrdiff_t)i0 * qs, qs, qb);
    gather(nb, theta + (ptrdiff_t)i0 * ts, ts, tb);
    mono_blk_geom(s, nb, qb, &b);
    mono_blk_store(s, nb, &b, tb, out, (ptrdiff_t)i0, 1);
  }
}

BB_CLONES
void bb_mono_eval_grid(const bb_mono *s, size_t nq, const double *q, ptrdiff_t qs, size_t nt,
                       const double *theta, ptrdiff_t ts, ptrdiff_t rs, ptrdiff_t cs,
                       const bb_mono_arrays *out) {
  size_t i0, i, j;
  if (nq == 0 || nt == 0) return;
  for (i0 = 0; i0 < nq; i0 += BB_BLOCK) {
    const size_t ni = nq - i0 < BB_BLOCK ? nq - i0 : BB_BLOCK;
    double qb[BB_BLOCK];
    mono_blk g;
    gather(ni, q + (ptrdiff_t)i0 * qs, qs, qb);
    mono_blk_geom(s, ni, qb, &g);
    if ((rs < 0 ? -rs : rs) >= (cs < 0 ? -cs : cs)) {
      /* Rows of constant q are the slow axis: one geometry per row, written as a stream. */
      for (i = 0; i < ni; i++) {
        mono_geom gi;
        gi.L = g.L[i];
        gi.dL = g.dL[i];
        gi.d2L = g.d2L[i];
        gi.px = g.px[i];
        gi.py = g.py[i];
        mono_row_store(s, nt, &gi, theta, ts, out, (ptrdiff_t)(i0 + i) * rs, cs);
      }
    } else {
      /* q is the fast axis: one column of constant theta per pass over the cached block. */
      for (j = 0; j < nt; j++) {
        const double tj = theta[(ptrdiff_t)j * ts];
        mono_col_store(s, ni, &g, fabs(tj) * s->r_m, bbu_sign(tj), out,
                       (ptrdiff_t)i0 * rs + (ptrdiff_t)j * cs, rs);
      }
    }
  }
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

static double biart_length(const bb_biart *s, double q1, double q2) {
  double c1, s1, c2, s2, ppx, ppy, ex, ey;
  biart_pt p;
  bbu_sincos(q1, &s1, &c1);
  bbu_sincos(q2, &s2, &c2);
  biart_row(s, c1, s1, &ppx, &ppy);
  biart_col(s, c2, s2, &ex, &ey);
  biart_pt_eval(s, ppx, ppy, ex, ey, &p);
  return p.L;
}

void bb_biart_eval(const bb_biart *s, double q1, double q2, bb_biart_out *out) {
  double c1, s1, c2, s2;
  bbu_sincos(q1, &s1, &c1);
  bbu_sincos(q2, &s2, &c2);
  bbu_biart_eval_cs(s, c1, s1, c2, s2, out);
}

/* The formulas' values into a bb_biart_out (its lever vectors are set apart). */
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

void bbu_biart_eval_cs(const bb_biart *s, double c1, double s1, double c2, double s2,
                       bb_biart_out *out) {
  const double k = s->k;
  double ppx, ppy, ex, ey, dl;
  biart_pt p;
  biart_row(s, c1, s1, &ppx, &ppy);
  biart_col(s, c2, s2, &ex, &ey);
  biart_pt_eval(s, ppx, ppy, ex, ey, &p);
  dl = p.L - s->length0;
  /* Both sides of the branch expand the same formulas (see bbu_mono_eval_cs). */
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

/* A block of geometries; the lever vectors are kept as components, their lengths formed only
 * in the output loops that want them. */
typedef struct biart_blk {
  double L[BB_BLOCK], L1[BB_BLOCK], L2[BB_BLOCK], H11[BB_BLOCK], H12[BB_BLOCK], H22[BB_BLOCK];
  double p1x[BB_BLOCK], p1y[BB_BLOCK], p2x[BB_BLOCK], p2y[BB_BLOCK];
} biart_blk;

/* Geometry of n points from per-point row parts (ppx, ppy) and column parts (ex, ey). */
BB_INLINE void biart_blk_geom(const bb_biart *s, size_t n, const double *restrict ppx,
                           const double *restrict ppy, const double *restrict ex,
                           const double *restrict ey, biart_blk *b) {
  size_t j;
  for (j = 0; j < n; j++) {
    biart_pt p;
    biart_pt_eval(s, ppx[j], ppy[j], ex[j], ey[j], &p);
    b->L[j] = p.L;
    b->L1[j] = p.L1;
    b->L2[j] = p.L2;
    b->H11[j] = p.H11;
    b->H12[j] = p.H12;
    b->H22[j] = p.H22;
    b->p1x[j] = p.p1x;
    b->p1y[j] = p.p1y;
    b->p2x[j] = p.p2x;
    b->p2y[j] = p.p2y;
  }
}

BB_INLINE void biart_blk_store(const bb_biart *s, size_t n, const biart_blk *b,
                            const bb_biart_arrays *out, ptrdiff_t off, ptrdiff_t os) {
  const double k = s->k, L0 = s->length0;
  const double *restrict L = b->L, *restrict L1 = b->L1, *restrict L2 = b->L2;
  const double *restrict H11 = b->H11, *restrict H12 = b->H12, *restrict H22 = b->H22;
  const double *restrict p1x = b->p1x, *restrict p1y = b->p1y;
  const double *restrict p2x = b->p2x, *restrict p2y = b->p2y;
  double dlb[BB_BLOCK];
  const double *restrict dl = dlb;
  size_t j;
  for (j = 0; j < n; j++) dlb[j] = L[j] - L0;
#define O(field) (out->field ? out->field + off : NULL)
  BIART_FORMULAS(STORE_, L[j], L1[j], L2[j], H11[j], H12[j], H22[j], p1x[j], p1y[j], p2x[j],
                 p2y[j], dl[j])
#undef O
}

/* Row parts (P') of n angles q1, column parts (E) of n angles q2. */
BB_INLINE void biart_rows(const bb_biart *s, size_t n, const double *q1, double *ppx, double *ppy) {
  double c[BB_BLOCK], sn[BB_BLOCK];
  size_t j;
  bbu_sincos_n(n, q1, sn, c);
  for (j = 0; j < n; j++) biart_row(s, c[j], sn[j], &ppx[j], &ppy[j]);
}

BB_INLINE void biart_cols(const bb_biart *s, size_t n, const double *q2, double *ex, double *ey) {
  double c[BB_BLOCK], sn[BB_BLOCK];
  size_t j;
  bbu_sincos_n(n, q2, sn, c);
  for (j = 0; j < n; j++) biart_col(s, c[j], sn[j], &ex[j], &ey[j]);
}

BB_CLONES
void bb_biart_eval_n(const bb_biart *s, size_t n, const double *q1, ptrdiff_t q1s,
                     const double *q2, ptrdiff_t q2s, const bb_biart_arrays *out) {
  size_t i0;
  for (i0 = 0; i0 < n; i0 += BB_BLOCK) {
    const size_t nb = n - i0 < BB_BLOCK ? n - i0 : BB_BLOCK;
    double a[BB_BLOCK], ppx[BB_BLOCK], ppy[BB_BLOCK], ex[BB_BLOCK], ey[BB_BLOCK];
    biart_blk b;
    gather(nb, q1 + (ptrdiff_t)i0 * q1s, q1s, a);
    biart_rows(s, nb, a, ppx, ppy);
    gather(nb, q2 + (ptrdiff_t)i0 * q2s, q2s, a);
    biart_cols(s, nb, a, ex, ey);
    biart_blk_geom(s, nb, ppx, ppy, ex, ey, &b);
    biart_blk_store(s, nb, &b, out, (ptrdiff_t)i0, 1);
  }
}

BB_CLONES
void bb_biart_eval_grid(const bb_biart *s, size_t n1, const double *q1, ptrdiff_t q1s,
                        size_t n2, const double *q2, ptrdiff_t q2s, ptrdiff_t rs, ptrdiff_t cs,
                        const bb_biart_arrays *out) {
  const int rows_outer = (rs < 0 ? -rs : rs) >= (cs < 0 ? -cs : cs);
  size_t i0, j0, i, j;
  /* Trigonometry once per row and per column block; the inner loops run along whichever axis
   * is contiguous in the output, with the other axis's part broadcast into a block. */
  for (i0 = 0; i0 < n1; i0 += BB_BLOCK) {
    const size_t ni = n1 - i0 < BB_BLOCK ? n1 - i0 : BB_BLOCK;
    double a[BB_BLOCK], rx[BB_BLOCK], ry[BB_BLOCK];
    gather(ni, q1 + (ptrdiff_t)i0 * q1s, q1s, a);
    biart_rows(s, ni, a, rx, ry);
    for (j0 = 0; j0 < n2; j0 += BB_BLOCK) {
      const size_t nj = n2 - j0 < BB_BLOCK ? n2 - j0 : BB_BLOCK;
      double ex[BB_BLOCK], ey[BB_BLOCK], bx[BB_BLOCK], by[BB_BLOCK];
      biart_blk b;
      gather(nj, q2 + (ptrdiff_t)j0 * q2s, q2s, a);
      biart_cols(s, nj, a, ex, ey);
      if (rows_outer) {
        for (i = 0; i < ni; i++) {
          for (j = 0; j < nj; j++) {
            bx[j] = rx[i];
            by[j] = ry[i];
          }
          biart_blk_geom(s, nj, bx, by, ex, ey, &b);
          biart_blk_store(s, nj, &b, out, (ptrdiff_t)(i0 + i) * rs + (ptrdiff_t)j0 * cs, cs);
        }
      } else {
        for (j = 0; j < nj; j++) {
          for (i = 0; i < ni; i++) {
            bx[i] = ex[j];
            by[i] = ey[j];
          }
          biart_blk_geom(s, ni, rx, ry, bx, by, &b);
          biart_blk_store(s, ni, &b, out, (ptrdiff_t)i0 * rs + (ptrdiff_t)(j0 + j) * cs, rs);
        }
      }
    }
  }
}
