/*
 * Writes the seed corpus fuzzing/corpus/NAME/seed-* of every harness (make fuzz-seeds): a few
 * meaningful inputs each, in the byte layout the harness reads (fuzz_common.h: a value is a
 * mode byte 0 and its 8 raw bytes, so every seed states its numbers exactly).
 *
 * The seeds: BioBiped1's structures, legs and experiments as they are; the geometries of
 * issue 10 whose length underflowed (refused now); structures at the limits of tendon.h; the
 * simulator inputs of issue 10's endless loop (experiment 3 with the left knee stretched to
 * -1.4 rad, which never returned before the fix) and of its motor chattering at theta = 0; the
 * fit problems of the test suite; operation sequences on the step API and the reproducers of
 * what fuzz_step.c found.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "biobiped/biobiped.h"

static unsigned char buf[4096];
static size_t len;

static void byte(int b) { buf[len++] = (unsigned char)b; }
static void raw(double v) {
  memcpy(buf + len, &v, 8); /* little-endian hosts, as the harnesses read */
  len += 8;
}
static void real(double v) { byte(0), raw(v); }  /* fz_real in raw mode */
static void nonneg(double v) { real(v), byte(1); } /* a positive value of nonneg() */
static void near(double v) { byte(0xA0), real(v); } /* fz_near: replace by v */

static void save(const char *dir, const char *name) {
  char path[512];
  FILE *f;
  snprintf(path, sizeof path, "%s/seed-%s", dir, name);
  f = fopen(path, "wb");
  if (f == NULL || fwrite(buf, 1, len, f) != len) {
    fprintf(stderr, "seeds: cannot write %s\n", path);
    exit(1);
  }
  fclose(f);
  len = 0;
}

/* A simulator field by name (fuzz_sim.c: pick_field). */
static void field_name(const char *name) {
  const size_t n = strlen(name);
  if (bb_sim_field_find(name) == NULL || n >= 32) {
    fprintf(stderr, "seeds: no field %s\n", name);
    exit(1);
  }
  byte(128 + (int)n);
  memcpy(buf + len, name, n);
  len += n;
}

/* ---- structures ------------------------------------------------------------------------- */

static void mono_seed(const char *dir, const char *name, const bb_mono *m, int motor) {
  static const double q[] = {-1.5, -1.0, -0.5, 0.0, 0.3, 3.0, 1e-300, 1e5};
  static const double th[] = {0.0, 0.2, 0.7, 1.2, -0.4, 1e-300, 3.0, 1e5};
  int i;
  byte(motor ? 1 : 2);
  nonneg(m->k);
  if (motor) nonneg(m->r_m);
  real(m->fixed[0]), real(m->fixed[1]), real(m->attach[0]), real(m->attach[1]), real(m->q0);
  raw(0.0);
  byte(8);
  for (i = 0; i < 8; i++) {
    real(q[i]);
    if (motor) real(th[i]);
  }
  byte(1), byte(1);
  save(dir, name);
}

static void biart_seed(const char *dir, const char *name, const bb_biart *b) {
  static const double q[] = {-0.8, -0.3, 0.0, 0.5, 1.0, -2.0, 1e-300, 7.0};
  int i;
  byte(3);
  nonneg(b->k);
  real(b->fixed[0]), real(b->fixed[1]), real(b->offset[0]), real(b->offset[1]);
  real(b->attach[0]), real(b->attach[1]), real(b->q0[0]), real(b->q0[1]);
  raw(0.0);
  byte(8);
  for (i = 0; i < 8; i++) real(q[i]), real(q[7 - i] * 0.5);
  save(dir, name);
}

