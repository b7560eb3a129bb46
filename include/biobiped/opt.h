/*
 * biobiped/opt.h - the optimizer layer on NLopt (bb_opt_*).
 *
 * Part of the public API; include <biobiped/biobiped.h> rather than this file. This header does
 * not include <nlopt.h>: NLopt is an implementation detail (link with -lnlopt, which
 * `pkg-config --libs biobiped` lists for static linking). docs/design.md describes the layer and
 * how a new problem plugs in.
 *
 * A problem is a plain struct (bb_opt_problem: n design variables with bounds, m inequality
 * constraints c_i(x) <= 0, one callback that evaluates the objective and every constraint at
 * x); a run is an opaque handle (bb_opt) whose options are set one by one, each setter
 * returning a result code. Problems built on it: the curve fit (fit.h) and the hop-energy
 * problem (hop.h). The set-point problem has a closed form: bb_leg_setpoint in leg.h.
 *
 * Nothing here keeps global state or prints; the one piece of state outside the library is
 * NLopt's random generator, which bb_opt_run seeds (see bb_opt_set_seed).
 */
#ifndef BIOBIPED_OPT_H
#define BIOBIPED_OPT_H

#include <stddef.h>

#include "result.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How an optimizer run ended: NLopt's result codes, with the same values (positive: stopped
 * normally, negative: failed). bb_opt_result.status holds one of these; the functions of this
 * header themselves return a bbtResult (BB_OK or a negative BB_ERR_* code). */
typedef enum bbtOptStatus {
  BB_OPT_FAILURE = -1,          /* NLopt failed for an unspecified reason */
  BB_OPT_INVALID_ARGS = -2,     /* NLopt rejected the arguments (bounds, options) */
  BB_OPT_OUT_OF_MEMORY = -3,    /* NLopt ran out of memory */
  BB_OPT_ROUNDOFF_LIMITED = -4, /* rounding errors stopped progress; x is often still useful */
  BB_OPT_FORCED_STOP = -5,      /* stopped early: progress callback, or an evaluation error */
  BB_OPT_SUCCESS = 1,           /* converged (no more specific reason given) */
  BB_OPT_STOPVAL_REACHED = 2,   /* the objective reached the stopval */
  BB_OPT_FTOL_REACHED = 3,      /* the objective changed by less than ftol_rel or ftol_abs */
  BB_OPT_XTOL_REACHED = 4,      /* x changed by less than xtol_rel */
  BB_OPT_MAXEVAL_REACHED = 5,   /* the evaluation budget (maxeval) is spent */
  BB_OPT_MAXTIME_REACHED = 6    /* the time budget (maxtime) is spent */
} bbtOptStatus;

/* NLopt's name of a status without its prefix, for example "XTOL_REACHED"; "UNKNOWN" for any
 * other value. Static storage, never NULL. */
const char *bb_opt_status_name(int status);

/* A one-line English meaning of a status, for users; never NULL. */
const char *bb_opt_status_string(int status);

/* Objective and constraints of a problem, at once (one simulation can give all of them).
 *
 * x holds the n design variables. Write the objective to *f and, when m > 0, the m constraint
 * values to c[0..m-1] (feasible when c_i <= 0). When grad is not NULL also write the gradient
 * df/dx_j to grad[j], and when cgrad is not NULL the constraint Jacobian dc_i/dx_j to
 * cgrad[i * n + j]. The layer passes gradient buffers exactly when the run's algorithm uses
 * gradients (and only to problems that declare them), so one call serves the objective and the
 * constraints at the same x. Return BB_OK, or a negative code to abort the run (bb_opt_run then
 * returns that code). Values must be finite; a problem that cannot evaluate a design should
 * report it through a constraint or a penalty (documented by the problem) or abort. */
typedef int (*bb_opt_eval_fn)(size_t n, const double *x, double *f, double *grad, size_t m,
                              double *c, double *cgrad, void *data);

/* A design problem, filled by the caller. bb_opt_create copies the bounds; names and data must
 * stay valid while the handle lives. */
typedef struct bb_opt_problem {
  size_t n;                 /* number of design variables, >= 1 */
  const char *const *names; /* n variable names for messages (for example "k"), or NULL */
  const double *lower;      /* n lower bounds; -HUGE_VAL for none (local algorithms only) */
  const double *upper;      /* n upper bounds; +HUGE_VAL for none */
  size_t m;                 /* number of inequality constraints c_i(x) <= 0 */
  bb_opt_eval_fn eval;      /* objective and constraints */
  void *data;               /* passed to eval */
  int gradient;             /* nonzero if eval can fill grad and cgrad */
} bb_opt_problem;

