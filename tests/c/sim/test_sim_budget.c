/*
 * Tests of the energy budget (csrc/sim/bb_sim_budget.c, BB_SIM_BUDGET in sim.h; docs/energy.md):
 *  - its switch, the model's energy_budget: off (the default), the budget is NaN and every
 *    other metric and channel is the same as with it, bit for bit;
 *  - no metric depends on the output rate (issue 19): the same run sampled at 0, 500 and
 *    1234 Hz gives the same consumed energies, budget and metrics, bit for bit;
 *  - the stores add up to bb_sim_mechanical_energy;
 *  - the first law at every output sample: electrical input = losses + change of the stores,
 *    within 3 rtol of the energy turned over, for runs 0-4, both gear models, a run with
 *    regeneration, and per motor (input = motor losses + rotor kinetic energy + work into the
 *    structure); a passive run (no loss anywhere) conserves the stores' sum;
 *  - the residual shrinks with rtol.
 */
#include <stdlib.h>
#include <string.h>

#include "sim/bb_sim_internal.h"
#include "bb_test.h"

/* Experiment n with the budget on (energy_budget = 1), or as by default (budget 0). */
static bb_sim_model model_budget(int experiment, int budget) {
  bb_sim_model m;
  char msg[512];
  BB_CHECK(bb_sim_default(&m, experiment, NULL, msg, sizeof msg) == BB_OK);
  BB_CHECK(m.energy_budget == 0); /* off by default */
  m.energy_budget = budget;
  BB_CHECK_MSG(bb_sim_setup(&m, msg, sizeof msg) == BB_OK, "%s", msg);
  return m;
}

static bb_sim_model model(int experiment) { return model_budget(experiment, 1); }

static void setup(bb_sim_model *m) {
  char msg[512];
  BB_CHECK_MSG(bb_sim_setup(m, msg, sizeof msg) == BB_OK, "%s", msg);
}

/* A run of duration s sampled at rate (0: none); the rows into *rows (malloc'd, NULL: none). */
static bb_sim_metrics run(const bb_sim_model *m, double duration, double rate, double **rows,
                          size_t *nrows) {
  const size_t cap = (size_t)(duration * rate) + 2;
  bb_sim_metrics me;
  bb_sim_output out;
  size_t n = 0;
  char msg[512];
  double *buf = rate > 0.0 ? malloc(cap * (size_t)bb_sim_nchannel() * sizeof(double)) : NULL;
  out.rate = rate;
  out.buffer = buf;
  out.capacity = cap;
  out.nwritten = &n;
  BB_CHECK_MSG(bb_sim_run(m, NULL, duration, &out, &me, NULL, NULL, NULL, msg, sizeof msg) ==
                   BB_OK, "%s", msg);
  if (rows) {
    *rows = buf;
    *nrows = n;
  } else {
    free(buf);
  }
  return me;
}

/* ---- issue 19: metrics independent of the output rate ----------------------------------- */

static int same(const void *a, const void *b, size_t n) { return memcmp(a, b, n) == 0; }

static void test_rate_independent(void) {
  const double rates[3] = {0.0, 500.0, 1234.0};
  int n, k;
  for (n = 3; n <= 4; n++) {
    bb_sim_model m = model(n);
    bb_sim_metrics ref = run(&m, 2.0, rates[0], NULL, NULL);
    for (k = 1; k < 3; k++) {
      bb_sim_metrics me = run(&m, 2.0, rates[k], NULL, NULL);
      BB_CHECK_MSG(same(me.energy, ref.energy, sizeof me.energy) &&
                       same(me.energy_whole, ref.energy_whole, sizeof me.energy_whole) &&
                       same(me.energy_steady, ref.energy_steady, sizeof me.energy_steady) &&
                       me.energy_leg == ref.energy_leg,
                   "run %d, rate %g: energy %.10f J vs %.10f J at rate 0", n, rates[k],
                   me.energy_leg, ref.energy_leg);
      BB_CHECK_MSG(same(me.budget, ref.budget, sizeof me.budget) &&
                       same(me.budget_start, ref.budget_start, sizeof me.budget_start),
                   "run %d, rate %g: the budget differs", n, rates[k]);
      BB_CHECK(me.nsteps == ref.nsteps && me.duty_factor[0] == ref.duty_factor[0] &&
               me.hop_height == ref.hop_height && me.peak_grf == ref.peak_grf &&
               same(me.max_voltage, ref.max_voltage, sizeof me.max_voltage));
    }
    printf("  run %d: metrics at output rates 0, 500, 1234 Hz identical (%.9f J per leg)\n", n,
           ref.energy_leg);
  }
}

