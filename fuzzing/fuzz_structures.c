/*
 * Harness (a): structure set-up and evaluation (include/biobiped/tendon.h).
 *
 * Input: a kind byte (b-SEA, u-SEA, passive, biarticular), the parameters, then up to 32
 * configurations. Checks:
 *   - set-up returns a defined code, writes a NUL-terminated message that fits its buffer,
 *     leaves a refused structure unchanged, and accepts only parameters within the documented
 *     ranges (tendon.h, docs/parameters.md);
 *   - for an accepted structure and inputs within the documented input ranges, every output
 *     of the point, scattered (_n) and grid kernels is finite and within its physical bound
 *     (|F| <= k (L + |theta| r_m), |moment arm| <= min(|P|, |a|), ...), slack outputs are
 *     exactly zero, the rest configuration has zero elongation exactly, and the three paths
 *     agree bit for bit (outside the input ranges they must still not crash).
 */
#include "fuzz_common.h"

enum { NMAX = 32, NGRID = 9 };

/* a and b the same double (both NaN counts as the same). */
static int same(double a, double b) {
  return (a == b && signbit(a) == signbit(b)) || (isnan(a) && isnan(b));
}

/* Set-up's contract for any input: a defined code, a message that fits, no change on refusal. */
#define CHECK_SETUP(type, fn, s)                                                               \
  do {                                                                                         \
    char small[6];                                                                             \
    type before_ = *(s), copy_ = *(s);                                                         \
    int rc_small_, rc_null_;                                                                   \
    memset(msg, 'x', sizeof msg);                                                              \
    rc = fn(s, msg, sizeof msg);                                                               \
    FZ_CHECK(fz_known_code(rc), "undefined code %d", rc);                                      \
    FZ_CHECK(rc == BB_OK || memchr(msg, 0, sizeof msg) != NULL, "message not terminated");                 \
    FZ_CHECK(rc == BB_OK || msg[0] != '\0', "refusal %d without a message", rc);               \
    FZ_CHECK(rc == BB_OK || memcmp(&before_, s, sizeof before_) == 0,                          \
             "refused structure changed: %s", msg);                                            \
    rc_small_ = fn(&copy_, small, sizeof small);                                               \
    copy_ = before_;                                                                           \
    rc_null_ = fn(&copy_, NULL, 0);                                                            \
    FZ_CHECK(rc_small_ == rc && rc_null_ == rc, "codes differ with other buffers");            \
    FZ_CHECK(rc == BB_OK || strlen(small) < sizeof small, "short buffer overrun");             \
  } while (0)

/* Documented parameter ranges (tendon.h), restated independently of bb_tendon.c. */
static int point_ok(const double v[2]) {
  return isfinite(v[0]) && isfinite(v[1]) && hypot(v[0], v[1]) <= BB_MAX_LENGTH;
}
static int stiffness_ok(double k) { return k >= 0.0 && k <= BB_MAX_STIFFNESS; }
static int rest_ok(double q0) { return fabs(q0) <= BB_MAX_REST_ANGLE; }

static double nonneg(fz_in *in, double scale) {
  const double v = fz_pos(in, scale);
  return (fz_byte(in) & 7) == 0 ? -v : v;
}

/* ---- b-SEA ---------------------------------------------------------------------------------- */

