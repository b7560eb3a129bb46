/*
 * A minimal test harness for the C unit tests: no dependencies, one header.
 *
 * Each test file defines test functions and a main() that runs them with BB_RUN(); BB_CHECK
 * records a failure with file and line and goes on, so one run reports every failure.
 */
#ifndef BB_TEST_H
#define BB_TEST_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static int tst_checks = 0, tst_failures = 0, tst_tests = 0, tst_failed_tests = 0;

#define BB_CHECK(cond)                                                                         \
  do {                                                                                         \
    tst_checks++;                                                                              \
    if (!(cond)) {                                                                             \
      tst_failures++;                                                                          \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);                \
    }                                                                                          \
  } while (0)

#define BB_CHECK_MSG(cond, ...)                                                                \
  do {                                                                                         \
    tst_checks++;                                                                              \
    if (!(cond)) {                                                                             \
      tst_failures++;                                                                          \
      fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);                \
      fprintf(stderr, __VA_ARGS__);                                                            \
      fprintf(stderr, "\n");                                                                   \
    }                                                                                          \
  } while (0)

/* |a - b| <= tol * scale, with a message giving both values. */
#define BB_CHECK_CLOSE(a, b, tol, scale)                                                       \
  BB_CHECK_MSG(fabs((a) - (b)) <= (tol) * (scale), "%.17g vs %.17g (tol %g, scale %g)",       \
               (double)(a), (double)(b), (double)(tol), (double)(scale))

#define BB_RUN(fn)                                                                             \
  do {                                                                                         \
    int before_ = tst_failures;                                                                \
    tst_tests++;                                                                               \
    fn();                                                                                      \
    if (tst_failures != before_) {                                                             \
      tst_failed_tests++;                                                                      \
      fprintf(stderr, "FAILED %s\n", #fn);                                                     \
    } else {                                                                                   \
      printf("ok %s\n", #fn);                                                                  \
    }                                                                                          \
  } while (0)

/* BB_RUN for a test that only repeats, at length, code paths the other tests already run
 * (convergence and order studies, conservation at rtol 1e-10: many long simulations): skipped when the environment sets
 * BB_TEST_SHORT, as the valgrind run does (make test-valgrind), where it would take minutes
 * and find nothing the native and ASan runs, which run it, do not. */
#define BB_RUN_LONG(fn)                                                                        \
  do {                                                                                         \
    if (getenv("BB_TEST_SHORT") != NULL)                                                       \
      printf("skipped %s (BB_TEST_SHORT)\n", #fn);                                             \
    else                                                                                       \
      BB_RUN(fn);                                                                              \
  } while (0)

/* Print the summary line and return the process exit status. */
static int tst_summary(const char *suite) {
  printf("%s: %d checks\n", suite, tst_checks);
  printf("%d passed, %d failed\n", tst_tests - tst_failed_tests, tst_failed_tests);
  return tst_failures ? 1 : 0;
}

/* A small deterministic generator (SplitMix64) so that every run checks the same points. */
typedef struct tst_rng {
  uint64_t s;
} tst_rng;

static inline double tst_uniform(tst_rng *r, double lo, double hi) {
  uint64_t z = (r->s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return lo + (hi - lo) * ((double)(z >> 11) * (1.0 / 9007199254740992.0));
}

#endif /* BB_TEST_H */