/* ---- the switch: energy_budget ----------------------------------------------------------- */

/* Without energy_budget the budget's metrics and channels are NaN, and every other metric and
 * channel is the one of the run with it, bit for bit: the budget feeds nothing back. */
static void test_switch(void) {
  const int nc = bb_sim_nchannel();
  int n, g, k, rate;
  for (n = 0; n <= 4; n++)
    for (rate = 0; rate <= 1; rate++) {
      bb_sim_model on = model_budget(n, 1), off = model_budget(n, 0);
      double *ron = NULL, *roff = NULL;
      size_t non = 0, noff = 0, r;
      bb_sim_metrics mon = run(&on, 1.0, rate ? 200.0 : 0.0, rate ? &ron : NULL, &non);
      bb_sim_metrics moff = run(&off, 1.0, rate ? 200.0 : 0.0, rate ? &roff : NULL, &noff);
      int nan = 1, finite = 1;
      for (k = 0; k < BB_SIM_NBUDGET; k++) {
        nan = nan && isnan(moff.budget[k]) && isnan(moff.budget_start[k]);
        finite = finite && isfinite(mon.budget[k]) && isfinite(mon.budget_start[k]);
        moff.budget[k] = moff.budget_start[k] = mon.budget[k] = mon.budget_start[k] = 0.0;
      }
      BB_CHECK_MSG(nan && finite, "run %d: the budget is NaN without the switch, finite with it",
                   n);
      BB_CHECK_MSG(same(&mon, &moff, sizeof mon), "run %d, rate %d: the metrics differ", n,
                   rate);
      BB_CHECK(non == noff);
      for (r = 0; r < non && r < noff; r++)
        for (g = 0; g < bb_sim_nchannel_group(); g++) {
          const bb_sim_channel_group *cg = bb_sim_channel_group_at(g);
          const int budget = strncmp(cg->name, "budget_", 7) == 0;
          for (k = cg->first; k < cg->first + cg->rows * cg->cols; k++) {
            const double a = ron[r * (size_t)nc + (size_t)k], b = roff[r * (size_t)nc + (size_t)k];
            if (budget)
              BB_CHECK_MSG(isfinite(a) && isnan(b), "row %zu: %s", r, cg->name);
            else
              BB_CHECK_MSG(same(&a, &b, sizeof a), "run %d row %zu: %s differs", n, r,
                           cg->name);
          }
        }
      free(ron);
      free(roff);
    }
  printf("  runs 0-4, 1 s, metrics only and at 200 Hz: without energy_budget the budget is NaN "
         "and every other metric and channel the same bit for bit\n");
  {
    bb_sim_model m = model(3);
    char msg[512];
    m.energy_budget = 2;
    BB_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_ERR_RANGE &&
             strstr(msg, "energy_budget") != NULL);
  }
}

/* ---- the first law ----------------------------------------------------------------------- */

/* Sums of one sample (a row of budget channels, or the metrics): input, losses, change of the
 * stores (value - start), and the energy turned over (the scale of the bound). */
typedef struct sums {
  double in, loss, store, scale;
} sums;

