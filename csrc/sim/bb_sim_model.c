/*
 * The simulator's model: field table, BioBiped1 defaults, validation, output channels.
 *
 * The defaults below are the simulator's half of the one place where BioBiped1's open
 * numbers are chosen (the structures' half is bb_preset.c); docs/parameters.md explains each
 * and must change with them.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

#define DEG (3.14159265358979323846 / 180.0)

/* ---- field table ------------------------------------------------------------------------- */

#define BB_TAB_I(name, doc) {#name, "", doc, 'i', 1, 1, offsetof(bb_sim_model, name)},
#define BB_TAB_S(name, unit, doc) {#name, unit, doc, 'd', 1, 1, offsetof(bb_sim_model, name)},
#define BB_TAB_V(name, n, unit, doc) {#name, unit, doc, 'd', 1, n, offsetof(bb_sim_model, name)},
#define BB_TAB_M(name, n, m, unit, doc) {#name, unit, doc, 'd', n, m, offsetof(bb_sim_model, name)},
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

/* ---- BioBiped1 defaults ------------------------------------------------------------------ */

/* Body: 1.1 m tall, 10 kg. Segment lengths from Winter's proportions (as bb_preset.c); the
 * mass is not human-like: each joint's motor unit (Maxon RE30 238 g + GP 32 C 194 g) sits on
 * the trunk (hip), the thigh (knee, at its pulley 15 cm above the knee) or the shank (ankle,
 * at its pulley 15 cm above the ankle). Structure masses are our estimates. */
#define H_ROBOT 1.1
#define M_ROBOT 10.0
#define M_MOTOR 0.432
#define M_THIGH_FRAME 0.35
#define M_SHANK_FRAME 0.25
#define M_FOOT 0.12

/* Add a point mass mp at (0, yp) to a rod of mass mr with its centre at (0, yr) and inertia
 * ir about it; returns mass, centre and inertia about the new centre. */
static void add_point_mass(double mr, double yr, double ir, double mp, double yp, double *m,
                           double *y, double *i) {
  *m = mr + mp;
  *y = (mr * yr + mp * yp) / *m;
  *i = ir + mr * (yr - *y) * (yr - *y) + mp * (yp - *y) * (yp - *y);
}

static void default_body(bb_sim_model *m, const bb_preset *p) {
  const double foot_len = 0.152 * H_ROBOT, ankle_h = 0.039 * H_ROBOT;
  int l;
  for (l = 0; l < BB_NLEG; l++) {
    const double lt = p->thigh_length, ls = p->shank_length;
    double mass, y, inertia;
    m->thigh_length[l] = lt;
    m->shank_length[l] = ls;
    /* Thigh: a rod (Winter: centre 0.433 l from the hip, radius of gyration 0.323 l) plus
     * the knee motor at its pulley. */
    add_point_mass(M_THIGH_FRAME, -0.433 * lt, M_THIGH_FRAME * (0.323 * lt) * (0.323 * lt),
                   M_MOTOR, -(lt - p->fixed[BB_VAS][1]), &mass, &y, &inertia);
    m->seg_mass[l][BB_THIGH] = mass;
    m->seg_com_x[l][BB_THIGH] = 0.0;
    m->seg_com_y[l][BB_THIGH] = y;
    m->seg_inertia[l][BB_THIGH] = inertia;
    /* Shank: a rod (0.433 l, 0.302 l) plus the ankle motor at its pulley. */
    add_point_mass(M_SHANK_FRAME, -0.433 * ls, M_SHANK_FRAME * (0.302 * ls) * (0.302 * ls),
                   M_MOTOR, -(ls - p->fixed[BB_SOL][1]), &mass, &y, &inertia);
    m->seg_mass[l][BB_SHANK] = mass;
    m->seg_com_x[l][BB_SHANK] = 0.0;
    m->seg_com_y[l][BB_SHANK] = y;
    m->seg_inertia[l][BB_SHANK] = inertia;
    /* Foot: ankle a quarter of the foot length from the heel, sole at the ankle height;
     * centre of mass mid-foot (Winter 0.5), radius of gyration 0.475 l. */
    m->heel[l][0] = -0.25 * foot_len;
    m->heel[l][1] = -ankle_h;
    m->toe[l][0] = 0.75 * foot_len;
    m->toe[l][1] = -ankle_h;
    m->seg_mass[l][BB_FOOT] = M_FOOT;
    m->seg_com_x[l][BB_FOOT] = 0.25 * foot_len;
    m->seg_com_y[l][BB_FOOT] = -0.5 * ankle_h;
    m->seg_inertia[l][BB_FOOT] = M_FOOT * (0.475 * foot_len) * (0.475 * foot_len);
  }
  m->trunk_mass = M_ROBOT;
  for (l = 0; l < BB_NLEG; l++)
    m->trunk_mass -= m->seg_mass[l][BB_THIGH] + m->seg_mass[l][BB_SHANK] + m->seg_mass[l][BB_FOOT];
  /* Trunk: from the hips to the top of the 1.1 m robot, centre of mass 0.2 m above the hips,
   * inertia of a 0.5 m x 0.2 m box. */
  m->trunk_com[0] = 0.0;
  m->trunk_com[1] = 0.2;
  m->trunk_inertia = m->trunk_mass * (0.5 * 0.5 + 0.2 * 0.2) / 12.0;
  m->gravity = 9.81;
}

