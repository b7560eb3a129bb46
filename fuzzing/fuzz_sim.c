/*
 * Harness (c): the simulator's set-up and a short run (include/biobiped/sim.h).
 *
 * Input: an experiment (0..4), then edits of the model's fields (through the field table,
 * any field by index or by name, any element) and of the legs' structures, then the run: duration (mostly a few
 * milliseconds), output rate and buffer, an optional edited initial state and a progress
 * callback that may stop the run. max_steps is capped at FZ_MAX_STEPS so every run is short.
 * Checks:
 *   - bb_sim_setup returns a defined code with a message naming a field; the unedited
 *     experiments are valid;
 *   - bb_sim_run returns (a hang is a libFuzzer -timeout), with a defined code and a message
 *     on failure, within its step budget (accepted + rejected steps <= max_steps), calling the
 *     progress callback with finite, non-decreasing times; a stop requested by the callback
 *     gives BB_ERR_INTERRUPTED;
 *   - the output buffer is written within its capacity (ASan sees any overrun of the exactly
 *     sized allocation), and on success the metrics, the samples and the final state are
 *     finite and the run reached its duration;
 *   - where the legs may be mirrored (mirror_legs set and the legs identical), the same run
 *     evaluating both legs gives the same code, metrics, samples and final state, bit for bit.
 */
#include "fuzz_common.h"

#define FZ_MAX_STEPS 400
#define FZ_CAPACITY 24 /* rows of the output buffer, at most */

typedef struct prog {
  long calls, stop_after;
  double last_t;
} prog;

static int progress(void *ctx, double t, double t_end) {
  prog *p = (prog *)ctx;
  FZ_CHECK(isfinite(t) && t >= p->last_t && t <= t_end * (1 + 1e-12) + 1e-12,
           "progress at t = %.17g after %.17g (t_end %.17g)", t, p->last_t, t_end);
  p->last_t = t;
  p->calls++;
  return p->stop_after > 0 && p->calls >= p->stop_after;
}

/* The run again with both legs evaluated (mirror_legs 0): the same code, and on success the
 * same metrics, samples and final state, bit for bit. */
