/*
 * Internal declarations of the simulator (csrc/sim/); not installed.
 *
 * The simulator is split by area, MuJoCo-style; every file includes this header:
 *   bb_sim_model.c      field table, validation (bb_sim_setup), state names
 *   bb_sim_defaults.c   BioBiped1's defaults (bb_sim_default)
 *   bb_sim_tree.c       the planar rigid-body tree: kinematics, bias forces, mass matrix, LTDL
 *   bb_sim_contact.c    compliant ground contact at heel and toe
 *   bb_sim_actuator.c   joints (friction, limits) and motors (eq. (1), (2), gear, elastic load)
 *   bb_sim_control.c    control modes: references, control laws, saturation, trajectories
 *   bb_sim_forward.c    the whole model at one instant (bbs_evaluate) and its energy
 *   bb_sim_integrate.c  integrators (ROS34PW2, DP5, RK4), error norm, step-size control
 *   bb_sim_metrics.c    the paper's metrics and the consumed-energy quadrature
 *   bb_sim_output.c     the output channels, declared once (BBS_CHANNELS)
 *   bb_sim_step.c       bb_sim_data, reset, step, run
 *
 * State vector of a set-up model (nq = 6 + the trunk's coordinates: 6 with the trunk fixed, 7
 * on the guide, 8 on the boom, 9 planar):
 *   [0, nq)            link positions: the trunk's (the hip height z on the guide; z, x on the
 *                      boom; z, x, pitch planar: BBS_TRUNK_Z, _X, _PITCH), then leg l joint j
 *   [nq, 2 nq)         link velocities, same order
 *   [2 nq, +6)         motor angles theta, leg l joint j at 3 l + j
 *   [2 nq + 6, +6)     motor speeds
 *   [2 nq + 12, +4)    tangential contact deflections, leg l contact c (0 heel, 1 toe) at 2 l + c
 *
 * The consumed energies, eq. (27), are not states: integrating max(P, 0) as part of the ODE
 * goes wrong with the Rosenbrock-W method, whose stage values of the stiff rotor speeds are
 * far from the solution at large h (low stage order), so P at the stages is too. They are
 * integrated along each accepted step instead, by Gauss-Legendre quadrature of the power on
 * the step's interpolant (bb_sim_metrics.c).
 */
#ifndef BIOBIPED_SIM_INTERNAL_H
#define BIOBIPED_SIM_INTERNAL_H

#include <math.h>
#include <string.h>

#include "biobiped/biobiped.h"

enum { BBS_NCONTACT = 4, BBS_NBODY = 7, BBS_MAXTRUNK = 3, BBS_MAXQ = 6 + BBS_MAXTRUNK };
#define BBS_MAXS BB_SIM_MAXSTATE

/* The trunk's coordinates, where the trunk mode has them: the hip height (guide, boom, planar),
 * the hip's forward position (boom, planar) and the pitch (planar). */
enum { BBS_TRUNK_Z = 0, BBS_TRUNK_X = 1, BBS_TRUNK_PITCH = 2 };

/* The number of the trunk's coordinates, 0 to 3 (the first nq - 6 link positions). */
static inline int bbs_ntrunk(const bb_sim_model *m) { return m->nq - 6; }

static inline int bbs_q(const bb_sim_model *m, int l, int j) { return (m->nq - 6) + 3 * l + j; }
static inline int bbs_qd(const bb_sim_model *m, int l, int j) { return m->nq + bbs_q(m, l, j); }
static inline int bbs_th(const bb_sim_model *m, int l, int j) { return 2 * m->nq + 3 * l + j; }
static inline int bbs_thd(const bb_sim_model *m, int l, int j) {
  return 2 * m->nq + 6 + 3 * l + j;
}
static inline int bbs_slip(const bb_sim_model *m, int l, int c) {
  return 2 * m->nq + 12 + 2 * l + c;
}

/* The state indices of the angle and the speed the control of motor (l, j) reads, and its
 * back-EMF sees: the rotor's (sea and none motors) or the joint's (a direct motor's rotor turns
 * with its joint; its own rotor states are constants). */
static inline int bbs_motor_angle(const bb_sim_model *m, int l, int j) {
  return m->motor_kind[l][j] == BB_MOTOR_DIRECT ? bbs_q(m, l, j) : bbs_th(m, l, j);
}
static inline int bbs_motor_speed(const bb_sim_model *m, int l, int j) {
  return m->motor_kind[l][j] == BB_MOTOR_DIRECT ? bbs_qd(m, l, j) : bbs_thd(m, l, j);
}

/* ---- small helpers ------------------------------------------------------------------------ */

/* Out of line: the paths of the variants of a model (a free trunk, motors that are not all
 * sea), so that BioBiped1's own path keeps the code, the results bit for bit and the
 * instruction count it had before they existed. */