static void fuzz_bsea(fz_in *in) {
  bb_bsea s;
  double q[NMAX], th[NMAX], qd[NMAX], td[NMAX], o[4][NMAX];
  char msg[128];
  int rc, i, n;
  bb_bsea_arrays ar;
  s.k = nonneg(in, 500.0);
  s.d = nonneg(in, 2.0);
  CHECK_SETUP(bb_bsea, bb_bsea_setup, &s);
  if (rc != BB_OK) return;
  FZ_CHECK(stiffness_ok(s.k) && s.d >= 0.0 && s.d <= BB_MAX_DAMPING, "accepted k=%g d=%g", s.k,
           s.d);
  n = fz_byte(in) % (NMAX + 1);
  for (i = 0; i < n; i++) {
    q[i] = fz_real(in, 3.0);
    th[i] = fz_real(in, 3.0);
    qd[i] = fz_real(in, 20.0);
    td[i] = fz_real(in, 20.0);
  }
  ar.tau_joint = o[0], ar.tau_motor = o[1], ar.dtau_joint_dq = o[2], ar.dtau_joint_dtheta = o[3];
  bb_bsea_eval_n(&s, (size_t)n, q, 1, th, 1, qd, 1, td, 1, &ar);
  for (i = 0; i < n; i++) {
    bb_bsea_out p;
    const int valid = fabs(q[i]) <= BB_MAX_ANGLE && fabs(th[i]) <= BB_MAX_ANGLE &&
                      fabs(qd[i]) <= BB_MAX_RATE && fabs(td[i]) <= BB_MAX_RATE;
    const double bound = s.k * (fabs(q[i]) + fabs(th[i])) + s.d * (fabs(qd[i]) + fabs(td[i]));
    bb_bsea_eval(&s, q[i], th[i], qd[i], td[i], &p);
    FZ_CHECK(same(p.tau_joint, o[0][i]) && same(p.tau_motor, o[1][i]) &&
                 same(p.dtau_joint_dq, o[2][i]) && same(p.dtau_joint_dtheta, o[3][i]),
             "b-SEA point and array differ at %d", i);
    if (valid)
      FZ_CHECK(isfinite(p.tau_joint) && fabs(p.tau_joint) <= bound * (1 + 1e-12) &&
                   p.tau_motor == p.tau_joint && p.dtau_joint_dq == -s.k,
               "b-SEA k=%g d=%g at q=%g theta=%g rates %g %g: tau=%g", s.k, s.d, q[i], th[i],
               qd[i], td[i], p.tau_joint);
  }
}

/* ---- monoarticular ---------------------------------------------------------------------- */

static void mono_arrays(bb_mono_arrays *a, double (*b)[NMAX * NMAX]) {
  a->length = b[0], a->elongation = b[1], a->force = b[2], a->lever_x = b[3];
  a->lever_y = b[4], a->lever_length = b[5], a->moment_arm = b[6], a->tau_joint = b[7];
  a->tau_motor = b[8], a->dtau_joint_dq = b[9], a->dtau_joint_dtheta = b[10];
  a->dtau_motor_dq = b[11], a->dtau_motor_dtheta = b[12];
}

static void mono_values(const bb_mono_out *o, double v[13]) {
  v[0] = o->length, v[1] = o->elongation, v[2] = o->force, v[3] = o->lever[0];
  v[4] = o->lever[1], v[5] = o->lever_length, v[6] = o->moment_arm, v[7] = o->tau_joint;
  v[8] = o->tau_motor, v[9] = o->dtau_joint_dq, v[10] = o->dtau_joint_dtheta;
  v[11] = o->dtau_motor_dq, v[12] = o->dtau_motor_dtheta;
}

/* Finite, bounded, exact zeros when slack (inputs in range). */
static void mono_check(const bb_mono *m, double q, double th, const bb_mono_out *o) {
  const double rp = hypot(m->fixed[0], m->fixed[1]), ra = hypot(m->attach[0], m->attach[1]);
  const double small = rp < ra ? rp : ra, tol = 1e-6 * (rp > ra ? rp : ra);
  /* The bound, with room for rounding; 1e-300 N absorbs the loss of relative precision of
   * subnormal forces (a stiffness near 1e-300 N/m gives forces near 1e-316 N). */
  const double fmax = m->k * (rp + ra + fabs(th) * m->r_m) * (1.0 + 1e-12) + 1e-300;
  double v[13];
  mono_values(o, v);
  FZ_CHECK(fz_finite(v, 13), "mono k=%.17g r_m=%.17g P=(%.17g, %.17g) a=(%.17g, %.17g) "
           "q0=%.17g at q=%.17g theta=%.17g: L=%g dl=%g F=%g tau=%g dtau/dq=%g", m->k, m->r_m,
           m->fixed[0], m->fixed[1], m->attach[0], m->attach[1], m->q0, q, th, o->length,
           o->elongation, o->force, o->tau_joint, o->dtau_joint_dq);
  FZ_CHECK(o->length >= 0.5 * BB_MIN_LENGTH && o->length <= rp + ra + tol, "length %g", o->length);
  FZ_CHECK(fabs(o->moment_arm) <= small + tol && o->lever_length <= small + tol,
           "moment arm %g, lever %g beyond min(|P|, |a|) = %g", o->moment_arm, o->lever_length,
           small);
  FZ_CHECK(o->force <= fmax && fabs(o->tau_joint) <= fmax * (small + tol) &&
               fabs(o->tau_motor) <= m->r_m * fmax,
           "force %g, tau %g, tau_motor %g beyond their bounds", o->force, o->tau_joint,
           o->tau_motor);
  if (!(o->elongation > 0.0))
    FZ_CHECK(v[2] == 0 && v[7] == 0 && v[8] == 0 && v[9] == 0 && v[10] == 0 && v[11] == 0 &&
                 v[12] == 0,
             "slack tendon with nonzero force or torque");
}

