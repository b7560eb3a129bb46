/*
 * Joint output torques of a leg, eq. (20)-(26), and their Jacobians (22)-(23).
 */
#include <stddef.h>
#include <string.h>

#include "core/bb_internal.h"
#include "core/bb_tendon_point.h"
#include "biobiped/biobiped.h"

/* The columns of BB_STRUCTURES (leg.h) as tables indexed by bbtStructure. */
#define NAME_(E, n, kind, type, j1, j2, motor, desc) #n,
#define KIND_(E, n, kind, type, j1, j2, motor, desc) kind,
#define J1_(E, n, kind, type, j1, j2, motor, desc) j1,
#define J2_(E, n, kind, type, j1, j2, motor, desc) j2,
#define MOTOR_(E, n, kind, type, j1, j2, motor, desc) motor,
#define DESC_(E, n, kind, type, j1, j2, motor, desc) desc,
#define OFFSET_(E, n, kind, type, j1, j2, motor, desc) offsetof(bb_leg, n),
static const char *const structure_names[BB_NSTRUCT] = {BB_STRUCTURES(NAME_)};
static const int structure_kind[BB_NSTRUCT] = {BB_STRUCTURES(KIND_)};
static const int structure_j1[BB_NSTRUCT] = {BB_STRUCTURES(J1_)};
static const int structure_j2[BB_NSTRUCT] = {BB_STRUCTURES(J2_)};
static const int structure_motor[BB_NSTRUCT] = {BB_STRUCTURES(MOTOR_)};
static const char *const structure_desc[BB_NSTRUCT] = {BB_STRUCTURES(DESC_)};
static const size_t structure_offset[BB_NSTRUCT] = {BB_STRUCTURES(OFFSET_)};
#undef NAME_
#undef KIND_
#undef J1_
#undef J2_
#undef MOTOR_
#undef DESC_
#undef OFFSET_

/* The C type of each member must be the one its kind uses: checked at compile time (a
 * negative array size stops the build). */
#define TYPE_OK_(E, n, kind, type, j1, j2, motor, desc)                                       \
  typedef char bb_leg_type_ok_##n[(kind == BB_KIND_BSEA ? sizeof(bb_bsea)                      \
                                   : kind == BB_KIND_BIART ? sizeof(bb_biart)                  \
                                                           : sizeof(bb_mono)) == sizeof(type)   \
                                      ? 1 : -1];
BB_STRUCTURES(TYPE_OK_)
#undef TYPE_OK_

static const char *const joint_names[BB_NJOINT] = {"hip", "knee", "ankle"};

static int valid(int s) { return s >= 0 && s < BB_NSTRUCT; }

const char *bb_structure_name(int s) { return valid(s) ? structure_names[s] : NULL; }

const char *bb_structure_description(int s) { return valid(s) ? structure_desc[s] : NULL; }

int bb_structure_kind(int s) { return valid(s) ? structure_kind[s] : -1; }

int bb_structure_motor(int s) { return valid(s) ? structure_motor[s] : -1; }

int bb_motor_structure(int j) {
  int s;
  for (s = 0; s < BB_NSTRUCT; s++)
    if (j >= 0 && structure_motor[s] == j) return s;
  return -1;
}

int bbu_motor_structure(int j) { return bb_motor_structure(j); }

const char *bbu_joint_name(int j) { return (j >= 0 && j < BB_NJOINT) ? joint_names[j] : NULL; }

int bb_structure_joints(int s, int *j1, int *j2) {
  if (!valid(s)) return BB_ERR_RANGE;
  if (j1) *j1 = structure_j1[s];
  if (j2) *j2 = structure_j2[s];
  return BB_OK;
}

/* The member of structure s, if s is of one of the kinds kind_a, kind_b. */
static void *member(bb_leg *leg, int s, int kind_a, int kind_b) {
  if (!valid(s) || (structure_kind[s] != kind_a && structure_kind[s] != kind_b)) return NULL;
  return (char *)leg + structure_offset[s];
}