/* Maxon RE30 24 V (catalogue: 0.611 Ohm, 25.9 mN m/A, 369 rpm/V, rotor 33.5 g cm^2, no-load
 * current 85.5 mA) with a GP 32 C 66:1 (3 stages, about 70 %, 0.8 g cm^2 assumed), reflected
 * to the joint side. Friction only in the u-SEAs' motors and joints, as in the paper: the
 * rotor's Coulomb friction is the no-load friction torque k_t I_0 reflected (0.146 N m). */
static void default_motors(bb_sim_model *m) {
  const double N = 66.0, kt = 0.0259, kv = 60.0 / (2.0 * 3.14159265358979323846 * 369.0);
  const double rotor = (33.5 + 0.8) * 1e-7;
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const int usea = j != BB_HIP;
      m->motor_resistance[l][j] = 0.611;
      m->motor_kt[l][j] = kt * N;
      m->motor_kv[l][j] = kv * N;
      m->motor_inertia[l][j] = rotor * N * N;
      m->motor_damping[l][j] = usea ? 0.005 : 0.0;
      m->motor_coulomb[l][j] = usea ? kt * 0.0855 * N : 0.0;
      m->motor_efficiency[l][j] = 0.7;
      m->joint_damping[l][j] = usea ? 0.01 : 0.0;
      m->joint_coulomb[l][j] = usea ? 0.05 : 0.0;
      /* Table IV. */
      m->kp[l][j] = j == BB_HIP ? 200.0 : 30.0;
      m->kd[l][j] = j == BB_HIP ? 50.0 : (j == BB_KNEE ? 8.0 : 4.0);
      m->limit_lo[l][j] = (j == BB_HIP ? -60.0 : j == BB_KNEE ? -150.0 : -60.0) * DEG;
      m->limit_hi[l][j] = (j == BB_HIP ? 120.0 : j == BB_KNEE ? 5.0 : 45.0) * DEG;
    }
  m->gear_model = BB_GEAR_PAPER;
  /* 0.3 deg: 0.1 mm of tendon on the 42 mm pulley (docs/simulator.md measures what it
   * changes). */
  m->winding_band = 0.005;
  m->voltage_limit = 24.0;
  m->friction_speed = 0.05;
  m->limits_enabled = 0;
  m->limit_stiffness = 500.0;
  m->limit_damping = 5.0;
}

