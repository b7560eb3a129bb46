/*
 * The hop-energy problem (include/biobiped/hop.h): one evaluation is one simulation of the
 * hopper with the design's structure parameters on both legs.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/bb_internal.h"
#include "opt/bb_opt_internal.h"
#include "biobiped/biobiped.h"

/* ---- variables ------------------------------------------------------------------------------ */

/* The parameter sets of the hop problem: a b-SEA's (k, d), a monoarticular tendon's
 * bbtMonoParam (u-SEA or passive alike), a biarticular tendon's bbtBiartParam. */
enum { KIND_BSEA = 0, KIND_MONO = 1, KIND_BIART = 2 };

static int struct_kind(int s) {
  const int kind = bb_structure_kind(s);
  return kind == BB_KIND_BSEA ? KIND_BSEA : kind == BB_KIND_BIART ? KIND_BIART : KIND_MONO;
}

static int kind_nparam(int kind) {
  return kind == KIND_BSEA ? 2 : kind == KIND_MONO ? BB_MONO_NPARAM : BB_BIART_NPARAM;
}

static const char *param_name(int s, int p) {
  static const char *const bsea[2] = {"k", "d"};
  const int kind = struct_kind(s);
  if (p < 0 || p >= kind_nparam(kind)) return NULL;
  return kind == KIND_BSEA ? bsea[p] : kind == KIND_MONO ? bb_mono_param_name(p)
                                                         : bb_biart_param_name(p);
}

/* Why a parameter of a structure is not a design variable of the hopper, or NULL. */
static const char *not_a_variable(int s, int p) {
  if (bb_structure_kind(s) == BB_KIND_PASSIVE && p == BB_MONO_R_M)
    return "a passive tendon has no motor pulley (r_m is 0)";
  if (struct_kind(s) == KIND_BIART && (p == BB_BIART_OFFSET_X || p == BB_BIART_OFFSET_Y))
    return "a biarticular tendon's offset is the segment between its joints (thigh_length or "
           "shank_length), not a free parameter";
  return NULL;
}

/* Append name to the comma-separated list in buf (len bytes; cut short if it does not fit). */
static void list_add(char *buf, size_t len, const char *name) {
  const size_t used = strlen(buf);
  if (used + 1 < len) snprintf(buf + used, len - used, "%s%s", used ? ", " : "", name);
}

int bb_hop_var_parse(const char *name, bb_hop_var *v, char *errbuf, size_t errlen) {
  const char *dot;
  char list[128] = "";
  int s, p;
  size_t len;
  if (name == NULL || v == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "name: NULL");
  dot = strchr(name, '.');
  len = dot ? (size_t)(dot - name) : 0;
  for (s = 0; dot && s < BB_NSTRUCT; s++) {
    const char *sn = bb_structure_name(s);
    if (strlen(sn) == len && strncmp(sn, name, len) == 0) break;
  }
  if (dot == NULL || s == BB_NSTRUCT) {
    for (s = 0; s < BB_NSTRUCT; s++) list_add(list, sizeof list, bb_structure_name(s));
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "%s: not a design variable; a name is structure.parameter with a structure "
                     "among %s (for example gas.k)", name, list);
  }
  for (p = 0; p < kind_nparam(struct_kind(s)); p++)
    if (strcmp(param_name(s, p), dot + 1) == 0) break;
  if (p == kind_nparam(struct_kind(s))) {
    /* The parameters that are design variables. */
    for (p = 0; p < kind_nparam(struct_kind(s)); p++)
      if (!not_a_variable(s, p)) list_add(list, sizeof list, param_name(s, p));
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "%s: %s has no parameter '%s'; its "
                     "parameters are %s", name, bb_structure_name(s), dot + 1, list);
  }
  if (not_a_variable(s, p))
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "%s: not a design variable: %s", name,
                     not_a_variable(s, p));
  v->structure = s;
  v->param = p;
  return BB_OK;
}

static int var_valid(const bb_hop_var *v) {
  return v->structure >= 0 && v->structure < BB_NSTRUCT &&
         param_name(v->structure, v->param) != NULL;
}

int bb_hop_var_name(const bb_hop_var *v, char *buf, size_t len) {
  if (v == NULL || !var_valid(v)) {
    if (buf && len) buf[0] = '\0';
    return BB_ERR_RANGE;
  }
  if (buf && len)
    snprintf(buf, len, "%s.%s", bb_structure_name(v->structure),
             param_name(v->structure, v->param));
  return BB_OK;
}

static double *bsea_param(bb_bsea *b, int p) { return p == 0 ? &b->k : &b->d; }

