/*
 * The simulator's output channels, declared once.
 *
 * BBS_CHANNELS lists every channel group: its name, the former name it still answers to (""
 * for none), unit, shape, meaning and the expression of one value. Everything else follows from
 * it: the channel names and units (bb_sim_channel), the lookup by name (bb_sim_channel_find),
 * the row writer (bbs_output_row), the group table (bb_sim_channel_group_at) from which the
 * Python layer builds SimResult's arrays and their shapes. Adding a channel is one line here
 * (and, when it needs a quantity the evaluation does not keep yet, a field of bbs_eval in
 * bb_sim_internal.h): tests/python/test_sim_channels.py builds a copy of the library with one
 * more line and checks that its name, its values and its place in the row follow. New
 * channels go at the end, so that the index of every channel stays what it was.
 *
 * Shapes: SCALAR (one channel), JOINT (per leg and joint), STRUCT (per leg and structure, in
 * bbtStructure order), CONTACT (per leg and contact point: heel, toe), LEG (per leg). In the
 * expression, l is the leg and i the joint, structure or contact point; m the model, t the
 * time, x the state, e the evaluation (bbs_eval), energy the consumed energies up to t and
 * budget the energy budget there (flows up to t, stores at t; BB_SIM_NBUDGET values; NULL
 * without the model's energy_budget, whose channels are then NaN).
 */
#include <stdio.h>
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

/* The total vertical ground force, summed heel and toe of leg 0, then of leg 1. */
static inline double grf_total(const bbs_eval *e) {
  double total = 0.0;
  int c;
  for (c = 0; c < BBS_NCONTACT; c++) total += e->contact_force[c][1];
  return total;
}

/* The trunk's coordinate k (BBS_TRUNK_X, BBS_TRUNK_PITCH) of state x, or its speed, 0 for a
 * trunk mode that holds it. */
static inline double trunk_coordinate(const bb_sim_model *m, const double *x, int k, int speed) {
  return bbs_ntrunk(m) > k ? x[speed ? m->nq + k : k] : 0.0;
}

