/*
 * bb_math.h - the kernel's vectorisable sine and cosine (internal, inlined into every kernel
 * so that each CPU-specific clone of a kernel gets its own vector width).
 *
 * bbu_sincos_n computes sine and cosine of an array with a branch-free loop that compilers
 * vectorise: Cody-Waite reduction by pi/2 in four parts (three of 33 bits, exact products for
 * |x| <= 1e5), then the fdlibm kernels on [-pi/4, pi/4]. It agrees with glibc to within two
 * units in the last place (tests/c/core/test_math.c measures it); larger or non-finite arguments
 * fall back to libm. bbu_tanh: the hyperbolic tangent, within 1.5 units of the exact value
 * (below).
 */
#ifndef BIOBIPED_MATH_H
#define BIOBIPED_MATH_H

#include <math.h>
#include <stddef.h>

#include "core/bb_internal.h"

/* fdlibm constants (e_rem_pio2.c, k_sin.c, k_cos.c; fdlibm's names with a BBM_ prefix, so that
 * they do not clash with an includer's names). */
#define BBM_INVPIO2 6.36619772367581382433e-01
#define BBM_PIO2_1 1.57079632673412561417e+00 /* first 33 bits of pi/2 */
#define BBM_PIO2_2 6.07710050630396597660e-11 /* second 33 bits */
#define BBM_PIO2_3 2.02226624871116645580e-21 /* third 33 bits */
#define BBM_PIO2_3T 8.47842766036889956997e-32 /* pi/2 - PIO2_1 - PIO2_2 - PIO2_3 */
#define BBM_S1 -1.66666666666666324348e-01
#define BBM_S2 8.33333333332248946124e-03
#define BBM_S3 -1.98412698298579493134e-04
#define BBM_S4 2.75573137070700676789e-06
#define BBM_S5 -2.50507602534068634195e-08
#define BBM_S6 1.58969099521155010221e-10
#define BBM_C1 4.16666666666666019037e-02
#define BBM_C2 -1.38888888888741095749e-03
#define BBM_C3 2.48015872894767294178e-05
#define BBM_C4 -2.75573143513906633035e-07
#define BBM_C5 2.08757232129817482790e-09
#define BBM_C6 -1.13596475577881948265e-11
#define BBM_MAGIC 6755399441055744.0 /* 1.5 * 2^52: adding it rounds to an integer */
#define BBM_REDUCE_MAX 1e5

/* Sine and cosine of one reduced-range argument (|xi| <= BBM_REDUCE_MAX), branch-free. */
BB_INLINE void bbu_sincos_kernel(double xi, double *s, double *c) {
  /* n = nearest integer to x / (pi/2); quadrant from n mod 4 in {-2, -1, 0, 1, 2}. */
  const double fn = (xi * BBM_INVPIO2 + BBM_MAGIC) - BBM_MAGIC;
  const double q4 = fn - 4.0 * ((fn * 0.25 + BBM_MAGIC) - BBM_MAGIC);
  const double aq = fabs(q4);
  const double r =
      (((xi - fn * BBM_PIO2_1) - fn * BBM_PIO2_2) - fn * BBM_PIO2_3) - fn * BBM_PIO2_3T;
  const double z = r * r;
  const double sr =
      r + r * z * (BBM_S1 + z * (BBM_S2 + z * (BBM_S3 + z * (BBM_S4 + z * (BBM_S5 + z * BBM_S6)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double cr =
      w + (((1.0 - w) - hz) +
           z * z *
               (BBM_C1 + z * (BBM_C2 + z * (BBM_C3 + z * (BBM_C4 + z * (BBM_C5 + z * BBM_C6))))));
  /* Quadrants 1 and 3 swap sine and cosine; sine is negative in 2 and 3, cosine in 1, 2. */
  const double so = aq == 1.0 ? cr : sr;
  const double co = aq == 1.0 ? sr : cr;
  *s = (aq == 2.0 || q4 == -1.0) ? -so : so;
  *c = (q4 == 1.0 || aq == 2.0) ? -co : co;
}

BB_INLINE void bbu_sincos_n(size_t n, const double *restrict x, double *restrict s,
                              double *restrict c) {
  size_t i;
  for (i = 0; i < n; i++) bbu_sincos_kernel(x[i], &s[i], &c[i]);
  /* Arguments the reduction does not cover (huge, infinite or NaN): libm. */
  for (i = 0; i < n; i++)
    if (!(fabs(x[i]) <= BBM_REDUCE_MAX)) {
      s[i] = sin(x[i]);
      c[i] = cos(x[i]);
    }
}

/* bbu_sincos inlined, for hot scalar code. */
BB_INLINE void bbu_sincos_fast(double x, double *s, double *c) {
  if (fabs(x) <= BBM_REDUCE_MAX) {
    bbu_sincos_kernel(x, s, c);
  } else {
    *s = sin(x);
    *c = cos(x);
  }
}

/* The hyperbolic tangent within 1.5 units in the last place of the exact value
 * (tests/c/core/test_math.c measures it against long double's tanhl), for the simulator's
 * smoothed friction and gear, several times per evaluation: Moshier's rational approximation
 * (Cephes tanh.c) for |x| <= 0.625, and like Cephes 1 - 2 / (e^2|x| + 1) above, 1 beyond 20
 * (tanh 20 = 1 - 8e-18), x itself below 1e-9. It costs an exp or a division where glibc's
 * costs an expm1 and a division: 3 % of a hop's instructions (December 2026). NaN gives NaN,
 * -0 gives -0. */
#define BBM_TANH_P0 -9.64399179425052238628e-01
#define BBM_TANH_P1 -9.92877231001918586564e+01
#define BBM_TANH_P2 -1.61468768441708447952e+03
#define BBM_TANH_Q0 1.12811678491632931402e+02
#define BBM_TANH_Q1 2.23548839060100448583e+03
#define BBM_TANH_Q2 4.84406305325125486048e+03
BB_INLINE double bbu_tanh(double x) {
  const double ax = fabs(x);
  if (ax > 0.625) {
    double r;
    if (ax > 20.0) return x > 0.0 ? 1.0 : -1.0;
    r = 1.0 - 2.0 / (exp(2.0 * ax) + 1.0);
    return x > 0.0 ? r : -r;
  }
  if (ax < 1e-9) return x; /* tanh x = x (1 - x^2 / 3 ...): x rounds it, -0 stays -0 */
  {
    const double z = x * x;
    const double p = (BBM_TANH_P0 * z + BBM_TANH_P1) * z + BBM_TANH_P2;
    const double q = ((z + BBM_TANH_Q0) * z + BBM_TANH_Q1) * z + BBM_TANH_Q2;
    return x + x * z * p / q;
  }
}

#endif /* BIOBIPED_MATH_H */
