/*
 * Tests of csrc/bb_hop.c, the hop-energy problem.
 *
 *  - variable names parse and print back; bad names, bad bounds, a structure the model does
 *    not attach, a passive r_m, a biarticular offset, bounds whose geometry allows a
 *    zero-length tendon, a start outside the bounds and a model that is not a hopper are
 *    refused with messages naming the variable and the rule;
 *  - an evaluation is the simulation of the edited model: its objective and constraints equal
 *    those computed from bb_sim_run on a model edited by hand (both legs);
 *  - a design the simulator cannot run counts as infeasible (every constraint +1, the
 *    failure objective), and a start it cannot run is refused;
 *  - the constrained optimisation (run 4, GAS stiffness and heel attachment, the start's own
 *    duty factor and clearance as limits, LN_COBYLA) improves on the start's energy, and a
 *    fresh simulation of its answer satisfies every constraint and reproduces its objective.
 */
#include <string.h>

#include "bb_test.h"
#include "biobiped/biobiped.h"

#define DURATION 2.0 /* short runs keep the test (and its valgrind pass) quick */

static bb_sim_model run4(void) {
  bb_sim_model m;
  char msg[256];
  BB_CHECK_MSG(bb_sim_default(&m, 4, NULL, msg, sizeof msg) == BB_OK, "%s", msg);
  return m;
}

/* The GAS problem of the command line: stiffness and heel attachment. */
static void gas_problem(bb_hop *h, double *x0) {
  static const char *const names[3] = {"gas.k", "gas.attach_x", "gas.attach_y"};
  static const double lo[3] = {1000.0, -0.06, -0.04}, hi[3] = {32000.0, -0.02, 0.0};
  bb_sim_model m = run4();
  char msg[256];
  size_t j;
  BB_CHECK(bb_hop_init(h, &m, msg, sizeof msg) == BB_OK);
  h->duration = DURATION;
  h->n = 3;
  for (j = 0; j < 3; j++) {
    BB_CHECK_MSG(bb_hop_var_parse(names[j], &h->var[j], msg, sizeof msg) == BB_OK, "%s", msg);
    h->lower[j] = lo[j];
    h->upper[j] = hi[j];
    x0[j] = bb_hop_var_get(&h->model, &h->var[j]);
  }
}

