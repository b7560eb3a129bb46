/*
 * biobiped/tendon.h - the four actuator models of BioBiped's tendon-driven legs.
 *
 * Part of the public API; include <biobiped/biobiped.h> rather than this file.
 *
 * Conventions (docs/conventions.md):
 *   - SI units everywhere: m, rad, N, N m, N/m, N m/rad.
 *   - Planar model in the x-y plane, z out of the page, angles counter-clockwise positive.
 *   - A joint angle q is the rotation of the distal segment relative to the proximal one;
 *     at q = 0 the distal joint frame coincides with the proximal one.
 *   - A joint torque is the generalized force on the joint coordinate, tau = -dV/dq for the
 *     spring potential V; positive torque accelerates q in the positive direction.
 *   - Tendon springs only pull: V = k dl^2 / 2 for elongation dl > 0 and 0 when slack. When a
 *     tendon is slack its force, torques and all their derivatives are exactly zero.
 *
 * Every structure is a plain struct that the caller fills and then passes once to its
 * bb_*_setup() function, which validates the parameters and fills the derived fields. The
 * evaluation functions assume a structure that passed set-up and do no checking.
 */
#ifndef BIOBIPED_TENDON_H
#define BIOBIPED_TENDON_H

#include <stddef.h>

#include "result.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------------------ */
/* Structures                                                                                 */
/* ------------------------------------------------------------------------------------------ */

/* (1) Monoarticular bidirectional SEA (hip, IL-GL), eq. (3):
 *     tau_J = k (theta - q) + d (thetadot - qdot);  tau_M = tau_J (reflected variables). */
typedef struct bb_bsea {
  double k; /* torsional stiffness [N m/rad], >= 0 */
  double d; /* torsional damping [N m s/rad], >= 0 */
} bb_bsea;

/* (2), (3) Monoarticular tendon across one joint: a unidirectional SEA (VAS, SOL) when its
 * pulley radius r_m > 0, or a passive tendon (PL, TA) when r_m = 0.
 *
 * fixed  P: fixed point on the proximal segment, in the joint frame fixed to that segment.
 * attach a: attachment point on the distal segment, in the joint frame fixed to that segment.
 * With A(q) = R(q) a and l(q) = P - A(q) (from the attachment towards the fixed point, the
 * direction of the pull on the distal segment), the tendon length is L(q) = |l(q)| and the
 * elongation dl(q, theta) = L(q) - L(q0) + |theta| r_m, eq. (4) and (11). */
typedef struct bb_mono {
  double k;         /* spring stiffness [N/m], >= 0 */
  double r_m;       /* radius of the motor pulley [m], >= 0; 0 for a passive tendon */
  double fixed[2];  /* P [m], proximal joint frame */
  double attach[2]; /* a [m], distal joint frame */
  double q0;        /* rest angle [rad]: the spring is at rest at q = q0, theta = 0 */
  /* Derived by bb_mono_setup; do not set. */
  double length0; /* L(q0) [m] */
} bb_mono;

/* (4) Biarticular passive tendon (GAS, RF, BF) across joint 1 (proximal) and joint 2 (distal).
 *
 * fixed  P:  fixed point on the proximal segment of joint 1, joint-1 frame.
 * offset r12: position of joint 2 in the middle segment's frame (origin on joint 1).
 * attach a:  attachment point on the distal segment, joint-2 frame.
 * A(q1, q2) = R(q1) r12 + R(q1 + q2) a, l = P - A, L = |l|, dl = L(q1, q2) - L(q10, q20). */
typedef struct bb_biart {
  double k;         /* spring stiffness [N/m], >= 0 */
  double fixed[2];  /* P [m] */
  double offset[2]; /* r12 [m] */
  double attach[2]; /* a [m] */
  double q0[2];     /* rest angles (q10, q20) [rad] */
  /* Derived by bb_biart_setup; do not set. */
  double length0; /* L(q10, q20) [m] */
} bb_biart;

/* The ranges set-up accepts (docs/parameters.md, "Valid ranges"). They are wide enough for any
 * physical leg and narrow enough that evaluation cannot overflow or divide by zero: */
#define BB_MIN_LENGTH 1e-7     /* shortest tendon length at any configuration [m] */
#define BB_MAX_LENGTH 10.0     /* largest |fixed|, |attach|, |offset| [m] */
#define BB_MAX_STIFFNESS 1e9   /* largest k [N/m] (b-SEA: [N m/rad]) */
#define BB_MAX_DAMPING 1e6     /* largest b-SEA damping d [N m s/rad] */
#define BB_MAX_PULLEY 1.0      /* largest pulley radius r_m [m] */
#define BB_MAX_REST_ANGLE 6.283185307179586 /* largest |q0| [rad]: one turn either way */
/* The inputs for which a structure that passed set-up gives finite outputs. Tendons take any
 * finite joint angle (q, q1, q2 enter only through their sine and cosine); motor angles theta
 * and the b-SEA's q need |angle| <= BB_MAX_ANGLE, its rates |rate| <= BB_MAX_RATE. Beyond these
 * the arithmetic is the same, but a product may overflow to infinity. */
