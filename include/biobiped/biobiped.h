/*
 * biobiped - analytic models and simulation of tendon-driven, series-elastic legs.
 *
 * The one header users include. C99, no global state: every function reads its inputs and
 * writes its outputs, and the library never prints, exits or keeps a "last error".
 *
 * core (csrc/core/):
 *   result.h  result codes and their messages
 *   tendon.h  the four actuator models (b-SEA, u-SEA, passive mono- and biarticular tendons)
 *   leg.h     the joint output torques of a leg with any set of structures attached
 *   preset.h  BioBiped1's documented default parameters
 *   grad.h    the structures' parameters by name, and torque derivatives with respect to them
 * sim (csrc/sim/):
 *   sim.h     the hopping simulator of the paper's Section V
 * model (csrc/model/):
 *   model.h   the model file: a robot in JSON, loaded into a bb_sim_model and written from one
 * opt (csrc/opt/):
 *   opt.h     the optimizer layer on NLopt
 *   fit.h     curve fits of a structure's torque or stiffness
 *   hop.h     the hop-energy problem, one simulation per evaluation
 */
#ifndef BIOBIPED_BIOBIPED_H
#define BIOBIPED_BIOBIPED_H

#define BIOBIPED_VERSION_MAJOR 0
#define BIOBIPED_VERSION_MINOR 1
#define BIOBIPED_VERSION_PATCH 0
#define BIOBIPED_VERSION_STRING "0.1.0"

#include "result.h"
#include "tendon.h"
#include "leg.h"
#include "preset.h"
#include "grad.h"
#include "sim.h"
#include "model.h"
#include "opt.h"
#include "fit.h"
#include "hop.h"

#endif /* BIOBIPED_BIOBIPED_H */
