/*
 * The simulator's model: the field table, validation (bb_sim_setup) and the names of the
 * state's entries. BioBiped1's defaults are in bb_sim_defaults.c.
 */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

#define DEG (3.14159265358979323846 / 180.0)

/* ---- field table ------------------------------------------------------------------------- */

#define BB_TAB_I(name, lo, hi, json, doc)                                                     \
  {#name, "", doc, 'i', 1, 1, offsetof(bb_sim_model, name), BB_RULE_ANY, lo, hi, json},
#define BB_TAB_S(name, unit, rule, lo, hi, json, doc)                                         \
  {#name, unit, doc, 'd', 1, 1, offsetof(bb_sim_model, name), rule, lo, hi, json},
#define BB_TAB_V(name, n, unit, rule, lo, hi, json, doc)                                      \
  {#name, unit, doc, 'd', 1, n, offsetof(bb_sim_model, name), rule, lo, hi, json},
#define BB_TAB_M(name, n, m, unit, rule, lo, hi, json, doc)                                   \
  {#name, unit, doc, 'd', n, m, offsetof(bb_sim_model, name), rule, lo, hi, json},
static const bb_sim_field fields[] = {BB_SIM_FIELDS(BB_TAB_I, BB_TAB_S, BB_TAB_V, BB_TAB_M)};
#undef BB_TAB_I
#undef BB_TAB_S
#undef BB_TAB_V
#undef BB_TAB_M

int bb_sim_nfield(void) { return (int)(sizeof fields / sizeof fields[0]); }

const bb_sim_field *bb_sim_field_at(int i) {
  return (i >= 0 && i < bb_sim_nfield()) ? &fields[i] : NULL;
}

const bb_sim_field *bb_sim_field_find(const char *name) {
  int i;
  if (name == NULL) return NULL;
  for (i = 0; i < bb_sim_nfield(); i++)
    if (strcmp(fields[i].name, name) == 0) return &fields[i];
  return NULL;
}

/* ---- named values of the option fields ---------------------------------------------------- */

#define BBS_OPTIONS(X)                                                                         \
  X(trunk_mode, BB_TRUNK_FIXED, "fixed", "held fixed in the air (runs 1-2)")                   \
  X(trunk_mode, BB_TRUNK_VERTICAL, "guide", "free on the vertical guide (runs 3-4)")           \
  X(trunk_mode, BB_TRUNK_PLANAR, "planar", "free in the plane: height, forward position and "  \
    "pitch")                                                                                   \
  X(trunk_mode, BB_TRUNK_BOOM, "boom", "on a boom: height and forward position free, upright") \
  X(motor_mode, BB_MOTOR_SEA, "sea", "drives its joint's series elastic structure (b-SEA or "  \
    "u-SEA)")                                                                                  \
  X(motor_mode, BB_MOTOR_NONE, "none", "no motor: its structure is anchored at the "           \
    "stretched set-point, no power")                                                           \
  X(motor_mode, BB_MOTOR_DIRECT, "direct", "geared rigidly to the joint: no series elasticity, " \
    "rotor inertia as armature")                                                               \
  X(gear_model, BB_GEAR_PAPER, "paper", "eq. (2) as printed: mu times the load both ways")     \
  X(gear_model, BB_GEAR_PHYSICAL, "physical",                                                  \
    "four-quadrant: load / mu when the motor drives, mu load when back-driven")                \
  X(gain_unit, BB_GAIN_VOLTAGE, "voltage", "kp, kd in V/rad, V s/rad: the PD output is u")     \
  X(gain_unit, BB_GAIN_TORQUE, "torque",                                                       \
    "kp, kd in N m/rad, N m s/rad: the PD output is the motor torque, through the current")   \
  X(setpoint_rule, BB_SETPOINT_BALANCE, "balance",                                             \
    "the motor angle balancing all the structures at the joint")                               \
  X(setpoint_rule, BB_SETPOINT_OWN, "own",                                                     \
    "each motor's own structure at rest at the posture (the same in runs 1-4)")                \
  X(setpoint_rule, BB_SETPOINT_STANCE, "stance",                                               \
    "each motor's own structure holding the posture against stance_load")                      \
  X(energy_window, BB_ENERGY_WHOLE, "whole", "the consumed energy over the whole run")          \
  X(energy_window, BB_ENERGY_STEADY, "steady", "the consumed energy after metrics_skip")       \
  X(integrator, BB_INT_ROSW, "ros34pw2", "adaptive Rosenbrock-W ROS34PW2")                     \
  X(integrator, BB_INT_ROSW_FIXED, "ros34pw2-fixed", "ROS34PW2 with the fixed step h_fixed")   \
  X(integrator, BB_INT_DP5, "dp5", "adaptive Dormand-Prince 5(4)")                             \
  X(integrator, BB_INT_RK4, "rk4", "classical Runge-Kutta 4 with the fixed step h_fixed")

#define BBS_OPTION_ROW(field, value, name, doc) {#field, name, value, doc},
static const bb_sim_option options[] = {BBS_OPTIONS(BBS_OPTION_ROW)};
#undef BBS_OPTION_ROW

int bb_sim_noption(void) { return (int)(sizeof options / sizeof options[0]); }

const bb_sim_option *bb_sim_option_at(int i) {
  return (i >= 0 && i < bb_sim_noption()) ? &options[i] : NULL;
}

const char *bb_sim_option_name(const char *field, int value) {
  int i;
  if (field == NULL) return NULL;
  for (i = 0; i < bb_sim_noption(); i++)
    if (options[i].value == value && strcmp(options[i].field, field) == 0) return options[i].name;
  return NULL;
}

/* "0 (paper) or 1 (physical)" for the values of field, into buf. */
static const char *option_list(const char *field, char *buf, size_t len) {
  size_t used = 0;
  int i, n = 0, k = 0;
  buf[0] = '\0';
  for (i = 0; i < bb_sim_noption(); i++) n += strcmp(options[i].field, field) == 0;
  for (i = 0; i < bb_sim_noption() && used + 1 < len; i++) {
    if (strcmp(options[i].field, field) != 0) continue;
    k++;
    used += (size_t)snprintf(buf + used, len - used, "%s%d (%s)",
                             k == 1 ? "" : (k == n ? " or " : ", "), options[i].value,
                             options[i].name);
  }
  return buf;
}

int bb_sim_option_value(const char *field, const char *name, int *value, char *errbuf,
                        size_t errlen) {
  char list[256];
  int i, known = 0;
  if (field == NULL || name == NULL || value == NULL)
    return bbu_error(BB_ERR_NULL, errbuf, errlen, "option: NULL argument");
  for (i = 0; i < bb_sim_noption(); i++) {
    if (strcmp(options[i].field, field) != 0) continue;
    known = 1;
    if (strcmp(options[i].name, name) == 0) {
      *value = options[i].value;
      return BB_OK;
    }
  }
  if (!known)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: not an option field", field);
  return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: unknown value '%s'; must be %s", field,
                   name, option_list(field, list, sizeof list));
}

/* Every option field holds one of its named values; every element of a double option field
 * (motor_mode) exactly one of them. */
static int check_option_fields(const bb_sim_model *m, char *errbuf, size_t errlen) {
  int k, e;
  for (k = 0; k < bb_sim_nfield(); k++) {
    const bb_sim_field *f = bb_sim_field_at(k);
    char list[256];
    int v;
    if (option_list(f->name, list, sizeof list)[0] == '\0') continue;
    if (f->kind == 'd') {
      const double *x = (const double *)((const char *)m + f->offset);
      for (e = 0; e < f->rows * f->cols; e++)
        if (!(x[e] >= INT_MIN && x[e] <= INT_MAX && x[e] == (double)(int)x[e]) ||
            bb_sim_option_name(f->name, (int)x[e]) == NULL)
          return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s[%d][%d]: must be %s, got %g",
                           f->name, e / f->cols, e % f->cols, list, x[e]);
      continue;
    }
    memcpy(&v, (const char *)m + f->offset, sizeof v);
    if (bb_sim_option_name(f->name, v) == NULL)
      return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be %s, got %d", f->name, list, v);
  }
  return BB_OK;
}

/* A directly geared motor has no series elastic structure: its own (bb_motor_structure) must
 * be detached. */
static int check_motors(const bb_sim_model *m, char *errbuf, size_t errlen) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const int s = bbu_motor_structure(j);
      if (m->motor_mode[l][j] == BB_MOTOR_DIRECT && (m->legs[l].enabled & BB_MASK(s)))
        return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                         "motor_mode[%d][%d]: a direct motor drives the %s itself, without "
                         "series elasticity; detach its %s %s (legs[%d].enabled) or make it "
                         "sea", l, j, bbu_joint_name(j),
                         bb_structure_kind(s) == BB_KIND_BSEA ? "b-SEA" : "u-SEA",
                         bb_structure_name(s), l);
    }
  return BB_OK;
}