/* The parameter a variable names, in one leg (v must name one; else NaN, or nothing set). */
static double leg_get(const bb_leg *leg, const bb_hop_var *v) {
  bb_leg *l = (bb_leg *)leg; /* read only */
  const bb_mono *mono = bb_leg_mono(l, v->structure);
  const bb_biart *bi = bb_leg_biart(l, v->structure);
  switch (struct_kind(v->structure)) {
  case KIND_BSEA: return *bsea_param(bb_leg_bsea(l, v->structure), v->param);
  case KIND_MONO: return mono ? bb_mono_param(mono, v->param) : NAN;
  default: return bb_biart_param(bi, v->param);
  }
}

static void leg_set(bb_leg *leg, const bb_hop_var *v, double value) {
  bb_mono *mono = bb_leg_mono(leg, v->structure);
  bb_biart *bi = bb_leg_biart(leg, v->structure);
  switch (struct_kind(v->structure)) {
  case KIND_BSEA: *bsea_param(bb_leg_bsea(leg, v->structure), v->param) = value; break;
  case KIND_MONO:
    if (mono) bb_mono_set_param(mono, v->param, value);
    break;
  default: bb_biart_set_param(bi, v->param, value); break;
  }
}

double bb_hop_var_get(const bb_sim_model *m, const bb_hop_var *v) {
  return leg_get(&m->legs[0], v);
}

void bb_hop_var_set(bb_sim_model *m, const bb_hop_var *v, double value) {
  int l;
  for (l = 0; l < BB_NLEG; l++) leg_set(&m->legs[l], v, value);
}

double bb_hop_duty(const bb_sim_metrics *met) {
  return fmax(met->duty_factor[0], met->duty_factor[1]);
}

double bb_hop_clearance(const bb_sim_metrics *met) {
  return fmin(met->ground_clearance[0], met->ground_clearance[1]);
}

/* ---- set-up --------------------------------------------------------------------------------- */

int bb_hop_init(bb_hop *h, const bb_sim_model *model, char *errbuf, size_t errlen) {
  if (h == NULL || model == NULL)
    return bbu_error(BB_ERR_NULL, errbuf, errlen, "h, model: NULL");
  memset(h, 0, sizeof *h);
  h->model = *model;
  h->duration = 10.0;
  h->duty_max = 1.0;
  h->clearance_min = 0.0;
  h->voltage_max = model->voltage_limit;
  h->failure_objective = NAN;
  h->objective = -1;
  return BB_OK;
}

/* The bounds of one variable: finite, ordered, and inside the parameter's valid range. */
static int check_bounds(const bb_hop *h, size_t j, char *errbuf, size_t errlen) {
  const bb_hop_var *v = &h->var[j];
  const char *name = h->names[j];
  const double lo = h->lower[j];
  const int kind = struct_kind(v->structure);
  int rc = bbu_check_bounds(name, lo, h->upper[j], errbuf, errlen);
  if (rc == BB_OK && kind == KIND_BSEA && v->param == 0)
    rc = bbu_check_low(name, lo, 1, " (the hip's set-point divides by its stiffness)", errbuf,
                       errlen);
  if (rc == BB_OK && (kind == KIND_BSEA || v->param == BB_MONO_K))
    rc = bbu_check_low(name, lo, 0, NULL, errbuf, errlen);
  if (rc == BB_OK && kind == KIND_MONO && v->param == BB_MONO_R_M)
    rc = bbu_check_low(name, lo, 1, " (a u-SEA needs a pulley)", errbuf, errlen);
  return rc;
}

/* The geometry of every varied structure over the box, on each leg. */
static int check_geometry(const bb_hop *h, char *errbuf, size_t errlen) {
  int s, l, p;
  size_t j;
  for (s = 0; s < BB_NSTRUCT; s++) {
    const int kind = struct_kind(s);
    int varied = 0;
    if (kind == KIND_BSEA) continue;
    for (j = 0; j < h->n; j++) varied |= h->var[j].structure == s;
    if (!varied) continue;
    for (l = 0; l < BB_NLEG; l++) {
      double lo[BB_BIART_NPARAM], hi[BB_BIART_NPARAM];
      bb_hop_var v;
      int rc;
      v.structure = s;
      for (p = 0; p < kind_nparam(kind); p++) {
        v.param = p;
        lo[p] = hi[p] = leg_get(&h->model.legs[l], &v);
      }
      for (j = 0; j < h->n; j++)
        if (h->var[j].structure == s) {
          lo[h->var[j].param] = h->lower[j];
          hi[h->var[j].param] = h->upper[j];
        }
      rc = bbu_box_geometry(kind == KIND_BIART, lo, hi, errbuf, errlen);
      if (rc != BB_OK) {
        char prefix[24];
        snprintf(prefix, sizeof prefix, "%s: ", bb_structure_name(s));
        bbu_error_prefix(errbuf, errlen, prefix);
        return rc;
      }
    }
  }
  return BB_OK;
}