static void check_mirror(const bb_sim_model *mirrored, const double *x0, double duration,
                         const bb_sim_output *out1, long stop_after, int rc1,
                         const bb_sim_metrics *me1, const double *xe1) {
  const size_t nch = (size_t)bb_sim_nchannel();
  bb_sim_model m = *mirrored;
  bb_sim_metrics me;
  bb_sim_output out = *out1;
  prog pr;
  double xe[BB_SIM_MAXSTATE];
  double *buffer = malloc((out.capacity > 0 ? out.capacity : 1) * nch * sizeof(double));
  size_t nwritten = 0;
  char msg[512];
  int rc;
  if (buffer == NULL) return;
  m.mirror_legs = 0;
  FZ_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_OK, "mirror_legs 0 refused: %s", msg);
  out.buffer = buffer;
  out.nwritten = &nwritten;
  pr.calls = 0;
  pr.last_t = -INFINITY;
  pr.stop_after = stop_after;
  memset(&me, 0, sizeof me);
  rc = bb_sim_run(&m, x0, duration, &out, &me, xe, progress, &pr, msg, sizeof msg);
  FZ_CHECK(rc == rc1, "mirrored legs: code %d, both legs evaluated: %d", rc1, rc);
  if (rc == BB_OK && rc1 == BB_OK) {
    FZ_CHECK(memcmp(&me, me1, sizeof me) == 0, "mirrored legs change the metrics");
    FZ_CHECK(nwritten == *out1->nwritten &&
                 memcmp(buffer, out1->buffer, nwritten * nch * sizeof(double)) == 0,
             "mirrored legs change the samples");
    FZ_CHECK(memcmp(xe, xe1, (size_t)m.nstate * sizeof(double)) == 0,
             "mirrored legs change the final state");
  }
  free(buffer);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  double *buffer;
  int nch = bb_sim_nchannel();
  fz_in in;
  bb_sim_model m;
  bb_sim_metrics me;
  bb_sim_output out;
  prog pr;
  double x0[BB_SIM_MAXSTATE], xe[BB_SIM_MAXSTATE], duration;
  size_t nwritten = 0;
  char msg[512];
  int rc, experiment, i, n, use_x0, ns;
  in.p = data;
  in.n = size;
  rc = fz_model(&in, &m, FZ_MAX_STEPS, &experiment, &n, msg, sizeof msg);
  if (rc != BB_OK) return 0;
  ns = bb_sim_nstate(&m);
  FZ_CHECK(ns > 0 && ns <= BB_SIM_MAXSTATE, "nstate %d", ns);

  /* The run: mostly 0.5 to 20.5 ms; sometimes any duration (bb_sim_run must refuse or bound
   * it: the step budget ends any run). */
  duration = (fz_byte(&in) & 7) ? 5e-4 + 0.02 * fz_byte(&in) / 255.0 : fz_real(&in, 0.01);
  out.rate = (fz_byte(&in) & 3) ? 1000.0 : fz_real(&in, 2000.0);
  out.capacity = fz_byte(&in) % (FZ_CAPACITY + 1);
  /* Exactly capacity rows, so that AddressSanitizer sees a write past the end. */
  buffer = malloc((out.capacity > 0 ? out.capacity : 1) * (size_t)nch * sizeof(double));
  if (buffer == NULL) return 0;
  out.buffer = buffer;
  out.nwritten = &nwritten;
  pr.calls = 0;
  pr.last_t = -INFINITY;
  pr.stop_after = (fz_byte(&in) & 7) == 0 ? 1 + fz_byte(&in) % 4 : 0;
  use_x0 = (fz_byte(&in) & 3) == 0;
  if (use_x0) {
    rc = bb_sim_initial_state(&m, x0, msg, sizeof msg);
    FZ_CHECK(rc == BB_OK, "initial state: %s", msg);
    n = fz_byte(&in) % 4;
    for (i = 0; i < n; i++) {
      const int k = fz_byte(&in) % ns;
      x0[k] = fz_near(&in, x0[k], 0.5);
    }
  }
  msg[0] = '\0';
  memset(&me, 0, sizeof me);
  rc = bb_sim_run(&m, use_x0 ? x0 : NULL, duration, &out, &me, xe, progress, &pr, msg,
                  sizeof msg);
  FZ_CHECK(fz_known_code(rc) && (rc == BB_OK || msg[0]), "bb_sim_run: code %d '%s'", rc, msg);
  FZ_CHECK(me.nsteps >= 0 && me.nrejected >= 0 && me.nsteps + me.nrejected <= m.max_steps,
           "%ld accepted and %ld rejected steps with max_steps = %d", me.nsteps, me.nrejected,
           m.max_steps);
  FZ_CHECK(nwritten <= out.capacity, "%zu rows written into a buffer of %zu", nwritten,
           out.capacity);
  if (pr.stop_after > 0 && pr.calls >= pr.stop_after)
    FZ_CHECK(rc == BB_ERR_INTERRUPTED, "a stop from the callback gave code %d", rc);
  if (rc == BB_OK) {
    const double *e = &me.energy[0][0];
    FZ_CHECK(fabs(me.t_end - duration) <= 1e-9 * (1.0 + duration), "ran to %.17g of %.17g s",
             me.t_end, duration);
    FZ_CHECK(fz_finite(e, BB_NMOTOR) && fz_finite(me.energy_joint, BB_NJOINT) &&
                   isfinite(me.energy_leg) && fz_finite(me.duty_factor, BB_NLEG) &&
                   fz_finite(me.ground_clearance, BB_NLEG) && isfinite(me.hop_height) &&
                   isfinite(me.peak_grf) && isfinite(me.max_abs_voltage),
               "metrics not finite after a successful run");
    FZ_CHECK(fz_finite(xe, (size_t)ns), "final state not finite after a successful run");
    FZ_CHECK(fz_rows_finite(&m, buffer, nwritten, nch), "samples not finite");
    for (i = 0; i < BB_NMOTOR; i++) FZ_CHECK(e[i] >= 0.0, "negative consumed energy %g", e[i]);
    FZ_CHECK(me.max_abs_voltage <= m.voltage_limit * (1 + 1e-12), "|u| = %g beyond the "
             "supply limit %g", me.max_abs_voltage, m.voltage_limit);
  }
  if (m.mirror_legs && m.legs_identical) check_mirror(&m, use_x0 ? x0 : NULL, duration, &out,
                                                    pr.stop_after, rc, &me, xe);
  free(buffer);
  return 0;
}
