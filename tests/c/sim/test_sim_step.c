/*
 * Tests of the simulator's data block and its step (csrc/sim/bb_sim_step.c):
 *  - the data API refuses what it cannot use, with the one code for a model not set up;
 *  - stepping in any increments toward a known end takes exactly the steps of bb_sim_run:
 *    the same states, samples and energies, bit for bit (the energy's quadrature is split at
 *    the output samples only, as in one call); without the end known, the last step is
 *    interpolated to the end instead of cut there;
 *  - a data block copied with memcpy continues like the original;
 *  - the duration limit (issue 10, defect 6) and interruption;
 *  - no state is ever subnormal (a relaxing contact spring reached 5e-324 m, and every
 *    operation on it cost a microcode assist).
 */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "sim/bb_sim_internal.h"
#include "bb_test.h"
#include "bb_sim_test.h"

static bb_sim_model model(int experiment) {
  bb_sim_model m;
  char msg[512];
  BB_CHECK(bb_sim_default(&m, experiment, NULL, msg, sizeof msg) == BB_OK);
  BB_CHECK_MSG(bb_sim_setup(&m, msg, sizeof msg) == BB_OK, "%s", msg);
  return m;
}

static double rel(double a, double b) { return fabs(a - b) / fmax(fabs(b), 1e-300); }