bb_bsea *bb_leg_bsea(bb_leg *leg, int s) {
  return (bb_bsea *)member(leg, s, BB_KIND_BSEA, BB_KIND_BSEA);
}

bb_mono *bb_leg_mono(bb_leg *leg, int s) {
  return (bb_mono *)member(leg, s, BB_KIND_USEA, BB_KIND_PASSIVE);
}

bb_biart *bb_leg_biart(bb_leg *leg, int s) {
  return (bb_biart *)member(leg, s, BB_KIND_BIART, BB_KIND_BIART);
}

bb_mono *bbu_leg_mono(bb_leg *leg, int s) { return bb_leg_mono(leg, s); }

const bb_mono *bbu_leg_mono_const(const bb_leg *leg, int s) {
  return bb_leg_mono((bb_leg *)leg, s); /* read-only use of the same member */
}

bb_biart *bbu_leg_biart(bb_leg *leg, int s) { return bb_leg_biart(leg, s); }

const bb_biart *bbu_leg_biart_const(const bb_leg *leg, int s) {
  return bb_leg_biart((bb_leg *)leg, s);
}

static const bb_bsea *leg_bsea_const(const bb_leg *leg, int s) {
  return bb_leg_bsea((bb_leg *)leg, s);
}

static int named(int rc, int s, char *errbuf, size_t errlen) {
  char prefix[16];
  if (rc == BB_OK) return rc;
  prefix[0] = '\0';
  strcat(prefix, structure_names[s]);
  strcat(prefix, ".");
  bbu_error_prefix(errbuf, errlen, prefix);
  return rc;
}

int bb_leg_setup(bb_leg *leg, char *errbuf, size_t errlen) {
  int rc, s;
  bb_leg tmp;
  if (leg == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "leg: NULL");
  if (leg->enabled & ~BB_MASK_ALL)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "enabled: unknown structure bits 0x%x",
                     leg->enabled & ~BB_MASK_ALL);
  /* Work on a copy so that a failure leaves the leg unchanged. Every structure's own rules
   * first, then that passive tendons have no pulley. */
  tmp = *leg;
  for (s = 0; s < BB_NSTRUCT; s++) {
    if (!(tmp.enabled & BB_MASK(s))) continue;
    switch (structure_kind[s]) {
    case BB_KIND_BSEA: rc = bb_bsea_setup(bb_leg_bsea(&tmp, s), errbuf, errlen); break;
    case BB_KIND_BIART: rc = bb_biart_setup(bb_leg_biart(&tmp, s), errbuf, errlen); break;
    default: rc = bb_mono_setup(bb_leg_mono(&tmp, s), errbuf, errlen); break;
    }
    if ((rc = named(rc, s, errbuf, errlen))) return rc;
  }
  for (s = 0; s < BB_NSTRUCT; s++) {
    const bb_mono *m = bb_leg_mono(&tmp, s);
    if ((tmp.enabled & BB_MASK(s)) && structure_kind[s] == BB_KIND_PASSIVE && m->r_m != 0.0)
      return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                       "%s.r_m: a passive tendon has no motor, r_m must be 0 (got %g)",
                       structure_names[s], m->r_m);
  }
  *leg = tmp;
  return BB_OK;
}

/* Add the b-SEA s across joint j, driven by motor mj. */
BB_INLINE void add_bsea(const bb_bsea *b, int s, int j, int mj, const double *q,
                        const double *theta, const double *qdot, const double *thetadot,
                        int deriv, bb_leg_out *o) {
  bb_bsea_out r;
  bbu_bsea_point(b, q[j], theta[mj], qdot ? qdot[j] : 0.0, thetadot ? thetadot[mj] : 0.0, &r);
  o->tau_joint[j] += r.tau_joint;
  o->tau_motor[mj] += r.tau_motor;
  o->tau_struct[s][0] = r.tau_joint;
  o->tau_struct_motor[s] = r.tau_motor;
  if (!deriv) return;
  o->dtau_joint[j][j] += r.dtau_joint_dq;
  o->dtau_joint[j][BB_NJOINT + mj] += r.dtau_joint_dtheta;
  o->dtau_motor[mj][j] += r.dtau_joint_dq;
  o->dtau_motor[mj][BB_NJOINT + mj] += r.dtau_joint_dtheta;
}