static void fuzz_mono(fz_in *in, int motor) {
  static double q[NMAX], th[NMAX], arr[13][NMAX * NMAX], grid[13][NMAX * NMAX],
      tgrid[13][NMAX * NMAX];
  bb_mono m;
  bb_mono_arrays a, g, t;
  bb_mono_out o;
  char msg[256];
  int rc, i, j, k, n, nq, nt;
  ptrdiff_t qs, ts;
  m.k = nonneg(in, 3e4);
  m.r_m = motor ? nonneg(in, 0.05) : 0.0;
  m.fixed[0] = fz_real(in, 0.2);
  m.fixed[1] = fz_real(in, 0.2);
  m.attach[0] = fz_real(in, 0.07);
  m.attach[1] = fz_real(in, 0.07);
  m.q0 = fz_real(in, PI);
  m.length0 = fz_raw(in); /* derived: set-up must overwrite whatever is there */
  CHECK_SETUP(bb_mono, bb_mono_setup, &m);
  if (rc != BB_OK) return;
  FZ_CHECK(stiffness_ok(m.k) && m.r_m >= 0 && m.r_m <= BB_MAX_PULLEY && point_ok(m.fixed) &&
               point_ok(m.attach) && rest_ok(m.q0) &&
               fabs(hypot(m.fixed[0], m.fixed[1]) - hypot(m.attach[0], m.attach[1])) >=
                   BB_MIN_LENGTH,
           "accepted out of range: k=%g r_m=%g P=(%g, %g) a=(%g, %g) q0=%g", m.k, m.r_m,
           m.fixed[0], m.fixed[1], m.attach[0], m.attach[1], m.q0);
  bb_mono_eval(&m, m.q0, 0.0, &o);
  FZ_CHECK(o.elongation == 0.0 && o.length == m.length0, "rest configuration dl = %g",
           o.elongation);
  n = fz_byte(in) % (NMAX + 1);
  for (i = 0; i < n; i++) {
    q[i] = fz_real(in, 4.0);
    th[i] = motor ? fz_real(in, 3.0) : 0.0;
  }
  /* Scattered: stride 1, or 0 to broadcast the first value. */
  qs = (fz_byte(in) & 3) == 0 ? 0 : 1;
  ts = (fz_byte(in) & 3) == 0 ? 0 : 1;
  mono_arrays(&a, arr);
  bb_mono_eval_n(&m, (size_t)n, q, qs, th, ts, &a);
  for (i = 0; i < n; i++) {
    const double qi = q[i * qs], ti = th[i * ts];
    double v[13];
    bb_mono_eval(&m, qi, ti, &o);
    mono_values(&o, v);
    for (k = 0; k < 13; k++)
      FZ_CHECK(same(v[k], arr[k][i]), "mono point and array differ: output %d at q=%.17g "
               "theta=%.17g: %.17g vs %.17g", k, qi, ti, v[k], arr[k][i]);
    if (isfinite(qi) && fabs(ti) <= BB_MAX_ANGLE) mono_check(&m, qi, ti, &o);
  }
  /* Grids over the first values, C-ordered and transposed. */
  nq = n < NGRID ? n : NGRID;
  nt = n - nq < NGRID ? n - nq : NGRID;
  mono_arrays(&g, grid);
  mono_arrays(&t, tgrid);
  bb_mono_eval_grid(&m, (size_t)nq, q, 1, (size_t)nt, th + nq, 1, nt, 1, &g);
  bb_mono_eval_grid(&m, (size_t)nq, q, 1, (size_t)nt, th + nq, 1, 1, nq, &t);
  for (i = 0; i < nq; i++)
    for (j = 0; j < nt; j++) {
      double v[13];
      bb_mono_eval(&m, q[i], th[nq + j], &o);
      mono_values(&o, v);
      for (k = 0; k < 13; k++)
        FZ_CHECK(same(v[k], grid[k][i * nt + j]) && same(v[k], tgrid[k][j * nq + i]),
                 "mono point and grid differ: output %d at q=%.17g theta=%.17g", k, q[i],
                 th[nq + j]);
    }
}