#define BB_MAX_ANGLE 1e5 /* [rad] */
#define BB_MAX_RATE 1e5  /* [rad/s] */

/* Validate a structure and fill its derived fields. Rules: every parameter finite; k in
 * [0, BB_MAX_STIFFNESS]; the b-SEA's d in [0, BB_MAX_DAMPING]; r_m in [0, BB_MAX_PULLEY];
 * |fixed|, |attach| and |offset| at most BB_MAX_LENGTH; every rest angle in
 * [-BB_MAX_REST_ANGLE, BB_MAX_REST_ANGLE]; and the tendon at least BB_MIN_LENGTH long at every
 * joint configuration, so no evaluation can divide by zero. A monoarticular tendon's shortest
 * length is ||fixed| - |attach||; a biarticular one's is the distance between the circles that
 * P and A run on, seen from the middle segment: |offset| - |fixed| - |attach| when that is
 * positive, else ||fixed| - |attach|| - |offset|. Codes: BB_ERR_NONFINITE, BB_ERR_NEGATIVE (a
 * stiffness, damping or radius below 0), BB_ERR_RANGE (a parameter above its range),
 * BB_ERR_GEOMETRY (a tendon shorter than BB_MIN_LENGTH). On failure returns the negative code
 * and, if errbuf is not NULL, writes a NUL-terminated message of at most errlen bytes naming
 * the parameter and the rule. The structure is left unchanged on failure. */
int bb_bsea_setup(bb_bsea *s, char *errbuf, size_t errlen);
int bb_mono_setup(bb_mono *s, char *errbuf, size_t errlen);
int bb_biart_setup(bb_biart *s, char *errbuf, size_t errlen);

/* ------------------------------------------------------------------------------------------ */
/* Evaluation at one configuration                                                            */
/* ------------------------------------------------------------------------------------------ */

/* Results for a b-SEA. */
typedef struct bb_bsea_out {
  double tau_joint;         /* [N m] */
  double tau_motor;         /* [N m], equal to tau_joint */
  double dtau_joint_dq;     /* -k [N m/rad] */
  double dtau_joint_dtheta; /* +k [N m/rad] */
} bb_bsea_out;

/* Results for a monoarticular tendon. Geometric outputs (length, lever, moment_arm) do not
 * depend on slack; force, torques and derivatives are exactly 0 when dl <= 0. */
typedef struct bb_mono_out {
  double length;            /* L(q) [m] */
  double elongation;        /* dl(q, theta) [m]; negative when slack */
  double force;             /* tendon force magnitude |F| = k max(dl, 0) [N] */
  double lever[2];          /* lever-arm vector (8) p_lever = a - ((a.l)/L^2) l, distal frame [m] */
  double lever_length;      /* |p_lever| [m] */
  double moment_arm;        /* signed moment arm m = -dL/dq [m] */
  double tau_joint;         /* joint torque (6)-(7), = -k dl dL/dq [N m] */
  double tau_motor;         /* motor torque (10), = -r_m |F| [N m] */
  double dtau_joint_dq;     /* [N m/rad] */
  double dtau_joint_dtheta; /* [N m/rad]; 0 at theta = 0 (mean of the one-sided values) */
  double dtau_motor_dq;     /* [N m/rad] */
  double dtau_motor_dtheta; /* [N m/rad]; 0 at theta = 0 */
} bb_mono_out;

/* Results for a biarticular tendon; index 0 is joint 1 (proximal), 1 is joint 2 (distal). */
typedef struct bb_biart_out {
  double length;          /* L(q1, q2) [m] */
  double elongation;      /* dl [m] */
  double force;           /* |F| [N] */
  double lever[2][2];     /* lever-arm vectors of joint 1 (joint-1 frame) and joint 2
                             (joint-2 frame, fixed to the distal segment) [m] */
  double lever_length[2]; /* their lengths [m] */
  double moment_arm[2];   /* -dL/dq1, -dL/dq2 [m] */
  double tau_joint[2];    /* -k dl dL/dq_i [N m] */
  double stiffness[2][2]; /* d tau_i / d q_j, symmetric [N m/rad] */
} bb_biart_out;

/* b-SEA torque at joint angle q, motor angle theta and their rates [rad, rad/s]. */
void bb_bsea_eval(const bb_bsea *s, double q, double theta, double qdot, double thetadot,
                  bb_bsea_out *out);

/* Monoarticular tendon at joint angle q and motor angle theta [rad] (theta is ignored when
 * r_m = 0). */
void bb_mono_eval(const bb_mono *s, double q, double theta, bb_mono_out *out);

/* Biarticular tendon at joint angles q1, q2 [rad]. */
void bb_biart_eval(const bb_biart *s, double q1, double q2, bb_biart_out *out);

/* ------------------------------------------------------------------------------------------ */
/* Evaluation over many configurations                                                        */
/* ------------------------------------------------------------------------------------------ */

/* Output arrays of the vectorised kernels. Each pointer is either NULL (that output is not
 * computed) or points to caller-owned storage; see each kernel for the layout. Vector-valued
 * outputs are split by component. */