static void test_names(void) {
  static const char *const good[] = {"gas.k", "vas.attach_x", "glil.d", "gas.q0_2", "sol.r_m",
                                     "pl.fixed_y", "bf.attach_y", "glil.k"};
  bb_hop_var v;
  char msg[256], back[32];
  size_t i;
  for (i = 0; i < sizeof good / sizeof *good; i++) {
    BB_CHECK_MSG(bb_hop_var_parse(good[i], &v, msg, sizeof msg) == BB_OK, "%s", msg);
    BB_CHECK(bb_hop_var_name(&v, back, sizeof back) == BB_OK && strcmp(back, good[i]) == 0);
  }
  BB_CHECK(bb_hop_var_parse("gas", &v, msg, sizeof msg) == BB_ERR_INVALID &&
           strstr(msg, "structure.parameter"));
  BB_CHECK(bb_hop_var_parse("foo.k", &v, msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(bb_hop_var_parse("gas.r_m", &v, msg, sizeof msg) == BB_ERR_INVALID &&
           strstr(msg, "gas has no parameter 'r_m'"));
  BB_CHECK(bb_hop_var_parse("pl.r_m", &v, msg, sizeof msg) == BB_ERR_INVALID &&
           strstr(msg, "no motor pulley"));
  BB_CHECK(bb_hop_var_parse("gas.offset_y", &v, msg, sizeof msg) == BB_ERR_INVALID &&
           strstr(msg, "shank_length"));
  BB_CHECK(bb_hop_var_parse("glil.q0", &v, msg, sizeof msg) == BB_ERR_INVALID);
  v.structure = 9;
  v.param = 0;
  BB_CHECK(bb_hop_var_name(&v, back, sizeof back) == BB_ERR_RANGE && back[0] == '\0');
}

/* Set up a modified problem and expect a code and a message fragment. */
static void expect_refused(bb_hop *h, const double *x0, int code, const char *fragment) {
  char msg[512] = "";
  const int rc = bb_hop_setup(h, x0, msg, sizeof msg);
  BB_CHECK_MSG(rc == code && strstr(msg, fragment) != NULL, "rc %d, message: %s (want %s)", rc,
               msg, fragment);
}

static void test_setup_errors(void) {
  bb_hop h;
  double x0[BB_HOP_MAXVAR];
  bb_sim_model m;
  char msg[256];

  gas_problem(&h, x0);
  h.n = 0;
  expect_refused(&h, x0, BB_ERR_RANGE, "vary: no design variable");

  gas_problem(&h, x0);
  h.var[2] = h.var[0];
  expect_refused(&h, x0, BB_ERR_INVALID, "gas.k is named twice");

  gas_problem(&h, x0);
  h.lower[0] = 5e4;
  expect_refused(&h, x0, BB_ERR_RANGE, "bounds of gas.k: low (50000) must not exceed high");

  gas_problem(&h, x0);
  h.lower[0] = -1.0;
  expect_refused(&h, x0, BB_ERR_NEGATIVE, "bounds of gas.k: low (-1) must be >= 0");

  gas_problem(&h, x0);
  h.upper[1] = HUGE_VAL;
  expect_refused(&h, x0, BB_ERR_NONFINITE, "bounds of gas.attach_x: both must be finite");

  gas_problem(&h, x0);
  h.lower[1] = -0.4; /* |attach| can reach |offset| - |fixed|: a zero-length tendon */
  expect_refused(&h, x0, BB_ERR_GEOMETRY, "gas: bounds: the tendon can reach zero length");

  gas_problem(&h, x0);
  x0[0] = 40000.0;
  expect_refused(&h, x0, BB_ERR_RANGE, "x0: gas.k = 40000 is outside its bounds");

  gas_problem(&h, x0);
  h.duration = 0.5;
  expect_refused(&h, x0, BB_ERR_RANGE, "duration: must be finite and longer than");

  gas_problem(&h, x0);
  BB_CHECK(bb_hop_var_parse("sol.r_m", &h.var[0], msg, sizeof msg) == BB_OK);
  h.lower[0] = 0.0;
  h.upper[0] = 0.05;
  x0[0] = 0.042;
  expect_refused(&h, x0, BB_ERR_NEGATIVE, "bounds of sol.r_m: low (0) must be > 0");

  gas_problem(&h, x0);
  h.duty_max = 0.0;
  expect_refused(&h, x0, BB_ERR_RANGE, "duty_max: must be in (0, 1]");

  /* Run 3 has no GAS; run 1 is held in the air. */
  BB_CHECK(bb_sim_default(&m, 3, NULL, msg, sizeof msg) == BB_OK);
  gas_problem(&h, x0);
  h.model = m;
  expect_refused(&h, x0, BB_ERR_INVALID, "gas.k: the model does not attach gas");
  BB_CHECK(bb_sim_default(&m, 1, NULL, msg, sizeof msg) == BB_OK);
  gas_problem(&h, x0);
  h.model = m;
  expect_refused(&h, x0, BB_ERR_INVALID, "needs a hopper");

  /* A start the simulator cannot run. */
  gas_problem(&h, x0);
  h.model.max_steps = 50;
  expect_refused(&h, x0, BB_ERR_STEPSIZE, "x0: the simulator cannot run the start design");

  /* Not set up. */
  {
    bb_opt_problem p;
    bb_hop_point pt;
    gas_problem(&h, x0);
    BB_CHECK(bb_hop_problem(&h, &p, msg, sizeof msg) == BB_ERR_INVALID);
    BB_CHECK(bb_hop_measure(&h, x0, &pt, msg, sizeof msg) == BB_ERR_INVALID);
  }
}

/* The evaluation against a model edited by hand and simulated directly. */
static void test_eval_is_the_simulation(void) {
  bb_hop h;
  double x0[BB_HOP_MAXVAR], x[3] = {15000.0, -0.05, -0.01}, f, c[BB_HOP_NCON];
  bb_sim_model m = run4();
  bb_sim_metrics met;
  char msg[256];
  int l;
  gas_problem(&h, x0);
  h.duty_max = 0.5;
  h.clearance_min = 0.05;
  h.voltage_max = 20.0;
  BB_CHECK_MSG(bb_hop_setup(&h, x0, msg, sizeof msg) == BB_OK, "%s", msg);
  BB_CHECK(bb_hop_eval(3, x, &f, NULL, BB_HOP_NCON, c, NULL, &h) == BB_OK);
  for (l = 0; l < BB_NLEG; l++) {
    m.legs[l].gas.k = x[0];
    m.legs[l].gas.attach[0] = x[1];
    m.legs[l].gas.attach[1] = x[2];
  }
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_OK);
  BB_CHECK(bb_sim_run(&m, NULL, DURATION, NULL, &met, NULL, NULL, NULL, msg, sizeof msg) ==
           BB_OK);
  BB_CHECK(f == met.energy_leg);
  BB_CHECK(c[BB_HOP_DUTY] == fmax(met.duty_factor[0], met.duty_factor[1]) / 0.5 - 1.0);
  BB_CHECK(c[BB_HOP_CLEARANCE] ==
           1.0 - fmin(met.ground_clearance[0], met.ground_clearance[1]) / 0.05);
  BB_CHECK(c[BB_HOP_VOLTAGE] == met.max_command_voltage / 20.0 - 1.0);
  /* The demand is at least the applied voltage, which saturates at the limit. */
  BB_CHECK(met.max_command_voltage >= met.max_abs_voltage);
  BB_CHECK(met.max_abs_voltage <= m.voltage_limit);
  /* The start is Table III's design: its record is that of the unedited model. */
  m = run4();
  BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_OK);
  BB_CHECK(bb_sim_run(&m, NULL, DURATION, NULL, &met, NULL, NULL, NULL, msg, sizeof msg) ==
           BB_OK);
  BB_CHECK(h.start.rc == BB_OK && h.start.f == met.energy_leg);
  BB_CHECK(h.failure_objective == h.start.f);
  /* A constraint turned off reads -1. */
  h.clearance_min = 0.0;
  h.voltage_max = HUGE_VAL;
  BB_CHECK(bb_hop_eval(3, x, &f, NULL, BB_HOP_NCON, c, NULL, &h) == BB_OK);
  BB_CHECK(c[BB_HOP_CLEARANCE] == -1.0 && c[BB_HOP_VOLTAGE] == -1.0);
}

