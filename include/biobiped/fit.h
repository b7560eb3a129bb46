/*
 * biobiped/fit.h - the curve fit: choose a structure's parameters so that its torque or
 * stiffness over a set of joint angles matches a target curve in weighted least squares.
 *
 * Part of the public API; include <biobiped/biobiped.h> rather than this file. It is one
 * bb_opt_problem (opt.h) with an exact gradient from the parameter gradients (grad.h).
 */
#ifndef BIOBIPED_FIT_H
#define BIOBIPED_FIT_H

#include <stddef.h>

#include "grad.h"
#include "opt.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum bbtFitKind {
  BB_FIT_USEA = 0,    /* a u-SEA (bb_mono with a motor): inputs q and theta */
  BB_FIT_PASSIVE = 1, /* a passive monoarticular tendon (r_m = 0): input q */
  BB_FIT_BIART = 2    /* a biarticular tendon: inputs q1 and q2 */
} bbtFitKind;

typedef enum bbtFitQuantity {
  BB_FIT_TAU_JOINT = 0, /* joint torque [N m]; biarticular: both joints (2 components) */
  BB_FIT_TAU_MOTOR = 1, /* motor torque [N m] (u-SEA only) */
  BB_FIT_STIFFNESS = 2  /* d tau_joint / d q [N m/rad]; biarticular: S11, S12, S22 (3) */
} bbtFitQuantity;

#define BB_FIT_MAXVARY 9 /* the most parameters a structure has (biarticular) */

/* A least-squares fit of a structure's output to a target curve, filled by the caller:
 * minimise f(x) = sum_i sum_c w_ic (y_c(point i; structure at x) - t_ic)^2
 * over the varied parameters x within their bounds. c runs over the components of the quantity
 * (1 for monoarticular tendons, 2 or 3 for biarticular ones, see bbtFitQuantity).
 *
 * Infeasible geometry: bb_fit_setup refuses bounds that contain a design whose tendon can
 * come closer than BB_MIN_LENGTH to zero length (bb_mono_setup / bb_biart_setup would fail
 * there), bounds that allow k < 0 or r_m < 0, and bounds beyond set-up's ranges (tendon.h: k,
 * r_m, rest angles, the points' distances), so every design the optimizer can try is valid and
 * the objective is smooth apart from the slack kinks. The optional attachment-radius limits are
 * inequality constraints (bb_opt_problem.m = 2): r_min^2 <= attach_x^2 + attach_y^2 <= r_max^2,
 * with r_max = 0 (none) or BB_MIN_LENGTH <= r_max <= BB_MAX_LENGTH. */
typedef struct bb_fit {
  int kind;        /* bbtFitKind */
  bb_mono mono;    /* the structure (BB_FIT_USEA, BB_FIT_PASSIVE), passed set-up */
  bb_biart biart;  /* the structure (BB_FIT_BIART), passed set-up */
  int quantity;    /* bbtFitQuantity */
  size_t npoint;   /* number of sample points, >= 1 */
  const double *q; /* npoint joint angles [rad] (biarticular: q1) */
  const double *b; /* npoint motor angles theta (u-SEA) or q2 (biarticular) [rad]; NULL for
                      all 0 (a passive tendon ignores it) */
  const double *target; /* npoint * ncomp target values, component fastest */
  const double *weight; /* npoint * ncomp weights >= 0, or NULL for all 1 */
  size_t nvary;         /* number of varied parameters, 1..BB_FIT_MAXVARY */
  const int *vary;      /* their indices (bbtMonoParam or bbtBiartParam), distinct */
  const double *lower;  /* nvary finite lower bounds */
  const double *upper;  /* nvary finite upper bounds, >= lower */
  double attach_radius[2]; /* (r_min, r_max) [m] of the attachment point; r_max = 0: none */
  /* Derived by bb_fit_setup; do not set. */
  size_t ncomp;                          /* components per point */
  size_t ncon;                           /* constraints: 0 or 2 */
  const char *names[BB_FIT_MAXVARY];     /* names of the varied parameters */
} bb_fit;

/* Validate a fit and fill its derived fields. Each message names the argument and the rule:
 * no parameter varied or one varied twice; an index outside the structure's parameters (r_m
 * of a passive tendon, say); a bound that is not finite or with lower > upper; bounds of k or
 * r_m below 0; bounds of the geometry that allow a zero-length tendon; a quantity the kind
 * lacks; a non-finite target or a weight that is negative or not finite; an attachment radius
 * with r_min > r_max. */
int bb_fit_setup(bb_fit *fit, char *errbuf, size_t errlen);

/* Fill a problem for the optimizer layer: n = nvary, the names and bounds of the fit, m =
 * fit->ncon, eval = bb_fit_eval, data = fit, gradient = 1. The fit must have passed set-up and
 * stay valid (with its arrays) while the problem is in use. */
void bb_fit_problem(const bb_fit *fit, bb_opt_problem *problem);

/* The problem's bb_opt_eval_fn (data = the bb_fit): the objective, its exact gradient and the
 * attachment-radius constraints, scaled by 1 / r_max^2 to be dimensionless. */
int bb_fit_eval(size_t n, const double *x, double *f, double *grad, size_t m, double *c,
                double *cgrad, void *data);

/* The current values of the varied parameters (nvary), a natural start. */
void bb_fit_start(const bb_fit *fit, double *x);

/* The structure with the varied parameters set to x, run through set-up: into *mono for the
 * monoarticular kinds, *biart for the biarticular one (the other may be NULL). */
int bb_fit_apply(const bb_fit *fit, const double *x, bb_mono *mono, bb_biart *biart,
                 char *errbuf, size_t errlen);

/* The fitted values y_c at every point for parameters x (npoint * ncomp values into y). */
int bb_fit_values(const bb_fit *fit, const double *x, double *y);

#ifdef __cplusplus
}
#endif
#endif /* BIOBIPED_FIT_H */