/* The output arrays, declared once: X(member, comment) in struct order. The extension's
 * evaluate() outputs are built on these lists (csrc/pyext/py_struct.c). */
#define BB_MONO_ARRAYS(X)                                                                      \
  X(length, "L(q) [m]")                                                                        \
  X(elongation, "dl [m]")                                                                      \
  X(force, "|F| [N]")                                                                          \
  X(lever_x, "lever-arm vector p_lever, x component, distal frame [m]")                        \
  X(lever_y, "lever-arm vector p_lever, y component [m]")                                      \
  X(lever_length, "|p_lever| [m]")                                                             \
  X(moment_arm, "-dL/dq [m]")                                                                  \
  X(tau_joint, "[N m]")                                                                        \
  X(tau_motor, "[N m]")                                                                        \
  X(dtau_joint_dq, "[N m/rad]")                                                                \
  X(dtau_joint_dtheta, "[N m/rad]")                                                            \
  X(dtau_motor_dq, "[N m/rad]")                                                                \
  X(dtau_motor_dtheta, "[N m/rad]")

#define BB_BIART_ARRAYS(X)                                                                     \
  X(length, "L(q1, q2) [m]")                                                                   \
  X(elongation, "dl [m]")                                                                      \
  X(force, "|F| [N]")                                                                          \
  X(lever_length1, "lever length of joint 1 [m]")                                              \
  X(lever_length2, "lever length of joint 2 [m]")                                              \
  X(moment_arm1, "-dL/dq1 [m]")                                                                \
  X(moment_arm2, "-dL/dq2 [m]")                                                                \
  X(tau_joint1, "[N m]")                                                                       \
  X(tau_joint2, "[N m]")                                                                       \
  X(stiffness11, "d tau_1 / d q_1 [N m/rad]")                                                  \
  X(stiffness12, "d tau_1 / d q_2 = d tau_2 / d q_1 [N m/rad]")                                \
  X(stiffness22, "d tau_2 / d q_2 [N m/rad]")

#define BB_BSEA_ARRAYS(X)                                                                      \
  X(tau_joint, "[N m]")                                                                        \
  X(tau_motor, "[N m]")                                                                        \
  X(dtau_joint_dq, "[N m/rad]")                                                                \
  X(dtau_joint_dtheta, "[N m/rad]")

#define BB_ARRAY_MEMBER_(name, comment) double *name;
typedef struct bb_mono_arrays {
  BB_MONO_ARRAYS(BB_ARRAY_MEMBER_)
} bb_mono_arrays;

typedef struct bb_biart_arrays {
  BB_BIART_ARRAYS(BB_ARRAY_MEMBER_) /* stiffness21 == stiffness12 */
} bb_biart_arrays;

typedef struct bb_bsea_arrays {
  BB_BSEA_ARRAYS(BB_ARRAY_MEMBER_)
} bb_bsea_arrays;
#undef BB_ARRAY_MEMBER_

/* Scattered configurations: point i reads q[i * q_stride] and theta[i * theta_stride] (strides
 * in elements; 0 repeats one value) and writes element i of every non-NULL output array, which
 * must hold n doubles. */
void bb_mono_eval_n(const bb_mono *s, size_t n, const double *q, ptrdiff_t q_stride,
                    const double *theta, ptrdiff_t theta_stride, const bb_mono_arrays *out);
void bb_biart_eval_n(const bb_biart *s, size_t n, const double *q1, ptrdiff_t q1_stride,
                     const double *q2, ptrdiff_t q2_stride, const bb_biart_arrays *out);
void bb_bsea_eval_n(const bb_bsea *s, size_t n, const double *q, ptrdiff_t q_stride,
                    const double *theta, ptrdiff_t theta_stride, const double *qdot,
                    ptrdiff_t qdot_stride, const double *thetadot, ptrdiff_t thetadot_stride,
                    const bb_bsea_arrays *out);

/* Grids: the outer product of na values of the first argument (q, or q1) and nb values of the
 * second (theta, or q2). Output element (i, j) is written at out[i * row_stride + j * col_stride]
 * (strides in elements, for example nb and 1 for a C-ordered na x nb array, or 1 and na for
 * the transposed layout). What depends on one axis only (trigonometry, tendon geometry) is
 * computed once per value of that axis. No allocation; work buffers live on the stack. */
void bb_mono_eval_grid(const bb_mono *s, size_t nq, const double *q, ptrdiff_t q_stride,
                       size_t ntheta, const double *theta, ptrdiff_t theta_stride,
                       ptrdiff_t row_stride, ptrdiff_t col_stride, const bb_mono_arrays *out);
void bb_biart_eval_grid(const bb_biart *s, size_t n1, const double *q1, ptrdiff_t q1_stride,
                        size_t n2, const double *q2, ptrdiff_t q2_stride, ptrdiff_t row_stride,
                        ptrdiff_t col_stride, const bb_biart_arrays *out);

#ifdef __cplusplus
}
#endif
#endif /* BIOBIPED_TENDON_H */