#if defined(__GNUC__)
#define BBS_NOINLINE __attribute__((noinline))
#else
#define BBS_NOINLINE
#endif

/* Whether n doubles at a and b are equal bit for bit (the mirrored legs' test). */
static inline int bbs_same(const double *a, const double *b, size_t n) {
  return memcmp(a, b, n * sizeof(double)) == 0;
}

/* The supply limit: u clipped to [-limit, limit]; *at_limit is 1 where |u| >= limit (at the
 * limit or beyond it), the one definition of a saturated motor (the integrator's Jacobian, the
 * metrics' time at the limit and the energy all use it). */
static inline double bbs_saturate(double u, double limit, int *at_limit) {
  if (u >= limit) {
    *at_limit = 1;
    return limit;
  }
  if (u <= -limit) {
    *at_limit = 1;
    return -limit;
  }
  *at_limit = 0;
  return u;
}

/* The raised cosine of the built-in motion between the values a (at phase angle 0) and b (at
 * phase angle pi), given the cosine c and sine s of the phase angle and its rate w [rad/s]:
 * writes a + (b - a) (1 - c) / 2 and its time derivative (b - a) w s / 2. */
static inline void bbs_raised_cosine(double a, double b, double c, double s, double w,
                                     double *value, double *rate) {
  const double d = b - a;
  *value = a + 0.5 * d * (1.0 - c);
  *rate = 0.5 * d * w * s;
}

/* The phase angle of the built-in motion with its bent posture at phase `skew` of the cycle
 * (two half cosines: phi runs from 0 to pi over [0, skew) and on to 2 pi over [skew, 1)),
 * at phase p [cycles] of a cycle of `period` seconds: cos phi, sin phi and phi's rate [rad/s],
 * for bbs_raised_cosine. The speed is continuous, its slope jumps where the halves meet. */
static inline void bbs_skewed_phase(double skew, double period, double p, double *c, double *s,
                                    double *w) {
  const double pi = 3.14159265358979323846;
  double phi;
  p -= floor(p);
  if (p < skew) {
    phi = pi * p / skew;
    *w = pi / (skew * period);
  } else {
    phi = pi + pi * (p - skew) / (1.0 - skew);
    *w = pi / ((1.0 - skew) * period);
  }
  *c = cos(phi);
  *s = sin(phi);
}

/* Eq. (4)'s |theta| for a u-SEA motor angle, with the reversal of the tendon's winding at
 * theta = 0 spread over |theta| < band by the even C2 polynomial
 * w = 3 b / 8 + 3 theta^2 / (4 b) - theta^4 / (8 b^3), which meets |theta| with its first two
 * derivatives at |theta| = b (a pulley whose tendon leaves it through a short arc, instead of a
 * kink: the motor torque -r_M |F| sgn(theta) of eq. (10) would otherwise jump at theta = 0 and
 * a motor pushed against it from both sides would chatter). band = 0 gives |theta| exactly.
 * Returns w and its derivatives dw/dtheta and d2w/dtheta2 in d1, d2. */
static inline double bbs_winding(double theta, double band, double *d1, double *d2) {
  if (!(fabs(theta) < band)) {
    *d1 = theta >= 0.0 ? 1.0 : -1.0;
    *d2 = 0.0;
    return fabs(theta);
  }
  {
    const double r = theta / band, r2 = r * r;
    *d1 = 0.5 * r * (3.0 - r2);
    *d2 = 1.5 * (1.0 - r2) / band;
    return band * (0.375 + r2 * (0.75 - 0.125 * r2));
  }
}

/* ---- control inputs ----------------------------------------------------------------------- */

/* The control inputs a model is evaluated with: the caller's (bb_sim_ctrl) and, for motors in
 * BB_CTRL_INTERPOLATED, the cubic Hermite segment the reference follows from (a, adot) at ta
 * to the written point (b, bdot) = (ctrl.theta, ctrl.thetadot) at tb (after tb it goes on at
 * bdot). NULL stands for the built-in control of every motor. */
typedef struct bbs_inputs {
  bb_sim_ctrl ctrl;
  double a[BB_NLEG][BB_NJOINT], adot[BB_NLEG][BB_NJOINT];
  double ta, tb;
  int legs_alike; /* 1: both legs' inputs are equal bit for bit (bbs_inputs_update) */
} bbs_inputs;

/* ---- the whole model at one instant (bb_sim_forward.c) ----------------------------------- */

/* Everything the dynamics computes at one (t, x), for the derivative, the outputs and the
 * metrics. */