static void test_failed_design_is_infeasible(void) {
  bb_hop h;
  double x0[BB_HOP_MAXVAR];
  bb_hop_point pt;
  char msg[256] = "";
  int i;
  gas_problem(&h, x0);
  BB_CHECK_MSG(bb_hop_setup(&h, x0, msg, sizeof msg) == BB_OK, "%s", msg);
  h.model.max_steps = 50; /* every run now runs out of steps */
  BB_CHECK(bb_hop_measure(&h, x0, &pt, msg, sizeof msg) == BB_OK);
  BB_CHECK_MSG(pt.rc == BB_ERR_STEPSIZE && strlen(msg) > 0, "rc %d: %s", pt.rc, msg);
  BB_CHECK(pt.f == h.start.f);
  for (i = 0; i < BB_HOP_NCON; i++) BB_CHECK(pt.c[i] == 1.0);
}

static void test_optimization_improves_and_holds(void) {
  bb_hop h;
  double x0[BB_HOP_MAXVAR], x[3];
  bb_opt_problem p;
  bb_opt *o;
  bb_opt_result res;
  bb_hop_point pt;
  char msg[256];
  int i;
  gas_problem(&h, x0);
  BB_CHECK_MSG(bb_hop_setup(&h, x0, msg, sizeof msg) == BB_OK, "%s", msg);
  /* Hop no worse than Table III's design: its own duty factor and clearance as limits. */
  h.duty_max = bb_hop_duty(&h.start.metrics);
  h.clearance_min = bb_hop_clearance(&h.start.metrics);
  BB_CHECK(bb_hop_problem(&h, &p, msg, sizeof msg) == BB_OK);
  BB_CHECK(bb_opt_create(&p, &o, msg, sizeof msg) == BB_OK);
  BB_CHECK(strcmp(bb_opt_get_algorithm(o), "LN_COBYLA") == 0);
  bb_opt_set_maxeval(o, 30);
  memcpy(x, x0, sizeof x);
  BB_CHECK_MSG(bb_opt_run(o, x, &res, msg, sizeof msg) == BB_OK, "%s", msg);
  printf("hop: %s, %zu evaluations, %.2f s: energy %.4g -> %.4g J (%s)\n", res.algorithm,
         res.evaluations, res.seconds, res.f_start, res.f, bb_opt_status_name(res.status));
  BB_CHECK(res.f_start == h.start.f);
  BB_CHECK_MSG(res.f < res.f_start, "%g vs %g", res.f, res.f_start);
  BB_CHECK(res.feasible);
  for (i = 0; i < 3; i++) BB_CHECK(x[i] >= h.lower[i] && x[i] <= h.upper[i]);
  /* A fresh simulation of the answer: the same energy, every constraint holds. */
  BB_CHECK(bb_hop_measure(&h, x, &pt, msg, sizeof msg) == BB_OK && pt.rc == BB_OK);
  BB_CHECK(pt.f == res.f);
  for (i = 0; i < BB_HOP_NCON; i++) BB_CHECK_MSG(pt.c[i] <= 1e-8, "c[%d] = %g", i, pt.c[i]);
  BB_CHECK(bb_hop_duty(&pt.metrics) <= h.duty_max + 1e-8);
  BB_CHECK(bb_hop_clearance(&pt.metrics) >= h.clearance_min * (1.0 - 1e-8));
  bb_opt_free(o);
}

int main(void) {
  BB_RUN(test_names);
  BB_RUN(test_setup_errors);
  BB_RUN(test_eval_is_the_simulation);
  BB_RUN(test_failed_design_is_infeasible);
  BB_RUN(test_optimization_improves_and_holds);
  return tst_summary("test_hop");
}