/* Add the monoarticular tendon s across joint j, at motor angle theta of motor mj (a passive
 * tendon: theta = 0 and mj = j; its motor outputs are exactly zero, so adding them to joint
 * j's motor entries changes no bit of the sums). */
BB_INLINE void add_mono(const bb_mono *m, int s, int j, int mj, const double *cq,
                        const double *sq, double theta, int deriv, bb_leg_out *o) {
  bb_mono_out r;
  bbu_mono_point(m, cq[j], sq[j], theta, &r);
  o->tau_joint[j] += r.tau_joint;
  o->tau_motor[mj] += r.tau_motor;
  o->tau_struct[s][0] = r.tau_joint;
  o->tau_struct_motor[s] = r.tau_motor;
  o->force_struct[s] = r.force;
  if (!deriv) return;
  o->dtau_joint[j][j] += r.dtau_joint_dq;
  o->dtau_joint[j][BB_NJOINT + mj] += r.dtau_joint_dtheta;
  o->dtau_motor[mj][j] += r.dtau_motor_dq;
  o->dtau_motor[mj][BB_NJOINT + mj] += r.dtau_motor_dtheta;
}

/* Add the biarticular tendon s across joints j1 and j2. */
BB_INLINE void add_biart(const bb_biart *b, int s, int j1, int j2, const double *cq,
                         const double *sq, int deriv, bb_leg_out *o) {
  bb_biart_out r;
  bbu_biart_point(b, cq[j1], sq[j1], cq[j2], sq[j2], &r);
  o->tau_joint[j1] += r.tau_joint[0];
  o->tau_joint[j2] += r.tau_joint[1];
  o->tau_struct[s][0] = r.tau_joint[0];
  o->tau_struct[s][1] = r.tau_joint[1];
  o->force_struct[s] = r.force;
  if (!deriv) return;
  o->dtau_joint[j1][j1] += r.stiffness[0][0];
  o->dtau_joint[j1][j2] += r.stiffness[0][1];
  o->dtau_joint[j2][j1] += r.stiffness[1][0];
  o->dtau_joint[j2][j2] += r.stiffness[1][1];
}

void bb_leg_eval(const bb_leg *leg, const double q[BB_NJOINT], const double theta[BB_NJOINT],
                 const double qdot[BB_NJOINT], const double thetadot[BB_NJOINT],
                 bb_leg_out *o) {
  double cq[BB_NJOINT], sq[BB_NJOINT];
  int j;
  for (j = 0; j < BB_NJOINT; j++) bbu_sincos(q[j], &sq[j], &cq[j]);
  bbu_leg_eval_cs(leg, q, cq, sq, theta, qdot, thetadot, o);
}

/* Every enabled structure's share added up, with their Jacobians when deriv is 1 (a constant
 * in each caller below, so the compiler drops the unused arithmetic of the other). */
