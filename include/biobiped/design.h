/*
 * biobiped/design.h - kept for programs written against biobiped 0.1: it includes the three
 * headers it was split into, opt.h (the NLopt layer), grad.h (parameter gradients) and fit.h
 * (the curve fit). New code includes <biobiped/biobiped.h>.
 */
#ifndef BIOBIPED_DESIGN_H
#define BIOBIPED_DESIGN_H

#include "opt.h"
#include "grad.h"
#include "fit.h"

#endif /* BIOBIPED_DESIGN_H */
