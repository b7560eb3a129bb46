/*
 * Joint output torques of a leg, eq. (20)-(26), and their Jacobians (22)-(23).
 */
#include <string.h>

#include "core/bb_internal.h"
#include "biobiped/biobiped.h"

static const char *const structure_names[BB_NSTRUCT] = {"glil", "vas", "sol", "pl",
                                                        "ta",   "gas", "rf",  "bf"};

/* The structure each joint's motor drives, and the joints' names. */
static const int motor_structures[BB_NJOINT] = {BB_GLIL, BB_VAS, BB_SOL};
static const char *const joint_names[BB_NJOINT] = {"hip", "knee", "ankle"};

/* Proximal and distal joint of each structure (-1: monoarticular). */
static const int structure_j1[BB_NSTRUCT] = {BB_HIP, BB_KNEE, BB_ANKLE, BB_KNEE,
                                             BB_ANKLE, BB_KNEE, BB_HIP, BB_HIP};
static const int structure_j2[BB_NSTRUCT] = {-1, -1, -1, -1, -1, BB_ANKLE, BB_KNEE, BB_KNEE};

const char *bb_structure_name(int s) {
  return (s >= 0 && s < BB_NSTRUCT) ? structure_names[s] : NULL;
}

int bbu_motor_structure(int j) { return (j >= 0 && j < BB_NJOINT) ? motor_structures[j] : -1; }

const char *bbu_joint_name(int j) { return (j >= 0 && j < BB_NJOINT) ? joint_names[j] : NULL; }

int bb_structure_joints(int s, int *j1, int *j2) {
  if (s < 0 || s >= BB_NSTRUCT) return BB_ERR_RANGE;
  if (j1) *j1 = structure_j1[s];
  if (j2) *j2 = structure_j2[s];
  return BB_OK;
}

bb_mono *bbu_leg_mono(bb_leg *leg, int s) {
  switch (s) {
  case BB_VAS: return &leg->vas;
  case BB_SOL: return &leg->sol;
  case BB_PL: return &leg->pl;
  case BB_TA: return &leg->ta;
  default: return NULL;
  }
}

const bb_mono *bbu_leg_mono_const(const bb_leg *leg, int s) {
  return bbu_leg_mono((bb_leg *)leg, s); /* read-only use of the same member */
}

bb_biart *bbu_leg_biart(bb_leg *leg, int s) {
  switch (s) {
  case BB_GAS: return &leg->gas;
  case BB_RF: return &leg->rf;
  case BB_BF: return &leg->bf;
  default: return NULL;
  }
}

const bb_biart *bbu_leg_biart_const(const bb_leg *leg, int s) {
  return bbu_leg_biart((bb_leg *)leg, s);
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
  int rc;
  bb_leg tmp;
  if (leg == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "leg: NULL");
  if (leg->enabled & ~BB_MASK_ALL)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "enabled: unknown structure bits 0x%x",
                     leg->enabled & ~BB_MASK_ALL);
  /* Work on a copy so that a failure leaves the leg unchanged. */
  tmp = *leg;
#define BB_CHECK(S, call)                                                                     \
  if (tmp.enabled & BB_MASK(S)) {                                                            \
    if ((rc = named(call, S, errbuf, errlen))) return rc;                                     \
  }
  BB_CHECK(BB_GLIL, bb_bsea_setup(&tmp.glil, errbuf, errlen))
  BB_CHECK(BB_VAS, bb_mono_setup(&tmp.vas, errbuf, errlen))
  BB_CHECK(BB_SOL, bb_mono_setup(&tmp.sol, errbuf, errlen))
  BB_CHECK(BB_PL, bb_mono_setup(&tmp.pl, errbuf, errlen))
  BB_CHECK(BB_TA, bb_mono_setup(&tmp.ta, errbuf, errlen))
  BB_CHECK(BB_GAS, bb_biart_setup(&tmp.gas, errbuf, errlen))
  BB_CHECK(BB_RF, bb_biart_setup(&tmp.rf, errbuf, errlen))
  BB_CHECK(BB_BF, bb_biart_setup(&tmp.bf, errbuf, errlen))
#undef BB_CHECK
  if ((tmp.enabled & BB_MASK(BB_PL)) && tmp.pl.r_m != 0.0)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "pl.r_m: a passive tendon has no motor, r_m must be 0 (got %g)", tmp.pl.r_m);
  if ((tmp.enabled & BB_MASK(BB_TA)) && tmp.ta.r_m != 0.0)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "ta.r_m: a passive tendon has no motor, r_m must be 0 (got %g)", tmp.ta.r_m);
  *leg = tmp;
  return BB_OK;
}

/* Add a monoarticular tendon across joint j driven (if r_m > 0) by motor j. */
static void add_mono(const bb_mono *m, int j, int s, double c, double sn, double theta,
                     bb_leg_out *o) {
  bb_mono_out r;
  bbu_mono_eval_cs(m, c, sn, theta, &r);
  o->tau_joint[j] += r.tau_joint;
  o->tau_motor[j] += r.tau_motor;
  o->dtau_joint[j][j] += r.dtau_joint_dq;
  o->dtau_joint[j][BB_NJOINT + j] += r.dtau_joint_dtheta;
  o->dtau_motor[j][j] += r.dtau_motor_dq;
  o->dtau_motor[j][BB_NJOINT + j] += r.dtau_motor_dtheta;
  o->tau_struct[s][0] = r.tau_joint;
  o->tau_struct_motor[s] = r.tau_motor;
  o->force_struct[s] = r.force;
}

