/*
 * Harness (e): the simulator's step API (include/biobiped/sim.h, "Step by step").
 *
 * Input: a model as in fuzz_sim.c (an experiment, up to five edits of fields or structures,
 * max_steps capped at FZ_MAX_STEPS), then up to FZ_MAX_OPS operations on one data block:
 *   - step by a fuzzed dt (mostly 0.05 to 5 ms; sometimes 0, negative, subnormal, NaN,
 *     infinite, huge);
 *   - write the control inputs of one motor or of all six (any mode, also invalid ones;
 *     set-points, speeds and voltages from the physical ones to 1e308, subnormals, inf, NaN);
 *   - create a trajectory from fuzzed knots and period (or pick one made before, or none) and
 *     make it the block's, optionally with every motor in trajectory mode;
 *   - bb_sim_set_stop at a fuzzed time; bb_sim_reset from the initial state or an edited one;
 *   - install an output buffer (fuzzed rate, capacity and starting row; or none);
 *   - bb_sim_forward; the built-in reference and a trajectory's reference at a fuzzed time;
 *   - install or remove a control callback (writes fuzzed inputs, may stop the step) and a
 *     progress callback (may stop the step).
 * The simulated time of an input is capped at FZ_MAX_TIME (a step that would pass it is
 * skipped, unless the library must refuse it), so that every input runs in well under 1 s.
 * Checks, after every operation:
 *   - every call returns a defined code, the documented one for a bad argument (dt <= 0 or not
 *     finite: BB_ERR_RANGE, the block untouched; bb_sim_set_stop(NaN): BB_ERR_NONFINITE;
 *     bb_sim_set_output: BB_ERR_RANGE for a bad rate, BB_ERR_INVALID for a start row beyond
 *     the buffer); invalid control inputs are refused before the block advances; a failed
 *     step leaves a message (bb_sim_data_error); BB_ERR_INTERRUPTED exactly when a callback
 *     asked for it;
 *   - the time never decreases (except through a successful reset, to 0), and a successful
 *     step ends at t + dt (or at the stop time, when t + dt rounds onto it);
 *   - the state, the observation row (bb_sim_read), the metrics (bb_sim_data_metrics) and
 *     every output row written are finite, the step budget holds (accepted + rejected steps
 *     <= max_steps), no consumed energy is negative, no applied voltage exceeds the supply,
 *     rows are written within the buffer (exactly sized: ASan sees an overrun) at times that
 *     do not decrease; a created trajectory and the built-in reference are finite at any
 *     finite time, and a reference that is returned with BB_OK is finite;
 *   - where the legs may be mirrored (mirror_legs set and the legs identical), the same
 *     operations with both legs evaluated give the same codes, times, states, rows, metrics
 *     and output buffers, bit for bit.
 */
#include "fuzz_common.h"

#define FZ_MAX_STEPS 300 /* max_steps, at most: the step budget of each reset */
#define FZ_MAX_TIME 0.1  /* simulated seconds per input, at most */
#define FZ_MAX_OPS 40
#define FZ_MAX_RESETS 3
#define FZ_MAX_TRAJ 3
#define FZ_MAX_KNOTS 8
#define FZ_MAX_OUT 4
#define FZ_CAPACITY 24   /* rows of an output buffer, at most */
#define FZ_NVAL 8        /* values a control callback cycles through */

enum {
  OP_STEP,
  OP_CTRL,
  OP_TRAJ,
  OP_STOP,
  OP_RESET,
  OP_OUTPUT,
  OP_FORWARD,
  OP_REFERENCE,
  OP_CALLBACK,
  OP_PROGRESS,
  OP_STEP2, /* more steps than anything else */
  OP_STEP3,
  OP_N
};

#define SKIPPED 1 /* the code recorded for a step the harness left out */

typedef struct op {
  int kind;
  double dt;                         /* OP_STEP */
  int motor, mode, what;             /* OP_CTRL: motor 0..5 or 6 (all), fields written */
  double theta, thetadot, voltage;
  int traj, all_traj;                /* OP_TRAJ: index into tr (-1: none) */
  double t;                          /* OP_STOP, OP_REFERENCE */
  int use_x0;                        /* OP_RESET */
  double x0[BB_SIM_MAXSTATE];
  int out_null;                      /* OP_OUTPUT */
  double rate;
  size_t capacity, start;
  int on;                            /* OP_CALLBACK, OP_PROGRESS */
  long stop_after;
  double vals[FZ_NVAL];
} op;