static sums add_up(const double *b, const double *start) {
  sums s = {0, 0, 0, 0};
  int g, k;
  for (g = 0; g < bb_sim_nbudget_group(); g++) {
    const bb_sim_budget_group *e = bb_sim_budget_group_at(g);
    for (k = e->first; k < e->first + e->rows * e->cols; k++) {
      if (e->role == BB_BUDGET_INPUT) s.in += b[k];
      if (e->role == BB_BUDGET_LOSS) s.loss += b[k];
      if (e->role == BB_BUDGET_STORE) s.store += b[k] - start[k];
      if (e->role != BB_BUDGET_PART) s.scale += fabs(e->role == BB_BUDGET_STORE ? b[k] - start[k] : b[k]);
    }
  }
  return s;
}

/* The budget of a row (flows up to the sample, stores there) in budget order: every entry's
 * channel group budget_NAME holds its elements in the same order. */
static void row_budget(const double *row, double *b) {
  int g, c, k;
  for (g = 0; g < bb_sim_nbudget_group(); g++) {
    const bb_sim_budget_group *e = bb_sim_budget_group_at(g);
    int first = -1;
    for (c = 0; c < bb_sim_nchannel_group(); c++) {
      const bb_sim_channel_group *cg = bb_sim_channel_group_at(c);
      if (strncmp(cg->name, "budget_", 7) == 0 && strcmp(cg->name + 7, e->name) == 0 &&
          cg->rows * cg->cols == e->rows * e->cols)
        first = cg->first;
    }
    BB_CHECK_MSG(first >= 0, "no channel group for budget entry %s", e->name);
    for (k = 0; k < e->rows * e->cols; k++) b[e->first + k] = row[first + k];
  }
}

/* The largest first-law residual of a run over its samples, relative to the energy turned
 * over there (with a floor of 1 mJ), and per motor the same of the motor's own balance. */
typedef struct law {
  double robot, motor;  /* largest |residual| / scale */
  double in_end, neg_end, res_end;
  double channel; /* largest |energy channel - electrical_positive| [J] */
  long nsteps;
} law;

static law first_law(const bb_sim_model *m, double duration) {
  const int nc = bb_sim_nchannel();
  double *rows, b[BB_SIM_NBUDGET];
  size_t n, r;
  law w = {0, 0, 0, 0, 0, 0, 0};
  bb_sim_metrics me = run(m, duration, 200.0, &rows, &n);
  BB_CHECK(n == (size_t)(duration * 200.0 + 0.5) + 1);
  for (r = 0; r < n; r++) {
    const double *row = rows + r * (size_t)nc;
    sums s;
    int l, j;
    row_budget(row, b);
    s = add_up(b, me.budget_start);
    w.robot = fmax(w.robot, fabs(s.in - s.loss - s.store) / fmax(s.scale, 1e-3));
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++) {
#define B(name) b[BB_BUDGET_##name + BB_NJOINT * l + j]
        const double kin = B(rotor_kinetic) - me.budget_start[BB_BUDGET_rotor_kinetic + 3 * l + j];
        const double losses = B(copper) + B(conversion) + B(gear) + B(rotor_viscous) +
                              B(rotor_coulomb);
        const double res = B(electrical) - losses - kin - B(structure_work);
        const double scale = fabs(B(electrical)) + fabs(losses) + fabs(kin) + fabs(B(structure_work));
        w.motor = fmax(w.motor, fabs(res) / fmax(scale, 1e-3));
        /* The parts: positive + negative = net; the positive part is the consumed energy. */
        BB_CHECK(fabs(B(electrical_positive) + B(electrical_negative) - B(electrical)) <=
                 1e-9 * (1.0 + fabs(B(electrical_positive))));
        /* The energy channel is the positive part, kept monotone (within a few uJ). */
        w.channel = fmax(w.channel, fabs(B(electrical_positive) -
                                         row[bb_sim_channel_find("energy[0][hip]") + 3 * l + j]));
#undef B
      }
  }
  {
    /* The last sample is the metrics' budget. */
    double zero[BB_SIM_NBUDGET];
    sums s;
    int k;
    memset(zero, 0, sizeof zero);
    s = add_up(me.budget, zero); /* the metrics hold the stores' changes */
    for (k = 0; k < BB_SIM_NBUDGET; k++)
      BB_CHECK_MSG(fabs(me.budget[k] + me.budget_start[k] - b[k]) <= 1e-9 * (1.0 + fabs(b[k])) ||
                       me.budget_start[k] == 0.0,
                   "element %d", k);
    w.in_end = s.in;
    w.res_end = s.in - s.loss - s.store;
    for (k = 0; k < BB_NMOTOR; k++) w.neg_end += me.budget[BB_BUDGET_electrical_negative + k];
  }
  w.nsteps = me.nsteps;
  free(rows);
  return w;
}

