/*
 * biobiped/leg.h - joint output torques of a three-segmented leg, eq. (20)-(26).
 *
 * Part of the public API; include <biobiped/biobiped.h> rather than this file.
 *
 * A leg has three joints (hip, knee, ankle), three motors (one per joint) and up to eight
 * structures, declared once in the table BB_STRUCTURES below: the hip b-SEA IL-GL, the knee and
 * ankle u-SEAs VAS and SOL, the passive knee and ankle flexors PL and TA, the biarticular GAS
 * (knee -> ankle) and RF and BF (hip -> knee).
 * Joint angles are ordered (hip, knee, ankle); so are motor angles.
 */
#ifndef BIOBIPED_LEG_H
#define BIOBIPED_LEG_H

#include "tendon.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { BB_HIP = 0, BB_KNEE = 1, BB_ANKLE = 2, BB_NJOINT = 3 };

/* The kinds of structure (tendon.h): which C type holds one and which inputs it takes. */
typedef enum bbtKind {
  BB_KIND_BSEA = 0,    /* bidirectional SEA, a bb_bsea: joint angle and motor angle */
  BB_KIND_USEA = 1,    /* unidirectional SEA, a bb_mono with r_m > 0: joint and motor angle */
  BB_KIND_PASSIVE = 2, /* passive monoarticular tendon, a bb_mono with r_m = 0: joint angle */
  BB_KIND_BIART = 3    /* biarticular passive tendon, a bb_biart: two joint angles */
} bbtKind;

/* The structures of one leg, declared once. Each row is
 *   X(ENUM, name, kind, type, j1, j2, motor, description)
 * ENUM: the bbtStructure constant without its BB_ prefix; name: the lower-case name, which is
 * also the bb_leg member, the Python attribute and the prefix of messages; kind: bbtKind; type:
 * the member's C type (bb_bsea for BB_KIND_BSEA, bb_mono for u-SEAs and passive tendons,
 * bb_biart for biarticular ones); j1: the proximal joint it spans (for a biarticular tendon
 * joint 1); j2: the distal joint of a biarticular tendon, -1 for a monoarticular one; motor:
 * the joint whose motor drives it, -1 for a passive structure (each joint's motor drives at
 * most one structure); description: one phrase for documentation.
 *
 * The enum, the bb_leg members, the C leg tables, the hop problem's names, the extension and
 * the Python classes (biobiped.STRUCTURES, SPANS, Leg, presets) all follow from this table.
 * The row order is part of the API: it is the bbtStructure order that indexes bb_leg_out and
 * every per-structure array. Adding a structure: a row here, its default dimensions in
 * bb_preset.c and their reasons in docs/parameters.md (docs/conventions.md, "Tables declared
 * once"). */
#define BB_STRUCTURES(X)                                                                       \
  X(GLIL, glil, BB_KIND_BSEA, bb_bsea, BB_HIP, -1, BB_HIP, "hip b-SEA IL-GL")                  \
  X(VAS, vas, BB_KIND_USEA, bb_mono, BB_KNEE, -1, BB_KNEE, "knee u-SEA VAS (extensor)")        \
  X(SOL, sol, BB_KIND_USEA, bb_mono, BB_ANKLE, -1, BB_ANKLE,                                   \
    "ankle u-SEA SOL (plantarflexor)")                                                         \
  X(PL, pl, BB_KIND_PASSIVE, bb_mono, BB_KNEE, -1, -1, "passive knee flexor PL")               \
  X(TA, ta, BB_KIND_PASSIVE, bb_mono, BB_ANKLE, -1, -1, "passive ankle dorsiflexor TA")        \
  X(GAS, gas, BB_KIND_BIART, bb_biart, BB_KNEE, BB_ANKLE, -1,                                  \
    "biarticular GAS, knee (joint 1) to ankle (joint 2)")                                      \
  X(RF, rf, BB_KIND_BIART, bb_biart, BB_HIP, BB_KNEE, -1,                                      \
    "biarticular RF, hip (joint 1) to knee (joint 2)")                                         \
  X(BF, bf, BB_KIND_BIART, bb_biart, BB_HIP, BB_KNEE, -1,                                      \
    "biarticular BF, hip (joint 1) to knee (joint 2)")

/* The structures of one leg, in table order: BB_GLIL = 0, BB_VAS, ..., BB_BF; BB_NSTRUCT. */
#define BB_STRUCT_ENUM_(E, n, kind, type, j1, j2, motor, desc) BB_##E,
typedef enum bbtStructure { BB_STRUCTURES(BB_STRUCT_ENUM_) BB_NSTRUCT } bbtStructure;
#undef BB_STRUCT_ENUM_

#define BB_MASK(s) (1u << (s))
#define BB_MASK_ALL ((1u << BB_NSTRUCT) - 1u)

/* Canonical lower-case name of a structure ("glil", "vas", ...); NULL for a bad index. */
const char *bb_structure_name(int s);