/* ---- biarticular ------------------------------------------------------------------------ */

static void biart_arrays(bb_biart_arrays *a, double (*b)[NMAX * NMAX]) {
  a->length = b[0], a->elongation = b[1], a->force = b[2], a->lever_length1 = b[3];
  a->lever_length2 = b[4], a->moment_arm1 = b[5], a->moment_arm2 = b[6], a->tau_joint1 = b[7];
  a->tau_joint2 = b[8], a->stiffness11 = b[9], a->stiffness12 = b[10], a->stiffness22 = b[11];
}

static void biart_values(const bb_biart_out *o, double v[12]) {
  v[0] = o->length, v[1] = o->elongation, v[2] = o->force, v[3] = o->lever_length[0];
  v[4] = o->lever_length[1], v[5] = o->moment_arm[0], v[6] = o->moment_arm[1];
  v[7] = o->tau_joint[0], v[8] = o->tau_joint[1], v[9] = o->stiffness[0][0];
  v[10] = o->stiffness[0][1], v[11] = o->stiffness[1][1];
}

static void biart_check(const bb_biart *b, double q1, double q2, const bb_biart_out *o) {
  const double rp = hypot(b->fixed[0], b->fixed[1]), ra = hypot(b->attach[0], b->attach[1]);
  const double rd = hypot(b->offset[0], b->offset[1]), lmax = rp + ra + rd;
  const double tol = 1e-6 * lmax, fmax = b->k * lmax * (1.0 + 1e-12) + 1e-300;
  double v[12];
  biart_values(o, v);
  FZ_CHECK(fz_finite(v, 12) && isfinite(o->lever[0][0]) && isfinite(o->lever[0][1]) &&
               isfinite(o->lever[1][0]) && isfinite(o->lever[1][1]),
           "biart k=%.17g P=(%.17g, %.17g) r12=(%.17g, %.17g) a=(%.17g, %.17g) q0=(%.17g, "
           "%.17g) at (%.17g, %.17g): L=%g F=%g tau=(%g, %g)", b->k, b->fixed[0], b->fixed[1],
           b->offset[0], b->offset[1], b->attach[0], b->attach[1], b->q0[0], b->q0[1], q1, q2,
           o->length, o->force, o->tau_joint[0], o->tau_joint[1]);
  FZ_CHECK(o->length >= 0.5 * BB_MIN_LENGTH && o->length <= lmax + tol && o->force <= fmax &&
               fabs(o->moment_arm[0]) <= rd + ra + tol && fabs(o->moment_arm[1]) <= ra + tol &&
               fabs(o->tau_joint[0]) <= fmax * (rd + ra + tol) &&
               fabs(o->tau_joint[1]) <= fmax * (ra + tol),
           "biart outputs beyond their bounds: L=%g F=%g m=(%g, %g)", o->length, o->force,
           o->moment_arm[0], o->moment_arm[1]);
  FZ_CHECK(o->stiffness[0][1] == o->stiffness[1][0], "stiffness not symmetric");
  if (!(o->elongation > 0.0))
    FZ_CHECK(v[2] == 0 && v[7] == 0 && v[8] == 0 && v[9] == 0 && v[10] == 0 && v[11] == 0,
             "slack tendon with nonzero force or torque");
}