static int check_thresholds(const bb_hop *h, char *errbuf, size_t errlen) {
  if (!(h->duty_max > 0.0 && h->duty_max <= 1.0))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "duty_max: must be in (0, 1] (got %g; 1 turns the constraint off)",
                     h->duty_max);
  if (!(h->clearance_min >= 0.0) || !isfinite(h->clearance_min))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "clearance_min: must be finite and >= 0 m (got %g; 0 turns the constraint "
                     "off)", h->clearance_min);
  if (!(h->voltage_max > 0.0))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "voltage_max: must be > 0 V (got %g; HUGE_VAL turns the constraint off)",
                     h->voltage_max);
  return BB_OK;
}

static int check_limits(const bb_hop *h, char *errbuf, size_t errlen) {
  int rc = check_thresholds(h, errbuf, errlen);
  if (rc != BB_OK) return rc;
  if (h->objective < -1 || h->objective >= bb_sim_nbudget_group())
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "objective: must be -1 (the consumed energy) or a budget entry 0..%d "
                     "(got %d)", bb_sim_nbudget_group() - 1, h->objective);
  if (!isfinite(h->failure_objective))
    return bbu_error(BB_ERR_NONFINITE, errbuf, errlen,
                     "failure_objective: must be finite (got %g)", h->failure_objective);
  return BB_OK;
}

static int simulate(const bb_hop *h, const double *x, bb_hop_point *pt, char *errbuf,
                    size_t errlen);

int bb_hop_setup(bb_hop *h, const double *x0, char *errbuf, size_t errlen) {
  size_t j, k;
  int rc, auto_failure;
  if (h == NULL || x0 == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "h, x0: NULL");
  h->ready = 0;
  if ((rc = bb_sim_setup(&h->model, errbuf, errlen)) != BB_OK) {
    bbu_error_prefix(errbuf, errlen, "model: ");
    return rc;
  }
  if (h->model.trunk_mode != BB_TRUNK_VERTICAL || !h->model.ground_enabled)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "model: the hop problem needs a hopper: the trunk on the vertical guide "
                     "(trunk_mode 1) and the ground on (ground_enabled 1), as in experiments 3 "
                     "and 4");
  if (!(h->duration > h->model.metrics_skip) || !isfinite(h->duration))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "duration: must be finite and longer than the metrics' transient "
                     "metrics_skip = %g s (got %g s)", h->model.metrics_skip, h->duration);
  if (h->n == 0)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "vary: no design variable; name at least one (for example gas.k)");
  if (h->n > BB_HOP_MAXVAR)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "vary: %zu variables, at most %d", h->n,
                     (int)BB_HOP_MAXVAR);
  for (j = 0; j < h->n; j++) {
    const bb_hop_var *v = &h->var[j];
    if (!var_valid(v))
      return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                       "var[%zu]: structure %d, parameter %d names no parameter", j,
                       v->structure, v->param);
    bb_hop_var_name(v, h->names[j], sizeof h->names[j]);
    h->name_ptr[j] = h->names[j];
    if (not_a_variable(v->structure, v->param))
      return bbu_error(BB_ERR_INVALID, errbuf, errlen, "%s: not a design variable: %s",
                       h->names[j], not_a_variable(v->structure, v->param));
    for (k = 0; k < j; k++)
      if (h->var[k].structure == v->structure && h->var[k].param == v->param)
        return bbu_error(BB_ERR_INVALID, errbuf, errlen, "vary: %s is named twice",
                         h->names[j]);
    if (!(h->model.legs[0].enabled & h->model.legs[1].enabled & BB_MASK(v->structure)))
      return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                       "%s: the model does not attach %s (experiment 3 has no gas; set "
                       "legs[].enabled or start from experiment 4 or 0)",
                       h->names[j], bb_structure_name(v->structure));
    if ((rc = check_bounds(h, j, errbuf, errlen)) != BB_OK) return rc;
  }
  if ((rc = check_geometry(h, errbuf, errlen)) != BB_OK) return rc;
  for (j = 0; j < h->n; j++)
    if (!isfinite(x0[j]) || x0[j] < h->lower[j] || x0[j] > h->upper[j])
      return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                       "x0: %s = %g is outside its bounds [%g, %g]", h->names[j], x0[j],
                       h->lower[j], h->upper[j]);
  if ((rc = check_thresholds(h, errbuf, errlen)) != BB_OK) return rc;
  auto_failure = isnan(h->failure_objective);
  if (auto_failure) h->failure_objective = 0.0;
  rc = simulate(h, x0, &h->start, errbuf, errlen);
  if (rc == BB_OK && h->start.rc != BB_OK) rc = h->start.rc;
  if (rc != BB_OK) {
    if (auto_failure) h->failure_objective = NAN;
    bbu_error_prefix(errbuf, errlen, "x0: the simulator cannot run the start design: ");
    return rc;
  }
  if (auto_failure) h->failure_objective = h->start.f;
  h->ready = 1;
  return BB_OK;
}