typedef struct bbs_eval {
  double qdd[BBS_MAXQ];                     /* link accelerations */
  double thdd[BB_NLEG][BB_NJOINT];          /* rotor accelerations */
  double slipd[BBS_NCONTACT];               /* tangential deflection rates */
  double power[BB_NLEG][BB_NJOINT];         /* electrical power u i [W] */
  double u[BB_NLEG][BB_NJOINT];             /* voltage after saturation [V] */
  double u_command[BB_NLEG][BB_NJOINT];     /* the control's demand, before saturation [V] */
  double current[BB_NLEG][BB_NJOINT];       /* [A] */
  double tau_m[BB_NLEG][BB_NJOINT];         /* motor torque k_t i [N m] */
  double theta_des[BB_NLEG][BB_NJOINT];     /* reference motor angles (NAN: none) */
  double thetadot_des[BB_NLEG][BB_NJOINT];  /* reference motor speeds (NAN: none) */
  int saturated[BB_NLEG][BB_NJOINT];        /* |u| at the limit */
  double law_kp[BB_NLEG][BB_NJOINT];        /* the control law's -du/dtheta [V/rad] */
  double law_kd[BB_NLEG][BB_NJOINT];        /* and -du/dthetadot [V s/rad] (0: voltage input) */
  bb_leg_out leg[BB_NLEG];                  /* every structure's torques and Jacobians (its
                                               tau_joint: the structures' joint torques) */
  double contact_pos[BBS_NCONTACT][2];      /* world positions of heel and toe [m] */
  double contact_force[BBS_NCONTACT][2];    /* ground force on the foot [N], world frame */
  double hip_height;                        /* [m] */
  /* For the Rosenbrock-W step: the diagonal stiff part of the rotor dynamics,
   * d thetadd / d theta = -a and d thetadd / d thetadot = -b, and of the joints: the joint
   * stiffness of the structures K = -d tau / d q and damping D = -d tau / d qdot (diagonal). */
  double rotor_a[BB_NLEG][BB_NJOINT], rotor_b[BB_NLEG][BB_NJOINT];
  double link_damping[BBS_MAXQ], link_stiffness[BBS_MAXQ];
  double mass_diag[BBS_MAXQ];               /* the link mass matrix's diagonal M_ii(q) */
} bbs_eval;

/* 1 when leg 1 may be copied from leg 0 at (x, in): the model allows it (mirror_legs, and the
 * legs are identical), leg 1's state equals leg 0's bit for bit, and so do their inputs
 * (in->legs_alike; NULL, the built-in control, is alike). Both legs then move alike
 * for ever (nothing in the dynamics tells them apart), so the copy is exact. */
int bbs_mirrored(const bb_sim_model *m, const bbs_inputs *in, const double *x);

/* Evaluate the model at (t, x) with the control inputs in (NULL: the built-in control of every
 * motor): fills e and, if dxdt is not NULL, the state derivative. Returns BB_OK or
 * BB_ERR_DIVERGED (a singular mass matrix). With dxdt NULL (an output sample: all
 * bbs_output_row reads) it stops before the link dynamics: e->qdd and e->mass_diag are left
 * unset, and the return is BB_OK. */
int bbs_evaluate(const bb_sim_model *m, const bbs_inputs *in, double t, const double *x,
                 bbs_eval *e, double *dxdt);

/* The state derivative alone at (t, x) into dxdt (bit for bit bbs_evaluate's), for the
 * integrators' inner stages: work is scratch space, left with only what the derivative needed
 * (not leg 1's share of a mirrored evaluation, not the W-matrix's stiff parts). Returns as
 * bbs_evaluate. */
int bbs_derivative(const bb_sim_model *m, const bbs_inputs *in, double t, const double *x,
                   bbs_eval *work, double *dxdt);

/* What the metrics need at a sample, without the dynamics: kinematics, normal contact forces
 * and the control's voltages. */
typedef struct bbs_obs {
  double hip_height;
  double fn[BBS_NCONTACT];      /* normal force of each contact point [N] */
  double height[BBS_NCONTACT];  /* height of each contact point [m] */
  double u[BB_NLEG][BB_NJOINT]; /* voltage after saturation [V] */
  double u_command[BB_NLEG][BB_NJOINT]; /* the control's demand, before saturation [V] */
  int saturated[BB_NLEG][BB_NJOINT];
} bbs_obs;

void bbs_observe(const bb_sim_model *m, const bbs_inputs *in, double t, const double *x,
                 bbs_obs *o);

/* The electrical power u i [W] of every motor at time t, with the voltage saturated: all the
 * consumed energy's quadrature needs (the hot loop of a run). It depends on the motors'
 * states alone: mot is the state's motor block, the six motor angles and then the six motor
 * speeds (x + bbs_th(m, 0, 0)), where a direct motor's entries hold its joint's angle and
 * speed instead (bbs_motor_angle); a none motor's power is exactly 0. */
void bbs_power(const bb_sim_model *m, const bbs_inputs *in, double t, const double *mot,
               double power[BB_NLEG][BB_NJOINT]);

/* ---- the planar rigid-body tree (bb_sim_tree.c) ------------------------------------------ */