static void structure_seeds(const char *dir, const bb_preset *p) {
  bb_mono m;
  bb_biart b;
  int i;
  /* The hip b-SEA at its preset and at the limits. */
  byte(0), nonneg(280.0), nonneg(0.2), byte(4);
  for (i = 0; i < 4; i++) real(0.1 * i), real(0.3 - 0.1 * i), real(2.0 * i), real(-1.0);
  save(dir, "bsea");
  byte(0), nonneg(BB_MAX_STIFFNESS), nonneg(BB_MAX_DAMPING), byte(2);
  real(BB_MAX_ANGLE), real(-BB_MAX_ANGLE), real(BB_MAX_RATE), real(-BB_MAX_RATE);
  real(1e300), real(0.0), real(0.0), real(0.0);
  save(dir, "bsea-limits");
  byte(0), nonneg(1e308), nonneg(0.2), byte(0); /* issue 10: accepted before, inf at theta 10 */
  save(dir, "bsea-k1e308");
  bb_preset_mono(p, BB_VAS, 5, 15000.0, -1.0472, &m, NULL, 0);
  mono_seed(dir, "vas", &m, 1);
  bb_preset_mono(p, BB_PL, 3, 8000.0, -1.0472, &m, NULL, 0);
  mono_seed(dir, "pl", &m, 0);
  bb_preset_biart(p, BB_GAS, 1, 1, 8000.0, -0.785, -0.175, &b, NULL, 0);
  biart_seed(dir, "gas", &b);
  /* Issue 10's geometries whose length underflowed, and its pulley of 1e308 m. */
  m.k = 1e4, m.r_m = 0.01, m.fixed[0] = m.fixed[1] = 0.0, m.attach[0] = 1e-200;
  m.attach[1] = 0.0, m.q0 = 0.0;
  mono_seed(dir, "usea-underflow", &m, 1);
  m.r_m = 0.0, m.fixed[0] = 1e-170, m.attach[0] = 0.0, m.attach[1] = 2e-170;
  mono_seed(dir, "passive-underflow", &m, 0);
  bb_preset_mono(p, BB_VAS, 5, 15000.0, -1.0472, &m, NULL, 0);
  m.r_m = 1e308;
  mono_seed(dir, "usea-rm1e308", &m, 1);
  b.fixed[0] = 1e-200, b.fixed[1] = 0.0;
  b.offset[0] = b.offset[1] = b.attach[0] = b.attach[1] = 0.0;
  biart_seed(dir, "biart-underflow", &b);
  /* At the limits: 10 m, k = 1e9, r_m = 1 m, one turn, the shortest length. */
  m.k = BB_MAX_STIFFNESS, m.r_m = BB_MAX_PULLEY, m.fixed[0] = BB_MAX_LENGTH, m.fixed[1] = 0.0;
  m.attach[0] = 0.0, m.attach[1] = BB_MAX_LENGTH - 1.01 * BB_MIN_LENGTH;
  m.q0 = BB_MAX_REST_ANGLE;
  mono_seed(dir, "usea-limits", &m, 1);
  b.k = BB_MAX_STIFFNESS, b.fixed[0] = 0.03, b.fixed[1] = 0.0, b.attach[0] = 0.02;
  b.attach[1] = 0.0, b.offset[0] = 0.0, b.offset[1] = 0.05 + 1.01 * BB_MIN_LENGTH;
  b.q0[0] = -BB_MAX_REST_ANGLE, b.q0[1] = BB_MAX_REST_ANGLE;
  biart_seed(dir, "biart-limits", &b);
}

/* ---- legs --------------------------------------------------------------------------------- */

static void leg_seed(const char *dir, const char *name, int experiment, int edit) {
  /* Three evaluations, each followed by a set-point request of joint i for tau[i] N m, at
   * postures where the u-SEAs are slack at theta = 0 (so the set-points exist). */
  static const double q[3][3] = {{0.1, -0.9, 0.05}, {0.1, -0.3, 0.05}, {-0.2, -0.5, -0.1}};
  static const double th[3] = {0.2, 0.8, 0.4}, tau[3] = {0.0, 5.0, -3.0};
  int i, j;
  byte(experiment);
  byte(0); /* no preset edits */
  if (edit) {
    byte(1), byte(BB_SOL), byte(BB_MONO_R_M), near(1e-6); /* a tiny pulley */
  } else {
    byte(0);
  }
  byte(1), byte(1); /* the enabled mask as set */
  byte(2);          /* three evaluations */
  for (i = 0; i < 3; i++) {
    byte(i == 1), byte(i); /* rates in the second evaluation */
    for (j = 0; j < 3; j++) {
      real(q[i][j]), real(th[j]);
      if (i == 1) real(1.0), real(-2.0);
    }
    real(tau[i]);
  }
  save(dir, name);
}