static void test_first_law_runs(void) {
  int n, gear;
  for (gear = BB_GEAR_PAPER; gear <= BB_GEAR_PHYSICAL; gear++)
    for (n = 0; n <= 4; n++) {
      bb_sim_model m = model(n);
      law w;
      m.gear_model = gear;
      setup(&m);
      w = first_law(&m, 1.5);
      BB_CHECK_MSG(w.channel <= 1e-4, "run %d: energy channel %g J off", n, w.channel);
      if (gear == BB_GEAR_PHYSICAL)
        printf("  run %d: the monotone energy channel is within %.1e J of the positive "
               "part\n", n, w.channel);
      BB_CHECK_MSG(w.robot <= 3.0 * m.rtol && w.motor <= 10.0 * m.rtol,
                   "run %d, gear %d: first-law residual %.2e (motors %.2e) of the energy "
                   "turned over, bounds 3 rtol = %.1e (motors 10 rtol)", n, gear, w.robot,
                   w.motor, 3.0 * m.rtol);
      printf("  run %d, %s gear: input %8.3f J (regenerated %7.3f J), residual %+.2e J; "
             "largest over the samples %.2e (motors %.2e) of the energy turned over\n",
             n, gear == BB_GEAR_PAPER ? "paper   " : "physical", w.in_end, w.neg_end,
             w.res_end, w.robot, w.motor);
      /* Runs 3 and 4 regenerate: the negative part of the electrical power is no rounding. */
      if (n >= 3) BB_CHECK(w.neg_end < -5.0);
    }
}

/* The stores of any state add up to the mechanical energy. */
static void test_stores_sum(void) {
  int n;
  for (n = 1; n <= 4; n++) {
    bb_sim_model m = model(n);
    bb_sim_data *d = bb_sim_data_create(&m, NULL, 0);
    double b[BB_SIM_NBUDGET], zero[BB_SIM_NBUDGET], E;
    sums s;
    memset(b, 0, sizeof b);
    memset(zero, 0, sizeof zero);
    BB_CHECK(bb_sim_step(&m, d, 0.6543) == BB_OK);
    BB_CHECK(bb_sim_budget_stores(&m, bb_sim_data_state(d), b) == BB_OK);
    s = add_up(b, zero);
    E = bb_sim_mechanical_energy(&m, bb_sim_data_state(d));
    BB_CHECK_MSG(fabs(s.store - E) <= 1e-12 * (1.0 + fabs(E)), "run %d: %.15g vs %.15g", n,
                 s.store, E);
    bb_sim_data_free(d);
  }
  {
    bb_sim_model raw;
    double b[BB_SIM_NBUDGET], x[BB_SIM_MAXSTATE] = {0};
    memset(&raw, 0, sizeof raw);
    BB_CHECK(bb_sim_budget_stores(&raw, x, b) == BB_ERR_INVALID);
    BB_CHECK(bb_sim_budget_stores(NULL, x, b) == BB_ERR_NULL);
  }
}

/* Every loss zero (no friction anywhere, an ideal gear, no b-SEA damper, no ground, 0 V on
 * motors without back-EMF, so no current): no input, no loss, and the stores' sum is
 * conserved up to the integrator's own dissipation, which shrinks with rtol. */
