/*
 * The curve fit (include/biobiped/fit.h): a structure's torque or stiffness over sample
 * points against a target, in weighted least squares, with the exact gradient of bb_grad.c.
 */
#include <math.h>
#include <string.h>

#include "core/bb_internal.h"
#include "opt/bb_opt_internal.h"
#include "biobiped/biobiped.h"

/* A structure at one design: the monoarticular or the biarticular one, by the fit's kind
 * (only that member is ever set or read). */
typedef union fit_struct {
  bb_mono m;
  bb_biart b;
} fit_struct;

static int nparam(int kind) { return kind == BB_FIT_BIART ? BB_BIART_NPARAM : BB_MONO_NPARAM; }

static const char *param_name(int kind, int p) {
  return kind == BB_FIT_BIART ? bb_biart_param_name(p) : bb_mono_param_name(p);
}

static int attach_param(int kind, int axis) {
  return kind == BB_FIT_BIART ? BB_BIART_ATTACH_X + axis : BB_MONO_ATTACH_X + axis;
}

/* The structure with parameters x, validated. */
static int fit_build(const bb_fit *fit, const double *x, fit_struct *s, char *errbuf,
                     size_t errlen) {
  size_t j;
  if (fit->kind == BB_FIT_BIART) {
    s->b = fit->biart;
    for (j = 0; j < fit->nvary; j++) bb_biart_set_param(&s->b, fit->vary[j], x[j]);
    return bb_biart_setup(&s->b, errbuf, errlen);
  }
  s->m = fit->mono;
  for (j = 0; j < fit->nvary; j++) bb_mono_set_param(&s->m, fit->vary[j], x[j]);
  return bb_mono_setup(&s->m, errbuf, errlen);
}

/* The fitted values at point i (ncomp of them) and, if dy is not NULL, their derivatives with
 * respect to every parameter of the structure. Without dy only the structure is evaluated (the
 * values param_grad reports are that evaluation's, so y is the same either way). */
static void fit_point(const bb_fit *fit, const fit_struct *s, size_t i, double y[3],
                      double dy[3][BB_BIART_NPARAM]) {
  const double a = fit->q[i], b = fit->b ? fit->b[i] : 0.0;
  int c;
  if (fit->kind == BB_FIT_BIART) {
    bb_biart_out o;
    bb_biart_grad g;
    if (dy)
      bb_biart_param_grad(&s->b, a, b, &o, &g);
    else
      bb_biart_eval(&s->b, a, b, &o);
    if (fit->quantity == BB_FIT_TAU_JOINT) {
      y[0] = o.tau_joint[0];
      y[1] = o.tau_joint[1];
      if (dy)
        for (c = 0; c < 2; c++) memcpy(dy[c], g.tau_joint[c], sizeof g.tau_joint[c]);
    } else {
      y[0] = o.stiffness[0][0];
      y[1] = o.stiffness[0][1];
      y[2] = o.stiffness[1][1];
      if (dy)
        for (c = 0; c < 3; c++) memcpy(dy[c], g.stiffness[c], sizeof g.stiffness[c]);
    }
  } else {
    bb_mono_out o;
    bb_mono_grad g;
    const double *d;
    const double theta = fit->kind == BB_FIT_USEA ? b : 0.0;
    if (dy)
      bb_mono_param_grad(&s->m, a, theta, &o, &g);
    else
      bb_mono_eval(&s->m, a, theta, &o);
    switch (fit->quantity) {
    case BB_FIT_TAU_MOTOR:
      y[0] = o.tau_motor;
      d = g.tau_motor;
      break;
    case BB_FIT_STIFFNESS:
      y[0] = o.dtau_joint_dq;
      d = g.dtau_joint_dq;
      break;
    default:
      y[0] = o.tau_joint;
      d = g.tau_joint;
      break;
    }
    if (dy) memcpy(dy[0], d, BB_MONO_NPARAM * sizeof(double));
  }
}

/* ---- set-up ---------------------------------------------------------------------------------- */