typedef struct input {
  bb_sim_model m;
  int nop, ntraj;
  op ops[FZ_MAX_OPS];
  bb_sim_trajectory *tr[FZ_MAX_TRAJ];
} input;

/* What one pass over the operations did, for the mirrored-legs comparison. */
typedef struct pass {
  const bb_sim_model *m;
  int ns, nch;
  int rc[FZ_MAX_OPS];
  double t[FZ_MAX_OPS];
  double *x, *row;                   /* per operation: ns and nch values */
  bb_sim_metrics me[FZ_MAX_OPS];
  double *buf[FZ_MAX_OUT];
  size_t cap[FZ_MAX_OUT], nwritten[FZ_MAX_OUT];
  int nout;
  /* callbacks */
  const op *cb_op;
  int cb_on;
  long cb_calls, pr_calls, pr_stop_after;
  double cb_last_t, pr_last_t;
  int stop_asked;
} pass;

/* ---- decoding ---------------------------------------------------------------------------- */

static void decode_traj(fz_in *in, input *inp) {
  double t[FZ_MAX_KNOTS], y[FZ_MAX_KNOTS * BB_NMOTOR], period;
  const int n = 1 + fz_byte(in) % FZ_MAX_KNOTS; /* 1: refused */
  char msg[256];
  int i, k;
  bb_sim_trajectory *tr;
  t[0] = (fz_byte(in) & 3) ? 0.0 : fz_real(in, 0.05);
  for (i = 1; i < n; i++)
    t[i] = t[i - 1] + ((fz_byte(in) & 7) ? 1e-3 + 0.05 * fz_byte(in) / 255.0 : fz_real(in, 0.01));
  for (i = 0; i < n; i++) {
    const int each = fz_byte(in) & 1;
    const double v = fz_real(in, 1.0);
    for (k = 0; k < BB_NMOTOR; k++)
      y[i * BB_NMOTOR + k] = each ? fz_real(in, 1.0) : v * (1.0 + 0.1 * k);
  }
  {
    const int p = fz_byte(in) & 3;
    period = p == 0 ? 0.0
             : p == 1 ? t[n - 1] - t[0] + 1e-3 + 0.05 * fz_byte(in) / 255.0
                      : fz_real(in, 0.1);
  }
  msg[0] = '\0';
  tr = bb_sim_trajectory_create(n, t, y, period, msg, sizeof msg);
  FZ_CHECK(tr != NULL || msg[0], "a trajectory refused without a message");
  if (tr == NULL) return;
  /* Finite at and between the knots, before and after them. */
  for (i = -1; i <= 2 * n; i++) {
    double th[BB_NLEG][BB_NJOINT], thd[BB_NLEG][BB_NJOINT];
    const double tt = i < 0 ? t[0] - 1.0
                      : i == 2 * n ? t[n - 1] + 1.0
                      : i % 2 == 0 ? t[i / 2]
                      : i / 2 + 1 < n ? 0.5 * (t[i / 2] + t[i / 2 + 1]) : t[n - 1] + 1e-3;
    bb_sim_trajectory_eval(tr, tt, th, thd);
    FZ_CHECK(fz_finite(&th[0][0], BB_NMOTOR) && fz_finite(&thd[0][0], BB_NMOTOR),
             "trajectory (%d knots, t[0] = %.17g, t[n-1] = %.17g, period %.17g) not finite "
             "at t = %.17g: theta %g, thetadot %g", n, t[0], t[n - 1], period, tt, th[0][0],
             thd[0][0]);
  }
  inp->tr[inp->ntraj++] = tr;
}

