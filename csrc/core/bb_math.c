/*
 * Scalar entry points of the kernel's math helpers (see bb_math.h).
 */
#include "core/bb_math.h"

void bbu_sincos(double x, double *s, double *c) { bbu_sincos_fast(x, s, c); }