/* radius_range reads a point's y parameter right after its x parameter: Y = X + 1 for every
 * point of bbtMonoParam and bbtBiartParam. Checked at compile time (a negative array size
 * stops the build if an enum is ever reordered). */
#define XY_ADJACENT(p) (p##_Y == p##_X + 1)
typedef char bb_fit_xy_adjacent[(XY_ADJACENT(BB_MONO_ATTACH) && XY_ADJACENT(BB_MONO_FIXED) &&
                                 XY_ADJACENT(BB_BIART_FIXED) && XY_ADJACENT(BB_BIART_OFFSET) &&
                                 XY_ADJACENT(BB_BIART_ATTACH)) ? 1 : -1];
#undef XY_ADJACENT

/* The range |v| takes over a box of v's coordinates: v[0] in [lo[ix], hi[ix]], v[1] in
 * [lo[ix + 1], hi[ix + 1]] (ix the x parameter of a point, ix + 1 its y parameter). */
static void radius_range(const double *lo, const double *hi, int ix, double out[2]) {
  double near[2], far[2];
  int k;
  for (k = 0; k < 2; k++) {
    const double l = lo[ix + k], h = hi[ix + k];
    near[k] = l > 0.0 ? l : h < 0.0 ? -h : 0.0;
    far[k] = fabs(l) > fabs(h) ? fabs(l) : fabs(h);
  }
  out[0] = hypot(near[0], near[1]);
  out[1] = hypot(far[0], far[1]);
}

/* Relative margin by which the geometry must stay clear of a zero-length tendon everywhere in
 * the bounds; larger than the set-up functions' own, so set-up never fails inside them. */
#define BOX_GEOM_MARGIN 1e-6

int bbu_box_geometry(int biart, const double *lo, const double *hi, char *errbuf,
                     size_t errlen) {
  double rp[2], ra[2];
  if (biart) {
    double rd[2], margin;
    radius_range(lo, hi, BB_BIART_FIXED_X, rp);
    radius_range(lo, hi, BB_BIART_ATTACH_X, ra);
    radius_range(lo, hi, BB_BIART_OFFSET_X, rd);
    margin = BOX_GEOM_MARGIN * (rp[1] + ra[1] + rd[1]);
    /* The circles P and A run on, seen from the middle segment, stay apart for every design in
     * the box if the offset is always longer than both radii together, or one radius always
     * exceeds the other by more than the offset. */
    if (rd[0] - rp[1] - ra[1] > margin || rp[0] - ra[1] - rd[1] > margin ||
        ra[0] - rp[1] - rd[1] > margin)
      return BB_OK;
    return bbu_error(BB_ERR_GEOMETRY, errbuf, errlen,
                     "bounds: the tendon can reach zero length (over the bounds |fixed| spans "
                     "[%g, %g] m, |offset| [%g, %g] m, |attach| [%g, %g] m); narrow them so that "
                     "|offset| > |fixed| + |attach| or ||fixed| - |attach|| > |offset| throughout",
                     rp[0], rp[1], rd[0], rd[1], ra[0], ra[1]);
  }
  radius_range(lo, hi, BB_MONO_FIXED_X, rp);
  radius_range(lo, hi, BB_MONO_ATTACH_X, ra);
  if (rp[0] - ra[1] > BOX_GEOM_MARGIN * (rp[1] + ra[1]) ||
      ra[0] - rp[1] > BOX_GEOM_MARGIN * (rp[1] + ra[1]))
    return BB_OK;
  return bbu_error(BB_ERR_GEOMETRY, errbuf, errlen,
                   "bounds: the tendon can reach zero length (over the bounds |fixed| spans "
                   "[%g, %g] m and |attach| [%g, %g] m, which meet); narrow the bounds of "
                   "fixed_x, fixed_y, attach_x, attach_y so that one radius stays the larger",
                   rp[0], rp[1], ra[0], ra[1]);
}

