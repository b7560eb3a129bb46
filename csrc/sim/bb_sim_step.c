/*
 * The simulator's data block and its step: bb_sim_data, bb_sim_reset, bb_sim_step, and
 * bb_sim_run as one loop over them.
 *
 * A data block holds the current instant (t, x, the control inputs and the evaluation there)
 * and the integrator's front, its last accepted step [t0, t1] with both end points and
 * derivatives (the cubic Hermite interpolant between them is the dense output). Advancing to a
 * time T processes the front up to min(T, t1) (output samples, metrics samples and the
 * consumed energy, all from the interpolant) and takes new steps while T lies beyond the
 * front. A step ends exactly at T only where something may change there that the integrator
 * cannot know: an input held between writes (set-point or voltage modes), a control instant
 * of the callback, the end of a bb_sim_run; otherwise it may end beyond T, and the next call
 * continues from the same front, so that the steps taken do not depend on how the time is cut
 * into calls. An input written between calls restarts the integrator at the current instant
 * (a new front, with the derivative under the new inputs).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

#define MAXS BBS_MAXS

/* ---- initial state ----------------------------------------------------------------------- */

int bb_sim_initial_state(const bb_sim_model *m, double *x, char *errbuf, size_t errlen) {
  int l, j, c;
  if (m == NULL || x == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  if (!m->ready)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "model: call bb_sim_setup first");
  memset(x, 0, (size_t)m->nstate * sizeof(double));
  for (l = 0; l < BB_NLEG; l++) {
    /* Each leg starts where its built-in motion starts (phase offsets included). */
    const double a = 2.0 * 3.14159265358979323846 * m->phase[l];
    double th[BB_NJOINT], thd[BB_NJOINT], rate, ca = cos(a), sa = sin(a), w;
    if (m->trajectory_skew != 0.5)
      bbs_skewed_phase(m->trajectory_skew, m->period, m->phase[l], &ca, &sa, &w);
    bbs_builtin_reference(m, l, 0.0, th, thd);
    for (j = 0; j < BB_NJOINT; j++) {
      bbs_raised_cosine(m->posture_stretched[l][j], m->posture_bent[l][j], ca, sa, 0.0,
                        &x[bbs_q(m, l, j)], &rate);
      x[bbs_th(m, l, j)] = th[j];
      x[bbs_thd(m, l, j)] = thd[j];
      /* The constant rotor states of the other modes: a none motor's structure anchored at
       * the stretched posture's set-point, a direct motor's slots at the joint's angle. */
      if (m->motor_kind[l][j] != BB_MOTOR_SEA) {
        x[bbs_th(m, l, j)] =
            m->motor_kind[l][j] == BB_MOTOR_NONE ? m->theta_stretched[l][j] : x[bbs_q(m, l, j)];
        x[bbs_thd(m, l, j)] = 0.0;
      }
    }
  }
  if (m->trunk_mode != BB_TRUNK_FIXED) { /* x and the pitch stay 0 */
    if (m->trunk_height > 0.0) {
      x[0] = m->trunk_height;
    } else {
      /* Lowest contact point on the ground. */
      double pos[BBS_NCONTACT][2], low = 1e300;
      x[0] = 0.0;
      bbs_contact_points(m, x, pos);
      for (c = 0; c < BBS_NCONTACT; c++)
        if (pos[c][1] < low) low = pos[c][1];
      x[0] = -low;
    }
  }
  return BB_OK;
}

/* ---- checks ------------------------------------------------------------------------------ */

static int check_model(const bb_sim_model *m, char *errbuf, size_t errlen) {
  if (m == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "model: NULL");
  if (!m->ready)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "model: call bb_sim_setup first");
  return BB_OK;
}

static int check_data(const bb_sim_model *m, const bb_sim_data *d, char *errbuf, size_t errlen) {
  int rc;
  if ((rc = check_model(m, errbuf, errlen)) != BB_OK) return rc;
  if (d == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "data: NULL");
  if (d->magic != BBS_DATA_MAGIC)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "data: not initialised (bb_sim_data_init or bb_sim_data_create)");
  if (d->nstate != m->nstate)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "data: made for a model with %d states, this one has %d", d->nstate,
                     m->nstate);
  return BB_OK;
}

/* A duration must be finite and > 0 (BB_ERR_RANGE), and within reach of the steps left at the
 * largest step: one beyond it would only run into max_steps, after a long time for a long
 * duration, so it stops at once (BB_ERR_STEPSIZE, the code of a run out of steps). */
