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

#endif /* BIOBIPED_OPT_INTERNAL_H */