/* The fit's box: every parameter's value, the varied ones widened to their bounds. */
static int check_geometry(const bb_fit *fit, char *errbuf, size_t errlen) {
  double lo[BB_BIART_NPARAM], hi[BB_BIART_NPARAM];
  const int np = nparam(fit->kind);
  int p;
  size_t j;
  for (p = 0; p < np; p++)
    lo[p] = hi[p] = fit->kind == BB_FIT_BIART ? bb_biart_param(&fit->biart, p)
                                              : bb_mono_param(&fit->mono, p);
  for (j = 0; j < fit->nvary; j++) {
    lo[fit->vary[j]] = fit->lower[j];
    hi[fit->vary[j]] = fit->upper[j];
  }
  return bbu_box_geometry(fit->kind == BB_FIT_BIART, lo, hi, errbuf, errlen);
}

int bbu_check_bounds(const char *name, double lo, double hi, char *errbuf, size_t errlen) {
  if (!isfinite(lo) || !isfinite(hi))
    return bbu_error(BB_ERR_NONFINITE, errbuf, errlen,
                     "bounds of %s: both must be finite (got [%g, %g])", name, lo, hi);
  if (lo > hi)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "bounds of %s: low (%g) must not exceed high (%g)", name, lo, hi);
  return BB_OK;
}

int bbu_check_low(const char *name, double lo, int strict, const char *why, char *errbuf,
                  size_t errlen) {
  if (strict ? lo > 0.0 : lo >= 0.0) return BB_OK;
  return bbu_error(BB_ERR_NEGATIVE, errbuf, errlen, "bounds of %s: low (%g) must be %s 0%s",
                   name, lo, strict ? ">" : ">=", why ? why : "");
}

static int check_array(const char *name, const double *v, size_t n, int nonneg, char *errbuf,
                       size_t errlen) {
  size_t i;
  for (i = 0; i < n; i++)
    if (!isfinite(v[i]) || (nonneg && v[i] < 0.0))
      return bbu_error(isfinite(v[i]) ? BB_ERR_NEGATIVE : BB_ERR_NONFINITE, errbuf, errlen,
                       "%s: element %zu is %g; every element must be finite%s", name, i, v[i],
                       nonneg ? " and >= 0" : "");
  return BB_OK;
}

static int check_vary(bb_fit *fit, char *errbuf, size_t errlen) {
  const int np = nparam(fit->kind);
  size_t j, k;
  if (fit->nvary == 0 || fit->vary == NULL)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "vary: no parameter to vary; name at least one");
  if (fit->nvary > (size_t)np)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "vary: %zu parameters, but the structure has "
                     "%d", fit->nvary, np);
  if (fit->lower == NULL || fit->upper == NULL)
    return bbu_error(BB_ERR_NULL, errbuf, errlen, "bounds: NULL");
  for (j = 0; j < fit->nvary; j++) {
    const int p = fit->vary[j];
    const char *name;
    if (p < 0 || p >= np)
      return bbu_error(BB_ERR_RANGE, errbuf, errlen, "vary[%zu]: %d is not a parameter index "
                       "(0..%d)", j, p, np - 1);
    name = param_name(fit->kind, p);
    if (fit->kind == BB_FIT_PASSIVE && p == BB_MONO_R_M)
      return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                       "vary: r_m is not a parameter of a passive tendon (it has no motor "
                       "pulley); its parameters are k, attach_x, attach_y, fixed_x, fixed_y, q0");
    for (k = 0; k < j; k++)
      if (fit->vary[k] == p)
        return bbu_error(BB_ERR_INVALID, errbuf, errlen, "vary: %s is named twice", name);
    int rc = bbu_check_bounds(name, fit->lower[j], fit->upper[j], errbuf, errlen);
    if (rc == BB_OK && p == BB_MONO_K)
      rc = bbu_check_low(name, fit->lower[j], 0, ", the smallest valid stiffness", errbuf,
                         errlen);
    if (rc == BB_OK && fit->kind != BB_FIT_BIART && p == BB_MONO_R_M)
      rc = bbu_check_low(name, fit->lower[j], 0, ", the smallest valid pulley radius", errbuf,
                         errlen);
    if (rc != BB_OK) return rc;
    fit->names[j] = name;
  }
  return BB_OK;
}

