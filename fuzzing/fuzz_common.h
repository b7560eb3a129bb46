/*
 * Shared helpers of the libFuzzer harnesses (fuzzing/README.md): reading typed values from
 * the fuzzer's bytes, and checks that abort with a message (libFuzzer reports an abort as a
 * crash and saves the input).
 *
 * Each harness defines LLVMFuzzerTestOneInput; fuzzing/replay.c gives it a main() for builds
 * without libFuzzer (any C compiler, valgrind).
 */
#ifndef BB_FUZZ_COMMON_H
#define BB_FUZZ_COMMON_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "biobiped/biobiped.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#ifndef PI
#define PI 3.14159265358979323846
#endif

/* The fuzzer's bytes, consumed from the front; past the end every read gives zeros, so any
 * input, however short, is a valid one. */
typedef struct fz_in {
  const uint8_t *p;
  size_t n;
} fz_in;

static inline uint8_t fz_byte(fz_in *in) {
  uint8_t b = 0;
  if (in->n > 0) {
    b = in->p[0];
    in->p++;
    in->n--;
  }
  return b;
}

static inline uint32_t fz_u32(fz_in *in) {
  uint32_t v = 0;
  int i;
  for (i = 0; i < 4; i++) v |= (uint32_t)fz_byte(in) << (8 * i);
  return v;
}

static inline double fz_raw(fz_in *in) {
  uint64_t bits = 0;
  double v;
  int i;
  for (i = 0; i < 8; i++) bits |= (uint64_t)fz_byte(in) << (8 * i);
  memcpy(&v, &bits, sizeof v);
  return v;
}

/* Values at the edges of every range: zero, subnormal, the library's limits and one ulp past
 * them, huge, infinite, NaN. */
static const double fz_special[] = {0.0,
                                    -0.0,
                                    5e-324,
                                    -5e-324,
                                    DBL_MIN,
                                    1e-300,
                                    1e-200,
                                    BB_MIN_LENGTH,
                                    1e-9,
                                    1e-3,
                                    1.0,
                                    -1.0,
                                    PI,
                                    -PI,
                                    BB_MAX_REST_ANGLE,
                                    -BB_MAX_REST_ANGLE,
                                    BB_MAX_LENGTH,
                                    BB_MAX_PULLEY,
                                    BB_MAX_STIFFNESS,
                                    BB_MAX_DAMPING,
                                    BB_MAX_ANGLE,
                                    -BB_MAX_ANGLE,
                                    1.0000000000000002 * BB_MAX_LENGTH,
                                    1.0000000000000002 * BB_MAX_STIFFNESS,
                                    1e10,
                                    1e300,
                                    -1e300,
                                    DBL_MAX,
                                    -DBL_MAX,
                                    INFINITY,
                                    -INFINITY,
                                    NAN};
#define FZ_NSPECIAL (sizeof fz_special / sizeof fz_special[0])

/* A real number near `scale`: a mode byte, then its payload. Mostly physical values (a signed
 * fraction of scale, on a log scale down to 1e-12 of it), sometimes an edge value or raw bits. */
static inline double fz_real(fz_in *in, double scale) {
  const uint8_t mode = fz_byte(in);
  if (mode < 16) return fz_raw(in);
  if (mode < 48) return fz_special[fz_byte(in) % FZ_NSPECIAL];
  {
    const uint32_t u = fz_u32(in);
    const double frac = ((double)(u & 0xFFFFFu) / (double)0xFFFFFu) * 2.0 - 1.0;
    const int decade = (int)((u >> 20) % 13u); /* 0..12: 1 down to 1e-12 of scale */
    return frac * scale * (mode < 160 ? 1.0 : pow(10.0, -(double)decade));
  }
}

/* A non-negative real number near scale. */
static inline double fz_pos(fz_in *in, double scale) {
  const double v = fz_real(in, scale);
  return v < 0 ? -v : v;
}

