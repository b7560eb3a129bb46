/*
 * Random structures shared by the C tests (include after bb_test.h and biobiped.h).
 *
 * Deterministic through tst_rng; every geometry is well clear of a zero-length tendon, so
 * identities and finite differences hold at every draw.
 */
#ifndef BB_RANDOM_H
#define BB_RANDOM_H

#ifndef PI
#define PI 3.14159265358979323846
#endif

/* A random monoarticular tendon with |P| and |a| at least 5 mm apart; r_m = 0 unless
 * with_motor. */
static inline bb_mono random_mono(tst_rng *r, int with_motor) {
  bb_mono m;
  for (;;) {
    const double rp = tst_uniform(r, 0.02, 0.3), ap = tst_uniform(r, -PI, PI);
    const double ra = tst_uniform(r, 0.01, 0.1), aa = tst_uniform(r, -PI, PI);
    if (fabs(rp - ra) < 0.005) continue;
    m.k = tst_uniform(r, 100.0, 50000.0);
    m.r_m = with_motor ? tst_uniform(r, 0.002, 0.05) : 0.0;
    m.fixed[0] = rp * cos(ap);
    m.fixed[1] = rp * sin(ap);
    m.attach[0] = ra * cos(aa);
    m.attach[1] = ra * sin(aa);
    m.q0 = tst_uniform(r, -PI, PI);
    BB_CHECK(bb_mono_setup(&m, NULL, 0) == BB_OK);
    return m;
  }
}

/* A random biarticular tendon: |offset| 0.2 to 0.4 m, both radii 0.02 to 0.08 m. */
static inline bb_biart random_biart(tst_rng *r) {
  bb_biart b;
  const double rp = tst_uniform(r, 0.02, 0.08), ap = tst_uniform(r, -PI, PI);
  const double ra = tst_uniform(r, 0.02, 0.08), aa = tst_uniform(r, -PI, PI);
  const double ro = tst_uniform(r, 0.2, 0.4), ao = tst_uniform(r, -PI, PI);
  b.k = tst_uniform(r, 100.0, 50000.0);
  b.fixed[0] = rp * cos(ap);
  b.fixed[1] = rp * sin(ap);
  b.offset[0] = ro * cos(ao);
  b.offset[1] = ro * sin(ao);
  b.attach[0] = ra * cos(aa);
  b.attach[1] = ra * sin(aa);
  b.q0[0] = tst_uniform(r, -PI, PI);
  b.q0[1] = tst_uniform(r, -PI, PI);
  BB_CHECK(bb_biart_setup(&b, NULL, 0) == BB_OK);
  return b;
}

#endif /* BB_RANDOM_H */