/* Desired motion: oscillation between the stretched and the bent posture every 0.4 s; the
 * hip between 3 and 20 deg (Section V). The knee and ankle postures are ours: bent 10 deg
 * short of VAS's and PL's rest angle (-60 deg, Table III) and 5 deg short of SOL's and TA's
 * (3 deg), so that the u-SEA motors keep their tendons wound (theta > 0) instead of
 * oscillating about theta = 0, where the |theta| of eq. (4) reverses the winding; stretched:
 * knee 10 deg short of full extension, ankle plantarflexed by 20 deg for the push-off. */
static void default_motion(bb_sim_model *m) {
  int l;
  m->period = 0.4;
  for (l = 0; l < BB_NLEG; l++) {
    m->phase[l] = 0.0;
    m->posture_stretched[l][BB_HIP] = 3.0 * DEG;
    m->posture_stretched[l][BB_KNEE] = -10.0 * DEG;
    m->posture_stretched[l][BB_ANKLE] = -20.0 * DEG;
    m->posture_bent[l][BB_HIP] = 20.0 * DEG;
    m->posture_bent[l][BB_KNEE] = -50.0 * DEG;
    m->posture_bent[l][BB_ANKLE] = -2.0 * DEG;
  }
}

/* Compliant ground (Hunt and Crossley 1975, Marhefka and Orin 1999): n = 1.5, alpha = 0.2 s/m;
 * k gives 2 mm of static penetration per contact point for a quarter of the robot's weight.
 * Tangential spring-damper in the Coulomb cone, mu = 0.8 (rubber soles on a floor). */
static void default_ground(bb_sim_model *m) {
  m->ground_enabled = 1;
  m->ground_stiffness = 2.7e5;
  m->ground_exponent = 1.5;
  m->ground_alpha = 0.2;
  m->ground_friction = 0.8;
  m->ground_tangent_stiffness = 2.0e4;
  m->ground_tangent_damping = 50.0;
}

static void default_numerics(bb_sim_model *m) {
  m->integrator = BB_INT_ROSW;
  m->rtol = 1e-3;
  m->atol = 1e-6;
  m->h_fixed = 1e-3; /* converged for ROS34PW2 (tests/c/sim/test_sim.c); RK4 needs about 1e-4 s */
  m->h_max = 5e-3;
  m->h_min = 1e-10;
  m->max_steps = 20000000;
  m->metrics_rate = 1000.0;
  m->metrics_skip = 0.8;
  m->max_speed = 1e3;
}

int bb_sim_default(bb_sim_model *m, int experiment, const bb_preset *preset, char *errbuf,
                   size_t errlen) {
  bb_preset p;
  int l, rc;
  if (m == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "model: NULL");
  if (experiment < 0 || experiment > BB_NEXPERIMENT)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "experiment: must be 0..%d (got %d)",
                     BB_NEXPERIMENT, experiment);
  if (preset)
    p = *preset;
  else
    bb_preset_default(&p);
  memset(m, 0, sizeof(*m));
  for (l = 0; l < BB_NLEG; l++)
    if ((rc = bb_preset_leg(&p, experiment, &m->legs[l], errbuf, errlen))) return rc;
  default_body(m, &p);
  default_motors(m);
  default_motion(m);
  default_ground(m);
  default_numerics(m);
  /* Runs 1 and 2: the robot held in the air, feet well clear of the (absent) ground. */
  if (experiment == 1 || experiment == 2) {
    m->trunk_mode = BB_TRUNK_FIXED;
    m->trunk_height = 0.8;
    m->ground_enabled = 0;
  } else {
    m->trunk_mode = BB_TRUNK_VERTICAL;
    m->trunk_height = 0.0;
  }
  return BB_OK;
}

/* ---- validation -------------------------------------------------------------------------- */

/* Rules per field: the value range every element must satisfy. */
typedef enum { R_ANY, R_POS, R_NONNEG, R_UNIT } rule_t;