static void decode_op(fz_in *in, input *inp, const double *xinit, int *nreset, op *o) {
  const bb_sim_model *m = &inp->m;
  int i, n;
  memset(o, 0, sizeof *o);
  o->kind = fz_byte(in) % OP_N;
  if (o->kind == OP_STEP2 || o->kind == OP_STEP3) o->kind = OP_STEP;
  if (o->kind == OP_RESET && *nreset >= FZ_MAX_RESETS) o->kind = OP_STEP;
  switch (o->kind) {
  case OP_STEP:
    o->dt = (fz_byte(in) & 7) ? 5e-5 + 5e-3 * fz_byte(in) / 255.0 : fz_real(in, 1e-3);
    break;
  case OP_CTRL: {
    const int b = fz_byte(in);
    o->motor = b % 7;
    o->mode = b < 252 ? fz_byte(in) % 5 : (int)fz_u32(in);
    o->what = fz_byte(in);
    o->theta = (o->what & 1) ? fz_real(in, 1.0) : 0.0;
    o->thetadot = (o->what & 2) ? fz_real(in, 10.0) : 0.0;
    o->voltage = (o->what & 4) ? fz_real(in, 24.0) : 0.0;
    break;
  }
  case OP_TRAJ:
    if ((fz_byte(in) & 1) && inp->ntraj < FZ_MAX_TRAJ) {
      const int before = inp->ntraj;
      decode_traj(in, inp);
      o->traj = inp->ntraj > before ? before : -1;
    } else {
      o->traj = fz_byte(in) % (inp->ntraj + 1);
      if (o->traj == inp->ntraj) o->traj = -1;
    }
    o->all_traj = fz_byte(in) & 1;
    break;
  case OP_STOP:
  case OP_REFERENCE:
    o->t = (fz_byte(in) & 3) ? 0.05 * fz_byte(in) / 255.0 : fz_real(in, 0.05);
    if (o->kind == OP_REFERENCE) o->traj = fz_byte(in) % (inp->ntraj + 1) - 1;
    break;
  case OP_RESET:
    (*nreset)++;
    o->use_x0 = fz_byte(in) & 1;
    if (o->use_x0) {
      const int ns = bb_sim_nstate(m);
      memcpy(o->x0, xinit, (size_t)ns * sizeof(double));
      n = fz_byte(in) % 4;
      for (i = 0; i < n; i++) {
        const int k = fz_byte(in) % ns;
        o->x0[k] = fz_near(in, o->x0[k], 0.5);
      }
    }
    break;
  case OP_OUTPUT:
    o->out_null = (fz_byte(in) & 7) == 0;
    o->rate = (fz_byte(in) & 3) ? 1000.0 * (1 + fz_byte(in) % 8) : fz_real(in, 2000.0);
    o->capacity = fz_byte(in) % (FZ_CAPACITY + 1);
    o->start = (fz_byte(in) & 3) ? 0 : fz_byte(in) % (o->capacity + 2);
    break;
  case OP_CALLBACK:
  case OP_PROGRESS:
    o->on = (fz_byte(in) & 3) != 0;
    o->stop_after = (fz_byte(in) & 7) == 0 ? 1 + fz_byte(in) % 8 : 0;
    if (o->kind == OP_CALLBACK)
      for (i = 0; i < FZ_NVAL; i++) o->vals[i] = fz_real(in, 1.0);
    break;
  default:
    break;
  }
}

/* ---- checks ------------------------------------------------------------------------------ */

/* Whether channel i may be NaN: the PD law's references of a motor under a voltage input
 * (documented: "NaN: voltage input"). */
static int may_be_nan(int i) {
  static int ref = -2, refd = -2;
  if (ref == -2) {
    ref = bb_sim_channel_find("theta_des[0][hip]");
    refd = bb_sim_channel_find("thetadot_des[0][hip]");
    FZ_CHECK(ref >= 0 && refd >= 0, "no channel theta_des or thetadot_des");
  }
  return (i >= ref && i < ref + BB_NMOTOR) || (i >= refd && i < refd + BB_NMOTOR);
}

/* A row of channels: finite, but for the references of voltage inputs, which are finite or
 * NaN. Returns the first bad channel, or -1. */
static int bad_channel(const bb_sim_model *m, const double *row, int nch) {
  int i;
  for (i = 0; i < nch; i++)
    if (!isfinite(row[i]) && !(isnan(row[i]) && may_be_nan(i)) && !fz_budget_off_channel(m, i))
      return i;
  return -1;
}

/* Whether the control inputs c can be used (sim.h: bbtControl, bb_sim_ctrl). */
static int ctrl_valid(const bb_sim_ctrl *c) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const int mode = c->mode[l][j];
      if (mode < BB_CTRL_BUILTIN || mode > BB_CTRL_VOLTAGE) return 0;
      if (mode == BB_CTRL_TRAJECTORY && c->trajectory == NULL) return 0;
      if ((mode == BB_CTRL_SETPOINT || mode == BB_CTRL_INTERPOLATED) &&
          !(fabs(c->theta[l][j]) <= BB_MAX_ANGLE && fabs(c->thetadot[l][j]) <= BB_MAX_RATE))
        return 0;
      if (mode == BB_CTRL_VOLTAGE && !isfinite(c->voltage[l][j])) return 0;
    }
  return 1;
}