int bb_hop_problem(const bb_hop *h, bb_opt_problem *p, char *errbuf, size_t errlen) {
  int rc;
  if (h == NULL || p == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "h, p: NULL");
  if (!h->ready)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "h: not set up (call bb_hop_setup)");
  if ((rc = check_limits(h, errbuf, errlen)) != BB_OK) return rc;
  p->n = h->n;
  p->names = h->name_ptr;
  p->lower = h->lower;
  p->upper = h->upper;
  p->m = BB_HOP_NCON;
  p->eval = bb_hop_eval;
  p->data = (void *)h;
  p->gradient = 0;
  return BB_OK;
}

/* ---- evaluation ----------------------------------------------------------------------------- */

static void constraints(const bb_hop *h, const bb_sim_metrics *met, double c[BB_HOP_NCON]) {
  c[BB_HOP_DUTY] = bb_hop_duty(met) / h->duty_max - 1.0;
  c[BB_HOP_CLEARANCE] =
      h->clearance_min > 0.0 ? 1.0 - bb_hop_clearance(met) / h->clearance_min : -1.0;
  c[BB_HOP_VOLTAGE] =
      isfinite(h->voltage_max) ? met->max_command_voltage / h->voltage_max - 1.0 : -1.0;
}

/* Simulate the design x into *pt (bb_hop_measure without its checks of h). */

/* The objective of a simulated design: the consumed energy per leg, or one leg's share of a
 * budget entry. */
static double objective(const bb_hop *h, const bb_sim_metrics *me) {
  const bb_sim_budget_group *g = bb_sim_budget_group_at(h->objective);
  double sum = 0.0;
  int k;
  if (g == NULL) return me->energy_leg;
  for (k = 0; k < g->rows * g->cols; k++) sum += me->budget[g->first + k];
  return sum / BB_NLEG;
}

static int simulate(const bb_hop *h, const double *x, bb_hop_point *pt, char *errbuf,
                    size_t errlen) {
  bb_sim_model m;
  size_t j;
  int rc, i;
  m = h->model;
  if (h->objective >= 0) m.energy_budget = 1; /* a budget entry is minimised: integrate it */
  for (j = 0; j < h->n; j++) {
    if (!isfinite(x[j]))
      return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "x: %s = %g is not finite",
                       h->names[j], x[j]);
    bb_hop_var_set(&m, &h->var[j], x[j]);
  }
  if ((rc = bb_sim_setup(&m, errbuf, errlen)) != BB_OK) return rc;
  memset(pt, 0, sizeof *pt);
  pt->rc = bb_sim_run(&m, NULL, h->duration, NULL, &pt->metrics, NULL, NULL, NULL, errbuf,
                      errlen);
  if (pt->rc != BB_OK) {
    pt->f = h->failure_objective;
    for (i = 0; i < BB_HOP_NCON; i++) pt->c[i] = 1.0;
    return BB_OK;
  }
  pt->f = objective(h, &pt->metrics);
  constraints(h, &pt->metrics, pt->c);
  return BB_OK;
}

int bb_hop_measure(const bb_hop *h, const double *x, bb_hop_point *pt, char *errbuf,
                   size_t errlen) {
  int rc;
  if (h == NULL || x == NULL || pt == NULL)
    return bbu_error(BB_ERR_NULL, errbuf, errlen, "h, x, pt: NULL");
  if (!h->ready)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "h: not set up (call bb_hop_setup)");
  if ((rc = check_thresholds(h, errbuf, errlen)) != BB_OK) return rc;
  return simulate(h, x, pt, errbuf, errlen);
}

int bb_hop_eval(size_t n, const double *x, double *f, double *grad, size_t m, double *c,
                double *cgrad, void *data) {
  const bb_hop *h = (const bb_hop *)data;
  bb_hop_point pt;
  int rc, i;
  (void)grad;
  (void)cgrad;
  if (n != h->n || m != BB_HOP_NCON) return BB_ERR_RANGE;
  rc = bb_hop_measure(h, x, &pt, NULL, 0);
  if (rc != BB_OK) return rc;
  *f = pt.f;
  for (i = 0; i < BB_HOP_NCON; i++) c[i] = pt.c[i];
  return BB_OK;
}