#define BBS_CHANNELS(X)                                                                        \
  X(t, "", "s", SCALAR, "time", t)                                                             \
  X(z, "", "m", SCALAR, "hip height", e->hip_height)                                           \
  X(zdot, "", "m/s", SCALAR, "hip speed (0 with the trunk held fixed)",                        \
    m->trunk_mode != BB_TRUNK_FIXED ? x[m->nq] : 0.0)                                          \
  X(q, "", "rad", JOINT, "joint angle", x[bbs_q(m, l, i)])                                     \
  X(qdot, "", "rad/s", JOINT, "joint speed", x[bbs_qd(m, l, i)])                               \
  X(theta, "", "rad", JOINT, "motor angle (joint side; a direct motor's is its joint's)",           \
    x[bbs_motor_angle(m, l, i)])                                                                 \
  X(thetadot, "", "rad/s", JOINT, "motor speed", x[bbs_motor_speed(m, l, i)])                   \
  X(theta_des, "", "rad", JOINT, "reference motor angle of the PD law (NaN: voltage input)",   \
    e->theta_des[l][i])                                                                        \
  X(tau_joint, "", "N m", JOINT, "the structures' torque on the joint, eq. (24)-(26)",         \
    e->leg[l].tau_joint[i])                                                                    \
  X(tau_em, "tau_m", "N m", JOINT, "the motor's electromagnetic torque k_t i (joint side)",    \
    e->tau_m[l][i])                                                                            \
  X(u, "", "V", JOINT, "motor voltage, after saturation", e->u[l][i])                          \
  X(current, "", "A", JOINT, "motor current", e->current[l][i])                                \
  X(power, "", "W", JOINT, "electrical power u i", e->power[l][i])                             \
  X(energy, "", "J", JOINT, "consumed energy so far, eq. (27) with positive power only",       \
    energy[l][i])                                                                              \
  X(tau_proximal, "tau", "N m", STRUCT, "a structure's torque on its proximal joint",          \
    e->leg[l].tau_struct[i][0])                                                                \
  X(tau_distal, "tau2", "N m", STRUCT,                                                         \
    "a biarticular structure's torque on its distal joint (0 for the others)",                 \
    e->leg[l].tau_struct[i][1])                                                                \
  X(tau_structure_motor, "taum", "N m", STRUCT,                                                \
    "a motor-driven structure's elastic torque on its motor, eq. (3)/(10) (0 for the others)", \
    e->leg[l].tau_struct_motor[i])                                                             \
  X(force, "", "N", STRUCT, "tendon force (0 for the b-SEA)", e->leg[l].force_struct[i])      \
  X(grf_x, "", "N", CONTACT, "horizontal ground force on the contact point",                   \
    e->contact_force[2 * l + i][0])                                                            \
  X(grf_y, "", "N", CONTACT, "vertical ground force on the contact point",                     \
    e->contact_force[2 * l + i][1])                                                            \
  X(foot_x, "", "m", CONTACT, "contact point position x", e->contact_pos[2 * l + i][0])        \
  X(foot_y, "", "m", CONTACT, "contact point height", e->contact_pos[2 * l + i][1])            \
  X(grf_total, "", "N", SCALAR, "total vertical ground force", grf_total(e))                   \
  X(u_command, "", "V", JOINT, "the voltage the control demands, before saturation",           \
    e->u_command[l][i])                                                                        \
  X(thetadot_des, "", "rad/s", JOINT, "reference motor speed of the PD law (NaN: voltage "     \
    "input)", e->thetadot_des[l][i])                                                           \
  X(x, "", "m", SCALAR, "forward position of the hip axis (0 unless planar or on the boom)",   \
    trunk_coordinate(m, x, BBS_TRUNK_X, 0))                                                    \
  X(xdot, "", "m/s", SCALAR, "forward speed of the hip axis (0 unless planar or on the boom)", \
    trunk_coordinate(m, x, BBS_TRUNK_X, 1))                                                    \
  X(pitch, "", "rad", SCALAR, "trunk pitch, counter-clockwise about +z: > 0 leans back (0 "    \
    "unless planar)", trunk_coordinate(m, x, BBS_TRUNK_PITCH, 0))                              \
  X(pitchdot, "", "rad/s", SCALAR, "trunk pitch rate (0 unless planar)",                       \
    trunk_coordinate(m, x, BBS_TRUNK_PITCH, 1))                                                \
  BB_SIM_BUDGET(BBS_BUDGET_CHANNEL, X)

/* The energy budget's entries (BB_SIM_BUDGET, include/biobiped/sim.h) as channels budget_NAME:
 * a flow's integral from time 0 up to the sample, a store's value at the sample [J]. */