/* A planar coordinate transform: the child frame sits at (0, y) in the parent frame, rotated
 * by the angle whose cosine and sine are c, s (spatial_v2's plnr with x = 0: every joint of the
 * tree lies on its parent's y axis, the hip at the trunk's origin, the knee and the ankle a
 * segment's length below the joint above). */
typedef struct bbs_plnr {
  double c, s, y;
} bbs_plnr;

/* Body inertia in its own frame: mass, first moment h = m c, inertia about the origin. */
typedef struct bbs_inertia {
  double m, hx, hy, io;
} bbs_inertia;

/* The tree of a model at one configuration: bodies 0 (trunk), 1 + 3 l + s (leg l, segment s).
 * The trunk's coordinates are a chain of joints in front of it: prismatic along the world's y
 * (z), prismatic along x (x), then revolute (pitch), with massless bodies between them; X[0]
 * is the last one's transform (the pitch's rotation, planar; else the height on the guide and
 * the boom, as when fixed). */
typedef struct bbs_tree {
  int trunk_dof;                           /* the trunk's last degree of freedom, the legs'
                                              parent: -1 fixed, BBS_TRUNK_Z on the guide,
                                              BBS_TRUNK_X on the boom, BBS_TRUNK_PITCH planar
                                              (so the trunk has trunk_dof + 1 of them) */
  bbs_plnr X[BBS_NBODY];                   /* parent -> body */
  bbs_inertia I[BBS_NBODY];
  double cphi[BBS_NBODY], sphi[BBS_NBODY]; /* cosine and sine of the world orientation */
  double o[BBS_NBODY][2];                  /* world origin */
  double v[BBS_NBODY][3];                  /* velocity, body coordinates */
  int nleg;                                /* 1: mirrored, leg 1's bodies left unset */
} bbs_tree;

/* Kinematics: transforms, world poses and velocities of every body. nleg = 1 (mirrored legs,
 * bbs_mirrored): leg 0's only, leg 1's bodies are left unset (every reader of such a tree reads
 * leg 0's), and bbs_tree_dynamics gives leg 1 leg 0's bias forces and mass-matrix diagonal (bit
 * for bit what both legs computed would give). */
void bbs_tree_kinematics(const bb_sim_model *m, const double *x, int nleg, bbs_tree *t);

/* World position and velocity (vel may be NULL) of point p (body coordinates) of a body at
 * world orientation (c, s) and origin o with velocity v (body coordinates). */
static inline void bbs_frame_point(double c, double s, const double o[2], const double v[3],
                                   const double p[2], double pos[2], double vel[2]) {
  const double vx = v[1] - v[0] * p[1], vy = v[2] + v[0] * p[0];
  pos[0] = o[0] + c * p[0] - s * p[1];
  pos[1] = o[1] + s * p[0] + c * p[1];
  if (vel) {
    vel[0] = c * vx - s * vy;
    vel[1] = s * vx + c * vy;
  }
}

/* The same for point p of body b of a tree. */
static inline void bbs_point_state(const bbs_tree *t, int b, const double p[2], double pos[2],
                                   double vel[2]) {
  bbs_frame_point(t->cphi[b], t->sphi[b], t->o[b], t->v[b], p, pos, vel);
}

/* The foot of one leg: its world orientation, origin and velocity (body coordinates), and the
 * leg's cos q and sin q, bit for bit bbs_tree_kinematics' (without the other bodies, the
 * transforms and the inertias: the energy budget's contact terms). */
typedef struct bbs_foot {
  double c, s, o[2], v[3];
  double cq[BB_NJOINT], sq[BB_NJOINT];
} bbs_foot;
void bbs_foot_kinematics(const bb_sim_model *m, const double *x, int l, bbs_foot *f);


/* Contact point positions (world) of a state, without dynamics (cheap). */
void bbs_contact_points(const bb_sim_model *m, const double *x, double pos[BBS_NCONTACT][2]);

/* Bias forces (gravity, velocity products, the external forces fext on the bodies in body
 * coordinates) by Newton-Euler with zero joint accelerations, and the mass matrix by the
 * composite-rigid-body algorithm; both indexed by degree of freedom. Of a mirrored tree
 * (nleg = 1) the mass matrix holds leg 0's block, the trunk's diagonal and its coupling to leg 0,
 * and leg 1's diagonal only: what bbs_link_accelerations reads. */
void bbs_tree_dynamics(const bb_sim_model *m, const double *x, const bbs_tree *t,
                       double fext[BBS_NBODY][3], double *bias, double mass[BBS_MAXQ][BBS_MAXQ]);

/* The link accelerations qdd = M^-1 (tau - bias) with the tree's LTDL factorisation; also
 * writes the mass matrix's diagonal. Returns BB_OK or BB_ERR_DIVERGED (M not positive
 * definite). */
int bbs_link_accelerations(const bb_sim_model *m, const double *x, const bbs_tree *t,
                           double fext[BBS_NBODY][3], const double *tau, double *mass_diag,
                           double *qdd);