static void add_biart(const bb_biart *b, int s, const double *cq, const double *sq,
                      bb_leg_out *o) {
  const int j1 = structure_j1[s], j2 = structure_j2[s];
  bb_biart_out r;
  bbu_biart_eval_cs(b, cq[j1], sq[j1], cq[j2], sq[j2], &r);
  o->tau_joint[j1] += r.tau_joint[0];
  o->tau_joint[j2] += r.tau_joint[1];
  o->dtau_joint[j1][j1] += r.stiffness[0][0];
  o->dtau_joint[j1][j2] += r.stiffness[0][1];
  o->dtau_joint[j2][j1] += r.stiffness[1][0];
  o->dtau_joint[j2][j2] += r.stiffness[1][1];
  o->tau_struct[s][0] = r.tau_joint[0];
  o->tau_struct[s][1] = r.tau_joint[1];
  o->force_struct[s] = r.force;
}

void bb_leg_eval(const bb_leg *leg, const double q[BB_NJOINT], const double theta[BB_NJOINT],
                 const double qdot[BB_NJOINT], const double thetadot[BB_NJOINT],
                 bb_leg_out *o) {
  double cq[BB_NJOINT], sq[BB_NJOINT];
  int j;
  for (j = 0; j < BB_NJOINT; j++) bbu_sincos(q[j], &sq[j], &cq[j]);
  bbu_leg_eval_cs(leg, q, cq, sq, theta, qdot, thetadot, o);
}

void bbu_leg_eval_cs(const bb_leg *leg, const double q[BB_NJOINT], const double cq[BB_NJOINT],
                     const double sq[BB_NJOINT], const double theta[BB_NJOINT],
                     const double qdot[BB_NJOINT], const double thetadot[BB_NJOINT],
                     bb_leg_out *o) {
  const unsigned en = leg->enabled;
  int i, j;
  memset(o, 0, sizeof(*o));
  if (en & BB_MASK(BB_GLIL)) {
    bb_bsea_out r;
    bb_bsea_eval(&leg->glil, q[BB_HIP], theta[BB_HIP], qdot ? qdot[BB_HIP] : 0.0,
                 thetadot ? thetadot[BB_HIP] : 0.0, &r);
    o->tau_joint[BB_HIP] += r.tau_joint;
    o->tau_motor[BB_HIP] += r.tau_motor;
    o->dtau_joint[BB_HIP][BB_HIP] += r.dtau_joint_dq;
    o->dtau_joint[BB_HIP][BB_NJOINT + BB_HIP] += r.dtau_joint_dtheta;
    o->dtau_motor[BB_HIP][BB_HIP] += r.dtau_joint_dq;
    o->dtau_motor[BB_HIP][BB_NJOINT + BB_HIP] += r.dtau_joint_dtheta;
    o->tau_struct[BB_GLIL][0] = r.tau_joint;
    o->tau_struct_motor[BB_GLIL] = r.tau_motor;
  }
  if (en & BB_MASK(BB_VAS))
    add_mono(&leg->vas, BB_KNEE, BB_VAS, cq[BB_KNEE], sq[BB_KNEE], theta[BB_KNEE], o);
  if (en & BB_MASK(BB_SOL))
    add_mono(&leg->sol, BB_ANKLE, BB_SOL, cq[BB_ANKLE], sq[BB_ANKLE], theta[BB_ANKLE], o);
  if (en & BB_MASK(BB_PL)) add_mono(&leg->pl, BB_KNEE, BB_PL, cq[BB_KNEE], sq[BB_KNEE], 0.0, o);
  if (en & BB_MASK(BB_TA))
    add_mono(&leg->ta, BB_ANKLE, BB_TA, cq[BB_ANKLE], sq[BB_ANKLE], 0.0, o);
  if (en & BB_MASK(BB_GAS)) add_biart(&leg->gas, BB_GAS, cq, sq, o);
  if (en & BB_MASK(BB_RF)) add_biart(&leg->rf, BB_RF, cq, sq, o);
  if (en & BB_MASK(BB_BF)) add_biart(&leg->bf, BB_BF, cq, sq, o);
  for (i = 0; i < BB_NJOINT; i++) {
    double sum = 0.0;
    for (j = 0; j < 2 * BB_NJOINT; j++) sum += o->dtau_joint[i][j];
    o->stiffness_sum[i] = sum;
  }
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
  s = motor_structures[joint];
  if (!(leg->enabled & BB_MASK(s)))
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "joint %s: its motor structure %s is not attached", joint_names[joint],
                     structure_names[s]);
  /* What the other structures contribute at q does not depend on this motor's angle. */
  others = *leg;
  others.enabled &= ~BB_MASK(s);
  bb_leg_eval(&others, q, zero, NULL, NULL, &o);
  rest = tau_target - o.tau_joint[joint];
  if (joint == BB_HIP) {
    if (!(leg->glil.k > 0.0))
      return bbu_error(BB_ERR_NOSOLUTION, errbuf, errlen, "glil.k: a zero stiffness holds no torque");
    *theta = q[BB_HIP] + rest / leg->glil.k;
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
    *theta = th;
    return BB_OK;
  }
}