static int check_duration(const bb_sim_model *m, const bb_sim_data *d, const char *name,
                          double dt, char *errbuf, size_t errlen) {
  const long left = m->max_steps - (d ? d->nsteps + d->nrejected : 0);
  const double hmax = bbs_integrator_adaptive(m) ? m->h_max : m->h_fixed;
  if (!(dt > 0.0) || !bbu_finite(dt))
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: must be finite and > 0 (got %g)", name,
                     dt);
  if (dt > (double)left * hmax)
    return bbu_error(BB_ERR_STEPSIZE, errbuf, errlen,
                     "%s: %g s cannot finish within the %ld steps left of max_steps = %d at the "
                     "largest step %s = %g s (at most %g s)", name, dt, left, m->max_steps,
                     bbs_integrator_adaptive(m) ? "h_max" : "h_fixed", hmax, (double)left * hmax);
  return BB_OK;
}

/* ---- samplers ---------------------------------------------------------------------------- */

static int sample_due(const bbs_sampler *sp, double t_end_step, double *tau) {
  if (sp->rate <= 0.0 || sp->next > sp->last) return 0;
  *tau = (double)sp->next / sp->rate;
  return *tau <= t_end_step * (1.0 + 1e-12) + 1e-15;
}

/* The last sample index of the outputs: none beyond t_stop, none beyond the buffer. */
static void output_limit(bb_sim_data *d) {
  const double big = BB_SIM_MAX_SAMPLE; /* beyond any sample index a run reaches */
  d->so.rate = d->have_out ? d->out.rate : 0.0;
  d->so.last = -1;
  if (d->so.rate > 0.0) {
    const double room = (double)d->so.next + (double)(d->out.capacity - d->nout) - 1.0;
    d->so.last = (long)fmin(fmin(big, room), floor(d->t_end * d->so.rate + 1e-9));
  }
}

/* The last sample index of each stream. */
static void sampler_limits(const bb_sim_model *m, bb_sim_data *d) {
  d->sm.rate = m->metrics_rate;
  d->sm.last = (long)fmin(BB_SIM_MAX_SAMPLE, floor(d->t_end * d->sm.rate + 1e-9));
  output_limit(d);
}

/* The budget of an output row into budget: the flows given and the stores at x; NULL
 * without energy_budget (flows NULL), the budget's channels then NaN. */
static const double *budget_row(const bb_sim_model *m, const double *x, const double *flows,
                                double budget[BB_SIM_NBUDGET]) {
  if (!m->energy_budget || flows == NULL) return NULL;
  memcpy(budget, flows, BB_SIM_NBUDGET * sizeof(double));
  bbs_budget_stores(m, x, budget);
  return budget;
}

/* An output row at tau: the consumed energy and the budget's flows up to tau given (flows:
 * NULL without energy_budget, whose channels are then NaN), its stores at x. The energy
 * channel never decreases: it is at least the last row's (a Gauss piece of a step up to a
 * sample can exceed the whole step's by its quadrature error, up to a few uJ;
 * docs/simulator.md). */
static void write_row(const bb_sim_model *m, bb_sim_data *d, double tau, const double *x,
                      const bbs_eval *e, double energy[BB_NLEG][BB_NJOINT],
                      const double *flows) {
  double budget[BB_SIM_NBUDGET];
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      d->energy_row[l][j] = energy[l][j] = fmax(d->energy_row[l][j], energy[l][j]);
  bbs_output_row(m, tau, x, e, (const double(*)[BB_NJOINT])energy,
                 budget_row(m, x, flows, budget), d->out.buffer + d->nout * (size_t)bb_sim_nchannel());
  d->nout++;
  if (d->out.nwritten) *d->out.nwritten = d->nout;
}

/* Samples due at the current instant, from its state and evaluation (time 0; after an output
 * buffer was set). */
static void flush_samples(const bb_sim_model *m, bb_sim_data *d) {
  double tau;
  while (sample_due(&d->so, d->t, &tau)) {
    write_row(m, d, tau, d->x, &d->e, d->energy_now, m->energy_budget ? d->budget_now : NULL);
    d->so.next++;
  }
  while (sample_due(&d->sm, d->t, &tau)) {
    bbs_obs o;
    bbs_observe(m, &d->in, tau, d->x, &o);
    bbs_meter_sample(&d->meter, &d->met, tau, &o);
    d->sm.next++;
  }
}

/* ---- the front --------------------------------------------------------------------------- */

/* The current instant from the front: its end, or the interpolant inside it; the energy up
 * to it (the committed energy and the piece of the front not committed yet). */