/* One evaluation, as delivered to a progress callback. The pointers are valid during the call
 * only. index 0 is the start point, which the run evaluates first. */
typedef struct bb_opt_record {
  size_t index;          /* evaluation number, 0-based */
  size_t n, m;           /* sizes of x and c */
  const double *x;       /* the design evaluated (n) */
  double f;              /* its objective */
  const double *c;       /* its constraint values (m), NULL when m == 0 */
  double violation;      /* max(0, max_i c_i): 0 when every constraint holds */
  double best_f;         /* objective of the best design so far (see bb_opt_run) */
  double best_violation; /* its violation */
  size_t budget;         /* maxeval, 0 when none */
  double seconds;        /* wall time since the run began [s] */
} bb_opt_record;

/* Called after every evaluation; return nonzero to stop the run (bb_opt_run then returns
 * BB_ERR_INTERRUPTED with status BB_OPT_FORCED_STOP and the best design so far). */
typedef int (*bb_opt_progress_fn)(const bb_opt_record *rec, void *data);

/* How a run ended. */
typedef struct bb_opt_result {
  int status;                  /* bbtOptStatus */
  double f;                    /* objective of the returned design */
  double violation;            /* its largest constraint violation, max(0, max_i c_i) */
  int feasible;                /* violation <= the constraint tolerance (bb_opt_set_ctol) */
  double f_start;              /* objective of the start design */
  double violation_start;      /* its violation */
  size_t evaluations;          /* calls of the problem's eval, the start point included */
  size_t recorded;             /* evaluations written to the history buffer */
  double seconds;              /* wall time of the run [s] */
  const char *algorithm;       /* NLopt's name of the algorithm used, e.g. "LD_SLSQP" */
  const char *local_algorithm; /* the local optimizer of MLSL or AUGLAG, else NULL */
} bb_opt_result;

/* An optimizer run: the problem, the algorithm and its options. Opaque; one per thread. */
typedef struct bb_opt bb_opt;

/* Check a problem and create a run for it with the defaults: the algorithm LD_SLSQP when the
 * problem has gradients, else LN_COBYLA when it has constraints, else LN_BOBYQA; xtol_rel
 * 1e-8; no other stopping criterion; constraint tolerance 1e-8; seed 1. Writes the handle to
 * *out (NULL on failure). The handle owns its memory: release it with bb_opt_free. */
int bb_opt_create(const bb_opt_problem *problem, bb_opt **out, char *errbuf, size_t errlen);

/* Release a run (NULL is allowed). */
void bb_opt_free(bb_opt *opt);

/* Choose the algorithm by NLopt's name without the "NLOPT_" prefix: local gradient-based
 * (LD_SLSQP, LD_MMA, LD_CCSAQ, LD_LBFGS, ...), local derivative-free (LN_COBYLA, LN_BOBYQA,
 * LN_SBPLX, LN_NELDERMEAD, ...), global (GN_ISRES, GN_CRS2_LM, GN_ESCH, GN_DIRECT_L, ...) or a
 * meta-algorithm that runs a local optimizer (G_MLSL, G_MLSL_LDS, GN_MLSL_LDS, AUGLAG,
 * LN_AUGLAG, ...). Refused, with a message saying why: an unknown name; an algorithm this NLopt
 * build lacks; a gradient-based algorithm for a problem without gradients; an algorithm that
 * takes no nonlinear constraints (BOBYQA, SBPLX, Nelder-Mead, L-BFGS, MLSL, ...) for a problem
 * with constraints (use LN_COBYLA, LD_SLSQP, LD_MMA, GN_ISRES or AUGLAG); a global algorithm
 * when a bound is infinite. Meta-algorithms get a local optimizer by default (LD_SLSQP with
 * gradients, else LN_BOBYQA), because NLopt 2.7 crashes on some of them without one. */
int bb_opt_set_algorithm(bb_opt *opt, const char *name, char *errbuf, size_t errlen);

/* The local optimizer of a meta-algorithm (MLSL, AUGLAG): a local algorithm by name ("LN_..."
 * or "LD_..."), or NULL for the default. It stops on the run's xtol_rel (1e-6 when the run has
 * none), ftol_rel and ftol_abs. */