/* ---- simulator ---------------------------------------------------------------------------- */

/* Experiment e with up to two field elements set (field NULL: none), run for duration_byte /
 * 255 of 20 ms plus 0.5 ms. */
typedef struct edit {
  const char *field;
  int elem;
  double v;
} edit;

static void sim_seed(const char *dir, const char *name, int e, edit a, edit b,
                     int duration_byte) {
  const edit ed[2] = {a, b};
  int i, n = (a.field != NULL) + (b.field != NULL);
  byte(e);
  byte(n);
  for (i = 0; i < n; i++) {
    byte(1), field_name(ed[i].field), byte(ed[i].elem);
    if (bb_sim_field_find(ed[i].field)->kind == 'i')
      byte(1), byte((int)ed[i].v);
    else
      near(ed[i].v);
  }
  byte(1), byte(duration_byte); /* duration */
  byte(1);                      /* output at 1 kHz */
  byte(24);                     /* into 24 rows */
  byte(1);                      /* the callback does not stop the run */
  byte(1);                      /* from the initial state */
  save(dir, name);
}

static void sim_seeds(const char *dir) {
  const edit none = {NULL, 0, 0.0};
  int e;
  char name[32];
  for (e = 0; e <= BB_NEXPERIMENT; e++) {
    snprintf(name, sizeof name, "exp%d", e);
    sim_seed(dir, name, e, none, none, 255);
  }
  /* Issue 10, defect 1: bb_sim_run never returned (it hangs within the first millisecond). */
  {
    const edit knee = {"posture_stretched", 1, -1.4};
    sim_seed(dir, "exp3-knee-1.4-defect1", 3, knee, none, 255);
  }
  /* Its related symptom: an ankle posture at the SOL/TA rest angle chatters about theta = 0. */
  {
    const edit ankle = {"posture_bent", 2, 0.0524}, ankle2 = {"posture_stretched", 5, 0.0524};
    sim_seed(dir, "exp3-ankle-rest", 3, ankle, ankle2, 255);
  }
  /* Runs that end on their step budget: RK4 with a tiny step, a tiny tolerance; the other
   * integrators; dense metrics. */
  {
    const edit rk4 = {"integrator", 0, BB_INT_RK4}, step = {"h_fixed", 0, 1e-9};
    const edit rtol = {"rtol", 0, 1e-14}, dp5 = {"integrator", 0, BB_INT_DP5};
    const edit fixed = {"integrator", 0, BB_INT_ROSW_FIXED}, rate = {"metrics_rate", 0, 1e6};
    sim_seed(dir, "exp4-rk4-tiny-step", 4, rk4, step, 40);
    sim_seed(dir, "exp3-rtol", 3, rtol, none, 40);
    sim_seed(dir, "exp2-dp5", 2, dp5, none, 255);
    sim_seed(dir, "exp3-rosw-fixed", 3, fixed, none, 255);
    sim_seed(dir, "exp3-metrics-rate", 3, rate, none, 40);
  }
}

/* ---- step API (fuzz_step.c) ---------------------------------------------------------------- */

/* Its operations (fuzz_step.c: OP_*, decode_op); each opcode byte is the operation's index. */
enum { S_STEP, S_CTRL, S_TRAJ, S_STOP, S_RESET, S_OUTPUT, S_FORWARD, S_REFERENCE, S_CALLBACK,
       S_PROGRESS };