static int check_field(const bb_sim_model *m, const char *name, rule_t rule, char *errbuf,
                       size_t errlen) {
  const bb_sim_field *f = bb_sim_field_find(name);
  const double *v = (const double *)((const char *)m + f->offset);
  int r, c;
  for (r = 0; r < f->rows; r++)
    for (c = 0; c < f->cols; c++) {
      const double x = v[r * f->cols + c];
      char where[64];
      if (f->rows > 1)
        snprintf(where, sizeof where, "%s[%d][%d]", name, r, c);
      else if (f->cols > 1)
        snprintf(where, sizeof where, "%s[%d]", name, c);
      else
        snprintf(where, sizeof where, "%s", name);
      if (!bbu_finite(x))
        return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "%s: must be finite (got %g)", where, x);
      if (rule == R_POS && !(x > 0.0))
        return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be > 0 (got %g)", where, x);
      if (rule == R_NONNEG && x < 0.0)
        return bbu_error(BB_ERR_NEGATIVE, errbuf, errlen, "%s: must be >= 0 (got %g)", where, x);
      if (rule == R_UNIT && !(x > 0.0 && x <= 1.0))
        return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be in (0, 1] (got %g)", where, x);
    }
  return BB_OK;
}

/* Each biarticular tendon's offset is the segment between its joints: GAS the shank (knee to
 * ankle), RF and BF the thigh (hip to knee). */