static void test_data_api(void) {
  bb_sim_model m = model(3), raw;
  bb_sim_data *d = NULL, *e;
  double x[BB_SIM_MAXSTATE], row[512], *mem;
  char msg[512];
  const size_t size = bb_sim_data_size();
  BB_CHECK(size % sizeof(double) == 0 && size > 1000);
  BB_CHECK(bb_sim_nchannel() < 512);
  /* A model not set up: BB_ERR_INVALID everywhere. */
  BB_CHECK(bb_sim_default(&raw, 3, NULL, msg, sizeof msg) == BB_OK);
  BB_CHECK(bb_sim_data_create(&raw, msg, sizeof msg) == NULL && strstr(msg, "bb_sim_setup"));
  BB_CHECK(bb_sim_derivative(&raw, 0.0, x, x) == BB_ERR_INVALID);
  BB_CHECK(bb_sim_state_name(&raw, 0, msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(bb_sim_initial_state(&raw, x, msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(isnan(bb_sim_mechanical_energy(&raw, x)) && bb_sim_max_duration(&raw) == 0.0);
  BB_CHECK(bb_sim_derivative(NULL, 0.0, x, x) == BB_ERR_NULL);
  /* Caller memory: too small or misaligned is refused; enough works and needs no freeing. */
  mem = malloc(size + sizeof(double));
  BB_CHECK(bb_sim_data_init(&m, mem, size - 8, &d, msg, sizeof msg) == BB_ERR_INVALID);
  BB_CHECK(bb_sim_data_init(&m, (char *)mem + 4, size, &d, msg, sizeof msg) == BB_ERR_INVALID &&
           strstr(msg, "aligned"));
  BB_CHECK(bb_sim_data_init(&m, mem, size, &d, msg, sizeof msg) == BB_OK && (void *)d == mem);
  BB_CHECK(bb_sim_data_time(d) == 0.0 && bb_sim_data_error(d)[0] == '\0');
  BB_CHECK(bb_sim_initial_state(&m, x, msg, sizeof msg) == BB_OK);
  BB_CHECK(memcmp(x, bb_sim_data_state(d), (size_t)m.nstate * sizeof(double)) == 0);
  /* The channels at the current instant: time, hip height. */
  BB_CHECK(bb_sim_read(&m, d, row) == BB_OK);
  BB_CHECK(row[bb_sim_channel_find("t")] == 0.0 && row[bb_sim_channel_find("z")] == x[0]);
  /* Bad steps and states. */
  BB_CHECK(bb_sim_step(&m, d, 0.0) == BB_ERR_RANGE && strstr(bb_sim_data_error(d), "dt: must"));
  BB_CHECK(bb_sim_step(&m, d, NAN) == BB_ERR_RANGE);
  x[3] = NAN;
  BB_CHECK(bb_sim_reset(&m, d, x) == BB_ERR_DIVERGED && strstr(bb_sim_data_error(d), "q[0]"));
  BB_CHECK(bb_sim_reset(&m, d, NULL) == BB_OK);
  /* A block for another model size, and one never initialised. */
  {
    bb_sim_model m1 = model(1); /* the trunk held fixed: 2 states fewer */
    BB_CHECK(bb_sim_step(&m1, d, 1e-3) == BB_ERR_INVALID && strstr(bb_sim_data_error(d), "states"));
    memset(mem, 0, size);
    BB_CHECK(bb_sim_step(&m, d, 1e-3) == BB_ERR_INVALID);
  }
  free(mem);
  e = bb_sim_data_create(&m, msg, sizeof msg);
  BB_CHECK(e != NULL && bb_sim_step(&m, e, 0.01) == BB_OK && fabs(bb_sim_data_time(e) - 0.01) < 1e-15);
  bb_sim_data_free(e);
  bb_sim_data_free(NULL);
}

/* Issue 10, defect 6: a duration the step budget cannot reach stops at once, naming it. */
static void test_duration_limit(void) {
  bb_sim_model m = model(3);
  bb_sim_data *d = bb_sim_data_create(&m, NULL, 0);
  char msg[512];
  int rc;
  BB_CHECK(bb_sim_max_duration(&m) == m.max_steps * m.h_max);
  rc = bb_sim_run(&m, NULL, 1e9, NULL, NULL, NULL, NULL, NULL, msg, sizeof msg);
  BB_CHECK_MSG(rc == BB_ERR_STEPSIZE && strncmp(msg, "duration: 1e+09 s cannot finish", 31) == 0,
               "%d %s", rc, msg);
  BB_CHECK(strstr(msg, "max_steps = 20000000") && strstr(msg, "at most 100000 s"));
  BB_CHECK(bb_sim_step(&m, d, 1e9) == BB_ERR_STEPSIZE && strstr(bb_sim_data_error(d), "dt: "));
  BB_CHECK(bb_sim_data_time(d) == 0.0);
  m.integrator = BB_INT_ROSW_FIXED;
  BB_CHECK(bb_sim_max_duration(&m) == m.max_steps * m.h_fixed);
  bb_sim_data_free(d);
}

/* Run experiment n for `duration` in one call, and step by step in increments of dt, both
 * sampling the outputs at rate; report the largest differences. */
typedef struct compare {
  double state, outputs, energy; /* largest relative differences */
  long steps_run, steps_step;
} compare;

static compare step_vs_run(int n, double duration, double dt, double rate, int known_end) {
  bb_sim_model m = model(n);
  const int nc = bb_sim_nchannel(), ie = bb_sim_channel_find("energy[0][hip]");
  const size_t cap = (size_t)(duration * rate) + 2;
  double *a = calloc(cap * (size_t)nc, sizeof(double)), *b = calloc(cap * (size_t)nc, sizeof(double));
  double xa[BB_SIM_MAXSTATE];
  size_t na = 0, nb = 0, r;
  bb_sim_output oa, ob;
  bb_sim_metrics ma, mb;
  bb_sim_data *d = bb_sim_data_create(&m, NULL, 0);
  compare c = {0, 0, 0, 0, 0};
  char msg[512];
  int i, j, l, k, steps = (int)(duration / dt + 0.5);
  oa.rate = ob.rate = rate;
  oa.buffer = a;
  ob.buffer = b;
  oa.capacity = ob.capacity = cap;
  oa.nwritten = &na;
  ob.nwritten = &nb;
  BB_CHECK(bb_sim_run(&m, NULL, duration, &oa, &ma, xa, NULL, NULL, msg, sizeof msg) == BB_OK);
  BB_CHECK(bb_sim_set_output(d, &ob) == BB_OK);
  if (known_end) BB_CHECK(bb_sim_set_stop(d, duration) == BB_OK);
  BB_CHECK(bb_sim_reset(&m, d, NULL) == BB_OK);
  for (k = 0; k < steps; k++) BB_CHECK(bb_sim_step(&m, d, duration / steps) == BB_OK);
  BB_CHECK(bb_sim_data_metrics(&m, d, &mb) == BB_OK);
  BB_CHECK_MSG(na == nb, "%zu vs %zu rows", na, nb);
  for (i = 0; i < m.nstate; i++)
    c.state = fmax(c.state, fabs(xa[i] - bb_sim_data_state(d)[i]) / (1.0 + fabs(xa[i])));
  for (r = 0; r < na && r < nb; r++)
    for (i = 0; i < nc; i++) {
      const double va = a[r * (size_t)nc + (size_t)i], vb = b[r * (size_t)nc + (size_t)i];
      const int energy_col = i >= ie && i < ie + BB_NMOTOR;
      if (va != vb || isnan(va) != isnan(vb)) {
        if (energy_col)
          c.energy = fmax(c.energy, rel(vb, va));
        else
          c.outputs = fmax(c.outputs, fabs(va - vb) / (1.0 + fabs(va)));
      }
    }
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) c.energy = fmax(c.energy, rel(mb.energy[l][j], ma.energy[l][j]));
  c.steps_run = ma.nsteps;
  c.steps_step = mb.nsteps;
  free(a);
  free(b);
  bb_sim_data_free(d);
  return c;
}

static void test_step_equals_run(void) {
  const double dts[3] = {1e-3, 3.7e-4, 0.05};
  int k, n;
  for (n = 3; n <= 4; n++)
    for (k = 0; k < 3; k++) {
      const compare c = step_vs_run(n, 2.0, dts[k], 100.0, 1);
      BB_CHECK_MSG(c.state == 0.0 && c.outputs == 0.0 && c.steps_run == c.steps_step,
                   "run %d, dt %g: state %g, outputs %g, steps %ld vs %ld", n, dts[k], c.state,
                   c.outputs, c.steps_run, c.steps_step);
      BB_CHECK_MSG(c.energy == 0.0, "run %d, dt %g: energy %g", n, dts[k], c.energy);
      printf("  run %d, 2 s in steps of %g s toward a known end: states, samples and energies "
             "identical to one bb_sim_run, %ld integrator steps both\n", n, dts[k], c.steps_step);
    }
  {
    /* Without the end known, only the last integrator step differs (it is interpolated to the
     * end instead of cut there): within the integrator's tolerance. */
    const compare c = step_vs_run(3, 2.0, 1e-3, 100.0, 0);
    BB_CHECK_MSG(c.state < 1e-3 && c.energy < 1e-3, "state %g energy %g", c.state, c.energy);
    printf("  run 3, 1 ms steps, end not known: largest state difference %.1e, samples %.1e, "
           "energies %.1e\n", c.state, c.outputs, c.energy);
  }
}

/* A copy of a data block (memcpy) continues exactly like the original. */
static void test_copy_and_resume(void) {
  bb_sim_model m = model(4);
  bb_sim_data *a = bb_sim_data_create(&m, NULL, 0);
  void *mem = malloc(bb_sim_data_size());
  bb_sim_data *b = (bb_sim_data *)mem;
  bb_sim_metrics ma, mb;
  BB_CHECK(bb_sim_step(&m, a, 0.7321) == BB_OK);
  memcpy(mem, a, bb_sim_data_size());
  BB_CHECK(bb_sim_step(&m, a, 0.5) == BB_OK && bb_sim_step(&m, b, 0.5) == BB_OK);
  BB_CHECK(memcmp(bb_sim_data_state(a), bb_sim_data_state(b), (size_t)m.nstate * sizeof(double)) == 0);
  bb_sim_data_metrics(&m, a, &ma);
  bb_sim_data_metrics(&m, b, &mb);
  BB_CHECK(ma.energy_leg == mb.energy_leg && ma.nsteps == mb.nsteps);
  bb_sim_data_free(a);
  free(mem);
}

static int stop_at(void *ctx, double t, double t_end) {
  (void)t_end;
  return t >= *(double *)ctx;
}

static void test_interrupt_and_continue(void) {
  bb_sim_model m = model(3);
  bb_sim_data *d = bb_sim_data_create(&m, NULL, 0);
  double when = 0.3;
  BB_CHECK(bb_sim_set_progress(d, stop_at, &when) == BB_OK);
  BB_CHECK(bb_sim_step(&m, d, 1.0) == BB_ERR_INTERRUPTED);
  BB_CHECK(strstr(bb_sim_data_error(d), "interrupted at t = ") != NULL);
  BB_CHECK(bb_sim_data_time(d) >= 0.3 && bb_sim_data_time(d) < 0.33);
  /* The block holds the last good instant: it continues. */
  BB_CHECK(bb_sim_set_progress(d, NULL, NULL) == BB_OK);
  BB_CHECK(bb_sim_step(&m, d, 0.1) == BB_OK && bb_sim_data_error(d)[0] == '\0');
  bb_sim_data_free(d);
}

/* Run 3's heels touch the ground at 2.7 s only, then stay in the air: their tangential springs
 * relax at 400 /s, so their deflections pass below DBL_MIN at about 4.5 s. The integrator sets the
 * step's end to zero there: no instant's state is subnormal, and the deflections end at 0. */
static void test_no_subnormal_state(void) {
  bb_sim_model m = model(3);
  bb_sim_data *d;
  char msg[512];
  int k, i, zero = 0, subnormal = 0;
  BB_CHECK((d = bb_sim_data_create(&m, msg, sizeof msg)) != NULL);
  BB_CHECK(bb_sim_set_stop(d, 10.0) == BB_OK);
  for (k = 0; k < 200; k++) {
    const double *x;
    BB_CHECK_MSG(bb_sim_step(&m, d, 0.05) == BB_OK, "%s", bb_sim_data_error(d));
    x = bb_sim_data_state(d);
    for (i = 0; i < m.nstate; i++) subnormal += x[i] != 0.0 && fabs(x[i]) < DBL_MIN;
    if (k >= 100) zero += x[bbs_slip(&m, 0, 0)] == 0.0 && x[bbs_slip(&m, 1, 0)] == 0.0;
  }
  printf("  run 3, 200 instants: %d subnormal entries; after 5 s both heels' deflections are 0 "
         "at %d of 100\n", subnormal, zero);
  BB_CHECK(subnormal == 0);
  BB_CHECK(zero == 100);
  bb_sim_data_free(d);
}

/* A failed reset leaves the block as it was (found by fuzzing/fuzz_step.c): with inputs that
 * the step refuses (trajectory mode without a trajectory) bb_sim_reset returned BB_ERR_INVALID
 * after it had set the time to 0 and cleared the metrics, leaving the old front in place, and
 * a state that is not finite was copied into the block before it was refused. Now both leave
 * time, state, metrics and front untouched: once the inputs are fixed the block goes on bit for
 * bit like a twin that never saw the failed reset. */
static void test_failed_reset_keeps_block(void) {
  const bb_sim_model m = model(3);
  char msg[256];
  bb_sim_data *d = bb_sim_data_create(&m, msg, sizeof msg);
  bb_sim_data *twin = bb_sim_data_create(&m, msg, sizeof msg);
  const int ns = bb_sim_nstate(&m);
  double x[BB_SIM_MAXSTATE], x0[BB_SIM_MAXSTATE];
  bb_sim_metrics me, me_twin;
  int k, l, j;
  BB_CHECK(bb_sim_step(&m, d, 4.8e-3) == BB_OK && bb_sim_step(&m, twin, 4.8e-3) == BB_OK);
  for (k = 0; k < 2; k++) {
    bb_sim_ctrl *c = bb_sim_data_ctrl(d);
    const double t = bb_sim_data_time(d);
    int rc;
    memcpy(x, bb_sim_data_state(d), (size_t)ns * sizeof(double));
    if (k == 0) {
      for (l = 0; l < BB_NLEG; l++)
        for (j = 0; j < BB_NJOINT; j++) c->mode[l][j] = BB_CTRL_TRAJECTORY;
      rc = bb_sim_reset(&m, d, NULL);
      BB_CHECK_MSG(rc == BB_ERR_INVALID && strstr(bb_sim_data_error(d), "ctrl.trajectory"),
                   "code %d: %s", rc, bb_sim_data_error(d));
      for (l = 0; l < BB_NLEG; l++)
        for (j = 0; j < BB_NJOINT; j++) c->mode[l][j] = BB_CTRL_BUILTIN;
    } else {
      BB_CHECK(bb_sim_initial_state(&m, x0, msg, sizeof msg) == BB_OK);
      x0[3] = NAN;
      rc = bb_sim_reset(&m, d, x0);
      BB_CHECK_MSG(rc == BB_ERR_DIVERGED, "code %d: %s", rc, bb_sim_data_error(d));
    }
    BB_CHECK(bb_sim_data_time(d) == t);
    BB_CHECK(memcmp(x, bb_sim_data_state(d), (size_t)ns * sizeof(double)) == 0);
    BB_CHECK(bb_sim_step(&m, d, 1.1e-3) == BB_OK && bb_sim_step(&m, twin, 1.1e-3) == BB_OK);
  }
  memset(&me, 0, sizeof me);
  memset(&me_twin, 0, sizeof me_twin);
  BB_CHECK(bb_sim_data_metrics(&m, d, &me) == BB_OK);
  BB_CHECK(bb_sim_data_metrics(&m, twin, &me_twin) == BB_OK);
  BB_CHECK(memcmp(&me, &me_twin, sizeof me) == 0);
  BB_CHECK(memcmp(bb_sim_data_state(d), bb_sim_data_state(twin), (size_t)ns * sizeof(double)) ==
           0);
  bb_sim_data_free(d);
  bb_sim_data_free(twin);
}

/* An output buffer installed at time t > 0 with a huge rate (found by fuzzing/fuzz_step.c):
 * bb_sim_set_output converted t * rate to long unchecked (undefined behaviour at 6.5e210, a
 * sample index of LONG_MIN on x86 and BB_OK). A rate whose first sample index would pass
 * BB_SIM_MAX_SAMPLE is refused with BB_ERR_RANGE, the block's output unchanged; up to it the
 * samples are written at their times. */
static void test_output_rate_limit(void) {
  const bb_sim_model m = model(3);
  char msg[256];
  bb_sim_data *d = bb_sim_data_create(&m, msg, sizeof msg);
  const int nch = bb_sim_nchannel();
  double *buf = malloc(4 * (size_t)nch * sizeof(double));
  size_t nw = 0;
  bb_sim_output out;
  const double t = 1e-3;
  BB_CHECK(buf != NULL && bb_sim_step(&m, d, t) == BB_OK);
  out.buffer = buf;
  out.capacity = 4;
  out.nwritten = &nw;
  out.rate = 6.5e210 / t;
  BB_CHECK(bb_sim_set_output(d, &out) == BB_ERR_RANGE);
  out.rate = 1.0001 * BB_SIM_MAX_SAMPLE / t;
  BB_CHECK(bb_sim_set_output(d, &out) == BB_ERR_RANGE);
  BB_CHECK(bb_sim_step(&m, d, 1e-3) == BB_OK && nw == 0);
  out.rate = 1e14; /* sample 2e11 at t = 2 ms, the next every 1e-14 s */
  BB_CHECK(bb_sim_set_output(d, &out) == BB_OK);
  BB_CHECK(bb_sim_step(&m, d, 1e-3) == BB_OK && nw == 4);
  BB_CHECK(fabs(buf[0] - 2e-3) < 1e-15 && fabs(buf[3 * (size_t)nch] - (2e-3 + 3e-14)) < 1e-15);
  free(buf);
  bb_sim_data_free(d);
}

/* A reset to motor angles of 1e306 rad was accepted (found by fuzzing/fuzz_step.c), and the
 * b-SEA's torque k (theta - q) was -inf in the channels. Angles beyond the structures' range
 * BB_MAX_ANGLE (tendon.h) are out of range, like a speed beyond max_speed: BB_ERR_DIVERGED,
 * naming the state; at the range's edge every channel is finite. */
static void test_reset_angle_range(void) {
  const bb_sim_model m = model(3);
  char msg[256], name[64];
  bb_sim_data *d = bb_sim_data_create(&m, msg, sizeof msg);
  double x0[BB_SIM_MAXSTATE], row[512];
  const int idx[2] = {bbs_th(&m, 0, BB_HIP), bbs_q(&m, 1, BB_KNEE)};
  int k, i;
  for (k = 0; k < 2; k++) {
    BB_CHECK(bb_sim_state_name(&m, idx[k], name, sizeof name) == BB_OK);
    for (i = 0; i < 2; i++) {
      int rc, finite = 1;
      BB_CHECK(bb_sim_initial_state(&m, x0, msg, sizeof msg) == BB_OK);
      x0[idx[k]] = i ? -BB_MAX_ANGLE : -9.4e306;
      rc = bb_sim_reset(&m, d, x0);
      if (i == 0) {
        BB_CHECK_MSG(rc == BB_ERR_DIVERGED && strstr(bb_sim_data_error(d), name),
                     "%s = %g: code %d '%s'", name, x0[idx[k]], rc, bb_sim_data_error(d));
        BB_CHECK(bb_sim_run(&m, x0, 1e-3, NULL, NULL, NULL, NULL, NULL, msg, sizeof msg) ==
                 BB_ERR_DIVERGED);
      } else {
        BB_CHECK_MSG(rc == BB_OK, "%s = %g: code %d '%s'", name, x0[idx[k]], rc,
                     bb_sim_data_error(d));
        BB_CHECK(bb_sim_read(&m, d, row) == BB_OK);
        finite &= tst_row_finite(row); /* the budget's channels are NaN while it is off */
        BB_CHECK_MSG(finite, "%s = %g: a channel is not finite", name, x0[idx[k]]);
      }
    }
  }
  bb_sim_data_free(d);
}

int main(void) {
  BB_RUN(test_data_api);
  BB_RUN(test_duration_limit);
  BB_RUN(test_step_equals_run);
  BB_RUN(test_copy_and_resume);
  BB_RUN(test_interrupt_and_continue);
  BB_RUN(test_no_subnormal_state);
  BB_RUN(test_failed_reset_keeps_block);
  BB_RUN(test_output_rate_limit);
  BB_RUN(test_reset_angle_range);
  return tst_summary("test_sim_step");
}