static void finish_instant(const bb_sim_model *m, bb_sim_data *d) {
  memcpy(d->energy_now, d->energy, sizeof d->energy);
  memcpy(d->steady_now, d->steady, sizeof d->steady);
  if (m->energy_budget) memcpy(d->budget_now, d->budget, sizeof d->budget);
  if (!d->have_step || d->t >= d->t1) {
    memcpy(d->x, d->x1, (size_t)m->nstate * sizeof(double));
    d->e = d->e1;
    return;
  }
  {
    const double s = (d->t - d->t0) / d->h_front;
    bbs_interpolate(m, d->h_front, s, d->x0, d->f0, d->x1, d->f1, d->x);
    bbs_evaluate(m, &d->in, d->t, d->x, &d->e, NULL);
    if (s > d->s_done)
      bbs_energy_add(m, &d->in, d->t0, d->h_front, d->s_done, s, d->x0, d->f0, d->x1,
                     d->f1, d->energy_now, d->steady_now,
                     m->energy_budget ? d->budget_now : NULL);
  }
}

/* The front's whole piece (piece_energy, piece_steady, piece_budget), once per step. */
static void front_piece(const bb_sim_model *m, bb_sim_data *d) {
  if (d->piece_ready) return;
  memcpy(d->piece_energy, d->energy, sizeof d->energy);
  memcpy(d->piece_steady, d->steady, sizeof d->steady);
  if (m->energy_budget) memcpy(d->piece_budget, d->budget, sizeof d->budget);
  bbs_energy_add(m, &d->in, d->t0, d->h_front, d->s_done, 1.0, d->x0, d->f0, d->x1, d->f1,
                 d->piece_energy, d->piece_steady, m->energy_budget ? d->piece_budget : NULL);
  d->piece_ready = 1;
}

/* Samples and metrics of the front from where its processing stopped up to min(target, t1),
 * and its energy and budget when the whole step is done; the current time moves there. The
 * metrics integrate whole steps (cut only where the integrator restarts and, for the steady
 * window, at metrics_skip), never at an output sample, so that no metric depends on the
 * output rate; a sample's energy and flows are the committed ones plus the piece
 * of the step up to it, which feeds nothing back. The pieces are those of one long call
 * whatever the targets. */
static void process_front(const bb_sim_model *m, bb_sim_data *d, double target) {
  const double h = d->h_front;
  const int whole = d->t1 <= target * (1.0 + 1e-14);
  const double bound = whole ? d->t1 : target;
  double xs[MAXS], tau;
  while (sample_due(&d->so, bound, &tau)) {
    const double frac = fmin(1.0, (tau - d->t0) / h);
    double energy[BB_NLEG][BB_NJOINT], budget[BB_SIM_NBUDGET];
    double *flows = m->energy_budget ? budget : NULL;
    bbs_eval es;
    int l, j;
    memcpy(energy, d->energy, sizeof energy);
    if (flows) memcpy(budget, d->budget, sizeof budget);
    if (frac > d->s_done) {
      bbs_energy_add(m, &d->in, d->t0, h, d->s_done, frac, d->x0, d->f0, d->x1, d->f1,
                     energy, NULL, flows);
      /* Never beyond what the whole step commits, so that the next step's rows can keep
       * the channel monotone and a row at the step's end is the committed energy. */
      front_piece(m, d);
      for (l = 0; l < BB_NLEG; l++)
        for (j = 0; j < BB_NJOINT; j++)
          energy[l][j] = fmin(energy[l][j], d->piece_energy[l][j]);
    }
    bbs_interpolate(m, h, frac, d->x0, d->f0, d->x1, d->f1, xs);
    bbs_evaluate(m, &d->in, tau, xs, &es, NULL);
    write_row(m, d, tau, xs, &es, energy, flows);
    d->so.next++;
  }
  while (sample_due(&d->sm, bound, &tau)) {
    bbs_obs o;
    bbs_interpolate(m, h, (tau - d->t0) / h, d->x0, d->f0, d->x1, d->f1, xs);
    bbs_observe(m, &d->in, tau, xs, &o);
    bbs_meter_sample(&d->meter, &d->met, tau, &o);
    d->sm.next++;
  }
  if (whole) {
    if (d->piece_ready) { /* computed for this step's samples */
      memcpy(d->energy, d->piece_energy, sizeof d->energy);
      memcpy(d->steady, d->piece_steady, sizeof d->steady);
      if (m->energy_budget) memcpy(d->budget, d->piece_budget, sizeof d->budget);
    } else {
      bbs_energy_add(m, &d->in, d->t0, h, d->s_done, 1.0, d->x0, d->f0, d->x1, d->f1,
                     d->energy, d->steady, m->energy_budget ? d->budget : NULL);
    }
    d->s_done = 1.0;
    d->piece_ready = 0;
  }
  d->t = whole ? d->t1 : target;
}

/* Whether new inputs c give every motor the command the inputs in give at their switch: same
 * modes, and per motor an interpolated point (whose segment starts at the reference), the
 * same built-in or tabulated reference, or the same held value. */
