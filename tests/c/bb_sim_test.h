/*
 * Helpers shared by the simulator's C tests (tests/c/sim): a preset model, a set-up that must
 * succeed, and whether an output row is finite.
 */
#ifndef BB_SIM_TEST_H
#define BB_SIM_TEST_H

#include <string.h>

#include "biobiped/sim.h"
#include "bb_test.h"

/* The preset of an experiment (bb_sim_default), checked. */
static inline bb_sim_model tst_sim_model(int experiment) {
  bb_sim_model m;
  char msg[512];
  BB_CHECK(bb_sim_default(&m, experiment, NULL, msg, sizeof msg) == BB_OK);
  return m;
}

/* bb_sim_setup, which must succeed (its message otherwise). */
static inline void tst_sim_setup_ok(bb_sim_model *m) {
  char msg[512];
  int rc = bb_sim_setup(m, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_OK, "setup: %s", msg);
}

/* Start x (an initial state of m) away from equilibrium with every link, spring and rotor
 * moving: the joints' speeds set, the motors' angles moved and their speeds set (the u-SEA
 * motors wound up far enough not to reach theta = 0, where |theta| makes the force direction
 * jump). */
static inline void tst_sim_perturb(const bb_sim_model *m, double *x) {
  int i;
  for (i = 0; i < m->nq; i++) x[m->nq + i] = 0.8 * sin(1.0 + i);
  for (i = 0; i < BB_NMOTOR; i++) {
    x[2 * m->nq + i] += i % 3 ? 0.4 : 0.2 * cos(2.0 + i);
    x[2 * m->nq + 6 + i] = 0.5 * sin(3.0 + i);
  }
}

/* Whether channel k is one of the energy budget's (budget_*), NaN while the budget is off
 * (sim.h: energy_budget). */
static inline int tst_budget_channel(int k) {
  char name[64];
  const char *unit;
  bb_sim_channel(k, name, sizeof name, &unit);
  return strncmp(name, "budget_", 7) == 0;
}

/* Whether every channel of an output row is finite, the budget's channels left out. */
static inline int tst_row_finite(const double *row) {
  int k, finite = 1;
  for (k = 0; k < bb_sim_nchannel(); k++)
    if (!tst_budget_channel(k)) finite &= isfinite(row[k]) != 0;
  return finite;
}

#endif