/* ---- validation -------------------------------------------------------------------------- */

int bb_sim_field_check(const bb_sim_field *f, double x, const char *where, char *errbuf,
                      size_t errlen) {
  /* A limit with its unit, none for a dimensionless field (unit "1"): "<= 1", not "<= 1 1". */
  const char *unit = strcmp(f->unit, "1") != 0 ? f->unit : "";
  const char *sp = unit[0] != '\0' ? " " : "";
  const int rule = f->rule;
  if (!bbu_finite(x))
    return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "%s: must be finite (got %g)", where, x);
  if (rule == BB_RULE_POS && !(x > 0.0))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be > 0 (got %g)", where, x);
  if (rule == BB_RULE_NONNEG && x < 0.0)
    return bbu_error(BB_ERR_NEGATIVE, errbuf, errlen, "%s: must be >= 0 (got %g)", where, x);
  if (rule == BB_RULE_UNIT && !(x > 0.0 && x <= 1.0))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be in (0, 1] (got %g)", where, x);
  if ((rule == BB_RULE_POS || rule == BB_RULE_UNIT) && x < f->lo)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be >= %g%s%s (got %g)", where,
                     f->lo, sp, unit, x);
  if (rule == BB_RULE_NONNEG && x != 0.0 && x < f->lo)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be 0 or >= %g%s%s (got %g)", where,
                     f->lo, sp, unit, x);
  if (fabs(x) > f->hi)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be %s %g%s%s (got %g)", where,
                     rule == BB_RULE_ANY ? "within +-" : "<=", f->hi, sp, unit, x);
  return BB_OK;
}

