/*
 * biobiped/grad.h - the structures' design parameters by name and index, and the derivatives
 * of their torques and stiffness with respect to those parameters, in closed form.
 *
 * Part of the public API; include <biobiped/biobiped.h> rather than this file. Part of the core
 * kernel (csrc/core/bb_grad.c): the curve fit (fit.h) uses the gradients, the hop-energy
 * problem (hop.h) the accessors. Units are SI (docs/conventions.md).
 */
#ifndef BIOBIPED_GRAD_H
#define BIOBIPED_GRAD_H

#include "tendon.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Design parameters of a monoarticular tendon (u-SEA or passive), in this order. */
typedef enum bbtMonoParam {
  BB_MONO_K = 0,        /* k [N/m] */
  BB_MONO_ATTACH_X = 1, /* attach[0] [m] */
  BB_MONO_ATTACH_Y = 2, /* attach[1] [m] */
  BB_MONO_FIXED_X = 3,  /* fixed[0] [m] */
  BB_MONO_FIXED_Y = 4,  /* fixed[1] [m] */
  BB_MONO_Q0 = 5,       /* q0 [rad] */
  BB_MONO_R_M = 6,      /* r_m [m] */
  BB_MONO_NPARAM = 7
} bbtMonoParam;

/* Design parameters of a biarticular tendon, in this order. */
typedef enum bbtBiartParam {
  BB_BIART_K = 0,        /* k [N/m] */
  BB_BIART_FIXED_X = 1,  /* fixed[0] [m] */
  BB_BIART_FIXED_Y = 2,  /* fixed[1] [m] */
  BB_BIART_OFFSET_X = 3, /* offset[0] [m] */
  BB_BIART_OFFSET_Y = 4, /* offset[1] [m] */
  BB_BIART_ATTACH_X = 5, /* attach[0] [m] */
  BB_BIART_ATTACH_Y = 6, /* attach[1] [m] */
  BB_BIART_Q0_1 = 7,     /* q0[0], rest angle of joint 1 [rad] */
  BB_BIART_Q0_2 = 8,     /* q0[1], rest angle of joint 2 [rad] */
  BB_BIART_NPARAM = 9
} bbtBiartParam;

/* Names of the parameters ("k", "attach_x", "attach_y", "fixed_x", "fixed_y", "q0", "r_m";
 * biarticular: "k", "fixed_x", "fixed_y", "offset_x", "offset_y", "attach_x", "attach_y",
 * "q0_1", "q0_2"); NULL for a bad index. The index of a name, or -1. */
const char *bb_mono_param_name(int p);
const char *bb_biart_param_name(int p);
int bb_mono_param_index(const char *name);
int bb_biart_param_index(const char *name);

/* Read or write one parameter (p must be a valid index). Writing does not validate: run
 * bb_mono_setup / bb_biart_setup afterwards (it also refreshes the rest length). */
double bb_mono_param(const bb_mono *s, int p);
void bb_mono_set_param(bb_mono *s, int p, double value);
double bb_biart_param(const bb_biart *s, int p);
void bb_biart_set_param(bb_biart *s, int p, double value);

/* Derivatives with respect to the parameters (index bbtMonoParam), at one configuration. */
typedef struct bb_mono_grad {
  double tau_joint[BB_MONO_NPARAM];     /* d tau_joint / d p [N m per unit of p] */
  double tau_motor[BB_MONO_NPARAM];     /* d tau_motor / d p */
  double dtau_joint_dq[BB_MONO_NPARAM]; /* d (d tau_joint / d q) / d p */
} bb_mono_grad;

typedef struct bb_biart_grad {
  double tau_joint[2][BB_BIART_NPARAM]; /* d tau_i / d p, joint 1 then joint 2 */
  double stiffness[3][BB_BIART_NPARAM]; /* d S / d p for S = stiffness 11, 12 (= 21), 22 */
} bb_biart_grad;

/* Evaluate a structure (that passed set-up) at one configuration like bb_mono_eval /
 * bb_biart_eval, writing the values to out (may be NULL), and the derivatives of its torques
 * and stiffness with respect to every parameter to g, in closed form by the chain rule through
 * the geometry (docs/design.md). The rest length L(q0) is a function of the parameters, so its
 * derivatives are included. When the tendon is slack (elongation <= 0) every derivative is
 * exactly 0, as are the values; at the slack boundary the one-sided (slack) value is taken.
 * d/d r_m is that of the u-SEA law dl = L(q) - L(q0) + |theta| r_m (0 at theta = 0). */
void bb_mono_param_grad(const bb_mono *s, double q, double theta, bb_mono_out *out,
                        bb_mono_grad *g);
void bb_biart_param_grad(const bb_biart *s, double q1, double q2, bb_biart_out *out,
                         bb_biart_grad *g);

#ifdef __cplusplus
}
#endif
#endif /* BIOBIPED_GRAD_H */