/* Which joints a structure spans: writes the proximal joint to *j1 and the distal joint (or -1
 * for a monoarticular structure) to *j2. Returns BB_ERR_RANGE for a bad index. */
int bb_structure_joints(int s, int *j1, int *j2);

/* A structure's bbtKind, and the joint whose motor drives it (-1: passive); -1 for a bad
 * index. */
int bb_structure_kind(int s);
int bb_structure_motor(int s);

/* One phrase describing a structure ("knee u-SEA VAS (extensor)"); NULL for a bad index. */
const char *bb_structure_description(int s);

/* The structure a joint's motor drives (BB_GLIL, BB_VAS, BB_SOL); -1 for a bad joint. */
int bb_motor_structure(int joint);

/* A leg: which structures are attached, and each structure's parameters, one member per row of
 * BB_STRUCTURES named like it (glil, vas, sol, pl, ta, gas, rf, bf). PL and TA must have
 * r_m = 0; a u-SEA's pulley is r_m. */
#define BB_STRUCT_MEMBER_(E, n, kind, type, j1, j2, motor, desc) type n;
typedef struct bb_leg {
  unsigned enabled; /* bit mask of BB_MASK(structure); disabled structures contribute nothing */
  BB_STRUCTURES(BB_STRUCT_MEMBER_)
} bb_leg;
#undef BB_STRUCT_MEMBER_

/* Structure s of a leg as the type its kind uses; NULL when s has another kind or is out of
 * range. The pointer is into *leg. */
bb_bsea *bb_leg_bsea(bb_leg *leg, int s);
bb_mono *bb_leg_mono(bb_leg *leg, int s);
bb_biart *bb_leg_biart(bb_leg *leg, int s);

typedef struct bb_leg_out {
  double tau_joint[BB_NJOINT]; /* total output torque on each joint, (24)-(26) [N m] */
  double tau_motor[BB_NJOINT]; /* elastic torque on each motor (b-SEA: tau_J; u-SEA: (10)) */
  /* Jacobians with respect to x = (q_hip, q_knee, q_ankle, theta_hip, theta_knee, theta_ankle):
   * dtau_joint[i][j] = d tau_joint[i] / d x[j], likewise for the motors [N m/rad]. */
  double dtau_joint[BB_NJOINT][2 * BB_NJOINT];
  double dtau_motor[BB_NJOINT][2 * BB_NJOINT];
  /* The paper's output stiffness (22)-(23): for each joint the sum of the partial derivatives
   * of its output torque, i.e. the row sums of dtau_joint [N m/rad]. */
  double stiffness_sum[BB_NJOINT];
  /* Each structure's own contribution: tau_struct[s][0] on its proximal joint, [s][1] on its
   * distal joint (0 for monoarticular structures), tau_struct_motor[s] on its motor (0 for
   * passive structures). All 0 for a disabled structure. */
  double tau_struct[BB_NSTRUCT][2];
  double tau_struct_motor[BB_NSTRUCT];
  double force_struct[BB_NSTRUCT]; /* tendon force magnitude [N] (b-SEA: 0) */
} bb_leg_out;

/* Validate every enabled structure (bb_*_setup) and that PL and TA have r_m = 0. The message
 * names the structure, for example "vas.k: must be finite and >= 0". */
int bb_leg_setup(bb_leg *leg, char *errbuf, size_t errlen);

/* Evaluate the leg at joint angles q, motor angles theta and their rates (qdot and thetadot
 * may be NULL for zero; they only enter the b-SEA damping, which the Jacobians omit). */
void bb_leg_eval(const bb_leg *leg, const double q[BB_NJOINT], const double theta[BB_NJOINT],
                 const double qdot[BB_NJOINT], const double thetadot[BB_NJOINT],
                 bb_leg_out *out);

/* Motor set-point: the motor angle theta[joint] at which the structures spanning `joint`
 * produce the output torque tau_target [N m] at joint angles q (tau_target = 0: the tendons'
 * equilibrium; -tau_gravity to hold a load). Only the joint's own motor enters (b-SEA at the
 * hip, u-SEA at knee and ankle), so the answer is in closed form:
 *   hip:   theta = q + (tau_target - tau_others) / k;
 *   u-SEA: the smallest theta >= 0 with k max(dl, 0) m = tau_target - tau_others, where m is
 *          the moment arm; for a zero torque that is the angle at which the tendon just
 *          becomes taut (dl = 0), the paper's "equilibrium length of the tendon".
 * Returns BB_ERR_NOSOLUTION when the motor cannot produce the torque (a tendon only pulls, in
 * the direction of its moment arm; or it is stretched beyond it already at theta = 0; or the
 * angle would lie beyond BB_MAX_ANGLE, the range in which evaluations are finite), and
 * BB_ERR_INVALID when the joint has no motor-driven structure enabled. */
int bb_leg_setpoint(const bb_leg *leg, int joint, const double q[BB_NJOINT], double tau_target,
                    double *theta, char *errbuf, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif /* BIOBIPED_LEG_H */
