/*
 * biobiped/hop.h - the hop-energy design problem: choose structure parameters of the hopper so
 * that it consumes the least energy over a hopping run, subject to duty-factor,
 * ground-clearance and voltage constraints. One evaluation is one simulation (sim.h); the
 * problem plugs into the optimizer layer of opt.h as a bb_opt_problem without gradients.
 *
 * Part of the public API; include <biobiped/biobiped.h> rather than this file. The objective
 * and constraints, the failure rule and the defaults are in docs/design.md ("The hop-energy
 * problem").
 *
 * Use:
 *   bb_hop h;
 *   bb_hop_init(&h, &model);                  // a hopper model from bb_sim_default, edited
 *   h.n = 3;                                  // the design variables, by name, with bounds
 *   bb_hop_var_parse("gas.k", &h.var[0], msg, len);  h.lower[0] = 1e3;  h.upper[0] = 3.2e4;
 *   ...
 *   bb_hop_setup(&h, x0, msg, len);           // validates; simulates the start into h.start
 *   h.duty_max = bb_hop_duty(&h.start.metrics);   // e.g. "no worse than the start"
 *   bb_hop_problem(&h, &p, msg, len);         // checks the limits, fills the problem
 *   bb_opt_create(&p, &o, ...); bb_opt_set_maxeval(o, 200); bb_opt_run(o, x, &res, ...);
 *   bb_hop_measure(&h, x, &answer, msg, len); // a fresh simulation of the answer
 *
 * Design variables apply to both legs alike (the legs of the paper's experiments are the same).
 * The library allocates nothing here; a bb_hop is a plain struct of a few kilobytes.
 */
#ifndef BIOBIPED_HOP_H
#define BIOBIPED_HOP_H

#include <stddef.h>

#include "grad.h"
#include "opt.h"
#include "sim.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { BB_HOP_MAXVAR = 32 };

/* The constraints c_i <= 0, in this order, each dimensionless (order 1 when violated by the
 * threshold's own size):
 *   BB_HOP_DUTY       max over legs of duty_factor / duty_max - 1
 *   BB_HOP_CLEARANCE  1 - min over legs of ground_clearance / clearance_min  (-1 when off)
 *   BB_HOP_VOLTAGE    max_command_voltage / voltage_max - 1                  (-1 when off) */
enum { BB_HOP_DUTY = 0, BB_HOP_CLEARANCE = 1, BB_HOP_VOLTAGE = 2, BB_HOP_NCON = 3 };

/* A design variable: one parameter of one structure, on both legs. param indexes the
 * structure's parameters: the hip b-SEA (glil) has 0 = k [N m/rad] and 1 = d [N m s/rad];
 * u-SEAs (vas, sol) and passive tendons (pl, ta) bbtMonoParam; biarticular tendons (gas, rf,
 * bf) bbtBiartParam. Not variables: a passive tendon's r_m (it has no pulley) and a
 * biarticular tendon's offset (fixed by the segment lengths, which the simulator checks). */
typedef struct bb_hop_var {
  int structure; /* bbtStructure */
  int param;
} bb_hop_var;

/* Parse a name "structure.parameter" ("gas.k", "vas.attach_x", "glil.d", "gas.q0_2") into
 * *v. BB_ERR_INVALID with a message listing the valid names otherwise. */
int bb_hop_var_parse(const char *name, bb_hop_var *v, char *errbuf, size_t errlen);

/* The name of a variable into buf ("gas.k"); BB_ERR_RANGE if it does not name a parameter. */
int bb_hop_var_name(const bb_hop_var *v, char *buf, size_t len);

/* The value of a variable in a model (leg 0's), and set it on both legs. Setting does not
 * validate: run bb_sim_setup afterwards. v must name a parameter. */
double bb_hop_var_get(const bb_sim_model *m, const bb_hop_var *v);
void bb_hop_var_set(bb_sim_model *m, const bb_hop_var *v, double value);

/* One simulated design: the run's result code (BB_OK, or why the simulator could not run it),
 * objective f [J], the constraint values and the run's metrics. */
typedef struct bb_hop_point {
  int rc;
  double f;
  double c[BB_HOP_NCON];
  bb_sim_metrics metrics;
} bb_hop_point;