static void check_metrics(const bb_sim_model *m, const bb_sim_metrics *me, const char *when) {
  const double *e = &me->energy[0][0];
  int i;
  FZ_CHECK(me->nsteps >= 0 && me->nrejected >= 0 && me->nsteps + me->nrejected <= m->max_steps,
           "%s: %ld accepted and %ld rejected steps with max_steps = %d", when, me->nsteps,
           me->nrejected, m->max_steps);
  FZ_CHECK(isfinite(me->t_end) && fz_finite(e, BB_NMOTOR) &&
               fz_finite(me->energy_joint, BB_NJOINT) && isfinite(me->energy_leg) &&
               fz_finite(me->duty_factor, BB_NLEG) && fz_finite(me->ground_clearance, BB_NLEG) &&
               isfinite(me->hop_height) && isfinite(me->peak_grf) &&
               isfinite(me->mean_peak_grf) && fz_finite(&me->max_voltage[0][0], BB_NMOTOR) &&
               fz_finite(&me->time_at_limit[0][0], BB_NMOTOR) &&
               isfinite(me->max_abs_voltage) && isfinite(me->standing_height) &&
               fz_finite(&me->energy_whole[0][0], BB_NMOTOR) &&
               fz_finite(&me->energy_steady[0][0], BB_NMOTOR),
           "%s: metrics not finite (energy %g, max_abs_voltage %g)", when, e[0],
           me->max_abs_voltage);
  FZ_CHECK(isfinite(me->max_command_voltage), "%s: max_command_voltage = %g", when,
           me->max_command_voltage);
  for (i = 0; i < BB_NMOTOR; i++) FZ_CHECK(e[i] >= 0.0, "%s: negative energy %g", when, e[i]);
  FZ_CHECK(me->max_abs_voltage <= m->voltage_limit * (1 + 1e-12),
           "%s: |u| = %g beyond the supply limit %g", when, me->max_abs_voltage,
           m->voltage_limit);
}

/* ---- callbacks --------------------------------------------------------------------------- */

static int control(const bb_sim_model *m, const bb_sim_data *d, double u[BB_NLEG][BB_NJOINT],
                   void *user) {
  pass *p = (pass *)user;
  const double t = bb_sim_data_time(d);
  double row[1024];
  int l, j, rc;
  FZ_CHECK(isfinite(t) && t >= p->cb_last_t, "control callback at t = %.17g after %.17g", t,
           p->cb_last_t);
  p->cb_last_t = t;
  rc = bb_sim_read(m, d, row);
  FZ_CHECK(rc == BB_OK && bad_channel(m, row, p->nch) < 0,
           "the channels in the control callback at t = %.17g: code %d or not finite", t, rc);
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      u[l][j] = p->cb_op->vals[(size_t)(p->cb_calls + BB_NJOINT * l + j) % FZ_NVAL];
  p->cb_calls++;
  if (p->cb_op->stop_after > 0 && p->cb_calls >= p->cb_op->stop_after) {
    p->stop_asked = 1;
    return 1;
  }
  return 0;
}

static int progress(void *ctx, double t, double t_end) {
  pass *p = (pass *)ctx;
  FZ_CHECK(isfinite(t) && t >= p->pr_last_t && t <= t_end * (1 + 1e-12) + 1e-12,
           "progress at t = %.17g after %.17g (heading for %.17g)", t, p->pr_last_t, t_end);
  if (getenv("FZ_TRACE")) fprintf(stderr, "  progress(%.17g, %.17g)\n", t, t_end);
  p->pr_last_t = t;
  p->pr_calls++;
  if (p->pr_stop_after > 0 && p->pr_calls >= p->pr_stop_after) {
    p->stop_asked = 1;
    return 1;
  }
  return 0;
}

/* ---- one pass ---------------------------------------------------------------------------- */

static const char *op_name(int kind) {
  static const char *names[] = {"step", "ctrl", "traj", "stop", "reset", "output", "forward",
                                "reference", "callback", "progress"};
  return kind >= 0 && kind < OP_STEP2 ? names[kind] : "?";
}