static int continues(const bbs_inputs *in, const bb_sim_ctrl *c) {
  const bb_sim_ctrl *o = &in->ctrl;
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const int mode = c->mode[l][j];
      if (mode != o->mode[l][j]) return 0;
      if (mode == BB_CTRL_TRAJECTORY && c->trajectory != o->trajectory) return 0;
      if (mode == BB_CTRL_SETPOINT &&
          (c->theta[l][j] != o->theta[l][j] || c->thetadot[l][j] != o->thetadot[l][j]))
        return 0;
      if (mode == BB_CTRL_VOLTAGE && c->voltage[l][j] != o->voltage[l][j]) return 0;
    }
  return 1;
}

/* A new front at the current instant under the current inputs, the next write expected at
 * t_next (after a reset, or when the inputs changed): no step to interpolate in, the
 * derivative evaluated afresh, unless the inputs continue the old ones at the front's end
 * (then the derivative there is the same, and so is the front). */
static int restart(const bb_sim_model *m, bb_sim_data *d, double t_next) {
  int rc, same;
  if ((rc = bbs_control_check(&d->ctrl, d->msg, BBS_MSGLEN)) != BB_OK) return rc;
  /* A front cut at the current instant: its energy up to here is final. */
  memcpy(d->energy, d->energy_now, sizeof d->energy);
  memcpy(d->steady, d->steady_now, sizeof d->steady);
  if (m->energy_budget) memcpy(d->budget, d->budget_now, sizeof d->budget);
  d->piece_ready = 0;
  same = !d->force_restart && d->have_step && d->t >= d->t1 && continues(&d->in, &d->ctrl);
  bbs_inputs_update(m, &d->in, &d->ctrl, d->t, t_next, d->x);
  d->force_restart = 0;
  if (same) return BB_OK;
  d->nrhs++;
  if (bbs_evaluate(m, &d->in, d->t, d->x, &d->e1, d->f1) != BB_OK)
    return bbu_error(BB_ERR_DIVERGED, d->msg, BBS_MSGLEN,
                     "diverged at t = %g: singular mass matrix", d->t);
  d->e = d->e1;
  d->t0 = d->t1 = d->t;
  memcpy(d->x1, d->x, (size_t)m->nstate * sizeof(double));
  d->have_step = 0;
  d->s_done = 1.0;
  return BB_OK;
}

/* The time of the next control instant, or INFINITY without a callback. */
static double next_control(const bb_sim_model *m, const bb_sim_data *d) {
  return d->control ? (double)d->control_next * m->control_period : INFINITY;
}

/* The time the next step must not pass. */
static double step_stop(const bb_sim_model *m, const bb_sim_data *d, double target) {
  double stop = d->t1 < d->t_stop * (1.0 - 1e-14) ? d->t_stop : INFINITY;
  stop = fmin(stop, next_control(m, d));
  if (d->control || bbs_control_held(&d->in)) stop = fmin(stop, target);
  return stop;
}

/* A rejected step: a smaller trial (a failed or diverging trial step is retried too), unless
 * the step falls below h_min. */
static int reject(const bb_sim_model *m, bb_sim_data *d, double hstep, double errn,
                  const double *err) {
  d->nrejected++;
  d->step.last_rejected = 1;
  d->step.h = bbs_step_after_reject(m, hstep, errn);
  if (d->step.h < m->h_min) {
    char name[64] = "?";
    const int i = bbs_worst_state(m, d->atol, d->x1, err);
    if (i >= 0) bb_sim_state_name(m, i, name, sizeof name);
    return bbu_error(BB_ERR_STEPSIZE, d->msg, BBS_MSGLEN,
                     "step size %g s below h_min = %g s at t = %.6f s (largest error in %s)",
                     d->step.h, m->h_min, d->t1, name);
  }
  return BB_OK;
}

/* The size of the next trial: the controller's, cut at the next stop. A stop within two of
 * the controller's steps is reached in one trial instead (unless the last trial was rejected):
 * with control instants every 1 ms and steps of about 0.85 ms, cutting would leave a sliver
 * step in every period; stretching saves 40 % of the right-hand sides of a 1 kHz callback
 * (benchmarks/bench_control.py), the error control still deciding. Never toward t_stop, the
 * end of a bb_sim_run, whose steps stay those of a run cut at its end. */
static double trial_size(const bb_sim_model *m, const bb_sim_data *d, double target) {
  const double left = step_stop(m, d, target) - d->t1;
  if (left <= 2.0 * d->step.h && !d->step.last_rejected && d->t_stop - d->t1 > left) return left;
  return fmin(d->step.h, left);
}

/* One pass of the integrator's loop from the front: an accepted step (the new front), a
 * rejected one, or a failure. Every pass counts toward max_steps; the progress callback
 * (Ctrl-C in Python) also runs every 256 passes, so a run whose steps shrink without advancing
 * time can still be stopped. */