static int check_offsets(const bb_sim_model *m, char *errbuf, size_t errlen) {
  int l, s;
  for (l = 0; l < BB_NLEG; l++)
    for (s = BB_GAS; s <= BB_BF; s++) {
      const bb_biart *b = bbu_leg_biart_const(&m->legs[l], s);
      const int shank = s == BB_GAS;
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

/* Motor set-points of one posture: the tendons' equilibrium (zero torque) at each joint. Where
 * no motor angle gives it (the other structures already pull the joint the way the u-SEA's
 * tendon would, which only pulls), the closest one: the tendon unloaded, just taut or, if it
 * is stretched already at theta = 0, theta = 0. clamped[j] tells which joints fell back. A
 * u-SEA without a pulley (r_m = 0) has no such angle: BB_ERR_INVALID. */
static int setpoints(const bb_sim_model *m, int l, const double q[BB_NJOINT],
                     double theta[BB_NJOINT], int clamped[BB_NJOINT], const char *posture,
                     char *errbuf, size_t errlen) {
  int j, rc;
  for (j = 0; j < BB_NJOINT; j++) {
    const int s = bbu_motor_structure(j);
    char msg[200];
    clamped[j] = 0;
    if (!(m->legs[l].enabled & BB_MASK(s))) {
      theta[j] = q[j]; /* a motor without its structure drives nothing */
      continue;
    }
    rc = bb_leg_setpoint(&m->legs[l], j, q, 0.0, &theta[j], msg, sizeof msg);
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

int bb_sim_setup(bb_sim_model *m, char *errbuf, size_t errlen) {
  static const struct {
    const char *name;
    rule_t rule;
  } rules[] = {
      {"trunk_height", R_ANY}, {"trunk_mass", R_POS}, {"trunk_com", R_ANY},
      {"trunk_inertia", R_POS}, {"gravity", R_NONNEG}, {"seg_mass", R_POS},
      {"seg_com_x", R_ANY}, {"seg_com_y", R_ANY}, {"seg_inertia", R_POS},
      {"thigh_length", R_POS}, {"shank_length", R_POS}, {"heel", R_ANY}, {"toe", R_ANY},
      {"motor_resistance", R_POS}, {"motor_kt", R_POS}, {"motor_kv", R_NONNEG},
      {"motor_inertia", R_POS}, {"motor_damping", R_NONNEG}, {"motor_coulomb", R_NONNEG},
      {"motor_efficiency", R_UNIT}, {"winding_band", R_NONNEG}, {"voltage_limit", R_POS}, {"joint_damping", R_NONNEG},
      {"joint_coulomb", R_NONNEG}, {"friction_speed", R_POS}, {"limit_lo", R_ANY},
      {"limit_hi", R_ANY}, {"limit_stiffness", R_NONNEG}, {"limit_damping", R_NONNEG},
      {"kp", R_NONNEG}, {"kd", R_NONNEG}, {"period", R_POS}, {"phase", R_ANY},
      {"posture_stretched", R_ANY}, {"posture_bent", R_ANY}, {"ground_stiffness", R_POS},
      {"ground_exponent", R_POS}, {"ground_alpha", R_NONNEG}, {"ground_friction", R_NONNEG},
      {"ground_tangent_stiffness", R_POS}, {"ground_tangent_damping", R_POS}, {"rtol", R_POS},
      {"atol", R_POS}, {"h_fixed", R_POS}, {"h_max", R_POS}, {"h_min", R_NONNEG},
      {"metrics_rate", R_POS}, {"metrics_skip", R_NONNEG}, {"max_speed", R_POS},
  };
  size_t i;
  int l, j, rc;
  if (m == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "model: NULL");
  m->ready = 0;
  for (i = 0; i < sizeof rules / sizeof rules[0]; i++)
    if ((rc = check_field(m, rules[i].name, rules[i].rule, errbuf, errlen))) return rc;
  if (m->trunk_mode != BB_TRUNK_FIXED && m->trunk_mode != BB_TRUNK_VERTICAL)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "trunk_mode: must be 0 (fixed) or 1 "
                     "(vertical guide), got %d", m->trunk_mode);
  if (m->trunk_mode == BB_TRUNK_FIXED && !(m->trunk_height > 0.0))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "trunk_height: a fixed trunk needs a "
                     "height > 0 (got %g)", m->trunk_height);
  if (m->gear_model != BB_GEAR_PAPER && m->gear_model != BB_GEAR_DISSIPATIVE)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "gear_model: must be 0 or 1, got %d",
                     m->gear_model);
  if (m->integrator < BB_INT_ROSW || m->integrator > BB_INT_RK4)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "integrator: must be 0..3, got %d",
                     m->integrator);
  if (m->ground_enabled != 0 && m->ground_enabled != 1)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "ground_enabled: must be 0 or 1");
  if (m->limits_enabled != 0 && m->limits_enabled != 1)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "limits_enabled: must be 0 or 1");
  if (m->winding_band > 0.5)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "winding_band: must be <= 0.5 rad (got %g)",
                     m->winding_band);
  if (m->ground_exponent < 1.0)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "ground_exponent: must be >= 1 (got %g)",
                     m->ground_exponent);
  if (!(m->rtol < 1.0))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "rtol: must be < 1 (got %g)", m->rtol);
  if (!(m->h_min < m->h_max))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "h_min: must be < h_max (%g >= %g)", m->h_min,
                     m->h_max);
  if (m->max_steps <= 0)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "max_steps: must be > 0");
  if (m->limits_enabled)
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++)
        if (!(m->limit_lo[l][j] < m->limit_hi[l][j]))
          return bbu_error(BB_ERR_RANGE, errbuf, errlen, "limit_lo[%d][%d]: must be < "
                           "limit_hi (%g >= %g)", l, j, m->limit_lo[l][j], m->limit_hi[l][j]);
  for (l = 0; l < BB_NLEG; l++) {
    char prefix[24]; /* "legs[%d]." for any int */
    if ((rc = bb_leg_setup(&m->legs[l], errbuf, errlen))) {
      snprintf(prefix, sizeof prefix, "legs[%d].", l);
      bbu_error_prefix(errbuf, errlen, prefix);
      return rc;
    }
  }
  if ((rc = check_offsets(m, errbuf, errlen))) return rc;
  for (l = 0; l < BB_NLEG; l++) {
    if ((rc = setpoints(m, l, m->posture_stretched[l], m->theta_stretched[l],
                        m->clamped_stretched[l], "posture_stretched", errbuf, errlen)))
      return rc;
    if ((rc = setpoints(m, l, m->posture_bent[l], m->theta_bent[l], m->clamped_bent[l],
                        "posture_bent", errbuf, errlen)))
      return rc;
  }
  m->nq = m->trunk_mode == BB_TRUNK_VERTICAL ? 7 : 6;
  m->nstate = 2 * m->nq + 16;
  m->ready = 1;
  return BB_OK;
}