/* Factorise a tree-structured mass matrix H = L^T D L in place (lambda: parent of each degree
 * of freedom, numbered after it; -1 for roots); returns 0, or -1 if H is not positive
 * definite. Then solve H x = b in place. */
int bbs_ltdl_factor(double h[BBS_MAXQ][BBS_MAXQ], int n, const int *lambda);
void bbs_ltdl_solve(double l[BBS_MAXQ][BBS_MAXQ], int n, const int *lambda, double *x);

/* ---- ground contact (bb_sim_contact.c) ---------------------------------------------------- */

/* z^n of the Hunt-Crossley normal force k z^n (1 + 1.5 alpha zdot) for a penetration z > 0
 * (n = ground_exponent; the default 1.5 without pow). */
static inline double bbs_ground_zn(const bb_sim_model *m, double z) {
  return m->ground_exponent == 1.5 ? z * sqrt(z) : pow(z, m->ground_exponent);
}

/* The energy of the normal ground spring at a contact point at height y [J]:
 * k (-y)^(n+1) / (n+1) below a ground, else 0. */
static inline double bbs_ground_elastic(const bb_sim_model *m, double y) {
  if (!(m->ground_enabled && y < 0.0)) return 0.0;
  return m->ground_stiffness * pow(-y, m->ground_exponent + 1.0) / (m->ground_exponent + 1.0);
}

/* Force f of the ground on a contact point at pos with velocity vel (world frame) and the rate
 * sdot of its tangential deflection s. */
void bbs_contact_force(const bb_sim_model *m, const double pos[2], const double vel[2],
                       double s, double f[2], double *sdot);

/* Every contact point of state x: positions, forces and deflection rates into e, and the
 * forces as spatial forces on the feet (body coordinates) added to fext. nleg = 1 (mirrored
 * legs, bbs_mirrored): leg 0's are computed and copied to leg 1. */
void bbs_contacts(const bb_sim_model *m, const bbs_tree *t, const double *x, int nleg,
                  bbs_eval *e, double fext[BBS_NBODY][3]);

/* ---- control (bb_sim_control.c) ----------------------------------------------------------- */

/* What the control of one motor asks of it at one instant. The integrator sees only this:
 * the demanded voltage and its partial derivatives with respect to the motor's own angle and
 * speed (the stiff part of its Jacobian). A new control law (a torque reading of the PD
 * gains, say) is a new case in bbs_control_leg, not a change to the integrator. */
typedef struct bbs_command {
  double u;            /* demanded voltage, before saturation [V] */
  double kp, kd;       /* -du/dtheta [V/rad] and -du/dthetadot [V s/rad] */
  double theta_ref;    /* the reference the law tracks [rad] (NAN: none) */
  double thetadot_ref; /* [rad/s] (NAN: none) */
} bbs_command;

/* The command of every motor of leg l at time t, motor angles theta and speeds thetadot, under
 * the control inputs in (NULL: built-in). */
void bbs_control_leg(const bb_sim_model *m, const bbs_inputs *in, int l, double t,
                     const double theta[BB_NJOINT], const double thetadot[BB_NJOINT],
                     bbs_command cmd[BB_NJOINT]);

/* The built-in desired motor angles and speeds of leg l at time t (the raised cosine between
 * the two postures' set-points). */
void bbs_builtin_reference(const bb_sim_model *m, int l, double t, double theta[BB_NJOINT],
                           double thetadot[BB_NJOINT]);

/* Check control inputs against the model: modes in range, finite inputs, a trajectory where a
 * motor follows one. Returns BB_OK or a code with a message naming the entry ("ctrl.mode[0][1]"). */
int bbs_control_check(const bb_sim_ctrl *c, char *errbuf, size_t errlen);

/* Whether any motor's input is written between steps (set-point, interpolated or voltage
 * modes): a step must then end exactly where the caller may write the next input. */
int bbs_control_held(const bbs_inputs *in);

/* The built-in control of every motor, zero inputs, no trajectory. */
void bbs_control_builtin(bb_sim_ctrl *c);

/* New inputs c from time t on, the next write expected at t_next > t: in's interpolated
 * segments start where their reference is at t (a motor that was not interpolated starts at
 * its own angle and speed in the state x) and reach c's points at t_next. Also sets
 * in->legs_alike: the same modes (none a trajectory table, whose columns may differ), points,
 * voltages and segment starts for both legs. */
void bbs_inputs_update(const bb_sim_model *m, bbs_inputs *in, const bb_sim_ctrl *c, double t,
                       double t_next, const double *x);

/* ---- joints and motors (bb_sim_actuator.c) ------------------------------------------------ */

/* The generalized forces on the joints of leg l (structures, friction, limits) into tau, and,
 * if jacobian is 1, the joints' stiffness and damping for the integrator into e. ql, qdl: the
 * leg's joint angles and speeds. */