int bb_opt_set_local_algorithm(bb_opt *opt, const char *name, char *errbuf, size_t errlen);

/* NLopt's name of the algorithm the run will use ("LD_SLSQP"); static storage. */
const char *bb_opt_get_algorithm(const bb_opt *opt);

/* Stopping criteria, each >= 0 (0 turns it off) and finite, else BB_ERR_RANGE:
 *   xtol_rel: stop when every variable changes by less than xtol_rel times its value;
 *   ftol_rel, ftol_abs: stop when the objective changes by less than ftol_rel |f| or ftol_abs;
 *   maxeval: the evaluation budget: at most maxeval calls of eval, the start point included,
 *            enforced by the layer even for algorithms that would overrun it (0: none);
 *   maxtime: stop after this many seconds of wall time (0: none).
 * stopval: stop when a feasible design reaches f <= stopval (-HUGE_VAL: off, the default).
 * Global algorithms stop only on maxeval, maxtime or stopval: bb_opt_run refuses them without
 * maxeval or maxtime. */
int bb_opt_set_xtol_rel(bb_opt *opt, double tol);
int bb_opt_set_ftol_rel(bb_opt *opt, double tol);
int bb_opt_set_ftol_abs(bb_opt *opt, double tol);
int bb_opt_set_stopval(bb_opt *opt, double stopval);
int bb_opt_set_maxeval(bb_opt *opt, size_t maxeval);
int bb_opt_set_maxtime(bb_opt *opt, double seconds);

/* Constraint tolerance (>= 0): a design is feasible when every c_i <= tol. Default 1e-8. */
int bb_opt_set_ctol(bb_opt *opt, double tol);

/* Population of the stochastic global algorithms (ISRES, CRS, ESCH, MLSL); 0: NLopt's
 * default. */
int bb_opt_set_population(bb_opt *opt, unsigned population);

/* Seed of NLopt's random generator, set at the start of every run so that runs of the
 * stochastic algorithms repeat exactly. NLopt keeps that generator per thread (or per process
 * when built without thread-local storage). Default 1. */
int bb_opt_set_seed(bb_opt *opt, unsigned long seed);

/* Call fn(record, data) after every evaluation (NULL: none). */
int bb_opt_set_progress(bb_opt *opt, bb_opt_progress_fn fn, void *data);

/* Record the first `capacity` evaluations into caller-owned arrays: x[i * n + j], f[i] and
 * c[i * m + k] for evaluation i; any of the three may be NULL. capacity 0 turns recording off.
 * The arrays must stay valid until the next bb_opt_run returns. */
int bb_opt_set_history(bb_opt *opt, size_t capacity, double *x, double *f, double *c);

/* Run the optimizer from the start design x (n values inside the bounds) and write the best
 * design found to x. The best design is the feasible evaluation with the lowest objective, or,
 * when no evaluation was feasible, the one with the smallest violation. res (not NULL) is
 * filled in every case in which the run started, also on failure. Returns
 *   BB_OK               the run stopped normally (res->status > 0);
 *   BB_ERR_INTERRUPTED  the progress callback stopped it (status FORCED_STOP);
 *   BB_ERR_OPTIMIZER    NLopt failed (status < 0); the message gives NLopt's reason;
 *   BB_ERR_NOMEM        out of memory;
 *   the code eval returned, if it aborted (status FORCED_STOP);
 *   BB_ERR_NONFINITE    eval returned a NaN or infinite value;
 *   BB_ERR_RANGE, BB_ERR_NONFINITE, BB_ERR_INVALID  a start outside the bounds or not
 *                       finite ("x0: ..."), a global algorithm without maxeval or maxtime
 *                       (before any evaluation; res->algorithm is then NULL).
 * Only the start point is evaluated outside NLopt, and only once: NLopt's first call at the
 * same point reuses it. */
int bb_opt_run(bb_opt *opt, double *x, bb_opt_result *res, char *errbuf, size_t errlen);

/* The i-th algorithm NLopt knows (i = 0, 1, ...) as (name, description), for listings; returns
 * NULL past the end. Names and descriptions are static. */
const char *bb_opt_algorithm_name(int i, const char **description);

#ifdef __cplusplus
}
#endif
#endif /* BIOBIPED_OPT_H */