/* Abort with a message: libFuzzer saves the input as a crash. */
#define FZ_CHECK(cond, ...)                                                                    \
  do {                                                                                         \
    if (!(cond)) {                                                                             \
      fprintf(stderr, "%s:%d: check failed: %s\n  ", __FILE__, __LINE__, #cond);              \
      fprintf(stderr, __VA_ARGS__);                                                            \
      fprintf(stderr, "\n");                                                                   \
      abort();                                                                                 \
    }                                                                                          \
  } while (0)

/* Whether channel i of model m's rows may be NaN as documented: the energy budget's channels
 * (budget_*) while the budget is off (sim.h: energy_budget). */
static inline int fz_budget_off_channel(const bb_sim_model *m, int i) {
  static int first = -2, n = 0;
  if (m->energy_budget) return 0;
  if (first == -2) { /* the budget's channels are one run at the table's end */
    int k;
    first = -1;
    for (k = 0; k < bb_sim_nchannel(); k++) {
      char name[64];
      const char *unit;
      bb_sim_channel(k, name, sizeof name, &unit);
      if (strncmp(name, "budget_", 7) == 0) {
        if (first < 0) first = k;
        n++;
      }
    }
  }
  return first >= 0 && i >= first && i < first + n;
}

/* Whether nrow rows of nch channels of model m are finite (the budget's channels exempt while
 * the budget is off). */
static inline int fz_rows_finite(const bb_sim_model *m, const double *rows, size_t nrow, int nch) {
  size_t r;
  int i;
  for (r = 0; r < nrow; r++)
    for (i = 0; i < nch; i++)
      if (!isfinite(rows[r * (size_t)nch + (size_t)i]) && !fz_budget_off_channel(m, i)) return 0;
  return 1;
}

static inline int fz_finite(const double *v, size_t n) {
  size_t i;
  for (i = 0; i < n; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* A defect found, reported and not yet fixed in a file this harness's author does not own
 * (fuzzing/README.md, "Findings", Fn): the harness steps over inputs that show it, so that it
 * keeps finding new ones, unless built with -DFZ_STRICT (make fuzz FUZZ_DEFS=-DFZ_STRICT),
 * which turns every such exclusion off. */
#ifdef FZ_STRICT
#define FZ_KNOWN(id, cond) 0
#else
#define FZ_KNOWN(id, cond) (cond)
#endif

/* A result code the library defines. */
static inline int fz_known_code(int rc) { return rc <= 0 && rc >= BB_ERR_INVALID; }

/* A new value for a parameter whose current value is old (typical magnitude scale): mostly a
 * change of old, sometimes a value from scratch. */
static inline double fz_near(fz_in *in, double old, double scale) {
  const uint8_t how = fz_byte(in);
  const double mag = fabs(old) > 0.0 ? fabs(old) : scale;
  if (how < 96) return old + fz_real(in, mag);
  if (how < 160) return old * (1.0 + fz_real(in, 1.0));
  return fz_real(in, scale);
}

/* Mutate one parameter of one structure of a leg, by index: the b-SEA's k or d, a
 * monoarticular tendon's or a biarticular one's bbtMonoParam / bbtBiartParam. The structure's
 * derived fields are left as they were (set-up recomputes them). */
static inline void fz_mutate_leg(fz_in *in, bb_leg *leg) {
  const int s = fz_byte(in) % BB_NSTRUCT, p = fz_byte(in);
  if (s == BB_GLIL) {
    double *v = (p & 1) ? &leg->glil.d : &leg->glil.k;
    *v = fz_near(in, *v, (p & 1) ? 1.0 : 300.0);
  } else if (s <= BB_TA) {
    bb_mono *m = s == BB_VAS ? &leg->vas : s == BB_SOL ? &leg->sol : s == BB_PL ? &leg->pl
                                                                              : &leg->ta;
    const int i = p % BB_MONO_NPARAM;
    const double scale = i == BB_MONO_K ? 1e4 : i == BB_MONO_Q0 ? 1.0 : 0.05;
    bb_mono_set_param(m, i, fz_near(in, bb_mono_param(m, i), scale));
  } else {
    bb_biart *b = s == BB_GAS ? &leg->gas : s == BB_RF ? &leg->rf : &leg->bf;
    const int i = p % BB_BIART_NPARAM;
    const double scale = i == BB_BIART_K ? 1e4 : i >= BB_BIART_Q0_1 ? 1.0 : 0.1;
    bb_biart_set_param(b, i, fz_near(in, bb_biart_param(b, i), scale));
  }
}

/* ---- simulator models (fuzz_sim.c, fuzz_step.c) ------------------------------------------ */

/* The field to edit: a byte below 128 picks one by index; from 128 on, (byte - 128) % 32
 * characters name it (the seeds do this, so that they keep their meaning when the field
 * table grows; an unknown name picks the first field). */
static inline const bb_sim_field *fz_pick_field(fz_in *in) {
  const int b = fz_byte(in);
  char name[33];
  int i, n;
  if (b < 128) return bb_sim_field_at(b % bb_sim_nfield());
  n = (b - 128) % 32;
  for (i = 0; i < n; i++) name[i] = (char)fz_byte(in);
  name[n] = '\0';
  return bb_sim_field_find(name) ? bb_sim_field_find(name) : bb_sim_field_at(0);
}

/* Edit one element of a field: doubles near their value, ints among small values. */
static inline void fz_mutate_field(fz_in *in, bb_sim_model *m) {
  const bb_sim_field *f = fz_pick_field(in);
  const int e = fz_byte(in) % (f->rows * f->cols);
  char *base = (char *)m + f->offset;
  if (f->kind == 'i') {
    int v;
    memcpy(&v, base, sizeof v);
    v = (fz_byte(in) & 3) ? (int)(int8_t)fz_byte(in) : (int)fz_u32(in);
    memcpy(base, &v, sizeof v);
  } else {
    double v;
    memcpy(&v, base + (size_t)e * sizeof(double), sizeof v);
    v = fz_near(in, v, 1.0);
    memcpy(base + (size_t)e * sizeof(double), &v, sizeof v);
  }
}

/* A model from the input: an experiment (0..4), then up to five edits, each of a field (by
 * index or name, any element) or of one structure of a leg; max_steps capped at max_steps so
 * that every run is short. Returns bb_sim_setup's code (its message in msg); *nedit receives
 * the number of edits (the unedited experiments are valid). */
static inline int fz_model(fz_in *in, bb_sim_model *m, int max_steps, int *experiment,
                           int *nedit, char *msg, size_t len) {
  int rc, i, n;
  *experiment = fz_byte(in) % (BB_NEXPERIMENT + 1);
  rc = bb_sim_default(m, *experiment, NULL, msg, len);
  FZ_CHECK(rc == BB_OK, "bb_sim_default(%d): %s", *experiment, msg);
  n = fz_byte(in) % 6;
  for (i = 0; i < n; i++) {
    if (fz_byte(in) & 3)
      fz_mutate_field(in, m);
    else
      fz_mutate_leg(in, &m->legs[fz_byte(in) & 1]);
  }
  *nedit = n;
  if (m->max_steps > max_steps) m->max_steps = max_steps;
  msg[0] = '\0';
  rc = bb_sim_setup(m, msg, len);
  FZ_CHECK(fz_known_code(rc) && (rc == BB_OK || msg[0]), "bb_sim_setup: code %d '%s'", rc, msg);
  FZ_CHECK(n > 0 || rc == BB_OK, "experiment %d is refused: %s", *experiment, msg);
  return rc;
}

#endif /* BB_FUZZ_COMMON_H */
