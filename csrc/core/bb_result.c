/*
 * Result codes and error messages.
 */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "core/bb_internal.h"
#include "biobiped/biobiped.h"

const char *bb_result_string(int code) {
  switch (code) {
  case BB_OK: return "success";
  case BB_ERR_NULL: return "a required pointer argument is NULL";
  case BB_ERR_NONFINITE: return "a parameter is NaN or infinite";
  case BB_ERR_NEGATIVE: return "a parameter that must be non-negative is negative";
  case BB_ERR_GEOMETRY: return "impossible geometry (a tendon can reach zero length)";
  case BB_ERR_RANGE: return "a count, index, option or parameter is out of range";
  case BB_ERR_NOMEM: return "out of memory";
  case BB_ERR_DIVERGED: return "the simulation diverged (non-finite or runaway state)";
  case BB_ERR_STEPSIZE: return "the integrator step size fell below its minimum";
  case BB_ERR_INTERRUPTED: return "the run was interrupted by its progress callback";
  case BB_ERR_NOSOLUTION: return "the equation has no solution in the allowed range";
  case BB_ERR_OPTIMIZER: return "the optimizer failed";
  case BB_ERR_INVALID: return "an argument is inconsistent with the model";
  default: return "unknown result code";
  }
}

const char *bb_result_name(int code) {
  switch (code) {
  case BB_OK: return "BB_OK";
  case BB_ERR_NULL: return "BB_ERR_NULL";
  case BB_ERR_NONFINITE: return "BB_ERR_NONFINITE";
  case BB_ERR_NEGATIVE: return "BB_ERR_NEGATIVE";
  case BB_ERR_GEOMETRY: return "BB_ERR_GEOMETRY";
  case BB_ERR_RANGE: return "BB_ERR_RANGE";
  case BB_ERR_NOMEM: return "BB_ERR_NOMEM";
  case BB_ERR_DIVERGED: return "BB_ERR_DIVERGED";
  case BB_ERR_STEPSIZE: return "BB_ERR_STEPSIZE";
  case BB_ERR_INTERRUPTED: return "BB_ERR_INTERRUPTED";
  case BB_ERR_NOSOLUTION: return "BB_ERR_NOSOLUTION";
  case BB_ERR_OPTIMIZER: return "BB_ERR_OPTIMIZER";
  case BB_ERR_INVALID: return "BB_ERR_INVALID";
  default: return "BB_UNKNOWN";
  }
}

int bbu_error(int code, char *errbuf, size_t errlen, const char *fmt, ...) {
  if (errbuf != NULL && errlen > 0) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(errbuf, errlen, fmt, ap);
    va_end(ap);
  }
  return code;
}

void bbu_error_prefix(char *errbuf, size_t errlen, const char *prefix) {
  size_t np, nm;
  if (errbuf == NULL || errlen == 0 || prefix == NULL) return;
  np = strlen(prefix);
  nm = strlen(errbuf);
  if (np + 1 >= errlen) return;
  if (np + nm + 1 > errlen) nm = errlen - np - 1;
  memmove(errbuf + np, errbuf, nm);
  memcpy(errbuf, prefix, np);
  errbuf[np + nm] = '\0';
}