void bbs_joints(const bb_sim_model *m, int l, const double ql[BB_NJOINT],
                const double qdl[BB_NJOINT], int jacobian, bbs_eval *e, double *tau);

/* The motors of leg l of an all-sea model (m->all_sea) under the commands cmd: saturated
 * voltage, current, torque, power (eq. (1)), the rotor acceleration (eq. (2) with the gear and
 * the elastic load of the structure, whose winding derivatives are w1 = dw/dtheta and
 * w2 = d2w/dtheta2) and, if jacobian is 1, its stiff part (rotor_a, rotor_b) into e.
 * thetadot: the leg's motor speeds. */
void bbs_motors(const bb_sim_model *m, int l, const double thetadot[BB_NJOINT],
                const double w1[BB_NJOINT], const double w2[BB_NJOINT],
                const bbs_command cmd[BB_NJOINT], int jacobian, bbs_eval *e);

/* The power p = Q thetadot of the structure's generalized force Q on motor j of leg l
 * (tau_motor: the elastic torque of the motor's own structure, bbu_leg_motor_torques; w1: the
 * winding's dw/dtheta), and the gear's factor on Q (eq. (2): the rotor feels factor Q), as
 * bbs_motors computes them: the gear delivers -p into the structure and loses p (1 - factor). */
double bbs_gear_power(const bb_sim_model *m, int l, int j, double tau_motor, double w1,
                      double thetadot, double *factor);

/* The same for any model, each motor by its motor_mode (thetadot: a direct motor's speed is
 * its joint's, bbs_motor_speed): a none motor is off (every output 0, its rotor's acceleration
 * and stiff part 0); a direct motor adds the gear's share of its torque to the joint's
 * generalized force tau[bbs_q(m, l, j)] and, if jacobian is 1, its stiffness and damping to
 * the joint's (link_stiffness, link_damping), its rotor at rest. */
void bbs_motors_by_mode(const bb_sim_model *m, int l, const double thetadot[BB_NJOINT],
                        const double w1[BB_NJOINT], const double w2[BB_NJOINT],
                        const bbs_command cmd[BB_NJOINT], int jacobian, bbs_eval *e,
                        double *tau);

/* ---- integration (bb_sim_integrate.c) ----------------------------------------------------- */

/* One step of size h of the model's integrator from (t, x), whose derivative f and evaluation
 * e are given: the end state x1, its derivative f1 and evaluation e1, and the embedded error
 * estimate err (0 for the fixed-step methods). Adds its right-hand sides to *nrhs. Returns
 * BB_OK or BB_ERR_DIVERGED (a singular mass matrix at a stage). When bbs_integrator_defers_end
 * is true, f1 and e1 are left to bbs_integrator_end, so that a step the error control rejects
 * costs no evaluation at its end. */
int bbs_integrator_step(const bb_sim_model *m, const bbs_inputs *in, double t, double h,
                        const double *x, const double *f, const bbs_eval *e, double *x1,
                        double *f1, bbs_eval *e1, double *err, long *nrhs);

/* Whether the model's integrator leaves the evaluation at a step's end to bbs_integrator_end
 * (the adaptive ROS34PW2, whose error estimate does not need it). */
int bbs_integrator_defers_end(const bb_sim_model *m);

/* The derivative f1 and the whole evaluation e1 at a step's end (t1, x1). */
int bbs_integrator_end(const bb_sim_model *m, const bbs_inputs *in, double t1, const double *x1,
                       double *f1, bbs_eval *e1, long *nrhs);

/* Whether the model's integrator adapts its step, and its error exponent 1 / (order + 1) of
 * the embedded estimate. */
int bbs_integrator_adaptive(const bb_sim_model *m);
double bbs_integrator_exponent(const bb_sim_model *m);

/* Per-state absolute tolerances (bb_sim_nstate values). */
void bbs_tolerances(const bb_sim_model *m, double *atol);

/* The step's error relative to the tolerances (accept when <= 1): the weighted RMS norm of
 * err over the states and the largest armature-voltage error of any motor under the control
 * laws of e (the evaluation at the step's start). */
double bbs_error_norm(const bb_sim_model *m, const bbs_eval *e, const double *atol,
                      const double *x, const double *x1, const double *err);

/* The state with the largest error relative to its tolerance, for messages. */
int bbs_worst_state(const bb_sim_model *m, const double *atol, const double *x, const double *err);

/* Step-size control of the adaptive integrators. */
typedef struct bbs_stepsize {
  double h;         /* next step [s] */
  double err_prev;  /* the last accepted step's error norm (PI control) */
  int last_rejected;
} bbs_stepsize;

/* The size of the next trial after a rejected step of size hstep with error norm errn. */
double bbs_step_after_reject(const bb_sim_model *m, double hstep, double errn);

