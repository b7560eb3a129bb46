/*
 * Harness (d): the curve fit's set-up and evaluation (include/biobiped/fit.h).
 *
 * Input: a kind (u-SEA, passive, biarticular) and BioBiped1's structure of that kind with
 * edits, a quantity, sample points, targets and weights, the varied parameters (any index)
 * and their bounds, the attachment-radius limits; then designs inside the bounds. Checks:
 *   - bb_fit_setup returns a defined code with a message;
 *   - fit.h's promise: inside accepted bounds set-up cannot fail, so bb_fit_eval returns BB_OK
 *     at every design in the box (corners and interior points), bb_fit_apply agrees, and for
 *     inputs within the documented ranges (|theta| <= BB_MAX_ANGLE; targets and weights up to
 *     1e100, so that their squares cannot overflow) the objective, its gradient and the
 *     constraints are finite, and the objective is >= 0.
 *
 *   - accepted bounds lie within tendon.h's ranges everywhere (box_in_ranges); F2 and F3 of
 *     fuzzing/README.md, found by this harness, are fixed.
 */
#include "fuzz_common.h"

enum { NPT = 16 };

/* The range of |v| over the box v[0] in [lo[ix], hi[ix]], v[1] in [lo[ix + 1], hi[ix + 1]]. */
static void radius_range(const double *lo, const double *hi, int ix, double r[2]) {
  double near[2], far[2];
  int k;
  for (k = 0; k < 2; k++) {
    const double l = lo[ix + k], h = hi[ix + k];
    near[k] = l > 0.0 ? l : h < 0.0 ? -h : 0.0;
    far[k] = fabs(l) > fabs(h) ? fabs(l) : fabs(h);
  }
  r[0] = hypot(near[0], near[1]);
  r[1] = hypot(far[0], far[1]);
}

/* Whether every design of the box lies within tendon.h's ranges, an oracle independent of
 * bb_fit_setup's own check; lo, hi: every parameter, the varied ones widened to their bounds. */