/* Run the operations on a new data block of model m, recording what each gives; check the
 * invariants when `check` is set. */
static int run_pass(const input *inp, const bb_sim_model *m, pass *p, int check) {
  const int ns = bb_sim_nstate(m), nch = bb_sim_nchannel();
  bb_sim_data *d;
  char msg[512], when[96];
  size_t out_lo = 0;
  int k, cur_out = -1;
  double t_stop = INFINITY, cur_rate = 0.0;
  p->m = m;
  p->ns = ns;
  p->nch = nch;
  p->cb_last_t = p->pr_last_t = -INFINITY;
  msg[0] = '\0';
  d = bb_sim_data_create(m, msg, sizeof msg);
  if (d == NULL) {
    /* The initial state of a model that set-up accepted may be out of range. */
    FZ_CHECK(msg[0], "bb_sim_data_create: NULL without a message");
    return 0;
  }
  for (k = 0; k < inp->nop; k++) {
    const op *o = &inp->ops[k];
    const double t0 = bb_sim_data_time(d);
    bb_sim_ctrl *c = bb_sim_data_ctrl(d);
    double x_before[BB_SIM_MAXSTATE];
    int rc = BB_OK, l, j;
    snprintf(when, sizeof when, "op %d (%s) at t = %.17g", k, op_name(o->kind), t0);
    memcpy(x_before, bb_sim_data_state(d), (size_t)ns * sizeof(double));
    p->stop_asked = 0;
    switch (o->kind) {
    case OP_STEP: {
      const int bad = !(o->dt > 0.0) || !isfinite(o->dt);
      const int valid = ctrl_valid(c);
      if (!bad && t0 + o->dt > FZ_MAX_TIME && o->dt <= bb_sim_max_duration(m)) {
        rc = SKIPPED;
        break;
      }
      rc = bb_sim_step(m, d, o->dt);
      if (!check) break;
      FZ_CHECK(fz_known_code(rc), "%s: bb_sim_step(%.17g) gave code %d", when, o->dt, rc);
      FZ_CHECK(rc == BB_OK || bb_sim_data_error(d)[0], "%s: code %d without a message", when,
               rc);
      if (bad) {
        FZ_CHECK(rc == BB_ERR_RANGE && bb_sim_data_time(d) == t0 &&
                     memcmp(x_before, bb_sim_data_state(d), (size_t)ns * sizeof(double)) == 0,
                 "%s: dt = %.17g gave code %d and moved the block", when, o->dt, rc);
      }
      FZ_CHECK((rc == BB_ERR_INTERRUPTED) == p->stop_asked,
               "%s: code %d, a callback asked to stop: %d", when, rc, p->stop_asked);
      if (!valid && !p->cb_on) {
        /* (A control callback may make them valid.) */
        FZ_CHECK(bb_sim_data_time(d) == t0,
                 "%s: invalid control inputs, the block advanced to %.17g (code %d)", when,
                 bb_sim_data_time(d), rc);
        FZ_CHECK(rc == BB_OK || rc == BB_ERR_RANGE || rc == BB_ERR_INVALID ||
                     rc == BB_ERR_NONFINITE || rc == BB_ERR_INTERRUPTED ||
                     rc == BB_ERR_STEPSIZE, /* dt beyond the steps left: checked first */
                 "%s: invalid control inputs gave code %d", when, rc);
      }
      if (rc == BB_OK && !bad) {
        const double target = t0 + o->dt, t1 = bb_sim_data_time(d);
        FZ_CHECK(fabs(t1 - target) <= 1e-13 * target ||
                     (isfinite(t_stop) && fabs(t1 - t_stop) <= 1e-9 * t_stop &&
                      fabs(target - t_stop) <= 1e-9 * t_stop),
                 "%s: a step of %.17g ended at %.17g (stop %.17g)", when, o->dt, t1, t_stop);
      }
      break;
    }
    case OP_CTRL:
      for (l = 0; l < BB_NLEG; l++)
        for (j = 0; j < BB_NJOINT; j++) {
          if (o->motor < BB_NMOTOR && o->motor != BB_NJOINT * l + j) continue;
          c->mode[l][j] = o->mode;
          if (o->what & 1) c->theta[l][j] = o->theta;
          if (o->what & 2) c->thetadot[l][j] = o->thetadot;
          if (o->what & 4) c->voltage[l][j] = o->voltage;
        }
      break;
    case OP_TRAJ:
      c->trajectory = o->traj >= 0 ? inp->tr[o->traj] : NULL;
      if (o->all_traj)
        for (l = 0; l < BB_NLEG; l++)
          for (j = 0; j < BB_NJOINT; j++) c->mode[l][j] = BB_CTRL_TRAJECTORY;
      break;
    case OP_STOP:
      rc = bb_sim_set_stop(d, o->t);
      if (check)
        FZ_CHECK(rc == (isnan(o->t) ? BB_ERR_NONFINITE : BB_OK), "%s: set_stop(%.17g): %d",
                 when, o->t, rc);
      if (rc == BB_OK) t_stop = o->t > 0.0 ? o->t : INFINITY;
      break;
    case OP_RESET:
      rc = bb_sim_reset(m, d, o->use_x0 ? o->x0 : NULL);
      if (check && getenv("FZ_TRACE") && o->use_x0)
        for (j = 0; j < ns; j++) fprintf(stderr, "  x0[%d] = %.17g\n", j, o->x0[j]);
      if (rc == BB_OK) p->pr_last_t = p->cb_last_t = -INFINITY;
      if (!check) break;
      FZ_CHECK(fz_known_code(rc) && (rc == BB_OK || bb_sim_data_error(d)[0]),
               "%s: bb_sim_reset gave code %d '%s'", when, rc, bb_sim_data_error(d));
      if (rc == BB_OK) {
        FZ_CHECK(bb_sim_data_time(d) == 0.0, "%s: reset to t = %g", when, bb_sim_data_time(d));
        out_lo = 0;
      }
      break;
    case OP_OUTPUT: {
      bb_sim_output out;
      int expect = BB_OK;
      if (p->nout == FZ_MAX_OUT) break;
      out.rate = o->rate;
      out.capacity = o->capacity;
      /* Exactly capacity rows, so that AddressSanitizer sees a write past the end; NaN
       * everywhere, so that the rows written can be told. */
      out.buffer = malloc(o->capacity > 0 ? o->capacity * (size_t)nch * sizeof(double) : 1);
      if (out.buffer == NULL) break;
      {
        size_t r;
        for (r = 0; r < o->capacity * (size_t)nch; r++) out.buffer[r] = NAN;
      }
      p->buf[p->nout] = out.buffer;
      p->cap[p->nout] = o->capacity;
      p->nwritten[p->nout] = o->start;
      out.nwritten = &p->nwritten[p->nout];
      rc = bb_sim_set_output(d, o->out_null ? NULL : &out);
      if (!o->out_null) {
        if (!(o->rate >= 0.0) || !isfinite(o->rate))
          expect = BB_ERR_RANGE;
        else if (o->rate > 0.0 && o->start > o->capacity)
          expect = BB_ERR_INVALID;
        else if (o->rate > 0.0 && !(cur_out >= 0 && cur_rate == o->rate) &&
                 ceil(t0 * o->rate - 1e-9) > BB_SIM_MAX_SAMPLE)
          expect = BB_ERR_RANGE;
      }
      if (check)
        FZ_CHECK(rc == expect, "%s: bb_sim_set_output(rate %.17g, capacity %zu, row %zu%s): "
                 "%d, expected %d", when, o->rate, o->capacity, o->start,
                 o->out_null ? ", NULL" : "", rc, expect);
      if (rc == BB_OK) {
        cur_out = o->out_null || !(o->rate > 0.0) ? -1 : p->nout;
        cur_rate = o->rate;
        out_lo = o->start;
      }
      p->nout++;
      break;
    }
    case OP_FORWARD:
      rc = bb_sim_forward(m, d);
      if (check) {
        FZ_CHECK(fz_known_code(rc), "%s: bb_sim_forward gave code %d", when, rc);
        FZ_CHECK(rc != BB_OK || ctrl_valid(c), "%s: forward accepted invalid inputs", when);
      }
      break;
    case OP_REFERENCE: {
      double th[BB_NLEG][BB_NJOINT], thd[BB_NLEG][BB_NJOINT];
      rc = bb_sim_builtin_reference(m, o->t, th, thd);
      if (check) {
        FZ_CHECK(rc == (!isfinite(o->t)                          ? BB_ERR_NONFINITE
                        : fabs(o->t) > bb_sim_max_duration(m) ? BB_ERR_RANGE
                                                                 : BB_OK),
                 "%s: bb_sim_builtin_reference(%.17g): %d", when, o->t, rc);
        FZ_CHECK(rc != BB_OK || (fz_finite(&th[0][0], BB_NMOTOR) &&
                                 fz_finite(&thd[0][0], BB_NMOTOR)),
                 "%s: built-in reference at t = %.17g is BB_OK but not finite (%g, %g)", when,
                 o->t, th[0][0], thd[0][0]);
      }
      if (o->traj >= 0 && o->traj < inp->ntraj && isfinite(o->t)) {
        bb_sim_trajectory_eval(inp->tr[o->traj], o->t, th, thd);
        if (check)
          FZ_CHECK(fz_finite(&th[0][0], BB_NMOTOR) && fz_finite(&thd[0][0], BB_NMOTOR),
                   "%s: trajectory %d at t = %.17g not finite", when, o->traj, o->t);
      }
      break;
    }
    case OP_CALLBACK:
      p->cb_op = o;
      p->cb_on = o->on;
      rc = bb_sim_set_control(d, o->on ? control : NULL, p);
      if (check) FZ_CHECK(rc == BB_OK, "%s: bb_sim_set_control: %d", when, rc);
      break;
    case OP_PROGRESS:
      p->pr_calls = 0;
      p->pr_stop_after = o->stop_after;
      rc = bb_sim_set_progress(d, o->on ? progress : NULL, p);
      if (check) FZ_CHECK(rc == BB_OK, "%s: bb_sim_set_progress: %d", when, rc);
      break;
    default:
      break;
    }
    if (check && getenv("FZ_TRACE"))
      fprintf(stderr, "%s: code %d, now t = %.17g (dt %.17g, mode %d, motor %d, t %.17g)\n",
              when, rc, bb_sim_data_time(d), o->dt, o->mode, o->motor, o->t);
    /* The block after any operation. */
    p->rc[k] = rc;
    p->t[k] = bb_sim_data_time(d);
    memcpy(p->x + (size_t)k * (size_t)ns, bb_sim_data_state(d), (size_t)ns * sizeof(double));
    memset(&p->me[k], 0, sizeof p->me[k]);
    {
      const int rr = bb_sim_read(m, d, p->row + (size_t)k * (size_t)nch);
      const int rm = bb_sim_data_metrics(m, d, &p->me[k]);
      if (!check) continue;
      FZ_CHECK(rr == BB_OK && rm == BB_OK, "%s: bb_sim_read %d, bb_sim_data_metrics %d", when,
               rr, rm);
    }
    {
      const double t1 = p->t[k];
      const double *row = p->row + (size_t)k * (size_t)nch;
      FZ_CHECK(isfinite(t1) && t1 >= 0.0, "%s: time %.17g", when, t1);
      FZ_CHECK(t1 >= t0 || (o->kind == OP_RESET && rc == BB_OK),
               "%s: the time went back from %.17g to %.17g (code %d)", when, t0, t1, rc);
      FZ_CHECK(fz_finite(p->x + (size_t)k * (size_t)ns, (size_t)ns),
               "%s: state not finite after code %d", when, rc);
      j = bad_channel(m, row, nch);
      FZ_CHECK(j < 0, "%s: channel %d of the row not finite (%g) after code %d", when, j,
               j < 0 ? 0.0 : row[j], rc);
      check_metrics(m, &p->me[k], when);
      FZ_CHECK(p->me[k].t_end == t1, "%s: metrics t_end %.17g at t = %.17g", when,
               p->me[k].t_end, t1);
    }
    if (cur_out >= 0) {
      const size_t nw = p->nwritten[cur_out];
      const double *b = p->buf[cur_out];
      size_t r;
      FZ_CHECK(nw <= p->cap[cur_out], "%s: %zu rows written into a buffer of %zu", when, nw,
               p->cap[cur_out]);
      for (r = out_lo; r < nw; r++) {
        FZ_CHECK(bad_channel(m, b + r * (size_t)nch, nch) < 0,
                 "%s: output row %zu, channel %d not finite", when, r,
                 bad_channel(m, b + r * (size_t)nch, nch));
        FZ_CHECK(b[r * (size_t)nch] <= p->t[k] * (1 + 1e-12) + 1e-15 &&
                     (r == out_lo || b[r * (size_t)nch] >= b[(r - 1) * (size_t)nch]),
                 "%s: output row %zu at t = %.17g (now %.17g)", when, r, b[r * (size_t)nch],
                 p->t[k]);
      }
    }
  }
  bb_sim_data_free(d);
  return 1;
}