static int take_step(const bb_sim_model *m, bb_sim_data *d, double target) {
  const double hstep = trial_size(m, d, target);
  const double hsave = d->step.h;
  double xn[MAXS], fn[MAXS], err[MAXS], errn = 1.0;
  bbs_eval en;
  int rc;
  if (d->progress && (d->t1 >= d->next_progress || (++d->npass & 255) == 0)) {
    d->next_progress = d->t1 + 0.02;
    if (d->progress(d->progress_ctx, d->t1, target))
      return bbu_error(BB_ERR_INTERRUPTED, d->msg, BBS_MSGLEN, "interrupted at t = %.6f s",
                       d->t1);
  }
  if (d->nsteps + d->nrejected >= m->max_steps)
    return bbu_error(BB_ERR_STEPSIZE, d->msg, BBS_MSGLEN,
                     "stopped at t = %.6f s after max_steps = %d steps", d->t1, m->max_steps);
  rc = bbs_integrator_step(m, &d->in, d->t1, hstep, d->x1, d->f1, &d->e1, xn, fn, &en,
                           err, &d->nrhs);
  if (rc == BB_OK) rc = bbs_diverged(m, d->t1 + hstep, xn, NULL, 0) ? BB_ERR_DIVERGED : BB_OK;
  if (bbs_integrator_adaptive(m)) {
    errn = rc == BB_OK ? bbs_error_norm(m, &d->e1, d->atol, d->x1, xn, err) : 1e10;
    /* The end's evaluation, when the integrator left it (a failure there rejects the step as
     * a failure at a stage would). */
    if (errn <= 1.0 && bbs_integrator_defers_end(m) &&
        bbs_integrator_end(m, &d->in, d->t1 + hstep, xn, fn, &en, &d->nrhs) != BB_OK)
      errn = 1e10;
    if (!(errn <= 1.0)) return reject(m, d, hstep, errn, err);
  } else if (rc != BB_OK) {
    if (rc == BB_ERR_DIVERGED) rc = bbs_diverged(m, d->t1 + hstep, xn, d->msg, BBS_MSGLEN);
    if (rc == BB_OK)
      rc = bbu_error(BB_ERR_DIVERGED, d->msg, BBS_MSGLEN,
                     "diverged at t = %.6f s: singular mass matrix", d->t1);
    return rc;
  }
  d->nsteps++;
  /* The new front. */
  d->t0 = d->t1;
  d->t1 = d->t0 + hstep;
  d->h_front = hstep;
  memcpy(d->x0, d->x1, (size_t)m->nstate * sizeof(double));
  memcpy(d->f0, d->f1, (size_t)m->nstate * sizeof(double));
  memcpy(d->x1, xn, (size_t)m->nstate * sizeof(double));
  memcpy(d->f1, fn, (size_t)m->nstate * sizeof(double));
  d->e1 = en;
  d->have_step = 1;
  d->s_done = 0.0;
  d->piece_ready = 0;
  bbs_step_after_accept(m, &d->step, hstep, hsave, errn);
  return BB_OK;
}

/* ---- the control callback ---------------------------------------------------------------- */

/* The callback at its instant, when the current time has reached it: it sees the current
 * instant and writes the inputs held until its next call. */
static int control_due(const bb_sim_model *m, bb_sim_data *d) {
  double u[BB_NLEG][BB_NJOINT], tk;
  int l, j, rc;
  if (d->control == NULL) return BB_OK;
  if (d->control_next < 0) d->control_next = (long)ceil(d->t / m->control_period - 1e-9);
  tk = (double)d->control_next * m->control_period;
  if (d->t < tk * (1.0 - 1e-12) - 1e-15) return BB_OK;
  finish_instant(m, d);
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      u[l][j] = d->ctrl.mode[l][j] == BB_CTRL_VOLTAGE ? d->ctrl.voltage[l][j]
                : d->ctrl.mode[l][j] >= BB_CTRL_SETPOINT ? d->ctrl.theta[l][j]
                                                         : 0.0;
  rc = d->control(m, d, u, d->control_user);
  d->control_next++;
  if (rc != 0)
    return bbu_error(BB_ERR_INTERRUPTED, d->msg, BBS_MSGLEN,
                     "interrupted by the control callback at t = %.6f s (it returned %d)", d->t,
                     rc);
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      if (d->ctrl.mode[l][j] == BB_CTRL_VOLTAGE) d->ctrl.voltage[l][j] = u[l][j];
      if (d->ctrl.mode[l][j] == BB_CTRL_SETPOINT || d->ctrl.mode[l][j] == BB_CTRL_INTERPOLATED)
        d->ctrl.theta[l][j] = u[l][j];
    }
  return BB_OK;
}

/* ---- advancing --------------------------------------------------------------------------- */