/* Every element of double field f in its range (the field's columns of BB_SIM_FIELDS); the
 * message names the element, "seg_mass[1][2]: must be > 0 (got 0)". */
static int check_field(const bb_sim_model *m, const bb_sim_field *f, char *errbuf,
                       size_t errlen) {
  const double *v = (const double *)((const char *)m + f->offset);
  int r, c, rc;
  for (r = 0; r < f->rows; r++)
    for (c = 0; c < f->cols; c++) {
      char where[64];
      if (f->rows > 1)
        snprintf(where, sizeof where, "%s[%d][%d]", f->name, r, c);
      else if (f->cols > 1)
        snprintf(where, sizeof where, "%s[%d]", f->name, c);
      else
        snprintf(where, sizeof where, "%s", f->name);
      if ((rc = bb_sim_field_check(f, v[r * f->cols + c], where, errbuf, errlen))) return rc;
    }
  return BB_OK;
}

/* Each biarticular tendon's offset is the segment between its joints (leg.h's table): the
 * shank for one that starts at the knee (GAS), the thigh for one that starts at the hip (RF,
 * BF). */
static int check_offsets(const bb_sim_model *m, char *errbuf, size_t errlen) {
  int l, s;
  for (l = 0; l < BB_NLEG; l++)
    for (s = 0; s < BB_NSTRUCT; s++) {
      const bb_biart *b = bbu_leg_biart_const(&m->legs[l], s);
      int j1 = -1, j2 = -1, shank;
      if (b == NULL) continue;
      bb_structure_joints(s, &j1, &j2);
      shank = j1 == BB_KNEE;
      const double len = shank ? m->shank_length[l] : m->thigh_length[l], tol = 1e-9;
      if ((m->legs[l].enabled & BB_MASK(s)) &&
          (fabs(b->offset[0]) > tol || fabs(b->offset[1] + len) > tol))
        return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                         "legs[%d].%s.offset: must be the %s in the %s frame, (0, %s%g), got "
                         "(%g, %g)",
                         l, bb_structure_name(s), shank ? "ankle" : "knee",
                         shank ? "shank" : "thigh", shank ? "-shank_length) = (0, " : "", -len,
                         b->offset[0], b->offset[1]);
    }
  return BB_OK;
}

