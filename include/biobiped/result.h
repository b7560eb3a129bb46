/*
 * biobiped/result.h - the result codes every fallible function of the library returns.
 *
 * Part of the public API; include <biobiped/biobiped.h> rather than this file. Zero is
 * success, negative codes are failures; bb_result_string and bb_result_name turn a code into
 * text. The library keeps no "last error": functions that can fail also take an error buffer
 * (errbuf, errlen) into which they write a message naming the argument and the rule.
 */
#ifndef BIOBIPED_RESULT_H
#define BIOBIPED_RESULT_H

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------------------ */
/* Result codes                                                                               */
/* ------------------------------------------------------------------------------------------ */

/* Every fallible function returns one of these: zero on success, negative on failure. */
typedef enum bbtResult {
  BB_OK = 0,
  BB_ERR_NULL = -1,        /* a required pointer argument is NULL */
  BB_ERR_NONFINITE = -2,   /* a parameter is NaN or infinite */
  BB_ERR_NEGATIVE = -3,    /* a parameter that must be >= 0 (stiffness, radius, ...) is not */
  BB_ERR_GEOMETRY = -4,    /* a tendon can reach zero length, or another impossible geometry */
  BB_ERR_RANGE = -5,       /* a count, index, option or parameter is outside its range */
  BB_ERR_NOMEM = -6,       /* memory allocation failed */
  BB_ERR_DIVERGED = -7,    /* a simulation produced a non-finite or runaway state */
  BB_ERR_STEPSIZE = -8,    /* the adaptive integrator needed a step below its minimum */
  BB_ERR_INTERRUPTED = -9, /* a progress callback asked the run to stop */
  BB_ERR_NOSOLUTION = -10, /* an equation (for example a motor set-point) has no solution */
  BB_ERR_OPTIMIZER = -11,  /* the optimizer (NLopt) failed; see the message it returned */
  BB_ERR_INVALID = -12     /* an argument is inconsistent with another or with the model; also
                              the one code for an object used before its set-up succeeded */
} bbtResult;

/* A short English description of a result code; never NULL, static storage. */
const char *bb_result_string(int code);

/* The symbolic name of a result code, for example "BB_ERR_GEOMETRY"; never NULL. */
const char *bb_result_name(int code);

#ifdef __cplusplus
}
#endif
#endif /* BIOBIPED_RESULT_H */