/* The size of the next step after an accepted step of size hstep with error norm errn; hsave
 * is the size the controller had asked for before the step was cut short. */
void bbs_step_after_accept(const bb_sim_model *m, bbs_stepsize *s, double hstep, double hsave,
                           double errn);

/* Whether state i is a speed: a link velocity or a motor speed. */
static inline int bbs_is_speed(const bb_sim_model *m, int i) {
  return (i >= m->nq && i < 2 * m->nq) || (i >= 2 * m->nq + 6 && i < 2 * m->nq + 12);
}

/* BB_OK, or BB_ERR_DIVERGED with a message naming the time and the state, for a non-finite
 * state, a joint or motor angle beyond BB_MAX_ANGLE, a speed beyond max_speed or a hip height
 * outside [-1, 100] m. */
int bbs_diverged(const bb_sim_model *m, double t, const double *x, char *errbuf, size_t errlen);

/* The cubic Hermite interpolant of a step of size h from (x0, f0) to (x1, f1) at fraction s. */
static inline void bbs_hermite(int n, double h, double s, const double *x0, const double *f0,
                               const double *x1, const double *f1, double *y) {
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  int i;
  for (i = 0; i < n; i++) y[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
}

/* The state at fraction s of a step (bbs_hermite over every state), with the constant rotor
 * states of none and direct motors kept exactly (the interpolant's weights sum to 1 only to
 * rounding). */
static inline void bbs_interpolate(const bb_sim_model *m, double h, double s, const double *x0,
                                   const double *f0, const double *x1, const double *f1,
                                   double *y) {
  int l, j;
  bbs_hermite(m->nstate, h, s, x0, f0, x1, f1, y);
  if (m->all_sea) return;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      if (m->motor_kind[l][j] != BB_MOTOR_SEA) {
        y[bbs_th(m, l, j)] = x1[bbs_th(m, l, j)];
        y[bbs_thd(m, l, j)] = x1[bbs_thd(m, l, j)];
      }
}

/* ---- metrics (bb_sim_metrics.c) ----------------------------------------------------------- */

/* The running state of the metrics: flights, contact phases, clearances. */
typedef struct bbs_meter {
  double dt, skip, weight;
  long nsamp, contact[BB_NLEG];
  int airborne[BB_NLEG], counting[BB_NLEG];
  double foot_max[BB_NLEG], clear_sum[BB_NLEG], hip_max, apex_sum;
  int nclear[BB_NLEG], nflight;
  int in_contact, counting_contact;
  double grf_peak_cur, grf_peak_sum;
  int ngrf;
} bbs_meter;

/* A fresh meter for model m; the standing height (the hop height's reference) into out. */
void bbs_meter_init(const bb_sim_model *m, bbs_meter *mt, bb_sim_metrics *out);

/* One metrics sample at time t. */
void bbs_meter_sample(bbs_meter *mt, bb_sim_metrics *out, double t, const bbs_obs *o);

/* The time averages of the metrics up to now into out (the meter is not changed). */
void bbs_meter_finish(const bbs_meter *mt, bb_sim_metrics *out);

/* Add the consumed energy, eq. (27) with positive power only, over the fractions [sa, sb] of
 * the step of size h from (t0, x0, f0) to (x1, f1), by 2-point Gauss-Legendre quadrature on
 * its interpolant, to energy, the part of it after metrics_skip to steady (unless NULL), and
 * the budget's flows over the same nodes to budget (unless NULL; BB_SIM_NBUDGET values, the
 * stores' left as they are). */
void bbs_energy_add(const bb_sim_model *m, const bbs_inputs *in, double t0, double h, double sa,
                    double sb, const double *x0, const double *f0, const double *x1,
                    const double *f1, double energy[BB_NLEG][BB_NJOINT],
                    double steady[BB_NLEG][BB_NJOINT], double *budget);

/* ---- the energy budget (bb_sim_budget.c) ------------------------------------------------- */

/* The integrands [W] of the budget's flows at (t, x) under the inputs in into the flow entries
 * of r (BB_SIM_NBUDGET values; the stores' are left as they are), and the electrical power of
 * every motor, bit for bit bbs_power's. It evaluates what the flows need only: the motor-driven
 * structures' torques on their motors (bbu_leg_motor_torques), the feet's frames on the
 * ground (bbs_foot_kinematics), the control law. */
void bbs_budget_rates(const bb_sim_model *m, const bbs_inputs *in, double t, const double *x,
                      double power[BB_NLEG][BB_NJOINT], double *r);

/* The stored energies of state x into the store entries of b (bb_sim_budget_stores). */
void bbs_budget_stores(const bb_sim_model *m, const double *x, double *b);

/* mask[k] = 1 where element k of the budget is a store, 0 where it is a flow. */
void bbs_budget_store_mask(unsigned char mask[BB_SIM_NBUDGET]);

/* ---- outputs (bb_sim_output.c) ------------------------------------------------------------ */

/* Fill one output row (bb_sim_nchannel values) from an evaluation, the consumed energies up
 * to t and the budget there (NULL: its channels NaN). */
void bbs_output_row(const bb_sim_model *m, double t, const double *x, const bbs_eval *e,
                    const double energy[BB_NLEG][BB_NJOINT], const double *budget, double *row);

/* ---- the data block (bb_sim_step.c) ------------------------------------------------------- */

/* Samples of one stream (outputs or metrics) at k / rate, k = next .. last. */
typedef struct bbs_sampler {
  double rate;
  long next, last;
} bbs_sampler;

#define BBS_DATA_MAGIC 0x62627364u /* "bbsd" */
#define BBS_MSGLEN 512

/* Everything a run needs to continue: a bb_sim_data holds no pointer into itself or into the
 * model, so a memcpy of bb_sim_data_size() bytes copies a run (the pointers it holds are the
 * caller's: the trajectory, the output buffer and the callbacks with their contexts). */
struct bb_sim_data {
  unsigned magic;
  int nstate;          /* of the model the block was initialised for */
  /* The current instant: time, state, control inputs and what follows from them. */
  double t;
  double x[BBS_MAXS];
  bbs_eval e;          /* at (t, x, ctrl); e.qdd and e.mass_diag may be unset (bbs_evaluate) */
  bb_sim_ctrl ctrl;    /* the inputs the caller writes between steps */
  /* The integrator's front: its last accepted step, from (t0, x0, f0) to (t1, x1, f1, e1),
   * computed with the inputs in. The current time lies in [t0, t1]: when the inputs
   * are a smooth function of time, a step may end beyond the time asked for and the state
   * there is interpolated, so that stepping in small increments takes the same steps as one
   * long call. s_done: the fraction of the step whose energy is committed. */
  double t0, t1, h_front, s_done;
  double x0[BBS_MAXS], f0[BBS_MAXS], x1[BBS_MAXS], f1[BBS_MAXS];
  bbs_eval e1;
  int have_step;
  int force_restart;   /* start a new front at the current instant before the next step */
  bbs_inputs in;       /* the inputs the front was computed with (in.ctrl: ctrl as then) */
  bbs_stepsize step;
  double atol[BBS_MAXS];
  double t_stop;       /* no step ends beyond it while it lies ahead (bb_sim_set_stop) */
  double t_end;        /* no sample beyond it (bb_sim_run: its duration); INFINITY: none */
  long nsteps, nrejected, nrhs, npass;
  double next_progress;
  /* The control callback, called at k * control_period (zero-order hold). */
  bb_sim_control_fn control;
  void *control_user;
  long control_next;
  bb_sim_progress_fn progress;
  void *progress_ctx;
  /* Outputs (the caller's buffer) and metrics. */
  bb_sim_output out;
  int have_out;
  size_t nout;
  bbs_sampler so, sm;
  bbs_meter meter;
  bb_sim_metrics met;  /* the running maxima and times (averages: bbs_meter_finish) */
  /* The consumed energy up to the front's committed fraction s_done, which moves at step ends
   * and restarts only (never at an output sample, so that no metric depends on the output
   * rate), and up to the current instant. */
  double energy[BB_NLEG][BB_NJOINT], energy_now[BB_NLEG][BB_NJOINT];
  /* The same after metrics_skip (the steady-state window). */
  double steady[BB_NLEG][BB_NJOINT], steady_now[BB_NLEG][BB_NJOINT];
  /* The energy budget's flows, likewise (committed, and up to the current instant), and its
   * stores at the reset. */
  double budget[BB_SIM_NBUDGET], budget_now[BB_SIM_NBUDGET], budget_start[BB_SIM_NBUDGET];
  double energy_row[BB_NLEG][BB_NJOINT]; /* the last output row's energy channel */
  /* What the front's end commits: energy, steady and (with energy_budget) budget with the
   * piece from s_done to the front's end added, computed once per step (at its first output
   * sample, which bounds the energy channel by it, or at its end); piece_ready while it is
   * the current front's. */
  double piece_energy[BB_NLEG][BB_NJOINT], piece_steady[BB_NLEG][BB_NJOINT];
  double piece_budget[BB_SIM_NBUDGET];
  int piece_ready;
  char msg[BBS_MSGLEN];
};

/* Initialise a data block (any memory of bb_sim_data_size() bytes) for model m: built-in
 * control, no callbacks, no outputs; then bb_sim_reset. */
void bbs_data_init(const bb_sim_model *m, bb_sim_data *d);

/* Advance d to time target (> d->t). Returns a code; the message is in d->msg. */
int bbs_advance(const bb_sim_model *m, bb_sim_data *d, double target);

#endif /* BIOBIPED_SIM_INTERNAL_H */