/* ---- postures and set-points -------------------------------------------------------------- */

/* Knee, ankle, heel and toe of leg l relative to the hip axis at joint angles q (world frame,
 * the trunk upright): a segment's world angle is the sum of the joint angles above it, the
 * thigh and shank hang along -y at q = 0, heel and toe are points of the ankle frame. */
static void leg_points(const bb_sim_model *m, int l, const double q[BB_NJOINT],
                       double p[4][2]) {
  const double a1 = q[0], a2 = q[0] + q[1], a3 = q[0] + q[1] + q[2];
  const double c3 = cos(a3), s3 = sin(a3);
  int k;
  p[0][0] = m->thigh_length[l] * sin(a1);
  p[0][1] = -m->thigh_length[l] * cos(a1);
  p[1][0] = p[0][0] + m->shank_length[l] * sin(a2);
  p[1][1] = p[0][1] - m->shank_length[l] * cos(a2);
  for (k = 0; k < 2; k++) {
    const double *f = k == 0 ? m->heel[l] : m->toe[l];
    p[2 + k][0] = p[1][0] + c3 * f[0] - s3 * f[1];
    p[2 + k][1] = p[1][1] + s3 * f[0] + c3 * f[1];
  }
}

int bb_sim_foot_points(const bb_sim_model *m, int leg, const double q[BB_NJOINT], double x[2],
                       double y[2]) {
  double p[4][2];
  if (m == NULL || q == NULL || x == NULL || y == NULL) return BB_ERR_NULL;
  if (leg < 0 || leg >= BB_NLEG) return BB_ERR_RANGE;
  leg_points(m, leg, q, p);
  x[0] = p[2][0];
  x[1] = p[3][0];
  y[0] = p[2][1];
  y[1] = p[3][1];
  return BB_OK;
}

int bb_sim_guide_ankle(const bb_sim_model *m, int leg, double hip, double knee, double *ankle,
                       char *errbuf, size_t errlen) {
  double q[BB_NJOINT], p[4][2], r, delta, ax, c, best = NAN, best_rise = -INFINITY;
  int k;
  if (m == NULL || ankle == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  if (leg < 0 || leg >= BB_NLEG)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "leg: must be 0 or 1 (got %d)", leg);
  if (!bbu_finite(hip) || !bbu_finite(knee))
    return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "hip, knee: must be finite");
  q[0] = hip;
  q[1] = knee;
  q[2] = 0.0;
  leg_points(m, leg, q, p);
  /* The toe's x is ax + r cos(a3 + delta), a3 the foot's world angle: zero at
   * a3 = -delta +- acos(-ax / r). */
  ax = p[1][0];
  r = hypot(m->toe[leg][0], m->toe[leg][1]);
  delta = atan2(m->toe[leg][1], m->toe[leg][0]);
  if (!(r > 0.0) || fabs(ax) > r)
    return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen,
                     "the ankle is %g m from the vertical through the hip at hip %g deg, knee "
                     "%g deg, farther than the toe's %g m from the ankle: no ankle angle puts the "
                     "toe under the hip", fabs(ax), hip / DEG, knee / DEG, r);
  c = acos(-ax / r);
  for (k = 0; k < 2; k++) {
    /* The foot's world angle a3 = hip + knee + ankle, the ankle wrapped into (-pi, pi]. */
    double a = (k == 0 ? -delta - c : -delta + c) - hip - knee, rise;
    a = atan2(sin(a), cos(a));
    q[2] = a;
    leg_points(m, leg, q, p);
    rise = p[2][1] - p[3][1]; /* heel above toe */
    if (rise > best_rise) {
      best_rise = rise;
      best = a;
    }
  }
  if (!(best_rise > 0.0))
    return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen,
                     "at hip %g deg, knee %g deg the toe reaches the vertical through the hip "
                     "only with the heel below it", hip / DEG, knee / DEG);
  *ankle = best;
  return BB_OK;
}

/* The generalized force on joint j of leg l of the stance load: stance_load body weights
 * pushing up at the leg's lowest contact point at posture q. The motor's structure must hold
 * minus this. */