static int pass_alloc(pass *p, int ns, int nch) {
  memset(p, 0, sizeof *p);
  p->x = malloc(FZ_MAX_OPS * (size_t)ns * sizeof(double));
  p->row = malloc(FZ_MAX_OPS * (size_t)nch * sizeof(double));
  return p->x != NULL && p->row != NULL;
}

static void pass_free(pass *p) {
  int i;
  free(p->x);
  free(p->row);
  for (i = 0; i < p->nout; i++) free(p->buf[i]);
}

/* The same operations with both legs evaluated: everything equal bit for bit. */
static void check_mirror(const input *inp, const pass *p1) {
  bb_sim_model m = inp->m;
  const int ns = p1->ns, nch = p1->nch;
  char msg[512];
  pass p2;
  int k, i;
  m.mirror_legs = 0;
  FZ_CHECK(bb_sim_setup(&m, msg, sizeof msg) == BB_OK, "mirror_legs 0 refused: %s", msg);
  if (!pass_alloc(&p2, ns, nch)) {
    pass_free(&p2);
    return;
  }
  run_pass(inp, &m, &p2, 0);
  for (k = 0; k < inp->nop; k++) {
    FZ_CHECK(p1->rc[k] == p2.rc[k] && p1->t[k] == p2.t[k],
             "op %d (%s): mirrored legs give code %d at t = %.17g, both legs %d at %.17g", k,
             op_name(inp->ops[k].kind), p1->rc[k], p1->t[k], p2.rc[k], p2.t[k]);
    FZ_CHECK(memcmp(p1->x + (size_t)k * (size_t)ns, p2.x + (size_t)k * (size_t)ns,
                    (size_t)ns * sizeof(double)) == 0,
             "op %d (%s): mirrored legs change the state", k, op_name(inp->ops[k].kind));
    FZ_CHECK(memcmp(p1->row + (size_t)k * (size_t)nch, p2.row + (size_t)k * (size_t)nch,
                    (size_t)nch * sizeof(double)) == 0,
             "op %d (%s): mirrored legs change the channels", k, op_name(inp->ops[k].kind));
    FZ_CHECK(memcmp(&p1->me[k], &p2.me[k], sizeof p2.me[k]) == 0,
             "op %d (%s): mirrored legs change the metrics", k, op_name(inp->ops[k].kind));
  }
  FZ_CHECK(p1->nout == p2.nout, "mirrored legs: %d output buffers, both legs %d", p1->nout,
           p2.nout);
  for (i = 0; i < p1->nout; i++)
    FZ_CHECK(p1->nwritten[i] == p2.nwritten[i] &&
                 memcmp(p1->buf[i], p2.buf[i], p1->cap[i] * (size_t)nch * sizeof(double)) == 0,
             "mirrored legs change output buffer %d", i);
  pass_free(&p2);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static input inp; /* large; one input at a time */
  double xinit[BB_SIM_MAXSTATE];
  fz_in in;
  pass p;
  char msg[512];
  int experiment, nedit, rc, nreset = 0, i;
  in.p = data;
  in.n = size;
  memset(&inp, 0, sizeof inp);
  rc = fz_model(&in, &inp.m, FZ_MAX_STEPS, &experiment, &nedit, msg, sizeof msg);
  if (rc != BB_OK) return 0;
  rc = bb_sim_initial_state(&inp.m, xinit, msg, sizeof msg);
  FZ_CHECK(rc == BB_OK, "initial state: %s", msg);
  while (in.n > 0 && inp.nop < FZ_MAX_OPS)
    decode_op(&in, &inp, xinit, &nreset, &inp.ops[inp.nop++]);
  if (pass_alloc(&p, bb_sim_nstate(&inp.m), bb_sim_nchannel()) &&
      run_pass(&inp, &inp.m, &p, 1) && inp.m.mirror_legs && inp.m.legs_identical)
    check_mirror(&inp, &p);
  pass_free(&p);
  for (i = 0; i < inp.ntraj; i++) bb_sim_trajectory_free(inp.tr[i]);
  return 0;
}