BB_INLINE void leg_eval(const bb_leg *leg, const double q[BB_NJOINT], const double cq[BB_NJOINT],
                        const double sq[BB_NJOINT], const double theta[BB_NJOINT],
                        const double qdot[BB_NJOINT], const double thetadot[BB_NJOINT],
                        int deriv, bb_leg_out *o) {
  const unsigned en = leg->enabled;
  int i, j;
  memset(o, 0, sizeof(*o));
  /* One call per row of BB_STRUCTURES, in table order, each with its joints and motor as
   * constants and its member by name: the table unrolled at compile time. */
#define ADD_BB_KIND_BSEA(m, S, j1, j2, motor)                                                  \
  add_bsea(m, S, j1, motor, q, theta, qdot, thetadot, deriv, o)
#define ADD_BB_KIND_USEA(m, S, j1, j2, motor)                                                  \
  add_mono(m, S, j1, motor, cq, sq, theta[motor], deriv, o)
#define ADD_BB_KIND_PASSIVE(m, S, j1, j2, motor) add_mono(m, S, j1, j1, cq, sq, 0.0, deriv, o)
#define ADD_BB_KIND_BIART(m, S, j1, j2, motor) add_biart(m, S, j1, j2, cq, sq, deriv, o)
#define ADD_(E, n, kind, type, j1, j2, motor, desc)                                            \
  if (en & BB_MASK(BB_##E)) ADD_##kind(&leg->n, BB_##E, j1, j2, motor);
  BB_STRUCTURES(ADD_)
#undef ADD_
#undef ADD_BB_KIND_BSEA
#undef ADD_BB_KIND_USEA
#undef ADD_BB_KIND_PASSIVE
#undef ADD_BB_KIND_BIART
  if (!deriv) return;
  for (i = 0; i < BB_NJOINT; i++) {
    double sum = 0.0;
    for (j = 0; j < 2 * BB_NJOINT; j++) sum += o->dtau_joint[i][j];
    o->stiffness_sum[i] = sum;
  }
}

void bbu_leg_eval_cs(const bb_leg *leg, const double q[BB_NJOINT], const double cq[BB_NJOINT],
                     const double sq[BB_NJOINT], const double theta[BB_NJOINT],
                     const double qdot[BB_NJOINT], const double thetadot[BB_NJOINT],
                     bb_leg_out *o) {
  leg_eval(leg, q, cq, sq, theta, qdot, thetadot, 1, o);
}

void bbu_leg_eval_forces(const bb_leg *leg, const double q[BB_NJOINT],
                         const double cq[BB_NJOINT], const double sq[BB_NJOINT],
                         const double theta[BB_NJOINT], const double qdot[BB_NJOINT],
                         const double thetadot[BB_NJOINT], bb_leg_out *o) {
  leg_eval(leg, q, cq, sq, theta, qdot, thetadot, 0, o);
}

void bbu_leg_motor_torques(const bb_leg *leg, const double q[BB_NJOINT],
                           const double cq[BB_NJOINT], const double sq[BB_NJOINT],
                           const double theta[BB_NJOINT], const double qdot[BB_NJOINT],
                           const double thetadot[BB_NJOINT], double tau_motor[BB_NJOINT]) {
  const unsigned en = leg->enabled;
  int j;
  for (j = 0; j < BB_NJOINT; j++) tau_motor[j] = 0.0;
  /* The motor-driven rows of BB_STRUCTURES only, as leg_eval evaluates them (the same
   * bits as its tau_struct_motor). */
#define MOTOR_BB_KIND_BSEA(m, j1, motor)                                                       \
  {                                                                                            \
    bb_bsea_out r;                                                                             \
    bbu_bsea_point(m, q[j1], theta[motor], qdot[j1], thetadot[motor], &r);                     \
    tau_motor[motor] = r.tau_motor;                                                            \
  }
#define MOTOR_BB_KIND_USEA(m, j1, motor)                                                       \
  {                                                                                            \
    bb_mono_out r;                                                                             \
    bbu_mono_point(m, cq[j1], sq[j1], theta[motor], &r);                                       \
    tau_motor[motor] = r.tau_motor;                                                            \
  }
#define MOTOR_BB_KIND_PASSIVE(m, j1, motor) {}
#define MOTOR_BB_KIND_BIART(m, j1, motor) {}
#define MOTOR_(E, n, kind, type, j1, j2, motor, desc)                                          \
  if (en & BB_MASK(BB_##E)) MOTOR_##kind(&leg->n, j1, motor)
  BB_STRUCTURES(MOTOR_)
#undef MOTOR_
#undef MOTOR_BB_KIND_BSEA
#undef MOTOR_BB_KIND_USEA
#undef MOTOR_BB_KIND_PASSIVE
#undef MOTOR_BB_KIND_BIART
}

int bb_leg_setpoint(const bb_leg *leg, int joint, const double q[BB_NJOINT], double tau_target,
                    double *theta, char *errbuf, size_t errlen) {
  const double zero[BB_NJOINT] = {0.0, 0.0, 0.0};
  bb_leg others;
  bb_leg_out o;
  double rest;
  int s;
  if (leg == NULL || q == NULL || theta == NULL)
    return bbu_error(BB_ERR_NULL, errbuf, errlen, "setpoint: NULL argument");
  if (joint < 0 || joint >= BB_NJOINT)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "joint: must be 0 (hip), 1 (knee) or 2 (ankle)");
  if (!bbu_finite(tau_target))
    return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "tau_target: must be finite");
  s = bb_motor_structure(joint);
  if (!(leg->enabled & BB_MASK(s)))
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "joint %s: its motor structure %s is not attached", joint_names[joint],
                     structure_names[s]);
  /* What the other structures contribute at q does not depend on this motor's angle. */
  others = *leg;
  others.enabled &= ~BB_MASK(s);
  bb_leg_eval(&others, q, zero, NULL, NULL, &o);
  rest = tau_target - o.tau_joint[joint];
  if (structure_kind[s] == BB_KIND_BSEA) {
    const bb_bsea *b = leg_bsea_const(leg, s);
    if (!(b->k > 0.0))
      return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen,
                       "%s.k: a zero stiffness holds no torque", structure_names[s]);
    *theta = q[joint] + rest / b->k;
    if (!(fabs(*theta) <= BB_MAX_ANGLE))
      return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen,
                       "%s.k: %g N m/rad is too small to hold %g N m (the motor angle would be "
                       "beyond %g rad)", structure_names[s], b->k, rest, BB_MAX_ANGLE);
    return BB_OK;
  } else {
    const bb_mono *m = bbu_leg_mono_const(leg, s);
    bb_mono_out r;
    double need, th;
    bb_mono_eval(m, q[joint], 0.0, &r);
    if (!(m->k > 0.0) || !(m->r_m > 0.0) || r.moment_arm == 0.0)
      return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen,
                       "%s: with k = %g, r_m = %g and moment arm %g it produces no torque",
                       structure_names[s], m->k, m->r_m, r.moment_arm);
    /* tau = k dl m for dl > 0: the elongation that gives the torque still needed. */
    need = rest / (m->k * r.moment_arm);
    if (need < 0.0)
      return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen,
                       "%s: the %s needs %g N m, but the tendon only pulls, giving torques of "
                       "the sign of its moment arm (%g m)",
                       structure_names[s], joint_names[joint], rest, r.moment_arm);
    if (need == 0.0) {
      /* Zero torque: the angle at which the tendon just becomes taut, if it is slack at 0. */
      if (r.elongation > 0.0)
        return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen,
                         "%s: at this %s angle the tendon is stretched by %g m already at "
                         "theta = 0, so its torque cannot vanish",
                         structure_names[s], joint_names[joint], r.elongation);
      th = -r.elongation / m->r_m;
    } else {
      th = (need - r.elongation) / m->r_m;
      if (th < 0.0)
        return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen,
                         "%s: at this %s angle the tendon is stretched by %g m already at "
                         "theta = 0, more than the %g m the torque needs",
                         structure_names[s], joint_names[joint], r.elongation, need);
    }
    if (!(th <= BB_MAX_ANGLE))
      return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen,
                       "%s: k = %g N/m, moment arm %g m and r_m = %g m are too small to give "
                       "%g N m (the motor angle would be beyond %g rad)",
                       structure_names[s], m->k, r.moment_arm, m->r_m, rest, BB_MAX_ANGLE);
    *theta = th;
    return BB_OK;
  }
}