static double stance_torque(const bb_sim_model *m, int l, int j, const double q[BB_NJOINT]) {
  double p[4][2], weight = m->trunk_mass, fy, origin_x;
  int s, k;
  for (k = 0; k < BB_NLEG; k++)
    for (s = 0; s < BB_NSEG; s++) weight += m->seg_mass[k][s];
  fy = m->stance_load * weight * m->gravity;
  leg_points(m, l, q, p);
  k = p[3][1] <= p[2][1] ? 3 : 2; /* the lower of toe and heel */
  origin_x = j == BB_HIP ? 0.0 : p[j - 1][0];
  /* (p - o) x F for a vertical F: (p_x - o_x) F_y. */
  return (p[k][0] - origin_x) * fy;
}

/* Motor set-points of one posture by the model's setpoint_rule (bbtSetpoint). balance: the
 * tendons' equilibrium (zero torque) of all the structures at each joint; own: the motor's
 * own structure at rest (zero torque of it alone); stance: its own structure holding the
 * posture against the stance load. Where no motor angle gives that (a tendon only pulls: the
 * other structures, or the load, already pull the joint the way it would), the closest one:
 * the tendon unloaded, just taut or, if it is stretched already at theta = 0, theta = 0.
 * clamped[j] tells which joints fell back. A u-SEA without a pulley (r_m = 0) has no such
 * angle: BB_ERR_INVALID. */
static int setpoints(const bb_sim_model *m, int l, const double q[BB_NJOINT],
                     double theta[BB_NJOINT], int clamped[BB_NJOINT], const char *posture,
                     char *errbuf, size_t errlen) {
  int j, rc;
  for (j = 0; j < BB_NJOINT; j++) {
    const int s = bbu_motor_structure(j);
    bb_leg own = m->legs[l];
    double tau = 0.0;
    char msg[200] = "";
    clamped[j] = 0;
    if (!(m->legs[l].enabled & BB_MASK(s))) {
      theta[j] = q[j]; /* a motor without its structure drives nothing */
      continue;
    }
    if (m->setpoint_rule != BB_SETPOINT_BALANCE) own.enabled = BB_MASK(s);
    if (m->setpoint_rule == BB_SETPOINT_STANCE) tau = -stance_torque(m, l, j, q);
    rc = bb_leg_setpoint(&own, j, q, tau, &theta[j], msg, sizeof msg);
    if (rc == BB_ERR_NOSOLUTION && j != BB_HIP) {
      const bb_mono *u = bbu_leg_mono_const(&m->legs[l], s);
      if (u->r_m > 0.0) {
        bb_mono_out o;
        bb_mono_eval(u, q[j], 0.0, &o);
        theta[j] = o.elongation < 0.0 ? -o.elongation / u->r_m : 0.0;
        clamped[j] = 1;
        rc = BB_OK;
      } else {
        /* Without a pulley the motor angle moves nothing, so no angle is the closest one:
         * the model is unusable as configured (like a joint without its motor structure). */
        rc = BB_ERR_INVALID;
      }
    }
    if (rc != BB_OK)
      return bbu_error(rc, errbuf, errlen,
                       "%s[%d][%d]: the %s motor cannot hold the %s at %g deg in tendon "
                       "equilibrium: %s",
                       posture, l, j, bbu_joint_name(j), bbu_joint_name(j), q[j] / DEG, msg);
  }
  return BB_OK;
}

/* The value range of every double field (each element), from its columns of BB_SIM_FIELDS.
 * The magnitudes are physical limits for a legged robot of up to human scale with room to
 * spare (docs/parameters.md, "Valid ranges"), and they keep every quantity of a run finite: a
 * motor resistance near 0, say, would make the electrical power overflow. */
static int check_ranges(const bb_sim_model *m, char *errbuf, size_t errlen) {
  int rc, k;
  for (k = 0; k < bb_sim_nfield(); k++)
    if (fields[k].kind == 'd' && (rc = check_field(m, &fields[k], errbuf, errlen))) return rc;
  return BB_OK;
}

