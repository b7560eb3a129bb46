/*
 * Tests of csrc/core/bb_math.h: the vectorised sine and cosine and the hyperbolic tangent
 * against libm.
 */
#include <float.h>
#include <string.h>

#include "core/bb_math.h"
#include "bb_test.h"

/* Distance in units in the last place of the reference value. */
static double ulps(double got, double want) {
  const double u = fabs(nextafter(want, INFINITY) - want);
  return fabs(got - want) / u;
}

static void test_sincos_accuracy(void) {
  enum { N = 200000 };
  static double x[N], s[N], c[N];
  tst_rng r = {21};
  double worst = 0.0, worst_x = 0.0;
  int i;
  for (i = 0; i < N; i++) {
    /* Mostly joint angles, some large arguments, some exact multiples of pi/4. */
    if (i % 4 == 0)
      x[i] = tst_uniform(&r, -1e5, 1e5);
    else if (i % 4 == 1)
      x[i] = (double)(i % 997 - 498) * 0.78539816339744830962;
    else
      x[i] = tst_uniform(&r, -7.0, 7.0);
  }
  bbu_sincos_n(N, x, s, c);
  for (i = 0; i < N; i++) {
    const double es = ulps(s[i], sin(x[i])), ec = ulps(c[i], cos(x[i]));
    const double e = es > ec ? es : ec;
    BB_CHECK_MSG(e <= 2.0, "x = %.17g: sin %.17g (libm %.17g), cos %.17g (libm %.17g)", x[i],
                 s[i], sin(x[i]), c[i], cos(x[i]));
    if (e > worst) {
      worst = e;
      worst_x = x[i];
    }
  }
  printf("  %d arguments: largest difference from libm %.2f ulp (at x = %.6g)\n", N, worst,
         worst_x);
}

static void test_sincos_special(void) {
  double x[6] = {0.0, -0.0, 1e300, INFINITY, NAN, 3e5}, s[6], c[6];
  bbu_sincos_n(6, x, s, c);
  BB_CHECK(s[0] == 0.0 && c[0] == 1.0);
  BB_CHECK(s[1] == 0.0 && c[1] == 1.0);
  BB_CHECK(s[2] == sin(1e300) && c[2] == cos(1e300));
  BB_CHECK(isnan(s[3]) && isnan(c[3]) && isnan(s[4]) && isnan(c[4]));
  BB_CHECK(s[5] == sin(3e5) && c[5] == cos(3e5));
  /* The scalar form is the same function. */
  {
    double s1, c1;
    bbu_sincos(0.7, &s1, &c1);
    BB_CHECK(fabs(s1 - sin(0.7)) <= DBL_EPSILON && fabs(c1 - cos(0.7)) <= DBL_EPSILON);
  }
}

/* Distance of got from the exact value want (long double) in units in the last place of want
 * rounded to double. */
static double ulps_exact(double got, long double want) {
  const double w = (double)want, u = fabs(nextafter(w, INFINITY) - w);
  return (double)(fabsl((long double)got - want) / (long double)u);
}

/* Whether long double arithmetic is wider than double here: not on every platform, and not
 * under valgrind, which computes x87 long doubles in double precision. */
static int long_double_is_wide(void) {
  volatile long double one = 1.0L, eps = LDBL_EPSILON;
  return LDBL_MANT_DIG > DBL_MANT_DIG && one + eps != one;
}

static void test_tanh(void) {
  enum { N = 400000 };
  tst_rng r = {22};
  const int wide = long_double_is_wide();
  double worst = 0.0, worst_x = 0.0, worst_libm = 0.0;
  int i;
  for (i = 0; i < N; i++) {
    /* Uniform over [-25, 25], and log-uniform magnitudes from 1e-12 to 30 of either sign:
     * both sides of the switch at 0.625 and of the clamp at 20. */
    const double x = i % 2 ? tst_uniform(&r, -25.0, 25.0)
                           : (i % 4 ? 1.0 : -1.0) * pow(10.0, tst_uniform(&r, -12.0, 1.5));
    const double got = bbu_tanh(x);
    double e;
    /* The reference: long double's tanhl where it is wider than double (x86-64: 64 bits of
     * mantissa), else libm's tanh with a bound that adds its own error (2 ulp, glibc's
     * documented bound for tanh) to ours. */
    if (wide) {
      e = ulps_exact(got, tanhl((long double)x));
      BB_CHECK_MSG(e <= 1.5, "x = %.17g: %.17g (tanhl %.21Lg)", x, got, tanhl((long double)x));
    } else {
      e = ulps(got, tanh(x));
      BB_CHECK_MSG(e <= 3.5, "x = %.17g: %.17g (libm %.17g)", x, got, tanh(x));
    }
    BB_CHECK(bbu_tanh(-x) == -got); /* odd, exactly */
    if (e > worst) {
      worst = e;
      worst_x = x;
    }
    e = ulps(got, tanh(x));
    if (e > worst_libm) worst_libm = e;
  }
  printf("  %d arguments: largest error %.2f ulp (at x = %.6g) against %s, %.2f ulp from libm's "
         "tanh\n",
         N, worst, worst_x, wide ? "tanhl" : "libm's tanh (long double is not wider here)",
         worst_libm);
  BB_CHECK(bbu_tanh(0.0) == 0.0 && !signbit(bbu_tanh(0.0)) && signbit(bbu_tanh(-0.0)));
  BB_CHECK(bbu_tanh(1e-300) == 1e-300);
  BB_CHECK(bbu_tanh(INFINITY) == 1.0 && bbu_tanh(-INFINITY) == -1.0 && isnan(bbu_tanh(NAN)));
  /* Monotone across the switch and the clamp (no step down at either). */
  BB_CHECK(bbu_tanh(nextafter(0.625, 1.0)) >= bbu_tanh(0.625));
  BB_CHECK(bbu_tanh(nextafter(20.0, 21.0)) >= bbu_tanh(20.0));
}

int main(void) {
  BB_RUN(test_sincos_accuracy);
  BB_RUN(test_sincos_special);
  BB_RUN(test_tanh);
  return tst_summary("test_math");
}