int bbs_advance(const bb_sim_model *m, bb_sim_data *d, double target) {
  int rc = BB_OK;
  d->msg[0] = '\0';
  while (d->t < target * (1.0 - 1e-14)) {
    if ((rc = control_due(m, d)) != BB_OK) break;
    if ((d->force_restart || memcmp(&d->ctrl, &d->in.ctrl, sizeof d->ctrl) != 0) &&
        (rc = restart(m, d, fmin(target, next_control(m, d)))) != BB_OK)
      break;
    flush_samples(m, d);
    if (d->have_step && d->t < d->t1)
      process_front(m, d, target);
    else if ((rc = take_step(m, d, target)) != BB_OK)
      break;
  }
  finish_instant(m, d);
  return rc;
}

/* ---- the public data API ----------------------------------------------------------------- */

size_t bb_sim_data_size(void) {
  return (sizeof(bb_sim_data) + sizeof(double) - 1) / sizeof(double) * sizeof(double);
}

void bbs_data_init(const bb_sim_model *m, bb_sim_data *d) {
  memset(d, 0, sizeof *d);
  d->magic = BBS_DATA_MAGIC;
  d->nstate = m->nstate;
  bbs_control_builtin(&d->ctrl);
  bbs_control_builtin(&d->in.ctrl);
  d->control = NULL;
  d->control_user = NULL;
  d->progress = NULL;
  d->progress_ctx = NULL;
  d->out.buffer = NULL;
  d->out.nwritten = NULL;
  d->t_stop = INFINITY;
  d->t_end = INFINITY;
}

int bb_sim_data_init(const bb_sim_model *m, void *mem, size_t size, bb_sim_data **d,
                     char *errbuf, size_t errlen) {
  int rc;
  if ((rc = check_model(m, errbuf, errlen)) != BB_OK) return rc;
  if (mem == NULL || d == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "mem, d: NULL");
  if (size < bb_sim_data_size() || (uintptr_t)mem % sizeof(double) != 0)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "mem: needs %zu bytes aligned for double (got %zu bytes at %p)",
                     bb_sim_data_size(), size, mem);
  bbs_data_init(m, (bb_sim_data *)mem);
  *d = (bb_sim_data *)mem;
  rc = bb_sim_reset(m, *d, NULL);
  if (rc != BB_OK) bbu_error(rc, errbuf, errlen, "%s", (*d)->msg);
  return rc;
}

bb_sim_data *bb_sim_data_create(const bb_sim_model *m, char *errbuf, size_t errlen) {
  void *mem;
  bb_sim_data *d = NULL;
  if (check_model(m, errbuf, errlen) != BB_OK) return NULL;
  mem = malloc(bb_sim_data_size());
  if (mem == NULL) {
    bbu_error(BB_ERR_NOMEM, errbuf, errlen, "data: out of memory");
    return NULL;
  }
  if (bb_sim_data_init(m, mem, bb_sim_data_size(), &d, errbuf, errlen) != BB_OK) {
    free(mem);
    return NULL;
  }
  return d;
}

void bb_sim_data_free(bb_sim_data *d) { free(d); }

int bb_sim_reset(const bb_sim_model *m, bb_sim_data *d, const double *x0) {
  double x[MAXS];
  int rc;
  if ((rc = check_data(m, d, d ? d->msg : NULL, BBS_MSGLEN)) != BB_OK) return rc;
  d->msg[0] = '\0';
  /* Everything that can refuse the reset is checked before the block changes, so that a
   * failed reset leaves it as it was (the state, the inputs). */
  if ((rc = bbs_control_check(&d->ctrl, d->msg, BBS_MSGLEN)) != BB_OK) return rc;
  if (x0)
    memcpy(x, x0, (size_t)m->nstate * sizeof(double));
  else if ((rc = bb_sim_initial_state(m, x, d->msg, BBS_MSGLEN)) != BB_OK)
    return rc;
  if ((rc = bbs_diverged(m, 0.0, x, d->msg, BBS_MSGLEN)) != BB_OK) return rc;
  memcpy(d->x, x, (size_t)m->nstate * sizeof(double));
  d->t = 0.0;
  d->nsteps = d->nrejected = d->nrhs = d->npass = 0;
  d->next_progress = 0.0;
  d->control_next = -1;
  memset(&d->met, 0, sizeof d->met);
  memset(d->energy, 0, sizeof d->energy);
  memset(d->energy_now, 0, sizeof d->energy_now);
  memset(d->steady, 0, sizeof d->steady);
  memset(d->steady_now, 0, sizeof d->steady_now);
  memset(d->budget, 0, sizeof d->budget);
  memset(d->budget_now, 0, sizeof d->budget_now);
  memset(d->energy_row, 0, sizeof d->energy_row);
  memset(d->budget_start, 0, sizeof d->budget_start);
  d->piece_ready = 0;
  if (m->energy_budget) bbs_budget_stores(m, d->x, d->budget_start);
  bbs_meter_init(m, &d->meter, &d->met);
  bbs_tolerances(m, d->atol);
  d->nout = 0;
  if (d->have_out && d->out.nwritten) *d->out.nwritten = 0;
  d->so.next = d->sm.next = 0;
  sampler_limits(m, d);
  d->step.h = bbs_integrator_adaptive(m) ? fmin(m->h_max, 1e-4) : m->h_fixed;
  d->step.err_prev = 1.0;
  d->step.last_rejected = 0;
  /* No front to continue: restart evaluates afresh (it fails only for a singular mass matrix;
   * then the next step tries again from the reset state). */
  d->have_step = 0;
  d->t0 = d->t1 = 0.0;
  memcpy(d->x1, d->x, (size_t)m->nstate * sizeof(double));
  if ((rc = restart(m, d, m->control_period)) != BB_OK) {
    d->force_restart = 1;
    return rc;
  }
  /* Interpolated points reach their values at the end of the first step, which is not known
   * yet: the first step starts their segments anew. */
  d->force_restart = bbs_control_held(&d->in);
  return BB_OK;
}

