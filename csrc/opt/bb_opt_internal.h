/*
 * Internal declarations of the optimizer layer (csrc/opt/); not installed. The opt layer
 * includes core and sim, never the other way round.
 */
#ifndef BIOBIPED_OPT_INTERNAL_H
#define BIOBIPED_OPT_INTERNAL_H

#include <stddef.h>

/* Whether no design in a box of a structure's parameters lets its tendon reach zero length
 * (bb_fit.c): lo[p] <= hi[p] bound parameter p (bbtBiartParam when biart, else bbtMonoParam;
 * equal for a parameter that does not vary). BB_OK, or BB_ERR_GEOMETRY with a message that
 * begins "bounds: ". The rule, with a relative margin of 1e-6, is in docs/design.md. */
int bbu_box_geometry(int biart, const double *lo, const double *hi, char *errbuf,
                     size_t errlen);

/* The bounds [lo, hi] of the design variable called name, shared by the fit and the hop
 * problem (bb_fit.c): both finite (else BB_ERR_NONFINITE) and lo <= hi (else BB_ERR_RANGE),
 * with the message "bounds of NAME: ...". */
int bbu_check_bounds(const char *name, double lo, double hi, char *errbuf, size_t errlen);

/* The low bound of a parameter that must not be negative: lo >= 0, or lo > 0 when strict
 * (else BB_ERR_NEGATIVE, "bounds of NAME: low (LO) must be >= 0" or "> 0", then why). */
int bbu_check_low(const char *name, double lo, int strict, const char *why, char *errbuf,
                  size_t errlen);

#endif /* BIOBIPED_OPT_INTERNAL_H */