int bb_fit_setup(bb_fit *fit, char *errbuf, size_t errlen) {
  int rc;
  size_t j;
  fit_struct s;
  if (fit == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "fit: NULL");
  if (fit->kind != BB_FIT_USEA && fit->kind != BB_FIT_PASSIVE && fit->kind != BB_FIT_BIART)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "kind: %d is not a bbtFitKind", fit->kind);
  /* The structure itself, as the caller gave it. */
  if (fit->kind == BB_FIT_BIART) {
    s.b = fit->biart;
    rc = bb_biart_setup(&s.b, errbuf, errlen);
  } else {
    s.m = fit->mono;
    rc = bb_mono_setup(&s.m, errbuf, errlen);
    if (rc == BB_OK && fit->kind == BB_FIT_PASSIVE && s.m.r_m != 0.0)
      rc = bbu_error(BB_ERR_INVALID, errbuf, errlen, "r_m: a passive tendon has r_m = 0");
  }
  if (rc != BB_OK) {
    bbu_error_prefix(errbuf, errlen, "structure: ");
    return rc;
  }
  if (fit->quantity != BB_FIT_TAU_JOINT && fit->quantity != BB_FIT_STIFFNESS &&
      !(fit->quantity == BB_FIT_TAU_MOTOR && fit->kind == BB_FIT_USEA))
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "quantity: %d is not one this structure has (tau_joint, stiffness%s)",
                     fit->quantity, fit->kind == BB_FIT_USEA ? ", tau_motor" : "");
  fit->ncomp = fit->kind != BB_FIT_BIART ? 1 : fit->quantity == BB_FIT_TAU_JOINT ? 2 : 3;
  if (fit->npoint == 0 || fit->q == NULL || fit->target == NULL)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "q, target: need at least one sample point");
  if ((rc = check_array("q", fit->q, fit->npoint, 0, errbuf, errlen)) ||
      (fit->b && (rc = check_array(fit->kind == BB_FIT_BIART ? "q2" : "theta", fit->b,
                                   fit->npoint, 0, errbuf, errlen))) ||
      (rc = check_array("target", fit->target, fit->npoint * fit->ncomp, 0, errbuf, errlen)) ||
      (fit->weight &&
       (rc = check_array("weights", fit->weight, fit->npoint * fit->ncomp, 1, errbuf, errlen))))
    return rc;
  if ((rc = check_vary(fit, errbuf, errlen)) != BB_OK) return rc;
  if ((rc = check_geometry(fit, errbuf, errlen)) != BB_OK) return rc;
  /* The attachment-radius limits: constraints when the attachment moves, else a check. */
  fit->ncon = 0;
  if (!isfinite(fit->attach_radius[0]) || !isfinite(fit->attach_radius[1]) ||
      fit->attach_radius[0] < 0.0 || fit->attach_radius[0] > fit->attach_radius[1])
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "attach_radius: need 0 <= r_min <= r_max (got %g, %g)",
                     fit->attach_radius[0], fit->attach_radius[1]);
  if (fit->attach_radius[1] > 0.0) {
    const double *a = fit->kind == BB_FIT_BIART ? fit->biart.attach : fit->mono.attach;
    const double r = hypot(a[0], a[1]);
    for (j = 0; j < fit->nvary; j++)
      if (fit->vary[j] == attach_param(fit->kind, 0) || fit->vary[j] == attach_param(fit->kind, 1))
        fit->ncon = 2;
    if (fit->ncon == 0 && (r < fit->attach_radius[0] || r > fit->attach_radius[1]))
      return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                       "attach_radius: the attachment point (not varied) is %g m from the joint, "
                       "outside [%g, %g] m",
                       r, fit->attach_radius[0], fit->attach_radius[1]);
  }
  return BB_OK;
}