int bb_sim_step(const bb_sim_model *m, bb_sim_data *d, double dt) {
  double target;
  int rc;
  if ((rc = check_data(m, d, d ? d->msg : NULL, BBS_MSGLEN)) != BB_OK) return rc;
  if ((rc = check_duration(m, d, "dt", dt, d->msg, BBS_MSGLEN)) != BB_OK) return rc;
  target = d->t + dt;
  /* Times summed from many increments miss the stop time by their rounding: take it. */
  if (bbu_finite(d->t_stop) && fabs(target - d->t_stop) <= 1e-9 * d->t_stop) target = d->t_stop;
  return bbs_advance(m, d, target);
}

int bb_sim_forward(const bb_sim_model *m, bb_sim_data *d) {
  int rc;
  if ((rc = check_data(m, d, d ? d->msg : NULL, BBS_MSGLEN)) != BB_OK) return rc;
  if ((rc = bbs_control_check(&d->ctrl, d->msg, BBS_MSGLEN)) != BB_OK) return rc;
  {
    bbs_inputs in = d->in;
    bbs_inputs_update(m, &in, &d->ctrl, d->t, d->t + m->control_period, d->x);
    return bbs_evaluate(m, &in, d->t, d->x, &d->e, NULL);
  }
}

int bb_sim_read(const bb_sim_model *m, const bb_sim_data *d, double *row) {
  int rc;
  if ((rc = check_data(m, d, NULL, 0)) != BB_OK) return rc;
  if (row == NULL) return BB_ERR_NULL;
  {
    double budget[BB_SIM_NBUDGET];
    bbs_output_row(m, d->t, d->x, &d->e, d->energy_now, budget_row(m, d->x, d->budget_now, budget),
                   row);
  }
  return BB_OK;
}

double bb_sim_data_time(const bb_sim_data *d) { return d ? d->t : NAN; }

const double *bb_sim_data_state(const bb_sim_data *d) { return d ? d->x : NULL; }

const char *bb_sim_data_error(const bb_sim_data *d) { return d ? d->msg : "data: NULL"; }

bb_sim_ctrl *bb_sim_data_ctrl(bb_sim_data *d) { return d ? &d->ctrl : NULL; }

int bb_sim_data_metrics(const bb_sim_model *m, const bb_sim_data *d, bb_sim_metrics *out) {
  int rc, l, j;
  if ((rc = check_data(m, d, NULL, 0)) != BB_OK) return rc;
  if (out == NULL) return BB_ERR_NULL;
  *out = d->met;
  out->t_end = d->t;
  out->nsteps = d->nsteps;
  out->nrejected = d->nrejected;
  out->nrhs = d->nrhs;
  bbs_meter_finish(&d->meter, out);
  out->energy_leg = 0.0;
  for (j = 0; j < BB_NJOINT; j++) {
    out->energy_joint[j] = 0.0;
    for (l = 0; l < BB_NLEG; l++) {
      out->energy_whole[l][j] = d->energy_now[l][j];
      out->energy_steady[l][j] = d->steady_now[l][j];
      out->energy[l][j] =
          m->energy_window == BB_ENERGY_STEADY ? d->steady_now[l][j] : d->energy_now[l][j];
      out->energy_joint[j] += out->energy[l][j] / BB_NLEG;
    }
    out->energy_leg += out->energy_joint[j];
  }
  if (!m->energy_budget) {
    int k; /* not integrated: NaN, never a number that looks like a budget */
    for (k = 0; k < BB_SIM_NBUDGET; k++) out->budget[k] = out->budget_start[k] = NAN;
  } else {
    /* The budget: flows up to now; stores as their change since the reset. */
    double now[BB_SIM_NBUDGET];
    unsigned char store[BB_SIM_NBUDGET];
    int k;
    bbs_budget_store_mask(store);
    memset(now, 0, sizeof now);
    bbs_budget_stores(m, d->x, now);
    for (k = 0; k < BB_SIM_NBUDGET; k++) {
      out->budget[k] = store[k] ? now[k] - d->budget_start[k] : d->budget_now[k];
      out->budget_start[k] = store[k] ? d->budget_start[k] : 0.0;
    }
  }
  return BB_OK;
}