/* The int fields that are not options (flags and counts) in their range [lo, hi]. */
static int check_int_fields(const bb_sim_model *m, char *errbuf, size_t errlen) {
  char list[256];
  int k, v;
  for (k = 0; k < bb_sim_nfield(); k++) {
    const bb_sim_field *f = &fields[k];
    if (f->kind != 'i' || option_list(f->name, list, sizeof list)[0] != '\0') continue;
    memcpy(&v, (const char *)m + f->offset, sizeof v);
    if ((double)v >= f->lo && (double)v <= f->hi) continue;
    if (f->lo == 0.0 && f->hi == 1.0)
      return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be 0 or 1", f->name);
    if (f->hi >= (double)INT_MAX)
      return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be > %d", f->name, (int)f->lo - 1);
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be %d..%d (got %d)", f->name,
                     (int)f->lo, (int)f->hi, v);
  }
  return BB_OK;
}

/* The modes and switches, and the rules that tie two fields together. */
static int check_options(const bb_sim_model *m, char *errbuf, size_t errlen) {
  int l, j, rc;
  if ((rc = check_option_fields(m, errbuf, errlen)) != BB_OK) return rc;
  if (m->trunk_mode == BB_TRUNK_FIXED && !(m->trunk_height > 0.0))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "trunk_height: a fixed trunk needs a "
                     "height > 0 (got %g)", m->trunk_height);
  if ((rc = check_int_fields(m, errbuf, errlen)) != BB_OK) return rc;
  if (m->ground_exponent < 1.0)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "ground_exponent: must be >= 1 (got %g)",
                     m->ground_exponent);
  if (!(m->rtol < 1.0))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "rtol: must be < 1 (got %g)", m->rtol);
  if (!(m->h_min < m->h_max))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "h_min: must be < h_max (%g >= %g)", m->h_min,
                     m->h_max);
  if (m->limits_enabled)
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++)
        if (!(m->limit_lo[l][j] < m->limit_hi[l][j]))
          return bbu_error(BB_ERR_RANGE, errbuf, errlen, "limit_lo[%d][%d]: must be < "
                           "limit_hi (%g >= %g)", l, j, m->limit_lo[l][j], m->limit_hi[l][j]);
  return BB_OK;
}

/* 1 when the two legs are the same model, bit for bit: every per-leg field of the table (its
 * rows for a matrix, its two entries for a vector of BB_NLEG, the trunk's centre of mass
 * excepted, which is a point), the structures and the derived set-points. Comparing bits
 * errs only toward 0 (-0.0 against 0.0, padding), which costs speed, never correctness; a
 * per-leg field added to the table is compared without a change here. */
static int legs_identical(const bb_sim_model *m) {
  const char *base = (const char *)m;
  size_t row;
  int i;
  for (i = 0; i < bb_sim_nfield(); i++) {
    const bb_sim_field *f = &fields[i];
    if (f->kind != 'd' || strcmp(f->name, "trunk_com") == 0) continue;
    if (f->rows == BB_NLEG) {
      row = (size_t)f->cols * sizeof(double);
      if (memcmp(base + f->offset, base + f->offset + row, row) != 0) return 0;
    } else if (f->rows == 1 && f->cols == BB_NLEG) {
      if (memcmp(base + f->offset, base + f->offset + sizeof(double), sizeof(double)) != 0)
        return 0;
    }
  }
  row = sizeof m->theta_stretched[0];
  return memcmp(&m->legs[0], &m->legs[1], sizeof m->legs[0]) == 0 &&
         memcmp(m->theta_stretched[0], m->theta_stretched[1], row) == 0 &&
         memcmp(m->theta_bent[0], m->theta_bent[1], row) == 0 &&
         memcmp(m->clamped_stretched[0], m->clamped_stretched[1], sizeof m->clamped_stretched[0]) == 0 &&
         memcmp(m->clamped_bent[0], m->clamped_bent[1], sizeof m->clamped_bent[0]) == 0;
}