typedef struct bb_hop {
  bb_sim_model model; /* the hopper: trunk on the guide, ground on (bb_sim_default 3 or 4) */
  double duration;    /* simulated time per evaluation [s], > model.metrics_skip; default 10 */
  size_t n;           /* design variables, 1..BB_HOP_MAXVAR */
  bb_hop_var var[BB_HOP_MAXVAR];
  double lower[BB_HOP_MAXVAR], upper[BB_HOP_MAXVAR]; /* finite bounds, lower <= upper */
  /* The constraints' thresholds (checked by bb_hop_problem):
   *   duty_max       each leg's duty factor <= duty_max, in (0, 1]; default 1 (off);
   *   clearance_min  each leg's ground clearance >= clearance_min [m], >= 0; default 0 (off);
   *   voltage_max    the controllers' largest demanded |u| <= voltage_max [V], > 0; default
   *                  model.voltage_limit (no motor saturates); HUGE_VAL turns it off. */
  double duty_max, clearance_min, voltage_max;
  /* Objective reported for a design the simulator cannot run (diverged, step size), with every
   * constraint at +1; finite. bb_hop_setup sets it to the start's energy when it is NaN (the
   * default), so a failed design never looks better than the start. */
  double failure_objective;
  /* What is minimised: -1 (the default) the consumed energy per leg (metrics.energy_leg, Table
   * V); g >= 0 entry g of the energy budget (bb_sim_budget_group_at(g), docs/energy.md), one
   * leg's share: its sum over the robot / BB_NLEG [J] (the copper loss, say); the runs then
   * integrate the budget (the model's energy_budget is set for them). */
  int objective;
  /* Filled by bb_hop_setup; do not set. */
  bb_hop_point start;          /* the start design, simulated */
  char names[BB_HOP_MAXVAR][24]; /* the variables' names */
  const char *name_ptr[BB_HOP_MAXVAR];
  int ready;
} bb_hop;

/* Fill h with a copy of model (not yet set up is fine) and the defaults above, n = 0. */
int bb_hop_init(bb_hop *h, const bb_sim_model *model, char *errbuf, size_t errlen);

/* Validate the problem and simulate the start design x0 (n values inside the bounds) into
 * h->start. Refused, with a message naming the variable and the rule: a model that fails
 * bb_sim_setup or has no ground or no free trunk; a duration not above metrics_skip; no
 * variables or too many; a variable named twice or naming a structure the model does not
 * attach, a passive r_m or a biarticular offset; bounds not finite or with lower > upper;
 * bounds of k, d below 0, of the hip's k or of a u-SEA's r_m not above 0; bounds of a
 * structure's geometry that contain a zero-length tendon (the rule of bb_fit_setup, on each
 * leg); a start outside the bounds; a start the simulator cannot run (its message). */
int bb_hop_setup(bb_hop *h, const double *x0, char *errbuf, size_t errlen);

/* Check the thresholds and fill the problem: n, the names and bounds, m = BB_HOP_NCON,
 * eval = bb_hop_eval, data = h, gradient = 0. h must have passed bb_hop_setup and stay valid
 * while the problem is in use; evaluations only read it, so one h serves one run at a time. */
int bb_hop_problem(const bb_hop *h, bb_opt_problem *p, char *errbuf, size_t errlen);

/* Simulate the design x (h->n values) into *pt: BB_OK also when the simulator could not run it
 * (then pt->rc says why, pt->f = failure_objective and every constraint is +1; the message
 * gives the simulator's reason); BB_ERR_GEOMETRY / BB_ERR_RANGE when set-up refuses the design
 * (only outside the bounds of a set-up problem). */
int bb_hop_measure(const bb_hop *h, const double *x, bb_hop_point *pt, char *errbuf,
                   size_t errlen);

/* The problem's bb_opt_eval_fn (data = the bb_hop): objective = the energy per leg consumed
 * over the run, metrics.energy_leg [J] (Table V's sum), and the three constraints. */
int bb_hop_eval(size_t n, const double *x, double *f, double *grad, size_t m, double *c,
                double *cgrad, void *data);

/* The figures the constraints use: the largest duty factor of the legs and the smallest
 * ground clearance [m]. */
double bb_hop_duty(const bb_sim_metrics *met);
double bb_hop_clearance(const bb_sim_metrics *met);

#ifdef __cplusplus
}
#endif
#endif /* BIOBIPED_HOP_H */