int bb_sim_set_control(bb_sim_data *d, bb_sim_control_fn fn, void *user) {
  if (d == NULL) return BB_ERR_NULL;
  d->control = fn;
  d->control_user = user;
  d->control_next = -1;
  /* A front computed beyond the current time did not stop at the callback's instants. */
  if (d->have_step && d->t < d->t1) d->force_restart = 1;
  return BB_OK;
}

int bb_sim_set_progress(bb_sim_data *d, bb_sim_progress_fn fn, void *ctx) {
  if (d == NULL) return BB_ERR_NULL;
  d->progress = fn;
  d->progress_ctx = ctx;
  return BB_OK;
}

int bb_sim_set_stop(bb_sim_data *d, double t_stop) {
  if (d == NULL) return BB_ERR_NULL;
  if (isnan(t_stop)) return BB_ERR_NONFINITE;
  d->t_stop = t_stop > 0.0 ? t_stop : INFINITY;
  return BB_OK;
}

int bb_sim_set_output(bb_sim_data *d, const bb_sim_output *out) {
  if (d == NULL) return BB_ERR_NULL;
  if (out == NULL || !(out->rate > 0.0)) {
    if (out && (!(out->rate >= 0.0) || !bbu_finite(out->rate))) return BB_ERR_RANGE;
    d->have_out = 0;
    d->so.rate = 0.0;
    d->so.last = -1;
    return BB_OK;
  }
  if (!bbu_finite(out->rate)) return BB_ERR_RANGE;
  if (out->buffer == NULL || out->nwritten == NULL || *out->nwritten > out->capacity)
    return BB_ERR_INVALID;
  /* The next sample: the same stream continues at the same rate; a new one starts at the
   * first sample time not yet passed, an index that must fit a long (a rate of 1e213 Hz at
   * t = 6 ms was converted unchecked: undefined behaviour). */
  if (!(d->have_out && d->out.rate == out->rate)) {
    const double next = ceil(d->t * out->rate - 1e-9);
    if (!(next <= BB_SIM_MAX_SAMPLE)) return BB_ERR_RANGE;
    d->so.next = (long)next;
  }
  d->out = *out;
  d->have_out = 1;
  d->nout = *out->nwritten;
  output_limit(d);
  return BB_OK;
}

/* ---- the one-call run -------------------------------------------------------------------- */

int bb_sim_run(const bb_sim_model *m, const double *x0, double duration,
               const bb_sim_output *out, bb_sim_metrics *metrics, double *x_end,
               bb_sim_progress_fn progress, void *ctx, char *errbuf, size_t errlen) {
  bb_sim_data d;
  bb_sim_metrics local;
  int rc;
  if ((rc = check_model(m, errbuf, errlen)) != BB_OK) return rc;
  if ((rc = check_duration(m, NULL, "duration", duration, errbuf, errlen)) != BB_OK) return rc;
  if (out && (!(out->rate >= 0.0) || !bbu_finite(out->rate) ||
              (out->rate > 0.0 && (out->buffer == NULL || out->nwritten == NULL))))
    return bbu_error(BB_ERR_INVALID, errbuf, errlen,
                     "out: rate must be >= 0 and a buffer and nwritten given when rate > 0");
  if (metrics == NULL) metrics = &local;
  memset(metrics, 0, sizeof(*metrics));
  if (out && out->nwritten) *out->nwritten = 0;
  bbs_data_init(m, &d);
  d.t_stop = d.t_end = duration;
  if (out && out->rate > 0.0) bb_sim_set_output(&d, out);
  if ((rc = bb_sim_reset(m, &d, x0)) != BB_OK) return bbu_error(rc, errbuf, errlen, "%s", d.msg);
  bb_sim_set_progress(&d, progress, ctx);
  rc = bbs_advance(m, &d, duration);
  bb_sim_data_metrics(m, &d, metrics);
  if (x_end) memcpy(x_end, d.x, (size_t)m->nstate * sizeof(double));
  if (rc != BB_OK) bbu_error(rc, errbuf, errlen, "%s", d.msg);
  return rc;
}
