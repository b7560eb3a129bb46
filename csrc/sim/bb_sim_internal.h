/*
 * Internal declarations of the simulator (csrc/sim/); not installed.
 *
 * State vector of a set-up model (nq = 6 with the trunk fixed, 7 on the guide):
 *   [0, nq)            link positions: the hip height z (guide only), then leg l joint j
 *   [nq, 2 nq)         link velocities, same order
 *   [2 nq, +6)         motor angles theta, leg l joint j at 3 l + j
 *   [2 nq + 6, +6)     motor speeds
 *   [2 nq + 12, +4)    tangential contact deflections, leg l contact c (0 heel, 1 toe) at 2 l + c
 *
 * The consumed energies, eq. (27), are not states: integrating max(P, 0) as part of the ODE
 * goes wrong with the Rosenbrock-W method, whose stage values of the stiff rotor speeds are
 * far from the solution at large h (low stage order), so P at the stages is too. They are
 * integrated along each accepted step instead, by Gauss-Legendre quadrature of the power on
 * the step's interpolant (bb_sim_integrate.c).
 */
#ifndef BIOBIPED_SIM_INTERNAL_H
#define BIOBIPED_SIM_INTERNAL_H

#include <math.h>

#include "biobiped/biobiped.h"

enum { BBS_NCONTACT = 4, BBS_NBODY = 7 };

static inline int bbs_q(const bb_sim_model *m, int l, int j) { return (m->nq - 6) + 3 * l + j; }
static inline int bbs_qd(const bb_sim_model *m, int l, int j) { return m->nq + bbs_q(m, l, j); }
static inline int bbs_th(const bb_sim_model *m, int l, int j) { return 2 * m->nq + 3 * l + j; }
static inline int bbs_thd(const bb_sim_model *m, int l, int j) {
  return 2 * m->nq + 6 + 3 * l + j;
}
static inline int bbs_slip(const bb_sim_model *m, int l, int c) {
  return 2 * m->nq + 12 + 2 * l + c;
}

/* Everything the dynamics computes at one (t, x), for the derivative, the outputs and the
 * metrics. */
typedef struct bbs_eval {
  double qdd[7];                            /* link accelerations */
  double thdd[BB_NLEG][BB_NJOINT];          /* rotor accelerations */
  double slipd[BBS_NCONTACT];                /* tangential deflection rates */
  double power[BB_NLEG][BB_NJOINT];         /* electrical power u i [W] */
  double u[BB_NLEG][BB_NJOINT];             /* voltage after saturation [V] */
  double current[BB_NLEG][BB_NJOINT];       /* [A] */
  double tau_m[BB_NLEG][BB_NJOINT];         /* motor torque k_t i [N m] */
  double theta_des[BB_NLEG][BB_NJOINT];     /* desired motor angles */
  int saturated[BB_NLEG][BB_NJOINT];        /* |u| at the limit */
  bb_leg_out leg[BB_NLEG];                  /* every structure's torques and Jacobians (its
                                               tau_joint: the structures' joint torques) */
  double contact_pos[BBS_NCONTACT][2];       /* world positions of heel and toe [m] */
  double contact_force[BBS_NCONTACT][2];     /* ground force on the foot [N], world frame */
  double hip_height;                        /* [m] */
  /* For the Rosenbrock-W step: the diagonal stiff part of the rotor dynamics,
   * d thetadd / d theta = -a and d thetadd / d thetadot = -b, and of the joints: the joint
   * stiffness of the structures K = -d tau / d q and damping D = -d tau / d qdot (diagonal). */
  double rotor_a[BB_NLEG][BB_NJOINT], rotor_b[BB_NLEG][BB_NJOINT];
  double link_damping[7], link_stiffness[7];
  double mass[7][7];                        /* link mass matrix M(q) */
} bbs_eval;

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

/* Evaluate the model at (t, x): fills e and, if dxdt is not NULL, the state derivative.
 * Returns BB_OK or BB_ERR_DIVERGED (a singular mass matrix). With dxdt NULL (an output
 * sample: all bbs_output_row reads) it stops before the link dynamics: e->qdd and e->mass are
 * left unset, and the return is BB_OK. */
int bbs_evaluate(const bb_sim_model *m, double t, const double *x, bbs_eval *e, double *dxdt);

/* Desired motor angles and speeds of leg l at time t. */
void bbs_desired_leg(const bb_sim_model *m, int l, double t, double theta[BB_NJOINT],
                     double thetadot[BB_NJOINT]);

/* Contact point positions (world) of a state, without dynamics (cheap). */
void bbs_contact_points(const bb_sim_model *m, const double *x, double pos[BBS_NCONTACT][2]);

/* What the metrics need at a sample, without the dynamics: kinematics, normal contact forces
 * and the controller's voltages. */
typedef struct bbs_obs {
  double hip_height;
  double fn[BBS_NCONTACT];      /* normal force of each contact point [N] */
  double height[BBS_NCONTACT];  /* height of each contact point [m] */
  double u[BB_NLEG][BB_NJOINT]; /* voltage after saturation [V] */
  double u_command[BB_NLEG][BB_NJOINT]; /* the controller's demand, before saturation [V] */
  int saturated[BB_NLEG][BB_NJOINT];
} bbs_obs;

void bbs_observe(const bb_sim_model *m, double t, const double *x, bbs_obs *o);

/* The electrical power u i [W] of every motor at (t, x), with the voltage saturated as in
 * bbs_observe: all the consumed energy's quadrature needs (the hot loop of a run). */
void bbs_power(const bb_sim_model *m, double t, const double *x,
               double power[BB_NLEG][BB_NJOINT]);

/* Fill one output row (bb_sim_nchannel values) from an evaluation and the consumed energies
 * up to t. */
void bbs_output_row(const bb_sim_model *m, double t, const double *x, const bbs_eval *e,
                    double energy[BB_NLEG][BB_NJOINT], double *row);

/* Factorise a tree-structured mass matrix H = L^T D L in place (lambda: parent of each degree
 * of freedom, numbered after it; -1 for roots); returns 0, or -1 if H is not positive
 * definite. Then solve H x = b in place. */
int bbs_ltdl_factor(double h[7][7], int n, const int *lambda);
void bbs_ltdl_solve(double l[7][7], int n, const int *lambda, double *x);

#endif /* BIOBIPED_SIM_INTERNAL_H */