#define BBS_BUDGET_CHANNEL(X, name, shape, role, doc)                                          \
  X(budget_##name, "", "J", shape, doc, budget ? budget[BB_BUDGET_##name + BIDX_##shape] : NAN)
#define BIDX_SCALAR 0
#define BIDX_JOINT (BB_NJOINT * l + i)
#define BIDX_STRUCT (BB_NSTRUCT * l + i)
#define BIDX_CONTACT (2 * l + i)
#define BIDX_LEG l

/* Rows and columns of each shape. */
#define ROWS_SCALAR 1
#define COLS_SCALAR 1
#define ROWS_JOINT BB_NLEG
#define COLS_JOINT BB_NJOINT
#define ROWS_STRUCT BB_NLEG
#define COLS_STRUCT BB_NSTRUCT
#define ROWS_CONTACT BB_NLEG
#define COLS_CONTACT 2
#define ROWS_LEG BB_NLEG
#define COLS_LEG 1
enum { K_SCALAR, K_JOINT, K_STRUCT, K_CONTACT, K_LEG };

/* ---- the group table --------------------------------------------------------------------- */

/* The first channel of each group, CH_name, as constants: each group's enumerator follows the
 * previous group's last channel. */
#define BBS_ENUM(name, alias, unit, shape, doc, expr)                                           \
  CH_##name, CH_LAST_##name = CH_##name + ROWS_##shape * COLS_##shape - 1,
enum { BBS_CHANNELS(BBS_ENUM) NCHANNEL };
#undef BBS_ENUM

typedef struct group {
  bb_sim_channel_group g;
  int kind;
} group;

#define BBS_GROUP(name, alias, unit, shape, doc, expr)                                          \
  {{#name, alias, unit, doc, ROWS_##shape, COLS_##shape, CH_##name}, K_##shape},
static const group groups[] = {BBS_CHANNELS(BBS_GROUP)};
#undef BBS_GROUP

enum { NGROUP = (int)(sizeof groups / sizeof groups[0]) };

int bb_sim_nchannel_group(void) { return NGROUP; }

const bb_sim_channel_group *bb_sim_channel_group_at(int g) {
  return (g >= 0 && g < NGROUP) ? &groups[g].g : NULL;
}

int bb_sim_nchannel(void) { return NCHANNEL; }

static const char *const contact_names[2] = {"heel", "toe"};

/* The suffix of element i (row-major) of a group: "[leg][joint]" and so on. */
static void suffix(const group *c, int i, char *buf, size_t len) {
  const int l = i / c->g.cols, k = i % c->g.cols;
  const char *what = c->kind == K_JOINT    ? bbu_joint_name(k)
                     : c->kind == K_STRUCT ? bb_structure_name(k)
                                           : contact_names[k];
  if (c->kind == K_SCALAR)
    buf[0] = '\0';
  else if (c->kind == K_LEG)
    snprintf(buf, len, "[%d]", l);
  else
    snprintf(buf, len, "[%d][%s]", l, what);
}

int bb_sim_channel(int i, char *name, size_t len, const char **unit) {
  int g;
  if (i < 0) return BB_ERR_RANGE;
  for (g = 0; g < NGROUP; g++) {
    const group *c = &groups[g];
    const int n = c->g.rows * c->g.cols;
    if (i < n) {
      if (unit) *unit = c->g.unit;
      if (name && len) {
        char sfx[32];
        suffix(c, i, sfx, sizeof sfx);
        snprintf(name, len, "%s%s", c->g.name, sfx);
      }
      return BB_OK;
    }
    i -= n;
  }
  return BB_ERR_RANGE;
}

int bb_sim_channel_find(const char *name) {
  int g, i, first = 0;
  if (name == NULL) return -1;
  for (g = 0; g < NGROUP; first += groups[g].g.rows * groups[g].g.cols, g++) {
    const group *c = &groups[g];
    const char *base[2];
    int b;
    base[0] = c->g.name;
    base[1] = c->g.alias;
    for (b = 0; b < 2; b++) {
      const size_t n = strlen(base[b]);
      if (n == 0 || strncmp(name, base[b], n) != 0) continue;
      if (c->kind == K_SCALAR) {
        if (name[n] == '\0') return first;
        continue;
      }
      for (i = 0; i < c->g.rows * c->g.cols; i++) {
        char sfx[32];
        suffix(c, i, sfx, sizeof sfx);
        if (strcmp(name + n, sfx) == 0) return first + i;
      }
    }
  }
  return -1;
}

/* ---- the row writer ---------------------------------------------------------------------- */

#define ROW_SCALAR(expr) row[k++] = (expr);
#define ROW_JOINT(expr)                                                                        \
  for (l = 0; l < BB_NLEG; l++)                                                                \
    for (i = 0; i < BB_NJOINT; i++) row[k++] = (expr);
#define ROW_STRUCT(expr)                                                                       \
  for (l = 0; l < BB_NLEG; l++)                                                                \
    for (i = 0; i < BB_NSTRUCT; i++) row[k++] = (expr);
#define ROW_CONTACT(expr)                                                                      \
  for (l = 0; l < BB_NLEG; l++)                                                                \
    for (i = 0; i < 2; i++) row[k++] = (expr);
#define ROW_LEG(expr)                                                                          \
  for (l = 0; l < BB_NLEG; l++) row[k++] = (expr);
#define BBS_ROW(name, alias, unit, shape, doc, expr) ROW_##shape(expr)

void bbs_output_row(const bb_sim_model *m, double t, const double *x, const bbs_eval *e,
                    const double energy[BB_NLEG][BB_NJOINT], const double *budget,
                    double *row) {
  int l, i, k = 0;
  BBS_CHANNELS(BBS_ROW)
}