int bb_sim_setup(bb_sim_model *m, char *errbuf, size_t errlen) {
  int l, rc;
  if (m == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "model: NULL");
  m->ready = 0;
  if ((rc = check_ranges(m, errbuf, errlen)) || (rc = check_options(m, errbuf, errlen)))
    return rc;
  for (l = 0; l < BB_NLEG; l++) {
    char prefix[24]; /* "legs[%d]." for any int */
    if ((rc = bb_leg_setup(&m->legs[l], errbuf, errlen))) {
      snprintf(prefix, sizeof prefix, "legs[%d].", l);
      bbu_error_prefix(errbuf, errlen, prefix);
      return rc;
    }
  }
  if ((rc = check_offsets(m, errbuf, errlen)) || (rc = check_motors(m, errbuf, errlen)))
    return rc;
  m->all_sea = 1;
  for (l = 0; l < BB_NLEG; l++) {
    int j;
    for (j = 0; j < BB_NJOINT; j++) {
      m->motor_kind[l][j] = (int)m->motor_mode[l][j];
      if (m->motor_kind[l][j] != BB_MOTOR_SEA) m->all_sea = 0;
    }
  }
  /* The budget's flows are derived for motors that drive their structures (docs/energy.md). */
  if (m->energy_budget && !m->all_sea)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "energy_budget: the budget needs every "
                     "motor_mode 'sea' (its flows for 'none' and 'direct' motors are not "
                     "derived yet)");
  for (l = 0; l < BB_NLEG; l++) {
    if ((rc = setpoints(m, l, m->posture_stretched[l], m->theta_stretched[l],
                        m->clamped_stretched[l], "posture_stretched", errbuf, errlen)))
      return rc;
    if ((rc = setpoints(m, l, m->posture_bent[l], m->theta_bent[l], m->clamped_bent[l],
                        "posture_bent", errbuf, errlen)))
      return rc;
  }
  m->nq = 6 + (m->trunk_mode == BB_TRUNK_VERTICAL ? 1
                : m->trunk_mode == BB_TRUNK_BOOM ? 2
                : m->trunk_mode == BB_TRUNK_PLANAR ? 3 : 0);
  m->nstate = 2 * m->nq + 16;
  m->legs_identical = legs_identical(m);
  m->ready = 1;
  return BB_OK;
}

int bb_sim_nstate(const bb_sim_model *m) { return (m && m->ready) ? m->nstate : 0; }

double bb_sim_max_duration(const bb_sim_model *m) {
  if (m == NULL || !m->ready) return 0.0;
  return (double)m->max_steps * (bbs_integrator_adaptive(m) ? m->h_max : m->h_fixed);
}

/* ---- names ------------------------------------------------------------------------------- */

static const char *const contact_names[2] = {"heel", "toe"};

/* The trunk's coordinates and speeds, in state order (BBS_TRUNK_Z, _X, _PITCH). */
static const char *const trunk_names[BBS_MAXTRUNK][2] = {
    {"z (hip height)", "zdot (hip speed)"},
    {"x (hip forward position)", "xdot (hip forward speed)"},
    {"pitch (trunk pitch)", "pitchdot (trunk pitch rate)"}};

int bb_sim_state_name(const bb_sim_model *m, int i, char *buf, size_t len) {
  int nq, base, k;
  if (m == NULL) return BB_ERR_NULL;
  if (!m->ready) return BB_ERR_INVALID;
  if (i < 0 || i >= m->nstate) return BB_ERR_RANGE;
  nq = m->nq;
  base = nq - 6;
  if (i < nq) {
    if (i < base)
      return snprintf(buf, len, "%s", trunk_names[i][0]) < 0 ? BB_ERR_RANGE : BB_OK;
    k = i - base;
    snprintf(buf, len, "q[%d][%d] (%s angle)", k / 3, k % 3, bbu_joint_name(k % 3));
  } else if (i < 2 * nq) {
    if (i - nq < base)
      return snprintf(buf, len, "%s", trunk_names[i - nq][1]) < 0 ? BB_ERR_RANGE : BB_OK;
    k = i - nq - base;
    snprintf(buf, len, "qdot[%d][%d] (%s speed)", k / 3, k % 3, bbu_joint_name(k % 3));
  } else if ((k = i - 2 * nq) < 6) {
    snprintf(buf, len, "theta[%d][%d] (%s motor angle)", k / 3, k % 3, bbu_joint_name(k % 3));
  } else if ((k -= 6) < 6) {
    snprintf(buf, len, "thetadot[%d][%d] (%s motor speed)", k / 3, k % 3, bbu_joint_name(k % 3));
  } else {
    k -= 6;
    snprintf(buf, len, "slip[%d][%s]", k / 2, contact_names[k % 2]);
  }
  return BB_OK;
}
