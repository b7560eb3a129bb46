/*
 * Tests of csrc/bb_preset.c: BioBiped1's defaults and Table III.
 */
#include <string.h>

#include "bb_test.h"
#include "biobiped/biobiped.h"

#define DEG (3.14159265358979323846 / 180.0)

static void test_attachment_points(void) {
  bb_preset p;
  bb_mono m;
  int ap;
  bb_preset_default(&p);
  /* Fig. 3: 36.4 mm nearest, 66.5 mm farthest. */
  BB_CHECK_CLOSE(p.ap_radius[0], 0.0364, 1e-15, 1.0);
  BB_CHECK_CLOSE(p.ap_radius[4], 0.0665, 1e-15, 1.0);
  for (ap = 1; ap <= BB_NAP; ap++) {
    BB_CHECK(bb_preset_mono(&p, BB_VAS, ap, 15000.0, -60 * DEG, &m, NULL, 0) == BB_OK);
    BB_CHECK_CLOSE(hypot(m.attach[0], m.attach[1]), p.ap_radius[ap - 1], 1e-15, 1.0);
    if (ap > 1) BB_CHECK(p.ap_radius[ap - 1] > p.ap_radius[ap - 2]);
  }
  BB_CHECK(bb_preset_mono(&p, BB_VAS, 6, 1.0, 0.0, &m, NULL, 0) == BB_ERR_RANGE);
  BB_CHECK(bb_preset_mono(&p, BB_GAS, 1, 1.0, 0.0, &m, NULL, 0) == BB_ERR_RANGE);
}

static void test_table3(void) {
  bb_preset p;
  bb_leg l;
  char msg[128];
  const unsigned base = BB_MASK(BB_GLIL) | BB_MASK(BB_VAS) | BB_MASK(BB_SOL);
  bb_preset_default(&p);
  BB_CHECK(bb_preset_leg(&p, 1, &l, msg, sizeof msg) == BB_OK);
  BB_CHECK(l.enabled == base);
  BB_CHECK_CLOSE(l.vas.k, 15000.0, 1e-12, 1.0);
  BB_CHECK_CLOSE(l.vas.q0, -60 * DEG, 1e-15, 1.0);
  BB_CHECK_CLOSE(l.sol.k, 8000.0, 1e-12, 1.0);
  BB_CHECK_CLOSE(l.glil.k, 280.0, 1e-12, 1.0);
  BB_CHECK(bb_preset_leg(&p, 2, &l, msg, sizeof msg) == BB_OK);
  BB_CHECK(l.enabled == (base | BB_MASK(BB_PL) | BB_MASK(BB_TA)));
  BB_CHECK_CLOSE(hypot(l.pl.attach[0], l.pl.attach[1]), p.ap_radius[0], 1e-15, 1.0);
  BB_CHECK_CLOSE(l.ta.k, 3000.0, 1e-12, 1.0);
  BB_CHECK(bb_preset_leg(&p, 3, &l, msg, sizeof msg) == BB_OK);
  BB_CHECK_CLOSE(hypot(l.pl.attach[0], l.pl.attach[1]), p.ap_radius[2], 1e-15, 1.0);
  BB_CHECK(bb_preset_leg(&p, 4, &l, msg, sizeof msg) == BB_OK);
  BB_CHECK(l.enabled == (base | BB_MASK(BB_PL) | BB_MASK(BB_TA) | BB_MASK(BB_GAS)));
  BB_CHECK_CLOSE(l.gas.q0[0], -45 * DEG, 1e-15, 1.0);
  BB_CHECK_CLOSE(l.gas.q0[1], -10 * DEG, 1e-15, 1.0);
  BB_CHECK_CLOSE(l.gas.offset[1], -p.shank_length, 1e-15, 1.0);
  BB_CHECK(bb_preset_leg(&p, 5, &l, msg, sizeof msg) == BB_ERR_RANGE);
  BB_CHECK(strstr(msg, "experiment") != NULL);
  /* A user's change to the defaults propagates and is validated. */
  p.r_m = -1.0;
  BB_CHECK(bb_preset_leg(&p, 1, &l, msg, sizeof msg) == BB_ERR_NEGATIVE);
}

/* The sign conventions of docs/conventions.md on BioBiped1's geometry: extensors give tau > 0 at the knee,
 * flexors tau < 0; at the ankle the plantarflexors SOL and GAS give tau < 0, TA tau > 0. */
static void test_signs(void) {
  bb_preset p;
  bb_leg l;
  double qk, qa;
  bb_preset_default(&p);
  BB_CHECK(bb_preset_leg(&p, 0, &l, NULL, 0) == BB_OK);
  for (qk = -85 * DEG; qk <= -5 * DEG; qk += 5 * DEG) {
    bb_mono_out o;
    bb_mono_eval(&l.vas, qk, 3.0, &o); /* wound far enough to be taut everywhere */
    BB_CHECK_MSG(o.moment_arm > 0.0 && o.tau_joint > 0.0 && o.tau_motor < 0.0,
                 "q = %g deg: m = %g, tau = %g", qk / DEG, o.moment_arm, o.tau_joint);
    bb_mono_eval(&l.pl, qk, 0.0, &o);
    BB_CHECK(o.moment_arm < 0.0 && o.tau_joint <= 0.0);
  }
  for (qa = -40 * DEG; qa <= 30 * DEG; qa += 5 * DEG) {
    bb_mono_out o;
    bb_biart_out b;
    bb_mono_eval(&l.sol, qa, 1.5, &o);
    BB_CHECK(o.moment_arm < 0.0 && o.tau_joint < 0.0);
    bb_mono_eval(&l.ta, qa, 0.0, &o);
    BB_CHECK(o.moment_arm > 0.0 && o.tau_joint >= 0.0);
    bb_biart_eval(&l.gas, -20 * DEG, qa, &b);
    BB_CHECK(b.moment_arm[1] < 0.0 && b.tau_joint[1] <= 0.0);
  }
}

int main(void) {
  BB_RUN(test_attachment_points);
  BB_RUN(test_table3);
  BB_RUN(test_signs);
  return tst_summary("test_preset");
}