int bb_sim_nstate(const bb_sim_model *m) { return (m && m->ready) ? m->nstate : 0; }

/* ---- names ------------------------------------------------------------------------------- */

static const char *const contact_names[2] = {"heel", "toe"};

int bb_sim_state_name(const bb_sim_model *m, int i, char *buf, size_t len) {
  int nq, base, k;
  if (m == NULL || !m->ready || i < 0 || i >= m->nstate) return BB_ERR_RANGE;
  nq = m->nq;
  base = nq - 6;
  if (i < nq) {
    if (i < base) return snprintf(buf, len, "z (hip height)") < 0 ? BB_ERR_RANGE : BB_OK;
    k = i - base;
    snprintf(buf, len, "q[%d][%d] (%s angle)", k / 3, k % 3, bbu_joint_name(k % 3));
  } else if (i < 2 * nq) {
    if (i - nq < base) return snprintf(buf, len, "zdot (hip speed)") < 0 ? BB_ERR_RANGE : BB_OK;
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

/* Output channels: groups of per-leg-per-index channels (see bbs_output_row for the values). */
typedef struct chan_group {
  const char *name, *unit;
  int per_leg; /* channels per leg (0: one global channel) */
  int kind;    /* 0 joint index, 1 structure index, 2 contact index, 3 none */
} chan_group;

static const chan_group groups[] = {
    {"t", "s", 0, 3},          {"z", "m", 0, 3},          {"zdot", "m/s", 0, 3},
    {"q", "rad", 3, 0},        {"qdot", "rad/s", 3, 0},   {"theta", "rad", 3, 0},
    {"thetadot", "rad/s", 3, 0}, {"theta_des", "rad", 3, 0}, {"tau_joint", "N m", 3, 0},
    {"tau_m", "N m", 3, 0},    {"u", "V", 3, 0},          {"current", "A", 3, 0},
    {"power", "W", 3, 0},      {"energy", "J", 3, 0},     {"tau", "N m", 8, 1},
    {"tau2", "N m", 8, 1},     {"taum", "N m", 8, 1},     {"force", "N", 8, 1},
    {"grf_x", "N", 2, 2},      {"grf_y", "N", 2, 2},      {"foot_x", "m", 2, 2},
    {"foot_y", "m", 2, 2},     {"grf_total", "N", 0, 3},
};

int bb_sim_nchannel(void) {
  size_t g;
  int n = 0;
  for (g = 0; g < sizeof groups / sizeof groups[0]; g++)
    n += groups[g].per_leg ? BB_NLEG * groups[g].per_leg : 1;
  return n;
}

int bb_sim_channel(int i, char *name, size_t len, const char **unit) {
  size_t g;
  if (i < 0) return BB_ERR_RANGE;
  for (g = 0; g < sizeof groups / sizeof groups[0]; g++) {
    const chan_group *c = &groups[g];
    const int n = c->per_leg ? BB_NLEG * c->per_leg : 1;
    if (i < n) {
      if (unit) *unit = c->unit;
      if (name && len) {
        if (!c->per_leg)
          snprintf(name, len, "%s", c->name);
        else if (c->kind == 0)
          snprintf(name, len, "%s[%d][%s]", c->name, i / c->per_leg,
                   bbu_joint_name(i % c->per_leg));
        else if (c->kind == 1)
          snprintf(name, len, "%s[%d][%s]", c->name, i / c->per_leg,
                   bb_structure_name(i % c->per_leg));
        else
          snprintf(name, len, "%s[%d][%s]", c->name, i / c->per_leg,
                   contact_names[i % c->per_leg]);
      }
      return BB_OK;
    }
    i -= n;
  }
  return BB_ERR_RANGE;
}