/* ---- the problem ----------------------------------------------------------------------------- */

void bb_fit_problem(const bb_fit *fit, bb_opt_problem *p) {
  p->n = fit->nvary;
  p->names = fit->names;
  p->lower = fit->lower;
  p->upper = fit->upper;
  p->m = fit->ncon;
  p->eval = bb_fit_eval;
  p->data = (void *)fit;
  p->gradient = 1;
}

void bb_fit_start(const bb_fit *fit, double *x) {
  size_t j;
  for (j = 0; j < fit->nvary; j++)
    x[j] = fit->kind == BB_FIT_BIART ? bb_biart_param(&fit->biart, fit->vary[j])
                                     : bb_mono_param(&fit->mono, fit->vary[j]);
}

int bb_fit_apply(const bb_fit *fit, const double *x, bb_mono *mono, bb_biart *biart,
                 char *errbuf, size_t errlen) {
  fit_struct s;
  int rc = fit_build(fit, x, &s, errbuf, errlen);
  if (rc != BB_OK) return rc;
  if (fit->kind == BB_FIT_BIART && biart) *biart = s.b;
  if (fit->kind != BB_FIT_BIART && mono) *mono = s.m;
  return BB_OK;
}

int bb_fit_values(const bb_fit *fit, const double *x, double *y) {
  fit_struct s;
  size_t i, c;
  int rc = fit_build(fit, x, &s, NULL, 0);
  if (rc != BB_OK) return rc;
  for (i = 0; i < fit->npoint; i++) {
    double v[3];
    fit_point(fit, &s, i, v, NULL);
    for (c = 0; c < fit->ncomp; c++) y[i * fit->ncomp + c] = v[c];
  }
  return BB_OK;
}

int bb_fit_eval(size_t n, const double *x, double *f, double *grad, size_t m, double *c,
                double *cgrad, void *data) {
  const bb_fit *fit = (const bb_fit *)data;
  const size_t nc = fit->ncomp;
  double sum = 0.0, y[3], dy[3][BB_BIART_NPARAM];
  size_t i, j, k;
  fit_struct s;
  /* Inside the bounds set-up cannot fail (bb_fit_setup checked the whole box). */
  if (fit_build(fit, x, &s, NULL, 0) != BB_OK) return BB_ERR_GEOMETRY;
  if (grad)
    for (j = 0; j < n; j++) grad[j] = 0.0;
  for (i = 0; i < fit->npoint; i++) {
    fit_point(fit, &s, i, y, grad ? dy : NULL);
    for (k = 0; k < nc; k++) {
      const double w = fit->weight ? fit->weight[i * nc + k] : 1.0;
      const double r = y[k] - fit->target[i * nc + k];
      sum += w * r * r;
      if (grad)
        for (j = 0; j < n; j++) grad[j] += 2.0 * w * r * dy[k][fit->vary[j]];
    }
  }
  *f = sum;
  if (m > 0) {
    /* r_min^2 <= |a|^2 <= r_max^2, divided by r_max^2. */
    const double *a = fit->kind == BB_FIT_BIART ? s.b.attach : s.m.attach;
    const double inv = 1.0 / (fit->attach_radius[1] * fit->attach_radius[1]);
    const double r2 = a[0] * a[0] + a[1] * a[1];
    c[0] = (fit->attach_radius[0] * fit->attach_radius[0] - r2) * inv;
    c[1] = (r2 - fit->attach_radius[1] * fit->attach_radius[1]) * inv;
    if (cgrad)
      for (j = 0; j < n; j++) {
        const int axis = fit->vary[j] == attach_param(fit->kind, 0)   ? 0
                         : fit->vary[j] == attach_param(fit->kind, 1) ? 1
                                                                      : -1;
        const double d = axis < 0 ? 0.0 : 2.0 * a[axis] * inv;
        cgrad[j] = -d;
        cgrad[n + j] = d;
      }
  }
  return BB_OK;
}