static int box_in_ranges(int biart, const double *lo, const double *hi) {
  double rp[2], ra[2], rd[2];
  if (biart) {
    radius_range(lo, hi, BB_BIART_FIXED_X, rp);
    radius_range(lo, hi, BB_BIART_ATTACH_X, ra);
    radius_range(lo, hi, BB_BIART_OFFSET_X, rd);
    return hi[BB_BIART_K] <= BB_MAX_STIFFNESS && rp[1] <= BB_MAX_LENGTH &&
           ra[1] <= BB_MAX_LENGTH && rd[1] <= BB_MAX_LENGTH &&
           fabs(lo[BB_BIART_Q0_1]) <= BB_MAX_REST_ANGLE &&
           fabs(hi[BB_BIART_Q0_1]) <= BB_MAX_REST_ANGLE &&
           fabs(lo[BB_BIART_Q0_2]) <= BB_MAX_REST_ANGLE &&
           fabs(hi[BB_BIART_Q0_2]) <= BB_MAX_REST_ANGLE &&
           (rd[0] - rp[1] - ra[1] >= BB_MIN_LENGTH || rp[0] - ra[1] - rd[1] >= BB_MIN_LENGTH ||
            ra[0] - rp[1] - rd[1] >= BB_MIN_LENGTH);
  }
  radius_range(lo, hi, BB_MONO_FIXED_X, rp);
  radius_range(lo, hi, BB_MONO_ATTACH_X, ra);
  return hi[BB_MONO_K] <= BB_MAX_STIFFNESS && hi[BB_MONO_R_M] <= BB_MAX_PULLEY &&
         rp[1] <= BB_MAX_LENGTH && ra[1] <= BB_MAX_LENGTH &&
         fabs(lo[BB_MONO_Q0]) <= BB_MAX_REST_ANGLE && fabs(hi[BB_MONO_Q0]) <= BB_MAX_REST_ANGLE &&
         (rp[0] - ra[1] >= BB_MIN_LENGTH || ra[0] - rp[1] >= BB_MIN_LENGTH);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const double pscale_mono[BB_MONO_NPARAM] = {1e4, 0.05, 0.05, 0.1, 0.1, 1.0, 0.04};
  static const double pscale_biart[BB_BIART_NPARAM] = {1e4, 0.05, 0.05, 0.2, 0.2,
                                                       0.05, 0.05, 1.0, 1.0};
  fz_in in;
  bb_preset pre;
  bb_fit fit;
  double q[NPT], b[NPT], target[3 * NPT], weight[3 * NPT], lower[BB_FIT_MAXVARY],
      upper[BB_FIT_MAXVARY], lo[BB_BIART_NPARAM], hi[BB_BIART_NPARAM];
  int vary[BB_FIT_MAXVARY];
  char msg[512];
  int rc, i, j, np, tries, biart, valid = 1;
  in.p = data;
  in.n = size;
  memset(&fit, 0, sizeof fit);
  bb_preset_default(&pre);
  fit.kind = fz_byte(&in) % 3;
  biart = fit.kind == BB_FIT_BIART;
  if (biart)
    rc = bb_preset_biart(&pre, BB_GAS, 1 + fz_byte(&in) % 5, 1 + fz_byte(&in) % 5, 8000.0,
                         -0.8, -0.17, &fit.biart, msg, sizeof msg);
  else
    rc = bb_preset_mono(&pre, fit.kind == BB_FIT_USEA ? BB_VAS : BB_PL, 1 + fz_byte(&in) % 5,
                        15000.0, -1.0, &fit.mono, msg, sizeof msg);
  FZ_CHECK(rc == BB_OK, "preset structure: %s", msg);
  np = biart ? BB_BIART_NPARAM : BB_MONO_NPARAM;
  /* Edits of the structure itself (set-up validates it). */
  for (i = fz_byte(&in) % 3; i > 0; i--) {
    const int p = fz_byte(&in) % np;
    if (biart)
      bb_biart_set_param(&fit.biart, p, fz_near(&in, bb_biart_param(&fit.biart, p), 0.1));
    else
      bb_mono_set_param(&fit.mono, p, fz_near(&in, bb_mono_param(&fit.mono, p), 0.1));
  }
  fit.quantity = fz_byte(&in) % 3;
  fit.npoint = (fz_byte(&in) & 15) ? 1 + fz_byte(&in) % NPT : 0;
  for (i = 0; i < (int)fit.npoint; i++) {
    q[i] = fz_real(&in, 1.5);
    b[i] = fz_real(&in, 1.5);
    valid = valid && fabs(b[i]) <= BB_MAX_ANGLE;
  }
  for (i = 0; i < 3 * (int)fit.npoint; i++) {
    target[i] = fz_real(&in, 50.0);
    weight[i] = (fz_byte(&in) & 31) ? fz_pos(&in, 1.0) : fz_real(&in, 1.0);
    valid = valid && fabs(target[i]) <= 1e100 && fabs(weight[i]) <= 1e100;
  }
  fit.q = q;
  fit.b = (fz_byte(&in) & 3) ? b : NULL;
  fit.target = target;
  fit.weight = (fz_byte(&in) & 1) ? weight : NULL;
  fit.nvary = fz_byte(&in) % (BB_FIT_MAXVARY + 1);
  for (j = 0; j < (int)fit.nvary; j++) {
    const int p = fz_byte(&in) % (np + 1); /* np: an invalid index */
    const double cur = p < np ? (biart ? bb_biart_param(&fit.biart, p)
                                       : bb_mono_param(&fit.mono, p))
                              : 0.0;
    const double sc = p < np ? (biart ? pscale_biart[p] : pscale_mono[p]) : 1.0;
    vary[j] = p;
    lower[j] = cur - fz_pos(&in, sc);
    upper[j] = cur + fz_pos(&in, sc);
    if ((fz_byte(&in) & 7) == 0) lower[j] = fz_real(&in, sc);
    if ((fz_byte(&in) & 7) == 0) upper[j] = fz_real(&in, sc);
    if ((p == 0 || (!biart && p == BB_MONO_R_M)) && lower[j] < 0.0 && (fz_byte(&in) & 1))
      lower[j] = 0.0; /* the smallest valid stiffness or radius */
  }
  fit.vary = vary;
  fit.lower = lower;
  fit.upper = upper;
  if ((fz_byte(&in) & 3) == 0) {
    fit.attach_radius[0] = fz_pos(&in, 0.04);
    fit.attach_radius[1] = fz_pos(&in, 0.07);
  }
  msg[0] = '\0';
  rc = bb_fit_setup(&fit, msg, sizeof msg);
  FZ_CHECK(fz_known_code(rc) && (rc == BB_OK || msg[0]), "bb_fit_setup: code %d '%s'", rc, msg);
  if (rc != BB_OK) return 0;
  FZ_CHECK(fit.ncomp >= 1 && fit.ncomp <= 3 && (fit.ncon == 0 || fit.ncon == 2), "derived sizes");
  for (i = 0; i < np; i++)
    lo[i] = hi[i] = biart ? bb_biart_param(&fit.biart, i) : bb_mono_param(&fit.mono, i);
  for (j = 0; j < (int)fit.nvary; j++) {
    lo[vary[j]] = lower[j];
    hi[vary[j]] = upper[j];
  }
  FZ_CHECK(box_in_ranges(biart, lo, hi), "bb_fit_setup accepted bounds beyond set-up's ranges");
  /* Designs in the box: both corners, then interior points. */
  for (tries = 0; tries < 4; tries++) {
    double x[BB_FIT_MAXVARY], g[BB_FIT_MAXVARY], c[2], cg[2 * BB_FIT_MAXVARY], f = -1.0;
    bb_mono mo;
    bb_biart bo;
    int rc_apply;
    for (j = 0; j < (int)fit.nvary; j++) {
      const double u = tries == 0 ? 0.0 : tries == 1 ? 1.0 : fz_byte(&in) / 255.0;
      x[j] = u == 1.0 ? upper[j] : lower[j] + u * (upper[j] - lower[j]);
      if (!(x[j] <= upper[j])) x[j] = upper[j];
    }
    rc = bb_fit_eval(fit.nvary, x, &f, g, fit.ncon, c, fit.ncon ? cg : NULL, &fit);
    rc_apply = bb_fit_apply(&fit, x, &mo, &bo, msg, sizeof msg);
    FZ_CHECK((rc == BB_OK) == (rc_apply == BB_OK), "bb_fit_eval (%d) and bb_fit_apply (%d) "
             "disagree", rc, rc_apply);
    if (rc != BB_OK) {
      FZ_CHECK(0, "bb_fit_eval fails inside accepted bounds (design %d): %s", tries, msg);
    }
    if (!valid) continue;
    FZ_CHECK(isfinite(f) && f >= 0.0 && fz_finite(g, fit.nvary) &&
                 (fit.ncon == 0 || (fz_finite(c, 2) && fz_finite(cg, 2 * fit.nvary))),
             "fit (kind %d, quantity %d, %zu points) not finite at design %d: f = %g", fit.kind,
             fit.quantity, fit.npoint, tries, f);
  }
  return 0;
}
