/*
 * The four actuator models (paper Section III, docs/conventions.md): set-up and closed-form evaluation.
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
#include "core/bb_tendon_point.h"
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

/* A finite value in [0, hi] (unit for the message). */
static int check_nonneg(const char *name, double v, double hi, const char *unit, char *errbuf,
                        size_t errlen) {
  int rc = check_finite(name, v, errbuf, errlen);
  if (rc) return rc;
  if (v < 0.0)
    return bbu_error(BB_ERR_NEGATIVE, errbuf, errlen, "%s: must be >= 0 (got %g)", name, v);
  if (v > hi)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be <= %g %s (got %g)", name, hi,
                     unit, v);
  return BB_OK;
}

/* A point with finite components at most BB_MAX_LENGTH from its joint; *r receives |v|. */
static int check_point(const char *name, const double v[2], double *r, char *errbuf,
                       size_t errlen) {
  if (!bbu_finite(v[0]) || !bbu_finite(v[1]))
    return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "%s: both components must be finite",
                     name);
  *r = hypot(v[0], v[1]);
  if (!(*r <= BB_MAX_LENGTH))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "%s: must lie within %g m of the joint axis (got |%s| = %g m)", name,
                     BB_MAX_LENGTH, name, *r);
  return BB_OK;
}

static int check_angle(const char *name, double v, char *errbuf, size_t errlen) {
  int rc = check_finite(name, v, errbuf, errlen);
  if (rc) return rc;
  if (!(fabs(v) <= BB_MAX_REST_ANGLE))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "%s: must be within +-2 pi rad, one turn either way (got %g)", name, v);
  return BB_OK;
}

int bb_bsea_setup(bb_bsea *s, char *errbuf, size_t errlen) {
  int rc;
  if (s == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "bsea: NULL structure");
  if ((rc = check_nonneg("k", s->k, BB_MAX_STIFFNESS, "N m/rad", errbuf, errlen))) return rc;
  if ((rc = check_nonneg("d", s->d, BB_MAX_DAMPING, "N m s/rad", errbuf, errlen))) return rc;
  return BB_OK;
}

int bb_mono_setup(bb_mono *s, char *errbuf, size_t errlen) {
  int rc;
  double rp = 0.0, ra = 0.0;
  if (s == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "mono: NULL structure");
  if ((rc = check_nonneg("k", s->k, BB_MAX_STIFFNESS, "N/m", errbuf, errlen))) return rc;
  if ((rc = check_nonneg("r_m", s->r_m, BB_MAX_PULLEY, "m", errbuf, errlen))) return rc;
  if ((rc = check_point("fixed", s->fixed, &rp, errbuf, errlen))) return rc;
  if ((rc = check_point("attach", s->attach, &ra, errbuf, errlen))) return rc;
  if ((rc = check_angle("q0", s->q0, errbuf, errlen))) return rc;
  /* The shortest tendon length, ||P| - |a||, reached where A passes through the line of P. */
  if (!(fabs(rp - ra) >= BB_MIN_LENGTH))
    return bbu_error(BB_ERR_GEOMETRY, errbuf, errlen,
                     "fixed, attach: |fixed| (%g m) and |attach| (%g m) must differ by at least "
                     "%g m, the shortest tendon length, or the tendon comes near zero length "
                     "at some joint angle",
                     rp, ra, BB_MIN_LENGTH);
  s->length0 = mono_length(s, s->q0);
  return BB_OK;
}

int bb_biart_setup(bb_biart *s, char *errbuf, size_t errlen) {
  int rc;
  double rp = 0.0, ra = 0.0, d = 0.0, gap;
  if (s == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "biart: NULL structure");
  if ((rc = check_nonneg("k", s->k, BB_MAX_STIFFNESS, "N/m", errbuf, errlen))) return rc;
  if ((rc = check_point("fixed", s->fixed, &rp, errbuf, errlen))) return rc;
  if ((rc = check_point("offset", s->offset, &d, errbuf, errlen))) return rc;
  if ((rc = check_point("attach", s->attach, &ra, errbuf, errlen))) return rc;
  if ((rc = check_angle("q0[0]", s->q0[0], errbuf, errlen))) return rc;
  if ((rc = check_angle("q0[1]", s->q0[1], errbuf, errlen))) return rc;
  /* In the middle frame P' runs on a circle of radius |P| about joint 1 and r12 + E on a
   * circle of radius |a| about joint 2, independently: the shortest tendon length is the
   * distance between the two circles (zero where they touch or intersect). */
  gap = d - rp - ra;
  if (fabs(rp - ra) - d > gap) gap = fabs(rp - ra) - d;
  if (!(gap >= BB_MIN_LENGTH))
    return bbu_error(BB_ERR_GEOMETRY, errbuf, errlen,
                     "fixed, offset, attach: the tendon comes near zero length (|fixed| = %g m, "
                     "|offset| = %g m, |attach| = %g m); its shortest length must be at least "
                     "%g m: |offset| >= |fixed| + |attach| + %g m or "
                     "||fixed| - |attach|| >= |offset| + %g m",
                     rp, d, ra, BB_MIN_LENGTH, BB_MIN_LENGTH, BB_MIN_LENGTH);
  s->length0 = biart_length(s, s->q0[0], s->q0[1]);
  return BB_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* b-SEA                                                                                      */
/* ------------------------------------------------------------------------------------------ */

void bb_bsea_eval(const bb_bsea *s, double q, double theta, double qdot, double thetadot,
                  bb_bsea_out *out) {
  bbu_bsea_point(s, q, theta, qdot, thetadot, out);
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
  bbu_mono_point(s, c, sn, theta, out);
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
  bbu_biart_point(s, c1, s1, c2, s2, out);
}

/* The formulas' values into a bb_biart_out (its lever vectors are set apart). */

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