static void step_model(int e) { byte(e), byte(0); } /* experiment e, no edits */
static void op_step(double dt) { byte(S_STEP), byte(0), real(dt); }           /* exactly dt */
static void op_step_ms(int b) { byte(S_STEP), byte(1), byte(b); } /* 0.05 + 5 b / 255 ms */
/* Motor `motor` (6: all) in mode `mode` with theta, thetadot and voltage written. */
static void op_ctrl(int motor, int mode, double theta, double thetadot, double voltage) {
  byte(S_CTRL), byte(motor), byte(mode), byte(7), real(theta), real(thetadot), real(voltage);
}
static void op_output(double rate, int capacity) {
  byte(S_OUTPUT), byte(1), byte(0), real(rate), byte(capacity), byte(1);
}
/* A trajectory of two knots t0, t1 (all motors 0 then v), clamped, every motor following it. */
static void op_traj2(double t0, double t1, double v) {
  byte(S_TRAJ), byte(1), byte(1), byte(0), real(t0), byte(0), real(t1 - t0);
  byte(0), real(0.0), byte(0), real(v), byte(0), byte(1);
}

static void step_seeds(const char *dir) {
  int e, i;
  char name[32];
  /* Every experiment stepped in pieces, with outputs, a set-point, a voltage and a reset. */
  for (e = 0; e <= BB_NEXPERIMENT; e++) {
    step_model(e);
    op_output(1000.0, 24);
    for (i = 0; i < 4; i++) op_step_ms(40 + 60 * i);
    op_ctrl(6, BB_CTRL_INTERPOLATED, 0.3, 0.0, 0.0);
    op_step_ms(200);
    op_ctrl(1, BB_CTRL_VOLTAGE, 0.0, 0.0, 5.0);
    op_step_ms(255);
    byte(S_FORWARD), byte(S_RESET), byte(0);
    op_step_ms(128);
    snprintf(name, sizeof name, "exp%d", e);
    save(dir, name);
  }
  /* A control callback at 1 kHz writing voltages, a progress callback, a stop time. */
  step_model(3);
  op_ctrl(6, BB_CTRL_VOLTAGE, 0.0, 0.0, 2.0);
  byte(S_CALLBACK), byte(1), byte(1);
  for (i = 0; i < 8; i++) real(1.5 * i - 5.0);
  byte(S_PROGRESS), byte(1), byte(1);
  byte(S_STOP), byte(0), real(0.0075);
  for (i = 0; i < 3; i++) op_step_ms(255);
  save(dir, "exp3-callback-stop");
  /* A trajectory followed by every motor, then the built-in reference at its time. */
  step_model(3);
  op_traj2(0.0, 0.05, 0.2);
  for (i = 0; i < 4; i++) op_step_ms(255);
  byte(S_REFERENCE), byte(1), byte(100), byte(1);
  save(dir, "exp3-trajectory");
  /* The findings of fuzz_step.c (fuzzing/README.md, F6 to F11), as minimal reproducers. */
  step_model(0), byte(S_REFERENCE), byte(0), real(NAN), byte(0);
  save(dir, "F6-reference-nan");
  step_model(3), op_ctrl(6, BB_CTRL_SETPOINT, 1e308, 0.0, 0.0), op_step(1e-3);
  save(dir, "F7-setpoint-1e308");
  step_model(3), op_ctrl(6, BB_CTRL_SETPOINT, 0.0, 1e308, 0.0), op_step(1e-3);
  save(dir, "F7-setpoint-speed-1e308");
  step_model(0), op_step_ms(244), byte(S_TRAJ), byte(0), byte(0), byte(1), byte(S_RESET),
      byte(0);
  save(dir, "F8-reset-without-trajectory");
  step_model(3), op_step_ms(100), byte(S_RESET), byte(1), byte(1), byte(3), near(NAN);
  op_step(1e-3);
  save(dir, "F8-reset-nan-state");
  step_model(3), op_step(6e-3), op_output(1e213, 4), op_step(1e-3);
  save(dir, "F9-output-rate-1e213");
  step_model(3), op_traj2(0.0, 1e300, 1.0), op_step(1e-3);
  save(dir, "F10-trajectory-knots-1e300");
  step_model(3), op_traj2(0.0, 1e-300, 1.0), op_step(1e-3);
  save(dir, "F10-trajectory-knots-1e-300");
  /* Experiment 3 (trunk on the guide: 7 link coordinates), state 14 = theta[0][hip]. */
  step_model(3), byte(S_RESET), byte(1), byte(1), byte(14), near(-9.4e306), op_step(1e-3);
  save(dir, "F11-reset-motor-angle-1e306");
}