static void fuzz_biart(fz_in *in) {
  static double q1[NMAX], q2[NMAX], arr[12][NMAX * NMAX], grid[12][NMAX * NMAX],
      tgrid[12][NMAX * NMAX];
  bb_biart b;
  bb_biart_arrays a, g, t;
  bb_biart_out o;
  char msg[320];
  int rc, i, j, k, n, n1, n2;
  double gap, rp, ra, rd;
  b.k = nonneg(in, 1e4);
  b.fixed[0] = fz_real(in, 0.07);
  b.fixed[1] = fz_real(in, 0.07);
  b.offset[0] = fz_real(in, 0.3);
  b.offset[1] = fz_real(in, 0.3);
  b.attach[0] = fz_real(in, 0.07);
  b.attach[1] = fz_real(in, 0.07);
  b.q0[0] = fz_real(in, PI);
  b.q0[1] = fz_real(in, PI);
  b.length0 = fz_raw(in);
  CHECK_SETUP(bb_biart, bb_biart_setup, &b);
  if (rc != BB_OK) return;
  rp = hypot(b.fixed[0], b.fixed[1]);
  ra = hypot(b.attach[0], b.attach[1]);
  rd = hypot(b.offset[0], b.offset[1]);
  gap = rd - rp - ra > fabs(rp - ra) - rd ? rd - rp - ra : fabs(rp - ra) - rd;
  FZ_CHECK(stiffness_ok(b.k) && point_ok(b.fixed) && point_ok(b.offset) && point_ok(b.attach) &&
               rest_ok(b.q0[0]) && rest_ok(b.q0[1]) && gap >= BB_MIN_LENGTH,
           "accepted out of range: k=%g |P|=%g |r12|=%g |a|=%g q0=(%g, %g)", b.k, rp, rd, ra,
           b.q0[0], b.q0[1]);
  bb_biart_eval(&b, b.q0[0], b.q0[1], &o);
  FZ_CHECK(o.elongation == 0.0, "rest configuration dl = %g", o.elongation);
  n = fz_byte(in) % (NMAX + 1);
  for (i = 0; i < n; i++) {
    q1[i] = fz_real(in, 4.0);
    q2[i] = fz_real(in, 4.0);
  }
  biart_arrays(&a, arr);
  bb_biart_eval_n(&b, (size_t)n, q1, 1, q2, 1, &a);
  for (i = 0; i < n; i++) {
    double v[12];
    bb_biart_eval(&b, q1[i], q2[i], &o);
    biart_values(&o, v);
    for (k = 0; k < 12; k++)
      FZ_CHECK(same(v[k], arr[k][i]), "biart point and array differ: output %d at (%.17g, "
               "%.17g)", k, q1[i], q2[i]);
    if (isfinite(q1[i]) && isfinite(q2[i])) biart_check(&b, q1[i], q2[i], &o);
  }
  n1 = n < NGRID ? n : NGRID;
  n2 = n < NGRID ? n : NGRID;
  biart_arrays(&g, grid);
  biart_arrays(&t, tgrid);
  bb_biart_eval_grid(&b, (size_t)n1, q1, 1, (size_t)n2, q2, 1, n2, 1, &g);
  bb_biart_eval_grid(&b, (size_t)n1, q1, 1, (size_t)n2, q2, 1, 1, n1, &t);
  for (i = 0; i < n1; i++)
    for (j = 0; j < n2; j++) {
      double v[12];
      bb_biart_eval(&b, q1[i], q2[j], &o);
      biart_values(&o, v);
      for (k = 0; k < 12; k++)
        FZ_CHECK(same(v[k], grid[k][i * n2 + j]) && same(v[k], tgrid[k][j * n1 + i]),
                 "biart point and grid differ: output %d at (%.17g, %.17g)", k, q1[i], q2[j]);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fz_in in;
  in.p = data;
  in.n = size;
  switch (fz_byte(&in) % 4) {
  case 0: fuzz_bsea(&in); break;
  case 1: fuzz_mono(&in, 1); break;
  case 2: fuzz_mono(&in, 0); break;
  default: fuzz_biart(&in); break;
  }
  return 0;
}