static double passive(double rtol, double *moved) {
  bb_sim_model m = model(2);
  bb_sim_data *d;
  bb_sim_ctrl *c;
  bb_sim_metrics me;
  double zero[BB_SIM_NBUDGET];
  sums s;
  int l, j, g, k;
  for (l = 0; l < BB_NLEG; l++) {
    for (j = 0; j < BB_NJOINT; j++) {
      m.motor_damping[l][j] = m.motor_coulomb[l][j] = 0.0;
      m.joint_damping[l][j] = m.joint_coulomb[l][j] = 0.0;
      m.motor_efficiency[l][j] = 1.0;
      m.motor_kv[l][j] = 0.0;
    }
    m.legs[l].glil.d = 0.0;
  }
  m.rtol = rtol;
  m.atol = 1e-2 * rtol;
  setup(&m);
  d = bb_sim_data_create(&m, NULL, 0);
  c = bb_sim_data_ctrl(d);
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      c->mode[l][j] = BB_CTRL_VOLTAGE;
      c->voltage[l][j] = 0.0;
    }
  BB_CHECK(bb_sim_step(&m, d, 1.0) == BB_OK && bb_sim_data_metrics(&m, d, &me) == BB_OK);
  memset(zero, 0, sizeof zero);
  s = add_up(me.budget, zero);
  for (g = 0; g < bb_sim_nbudget_group(); g++) {
    const bb_sim_budget_group *e = bb_sim_budget_group_at(g);
    for (k = e->first; k < e->first + e->rows * e->cols; k++)
      if (e->role == BB_BUDGET_LOSS || e->role == BB_BUDGET_INPUT)
        BB_CHECK_MSG(me.budget[k] == 0.0, "%s: %g J", e->name, me.budget[k]);
  }
  bb_sim_data_free(d);
  *moved = s.scale;
  return s.store;
}

static void test_passive(void) {
  double moved, drift[3];
  int k;
  for (k = 0; k < 3; k++) {
    drift[k] = passive(pow(10.0, -6.0 - k), &moved);
    printf("  passive run 2 (1 s, rtol 1e-%d): no input, no loss; the stores' sum changes by "
           "%+.2e J while %.3f J move between them\n", 6 + k, drift[k], moved);
  }
  BB_CHECK_MSG(fabs(drift[2]) <= 1e-6 * moved && fabs(drift[2]) < 0.1 * fabs(drift[0]),
               "drift %g J at rtol 1e-8, %g J at 1e-6", drift[2], drift[0]);
}

/* The residual shrinks with rtol. */
static void test_convergence(void) {
  const int runs[2] = {1, 3};
  int i, k;
  for (i = 0; i < 2; i++) {
    double res[3], mot[3];
    for (k = 0; k < 3; k++) {
      bb_sim_model m = model(runs[i]);
      law w;
      m.rtol = pow(10.0, -3.0 - k);
      setup(&m);
      w = first_law(&m, 1.0);
      res[k] = w.robot;
      mot[k] = w.motor;
    }
    printf("  run %d: motors %.2e %.2e %.2e\n", runs[i], mot[0], mot[1], mot[2]);
    BB_CHECK_MSG(res[2] < 0.2 * res[0] && res[1] < res[0],
                 "run %d: residuals %.2e %.2e %.2e at rtol 1e-3, 1e-4, 1e-5", runs[i], res[0],
                 res[1], res[2]);
    printf("  run %d: largest relative residual %.2e, %.2e, %.2e at rtol 1e-3, 1e-4, 1e-5\n",
           runs[i], res[0], res[1], res[2]);
  }
}

int main(void) {
  BB_RUN(test_switch);
  BB_RUN(test_rate_independent);
  BB_RUN(test_stores_sum);
  BB_RUN(test_first_law_runs);
  BB_RUN(test_passive);
  BB_RUN(test_convergence);
  return tst_summary("test_sim_budget");
}