/* ---- fit ---------------------------------------------------------------------------------- */

/* One fit: kind, quantity, npoint sample points, the varied parameters and their bounds
 * (lower = value - dlo, upper = value + dhi), the attachment limit r_max (0: none). */
static void fit_seed(const char *dir, const char *name, int kind, int quantity, int npoint,
                     int nvary, const int *vary, const double *dlo, const double *dhi,
                     double r_max) {
  int i;
  byte(kind);
  if (kind == BB_FIT_BIART)
    byte(0), byte(0); /* AP1, AP1 */
  else
    byte(4); /* AP5 */
  byte(0);   /* no edits */
  byte(quantity);
  byte(1), byte(npoint - 1);
  for (i = 0; i < npoint; i++) real(-1.2 + 1.2 * i / npoint), real(0.1 + 0.05 * i);
  for (i = 0; i < 3 * npoint; i++) real(10.0 - i), byte(1), real(1.0);
  byte(1); /* theta / q2 given */
  byte(1); /* weights given */
  byte(nvary);
  for (i = 0; i < nvary; i++) {
    byte(vary[i]), real(dlo[i]), real(dhi[i]), byte(1), byte(1); /* lower bounds stay > 0 */
  }
  if (r_max > 0)
    byte(0), real(0.0364), real(r_max);
  else
    byte(1);
  for (i = 0; i < 2 * nvary; i++) byte(64 + 40 * i);
  save(dir, name);
}

static void fit_seeds(const char *dir) {
  const int vk[4] = {BB_MONO_K, BB_MONO_ATTACH_X, BB_MONO_ATTACH_Y, BB_MONO_Q0};
  const double lk[4] = {5000.0, 0.02, 0.02, 0.5}, hk[4] = {30000.0, 0.02, 0.01, 0.5};
  const int vb[3] = {BB_BIART_K, BB_BIART_ATTACH_X, BB_BIART_Q0_2};
  const double lb[3] = {4000.0, 0.01, 0.3}, hb[3] = {10000.0, 0.01, 0.3};
  const int vr[2] = {BB_MONO_R_M, BB_MONO_K};
  const double lr[2] = {0.02, 1000.0}, hr[2] = {0.02, 1e4};
  fit_seed(dir, "usea-knee", BB_FIT_USEA, BB_FIT_TAU_JOINT, 8, 4, vk, lk, hk, 0.0);
  fit_seed(dir, "usea-knee-radius", BB_FIT_USEA, BB_FIT_STIFFNESS, 5, 3, vk, lk, hk, 0.0665);
  fit_seed(dir, "usea-motor-rm", BB_FIT_USEA, BB_FIT_TAU_MOTOR, 6, 2, vr, lr, hr, 0.0);
  fit_seed(dir, "passive", BB_FIT_PASSIVE, BB_FIT_TAU_JOINT, 4, 2, vk, lk, hk, 0.0);
  fit_seed(dir, "biart", BB_FIT_BIART, BB_FIT_STIFFNESS, 6, 3, vb, lb, hb, 0.0);
}

int main(int argc, char **argv) {
  const char *root = argc > 1 ? argv[1] : "fuzzing/corpus";
  char dir[400];
  bb_preset p;
  bb_preset_default(&p);
  snprintf(dir, sizeof dir, "%s/structures", root);
  structure_seeds(dir, &p);
  snprintf(dir, sizeof dir, "%s/leg", root);
  leg_seed(dir, "exp0", 0, 0);
  leg_seed(dir, "exp3", 3, 0);
  leg_seed(dir, "exp4", 4, 0);
  leg_seed(dir, "exp2-tiny-pulley", 2, 1);
  snprintf(dir, sizeof dir, "%s/sim", root);
  sim_seeds(dir);
  snprintf(dir, sizeof dir, "%s/fit", root);
  fit_seeds(dir);
  snprintf(dir, sizeof dir, "%s/step", root);
  step_seeds(dir);
  printf("seeds written under %s\n", root);
  return 0;
}
