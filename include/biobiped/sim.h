/*
 * biobiped/sim.h - the BioBiped1 hopping simulator (paper Section V).
 *
 * Part of the public API; include <biobiped/biobiped.h> rather than this file.
 *
 * Model: a trunk on a vertical guide, free in the plane, on a boom or held fixed, two three-segmented legs (thigh, shank,
 * foot with heel and toe contact points) with hip, knee and ankle joints, and per joint a
 * geared DC motor with its own rotor degree of freedom (reduced model: the rotor's kinetic
 * energy is I_m thetadot^2 / 2 about its own axis, coupled to the links only through the
 * series elastic structures). The structures are the leg's bb_leg (core kernel); their torques
 * are generalized forces on the joint and rotor coordinates. Motor electrical dynamics eq. (1)
 * without inductance, rotor dynamics eq. (2), PD control on the motor angle with the voltage
 * saturated, compliant Hunt-Crossley ground contact with a tangential spring-damper limited
 * to the Coulomb cone. See docs/simulator.md for the equations and docs/parameters.md for
 * every default.
 *
 * MuJoCo-style split: bb_sim_model holds every parameter (a plain struct, filled by
 * bb_sim_default and edited by the caller, then validated once by bb_sim_setup); a bb_sim_data
 * block holds everything a simulation needs to continue (time, state, control inputs, the
 * integrator's memory, the running metrics and the latest derived quantities). bb_sim_reset
 * starts it, bb_sim_step advances it by any time (adaptive sub-steps inside), bb_sim_read gives
 * every output channel at the current instant; between steps the caller writes the control
 * inputs (bb_sim_data_ctrl), or installs a control callback. bb_sim_run is one such loop over a
 * data block on its stack: it writes caller-provided buffers (bb_sim_output) and a
 * bb_sim_metrics struct. The library keeps no state between calls; one model serves any number
 * of data blocks (one per thread), since nothing writes the model during a simulation.
 *
 * Indices: leg 0 is the left leg, 1 the right; joints BB_HIP, BB_KNEE, BB_ANKLE; segments
 * BB_THIGH, BB_SHANK, BB_FOOT. SI units throughout.
 */
#ifndef BIOBIPED_SIM_H
#define BIOBIPED_SIM_H

#include <limits.h>

#include "leg.h"
#include "preset.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { BB_NLEG = 2, BB_NMOTOR = BB_NLEG * BB_NJOINT };
enum { BB_THIGH = 0, BB_SHANK = 1, BB_FOOT = 2, BB_NSEG = 3 };

/* How the trunk (the root of the tree) is held. Its coordinates, in this order in the state
 * (docs/simulator.md, "The trunk"): the hip axis's height z (the plane's y), its forward
 * position x and the trunk's pitch, the angle of the trunk frame from upright,
 * counter-clockwise about +z (docs/conventions.md): pitch > 0 tilts the trunk backwards (its
 * top moves towards -x), pitch < 0 forwards. The hip angles stay relative to the trunk. */
typedef enum bbtTrunk {
  BB_TRUNK_FIXED = 0,    /* held in the air at trunk_height (runs 1 and 2): no coordinate */
  BB_TRUNK_VERTICAL = 1, /* free on a vertical guide (runs 3 and 4): z */
  BB_TRUNK_PLANAR = 2,   /* free in the plane: z, x and pitch */
  BB_TRUNK_BOOM = 3      /* on a boom that keeps it upright: z and x free, the pitch held at 0 */
} bbtTrunk;

/* The gearhead's efficiency mu in eq. (2) (docs/simulator.md, "Motors"). */
typedef enum bbtGear {
  BB_GEAR_PAPER = 0,    /* eq. (2) as printed: the rotor feels mu times the elastic load in
                           both directions of power flow, so with mu < 1 the gear hands the
                           spring more power than the motor gives it (it creates energy) */
  BB_GEAR_PHYSICAL = 1, /* four-quadrant (the default): load / mu when the motor drives the
                           load, mu times the load when the load drives the motor; the gear
                           loses (1 - mu) of the power in the direction it flows */
  BB_GEAR_DISSIPATIVE = BB_GEAR_PHYSICAL /* the former name of BB_GEAR_PHYSICAL */
} bbtGear;

/* What the motor of a joint does (motor_mode, one per leg and joint; docs/simulator.md,
 * "Motors: sea, none, direct"). The state keeps every motor's rotor angle and speed whatever
 * the mode, so that its layout and the integrator's W-matrix are the same for every model:
 * the rotor states of a none or a direct motor are constants (their derivatives are exactly
 * zero, whatever values they hold). */
typedef enum bbtMotor {
  BB_MOTOR_SEA = 0,   /* drives its joint's series elastic structure (the hip's b-SEA GLIL, the
                         knee's u-SEA VAS, the ankle's u-SEA SOL; bb_motor_structure): the
                         paper's robot, the default */
  BB_MOTOR_NONE = 1,  /* no motor: no rotor, no voltage, no current, no power, no control. The
                         motor's structure, if attached, is a passive spring to a fixed anchor:
                         the u-SEA's pulley, the b-SEA's motor side, held at the rotor angle of
                         the state (bb_sim_initial_state puts it at the stretched posture's
                         set-point of setpoint_rule, theta_stretched, for the whole run) */
  BB_MOTOR_DIRECT = 2 /* rigid, directly geared: the motor drives the joint through the gear,
                         no series elasticity (the motor's structure must be detached). The
                         rotor turns with the joint (its angle and speed are the joint's, the
                         rotor states are unused), its inertia motor_inertia adds to the joint's
                         diagonal of the mass matrix (armature), the joint gets the gear's share
                         of k_t i minus the rotor's friction, and the PD law acts on the joint
                         angle (the set-points are the postures themselves) */
} bbtMotor;

/* How the motor set-points of the two postures are derived at set-up (docs/simulator.md,
 * "Control"). Section V estimates the motor angles "by computing the equilibrium length of
 * the tendons for the desired joint angles" and keeps "the motor trajectories and control"
 * unchanged from run to run. */
typedef enum bbtSetpoint {
  BB_SETPOINT_BALANCE = 0, /* the motor angle at which all the structures spanning the joint
                              are in balance (zero torque): it changes when an antagonist is
                              attached, so runs 1-4 get different set-points */
  BB_SETPOINT_OWN = 1,     /* each motor's own structure at rest at the posture: the u-SEA's
                              tendon just taut (dl = 0), the b-SEA undeflected (theta = q);
                              the same set-points in runs 1-4 (the default) */
  BB_SETPOINT_STANCE = 2   /* each motor's own structure holds the posture against the stance
                              load: stance_load body weights per leg pushing up at the foot's
                              lowest contact point; the same in runs 1-4 */
} bbtSetpoint;

/* The unit of the PD gains kp, kd (Table IV gives none). */
typedef enum bbtGainUnit {
  BB_GAIN_VOLTAGE = 0, /* V/rad and V s/rad: the PD law's output is the voltage (the default) */
  BB_GAIN_TORQUE = 1   /* N m/rad and N m s/rad of a torque loop: the motor torque
                          kp e + kd edot, realised through the current by the voltage
                          u = R / k_t (kp e + kd edot) + k_v thetadot, saturated at
                          voltage_limit like every command */
} bbtGainUnit;

/* Which part of a run the consumed energy (metrics energy, energy_joint, energy_leg) covers;
 * both are always in energy_whole and energy_steady. */
typedef enum bbtEnergyWindow {
  BB_ENERGY_WHOLE = 0, /* the whole run (the default) */
  BB_ENERGY_STEADY = 1 /* the steady state after metrics_skip, like the other metrics */
} bbtEnergyWindow;

typedef enum bbtIntegrator {
  BB_INT_ROSW = 0,       /* adaptive Rosenbrock-W ROS34PW2, order 3(2): the default */
  BB_INT_ROSW_FIXED = 1, /* the same scheme with the fixed step h_fixed */
  BB_INT_DP5 = 2,        /* adaptive explicit Dormand-Prince 5(4) (non-stiff cross-check) */
  BB_INT_RK4 = 3         /* classical Runge-Kutta 4 with the fixed step h_fixed */
} bbtIntegrator;

/* The valid range of a double field, element by element (docs/parameters.md, "Valid
 * ranges"): the sign every element must have, with lo and hi the range of its magnitude. */
typedef enum bbtRule {
  BB_RULE_ANY = 0,    /* any sign, |x| <= hi */
  BB_RULE_POS = 1,    /* x > 0 and lo <= x <= hi (lo 0: any x > 0) */
  BB_RULE_NONNEG = 2, /* x = 0, or lo <= x <= hi */
  BB_RULE_UNIT = 3    /* 0 < x <= 1 and lo <= x <= hi */
} bbtRule;

/* Every parameter of the model, once: type, name, shape, unit, valid range, place in a model
 * file and meaning. The struct below, the field table (bb_sim_field), set-up's range checks,
 * the Python configuration, the model file's loader and writer, its JSON Schema
 * (models/schema.json) and its reference (docs/model-format.md) are all generated from it.
 *   BB_I(name, lo, hi, json, doc)                   int in [lo, hi] (option fields: one of
 *                                                   their named values, bb_sim_option)
 *   BB_S(name, unit, rule, lo, hi, json, doc)       double
 *   BB_V(name, n, unit, rule, lo, hi, json, doc)    double[n]
 *   BB_M(name, n, m, unit, rule, lo, hi, json, doc) double[n][m]
 * rule is a bbtRule. json is the field's place in a model file (docs/model-format.md): a path
 * from the document's root in which each "[]" (or "<joint>", a key named after the joint)
 * takes the next index of the element, the leg first; an index left over selects an element
 * of the number array found there. " x gear_ratio" (or "^2") says that the file holds the
 * motor's own value and the field is that times the motor's gear ratio (squared). */
#define BB_SIM_FIELDS(BB_I, BB_S, BB_V, BB_M)                                                  \
  /* trunk */                                                                                  \
  BB_I(trunk_mode, 0, 3, "root.type",                                                          \
       "bbtTrunk: 0 held fixed in the air (runs 1-2), 1 on a vertical guide (runs 3-4), 2 "     \
       "planar (x, z and pitch free), 3 boom (x and z free, upright)")                          \
  BB_S(trunk_height, "m", BB_RULE_ANY, 0, 10, "root.height",                                   \
       "height of the hip axis: constant when fixed; the initial height when free, or <= 0 "   \
       "to start with the lowest contact point on the ground")                                 \
  BB_S(trunk_mass, "kg", BB_RULE_POS, 1e-3, 1e4, "root.mass",                                  \
       "trunk mass, hip motors included")                                                      \
  BB_V(trunk_com, 2, "m", BB_RULE_ANY, 0, 10, "root.com",                                      \
       "trunk centre of mass in the trunk frame (origin on the hip axis)")                     \
  BB_S(trunk_inertia, "kg m^2", BB_RULE_POS, 1e-9, 1e4, "root.inertia",                        \
       "trunk inertia about its centre of mass")                                               \
  BB_S(gravity, "m/s^2", BB_RULE_NONNEG, 1e-3, 100, "gravity",                                 \
       "gravitational acceleration")                                                           \
  /* segments */                                                                               \
  BB_M(seg_mass, 2, 3, "kg", BB_RULE_POS, 1e-4, 1e3, "legs[].segments[].mass",                 \
       "mass of thigh, shank, foot (motors they carry included)")                              \
  BB_M(seg_com_x, 2, 3, "m", BB_RULE_ANY, 0, 10, "legs[].segments[].com[0]",                   \
       "centre of mass x in the segment's proximal joint frame")                               \
  BB_M(seg_com_y, 2, 3, "m", BB_RULE_ANY, 0, 10, "legs[].segments[].com[1]",                   \
       "centre of mass y in the segment's proximal joint frame")                               \
  BB_M(seg_inertia, 2, 3, "kg m^2", BB_RULE_POS, 1e-12, 1e3, "legs[].segments[].inertia",      \
       "segment inertia about its centre of mass")                                             \
  BB_V(thigh_length, 2, "m", BB_RULE_POS, 1e-3, 10, "legs[].segments[0].length",               \
       "hip to knee; must match the RF/BF offsets")                                            \
  BB_V(shank_length, 2, "m", BB_RULE_POS, 1e-3, 10, "legs[].segments[1].length",               \
       "knee to ankle; must match the GAS offset")                                             \
  BB_M(heel, 2, 2, "m", BB_RULE_ANY, 0, 10, "legs[].segments[2].contacts.heel",                \
       "heel contact point (x, y) in the ankle frame of the foot")                             \
  BB_M(toe, 2, 2, "m", BB_RULE_ANY, 0, 10, "legs[].segments[2].contacts.toe",                  \
       "toe contact point (x, y) in the ankle frame of the foot")                              \
  /* motors, reflected to the joint side */                                                    \
  BB_M(motor_mode, 2, 3, "1", BB_RULE_NONNEG, 1, 2, "legs[].motors[].drives",                  \
       "bbtMotor, an option field of doubles: 0 sea (drives its u-SEA or b-SEA), 1 none (no "   \
       "motor; its structure anchored), 2 direct (geared rigidly to the joint)")               \
  BB_M(motor_resistance, 2, 3, "Ohm", BB_RULE_POS, 1e-4, 1e6, "legs[].motors[].resistance",    \
       "armature resistance R_a")                                                              \
  BB_M(motor_kt, 2, 3, "N m/A", BB_RULE_POS, 1e-6, 1e4, "legs[].motors[].kt x gear_ratio",     \
       "torque constant times the gear ratio")                                                 \
  BB_M(motor_kv, 2, 3, "V s/rad", BB_RULE_NONNEG, 0, 1e4, "legs[].motors[].kv x gear_ratio",   \
       "speed (back-EMF) constant times the gear ratio")                                       \
  BB_M(motor_inertia, 2, 3, "kg m^2", BB_RULE_POS, 1e-9, 1e3,                                  \
       "legs[].motors[].rotor_inertia x gear_ratio^2",                                         \
       "rotor and gearhead inertia times the gear ratio^2")                                    \
  BB_M(motor_damping, 2, 3, "N m s/rad", BB_RULE_NONNEG, 0, 1e4,                               \
       "legs[].motors[].damping x gear_ratio^2",                                               \
       "viscous friction d_m of the rotor")                                                    \
  BB_M(motor_coulomb, 2, 3, "N m", BB_RULE_NONNEG, 0, 1e4, "legs[].motors[].coulomb x gear_ratio", \
       "Coulomb friction of the rotor (smoothed)")                                             \
  BB_M(motor_efficiency, 2, 3, "1", BB_RULE_UNIT, 0.01, 1, "legs[].motors[].efficiency",       \
       "gearhead efficiency mu, in (0, 1]")                                                    \
  BB_I(gear_model, 0, 1, "actuation.gear_model",                                               \
       "bbtGear: 0 paper (eq. (2) as printed), 1 physical (four-quadrant)")                    \
  BB_S(winding_band, "rad", BB_RULE_NONNEG, 0, 0.5, "actuation.winding_band",                  \
       "half-width of the band about theta = 0 over which a u-SEA's tendon reverses its "      \
       "winding: eq. (4)'s |theta| is a C2 polynomial inside it (0: exact)")                   \
  BB_S(voltage_limit, "V", BB_RULE_POS, 1e-3, 1e4, "actuation.voltage_limit",                  \
       "supply voltage: |u| is saturated here")                                                \
  /* joint friction and limits */                                                              \
  BB_M(joint_damping, 2, 3, "N m s/rad", BB_RULE_NONNEG, 0, 1e4,                              \
       "legs[].segments[].joint.damping",                                                      \
       "viscous friction in the joint")                                                        \
  BB_M(joint_coulomb, 2, 3, "N m", BB_RULE_NONNEG, 0, 1e4, "legs[].segments[].joint.coulomb",  \
       "Coulomb friction in the joint (smoothed)")                                             \
  BB_S(friction_speed, "rad/s", BB_RULE_POS, 1e-6, 1e3, "joints.friction_speed",               \
       "Coulomb friction is c tanh(v / friction_speed)")                                       \
  BB_I(limits_enabled, 0, 1, "joints.limits_enabled",                                          \
       "1: joint limits act as stiff one-sided spring-dampers (off: paper)")                   \
  BB_M(limit_lo, 2, 3, "rad", BB_RULE_ANY, 0, 100, "legs[].segments[].joint.limits[0]",        \
       "lower joint limit")                                                                    \
  BB_M(limit_hi, 2, 3, "rad", BB_RULE_ANY, 0, 100, "legs[].segments[].joint.limits[1]",        \
       "upper joint limit")                                                                    \
  BB_S(limit_stiffness, "N m/rad", BB_RULE_NONNEG, 0, 1e9, "joints.limit_stiffness",           \
       "stiffness of a joint limit")                                                           \
  BB_S(limit_damping, "N m s/rad", BB_RULE_NONNEG, 0, 1e6, "joints.limit_damping",             \
       "damping of a joint limit (only while it is penetrated)")                               \
  /* control */                                                                                \
  BB_M(kp, 2, 3, "V/rad", BB_RULE_NONNEG, 0, 1e6, "legs[].motors[].kp",                        \
       "P gain of the motor-angle PD controller (Table IV; N m/rad with gain_unit torque)")    \
  BB_M(kd, 2, 3, "V s/rad", BB_RULE_NONNEG, 0, 1e6, "legs[].motors[].kd",                      \
       "D gain (Table IV; N m s/rad with gain_unit torque)")                                   \
  BB_I(gain_unit, 0, 1, "control.gain_unit",                                                   \
       "bbtGainUnit: 0 voltage (kp, kd in V/rad), 1 torque (N m/rad of a torque loop)")        \
  BB_S(period, "s", BB_RULE_POS, 1e-3, 1e12, "control.period",                                 \
       "cycle time of the desired motor trajectories")                                         \
  BB_S(control_period, "s", BB_RULE_POS, 1e-6, 10, "control.control_period",                   \
       "period of a control callback (or a Python controller): its output is held for one "    \
       "period (zero-order hold)")                                                             \
  BB_V(phase, 2, "1", BB_RULE_ANY, 0, 1e3, "legs[].phase",                                     \
       "phase offset of each leg, in cycles (0, 0: synchronous; 0, 0.5: alternate)")           \
  BB_M(posture_stretched, 2, 3, "rad", BB_RULE_ANY, 0, 6.3, "legs[].postures.stretched.<joint>", \
       "joint angles of the stretched posture (hip, knee, ankle)")                             \
  BB_M(posture_bent, 2, 3, "rad", BB_RULE_ANY, 0, 6.3, "legs[].postures.bent.<joint>",         \
       "joint angles of the bent posture")                                                     \
  BB_S(trajectory_skew, "1", BB_RULE_POS, 0.05, 0.95, "control.trajectory_skew",               \
       "phase of the cycle at which the built-in motion reaches the bent posture (0.5: the "   \
       "raised cosine; else two half cosines)")                                                \
  BB_I(setpoint_rule, 0, 2, "control.setpoint_rule",                                           \
       "bbtSetpoint: 0 balance (all structures), 1 own (each motor's own structure at "        \
       "rest), 2 stance (own structure against stance_load)")                                  \
  BB_S(stance_load, "1", BB_RULE_NONNEG, 0, 100, "control.stance_load",                        \
       "setpoint_rule stance: the vertical force on each leg's lowest contact point, in "      \
       "body weights")                                                                         \
  /* ground */                                                                                 \
  BB_I(ground_enabled, 0, 1, "ground.enabled",                                                 \
       "1: ground contact at heel and toe (runs 3-4); 0: no ground")                           \
  BB_S(ground_stiffness, "N/m^n", BB_RULE_POS, 1, 1e12, "ground.stiffness",                    \
       "Hunt-Crossley stiffness k: f = k z^n (1 + 1.5 alpha zdot)")                            \
  BB_S(ground_exponent, "1", BB_RULE_POS, 0, 3, "ground.exponent",                             \
       "Hunt-Crossley exponent n")                                                             \
  BB_S(ground_alpha, "s/m", BB_RULE_NONNEG, 0, 1e3, "ground.alpha",                            \
       "Hunt-Crossley damping alpha")                                                          \
  BB_S(ground_friction, "1", BB_RULE_NONNEG, 0, 10, "ground.friction",                         \
       "Coulomb friction coefficient mu")                                                      \
  BB_S(ground_tangent_stiffness, "N/m", BB_RULE_POS, 1e-3, 1e9, "ground.tangent_stiffness",    \
       "tangential (stiction) spring")                                                         \
  BB_S(ground_tangent_damping, "N s/m", BB_RULE_POS, 1e-3, 1e7, "ground.tangent_damping",      \
       "tangential damper in parallel with the spring")                                        \
  /* integration and outputs */                                                                \
  BB_I(integrator, 0, 3, "integrator.method",                                                  \
       "0: adaptive ROS34PW2, 1: ROS34PW2 fixed step, 2: adaptive DP5, 3: RK4")                \
  BB_S(rtol, "1", BB_RULE_POS, 1e-14, 1, "integrator.rtol",                                    \
       "relative tolerance of the adaptive integrators")                                       \
  BB_S(atol, "1", BB_RULE_POS, 1e-15, 1, "integrator.atol",                                    \
       "absolute tolerance, scaled per state (rad, m, J ...; docs/simulator.md)")              \
  BB_S(atol_rate, "1/s", BB_RULE_POS, 1e-3, 1e6, "integrator.atol_rate",                       \
       "the speeds' absolute tolerance is atol_rate atol (rad/s, m/s): the rate at which a "   \
       "speed error weighs as much as an angle error")                                         \
  BB_S(h_fixed, "s", BB_RULE_POS, 1e-9, 1, "integrator.h_fixed",                               \
       "step of the fixed-step integrators")                                                   \
  BB_S(h_max, "s", BB_RULE_POS, 1e-9, 1, "integrator.h_max",                                   \
       "largest step of the adaptive integrators")                                             \
  BB_S(h_min, "s", BB_RULE_NONNEG, 0, 1, "integrator.h_min",                                   \
       "smallest step: below it the run stops with BB_ERR_STEPSIZE")                           \
  BB_I(max_steps, 1, INT_MAX, "integrator.max_steps",                                          \
       "step budget: a run that needs more stops with BB_ERR_STEPSIZE")                        \
  BB_S(metrics_rate, "Hz", BB_RULE_POS, 1e-3, 1e7, "metrics.rate",                             \
       "sampling rate of the metrics (duty factor, clearance, voltage)")                       \
  BB_S(metrics_skip, "s", BB_RULE_NONNEG, 0, 1e6, "metrics.skip",                              \
       "initial transient left out of the metrics")                                            \
  BB_I(energy_window, 0, 1, "metrics.energy_window",                                           \
       "bbtEnergyWindow: 0 whole run, 1 steady state after metrics_skip")                      \
  BB_I(energy_budget, 0, 1, "metrics.energy_budget",                                           \
       "1: integrate the energy budget (BB_SIM_BUDGET, docs/energy.md) at the consumed "       \
       "energy's quadrature nodes; 0 (the default, a run's cost without it): its metrics and " \
       "budget_* channels are NaN; every other metric and channel is the same bit for bit "    \
       "either way")                                                                           \
  BB_S(max_speed, "rad/s", BB_RULE_POS, 1e-3, 1e7, "integrator.max_speed",                     \
       "a joint or rotor speed beyond this counts as divergence")                              \
  BB_I(mirror_legs, 0, 1, "integrator.mirror_legs",                                            \
       "1: while the two legs, their states and their inputs are identical, evaluate one "     \
       "and copy it to the other (bit for bit the same results); 0: both always")

typedef struct bb_sim_model {
#define BB_DECL_I(name, lo, hi, json, doc) int name;
#define BB_DECL_S(name, unit, rule, lo, hi, json, doc) double name;
#define BB_DECL_V(name, n, unit, rule, lo, hi, json, doc) double name[n];
#define BB_DECL_M(name, n, m, unit, rule, lo, hi, json, doc) double name[n][m];
  BB_SIM_FIELDS(BB_DECL_I, BB_DECL_S, BB_DECL_V, BB_DECL_M)
#undef BB_DECL_I
#undef BB_DECL_S
#undef BB_DECL_V
#undef BB_DECL_M
  bb_leg legs[BB_NLEG]; /* the structures of each leg (core kernel) */
  /* Derived by bb_sim_setup; do not set. */
  double theta_stretched[BB_NLEG][BB_NJOINT]; /* motor set-points of the two postures [rad] */
  double theta_bent[BB_NLEG][BB_NJOINT];
  /* 1 where no motor angle holds the posture in equilibrium (the other structures pull the
   * joint the way the tendon would) and the set-point is the tendon just unloaded instead. */
  int clamped_stretched[BB_NLEG][BB_NJOINT], clamped_bent[BB_NLEG][BB_NJOINT];
  int motor_kind[BB_NLEG][BB_NJOINT]; /* motor_mode as a bbtMotor */
  int all_sea;        /* 1: every motor is BB_MOTOR_SEA (the paper's robot, whose code path is
                         that of the simulator before motor_mode existed) */
  int legs_identical; /* 1: the legs' parameters are equal bit for bit (mirror_legs can act) */
  int nq;      /* link degrees of freedom: 6 (trunk fixed), 7 (guide), 8 (boom), 9 (planar) */
  int nstate;  /* length of the state vector */
  int ready;   /* set by a successful bb_sim_setup */
} bb_sim_model;

/* Field table: every BB_SIM_FIELDS entry with its offset, for generic access (the Python
 * layer, the model file, documentation). kind: 'i' int, 'd' double; rows x cols doubles for
 * arrays. rule (a bbtRule), lo and hi: the valid range of every element (ints: lo <= x <= hi,
 * rule unused); json: the field's place in a model file (BB_SIM_FIELDS). */
typedef struct bb_sim_field {
  const char *name, *unit, *doc;
  char kind;
  int rows, cols;
  size_t offset;
  int rule;
  double lo, hi;
  const char *json;
} bb_sim_field;

/* The number of fields and field i (NULL when out of range); static storage. */
int bb_sim_nfield(void);
const bb_sim_field *bb_sim_field_at(int i);
/* The field called name, or NULL. */
const bb_sim_field *bb_sim_field_find(const char *name);
/* Check one element x of the double field f against its range (rule, lo, hi), as
 * bb_sim_setup does: BB_OK, or BB_ERR_NONFINITE, BB_ERR_NEGATIVE or BB_ERR_RANGE with a
 * message that starts with `where` (the element's name, e.g. "seg_mass[1][2]") and states the
 * rule. */
int bb_sim_field_check(const bb_sim_field *f, double x, const char *where, char *errbuf,
                       size_t errlen);

/* The named values of the option fields (the int fields that select a reading or a mode:
 * trunk_mode, gear_model, gain_unit, setpoint_rule, energy_window, integrator; and the one
 * per-motor option, the double matrix motor_mode, each element of which must be exactly one
 * of its values), declared once; set-up refuses a value that is not listed, naming the field
 * (the element) and its values, and the Python layer takes the names. */
typedef struct bb_sim_option {
  const char *field, *name; /* e.g. "gear_model", "physical" */
  int value;                /* the enum value, e.g. BB_GEAR_PHYSICAL */
  const char *doc;
} bb_sim_option;
/* The number of named values, and value i (NULL when out of range); static storage. */
int bb_sim_noption(void);
const bb_sim_option *bb_sim_option_at(int i);
/* The value called name of the option field `field` into *value: BB_OK, or BB_ERR_RANGE (with
 * a message listing the names) for an unknown field or name. */
int bb_sim_option_value(const char *field, const char *name, int *value, char *errbuf,
                        size_t errlen);
/* The name of value `value` of the option field `field`, or NULL. */
const char *bb_sim_option_name(const char *field, int value);

/* BioBiped1's defaults (docs/parameters.md) with the legs and settings of experiment 1..4 of
 * Table III (runs 1-2: trunk fixed, no ground; runs 3-4: vertical guide on the ground), or 0
 * for every structure attached, on the ground. preset may be NULL for bb_preset_default. The
 * model still needs bb_sim_setup. */
int bb_sim_default(bb_sim_model *m, int experiment, const bb_preset *preset, char *errbuf,
                   size_t errlen);

/* Validate every parameter (the message names the field, e.g. "motor_kt[1][2]: must be > 0"),
 * check that the biarticular offsets match the segment lengths, compute the motor set-points
 * of the two postures from the tendon equilibrium (bb_leg_setpoint with zero torque; where
 * none exists, the closest motor angle, flagged in clamped_*; a u-SEA without a pulley,
 * r_m = 0, has none: BB_ERR_INVALID) and the derived sizes. */
int bb_sim_setup(bb_sim_model *m, char *errbuf, size_t errlen);

/* Postures that fit the vertical guide: the ankle angle [rad] that puts the toe of leg `leg`
 * straight under the hip axis (zero horizontal distance) at the hip and knee angles hip,
 * knee [rad], with the foot pitched toe down (the toe its lowest contact point, as SOL's 3 deg
 * rest angle of Table III requires of every ankle set-point below it), from the model's
 * thigh_length, shank_length, heel and toe (m need not be set up). Of the two ankle angles
 * that put the toe under the hip, the one with the heel above the toe. BB_ERR_NOSOLUTION when
 * the toe cannot reach the vertical through the hip (the ankle lies farther from it than the
 * toe's distance from the ankle); BB_ERR_RANGE for a bad leg. docs/parameters.md gives the
 * constraint and the default postures derived from it. */
int bb_sim_guide_ankle(const bb_sim_model *m, int leg, double hip, double knee, double *ankle,
                       char *errbuf, size_t errlen);

/* The horizontal position [m] of the toe and heel of leg `leg` relative to the hip axis, and
 * their heights relative to it, at joint angles q (hip, knee, ankle) [rad]: x[0] heel, x[1]
 * toe; y likewise (forward kinematics of docs/conventions.md; m need not be set up). */
int bb_sim_foot_points(const bb_sim_model *m, int leg, const double q[BB_NJOINT], double x[2],
                       double y[2]);

/* ------------------------------------------------------------------------------------------ */
/* Outputs                                                                                    */
/* ------------------------------------------------------------------------------------------ */

/* Time series: sampled at `rate` [Hz] (0: none) into buffer, row-major nsample x nchannel,
 * with nchannel = bb_sim_nchannel() and at most capacity rows; *nwritten receives the number
 * of rows written. The buffer is owned by the caller. */
typedef struct bb_sim_output {
  double rate;
  double *buffer;
  size_t capacity;
  size_t *nwritten;
} bb_sim_output;

/* The fixed list of output channels (time, joint and motor states, every structure's torques,
 * motor torque, voltage, current and power, contact forces, hip height, energies, the
 * demanded voltages and the references), declared once in csrc/sim/bb_sim_output.c; new
 * channels are appended, so a channel's index never changes. */
int bb_sim_nchannel(void);
/* Name and unit of channel i: the name, e.g. "q[0][knee]" (left knee angle),
 * "tau_proximal[1][vas]", "grf_y[0][toe]", "t", is written into name (len bytes,
 * NUL-terminated); *unit points to static storage. Returns BB_ERR_RANGE for a bad index. */
int bb_sim_channel(int i, char *name, size_t len, const char **unit);
/* The index of the channel called name, or -1. Former names of renamed channels are accepted
 * too: "tau_m[l][j]" (now tau_em), "tau[l][s]" (tau_proximal), "tau2[l][s]" (tau_distal) and
 * "taum[l][s]" (tau_structure_motor). */
int bb_sim_channel_find(const char *name);

/* The channels in groups of one quantity each, in channel order: a scalar (rows = cols = 1), or
 * one channel per leg and joint (BB_NLEG x BB_NJOINT), per leg and structure (BB_NLEG x
 * BB_NSTRUCT, bbtStructure order) or per leg and contact point (BB_NLEG x 2: heel, toe), row
 * by row from channel `first` on. alias is the group's former name ("" for none). */
typedef struct bb_sim_channel_group {
  const char *name, *alias, *unit, *doc;
  int rows, cols, first;
} bb_sim_channel_group;
/* The number of groups, and group g (NULL when out of range); static storage. */
int bb_sim_nchannel_group(void);
const bb_sim_channel_group *bb_sim_channel_group_at(int g);

/* The energy budget of a run (docs/energy.md), declared once: every way the model takes in,
 * dissipates or stores energy, found term by term in its equations of motion. The metrics
 * (bb_sim_metrics.budget), the output channels budget_NAME (csrc/sim/bb_sim_output.c), the
 * Python dict and SimResult.energy_budget, the command line and the docs all follow from this
 * list.
 *   X(Y, name, shape, role, doc)   Y: passed through (for tables that nest this one)
 * shape: JOINT (per leg and joint: its motor, its joint), STRUCT (per leg and structure,
 * bbtStructure order), CONTACT (per leg and contact point: heel, toe), LEG (per leg), SCALAR.
 * role: INPUT (energy drawn from the supply), LOSS (dissipated), STORE (stored; the budget
 * counts its change), PART (a share or a transfer inside the budget, not in the first law's
 * sum). The first law: sum of INPUT = sum of LOSS + sum of the changes of STORE, at every
 * instant, within the integrator's tolerance (tests/c/sim/test_sim_budget.c). Flows are
 * integrated along every step with the consumed energy's quadrature; stores are state
 * functions. All in J. Only with the model's energy_budget = 1: without it (the default) the
 * metrics and channels of the budget are NaN and a run costs what it did before the budget. */
#define BB_SIM_BUDGET(X, Y)                                                                    \
  X(Y, electrical, JOINT, INPUT, "electrical energy u i drawn from the supply, net")           \
  X(Y, electrical_positive, JOINT, PART,                                                       \
    "its positive part: the consumed energy of eq. (27), bit for bit")                         \
  X(Y, electrical_negative, JOINT, PART,                                                       \
    "its negative part (<= 0): what a regenerating supply would get back")                     \
  X(Y, copper, JOINT, LOSS, "copper loss R_a i^2 of the winding")                              \
  X(Y, conversion, JOINT, LOSS,                                                                \
    "(k_v - k_t) i thetadot: the back-EMF power k_v i thetadot minus the mechanical power "    \
    "k_t i thetadot (nonzero when the two constants differ, as the catalogue's do)")          \
  X(Y, gear, JOINT, LOSS,                                                                      \
    "gearhead loss: the share (1 - mu) of the power in the direction it flows (negative: "    \
    "energy the gear creates, under the paper's gear model or within the smoothing band)")     \
  X(Y, rotor_viscous, JOINT, LOSS, "rotor viscous friction d_m thetadot^2")                    \
  X(Y, rotor_coulomb, JOINT, LOSS, "rotor Coulomb friction c_m tanh(thetadot / v_s) thetadot") \
  X(Y, rotor_kinetic, JOINT, STORE, "rotor kinetic energy I_m thetadot^2 / 2")                 \
  X(Y, structure_work, JOINT, PART,                                                            \
    "mechanical work the gear delivers into the motor's structure (b-SEA, VAS, SOL)")          \
  X(Y, joint_friction, JOINT, LOSS, "joint friction, viscous and Coulomb")                     \
  X(Y, limit_damping, JOINT, LOSS, "damping of a penetrated joint limit")                      \
  X(Y, limit_elastic, JOINT, STORE, "spring energy of a penetrated joint limit")               \
  X(Y, elastic, STRUCT, STORE, "elastic energy of the structure: F^2 / 2k, k (theta - q)^2 / 2") \
  X(Y, bsea_damping, LEG, LOSS, "the hip b-SEA's damper d (thetadot - qdot)^2")                \
  X(Y, ground_damping, CONTACT, LOSS,                                                          \
    "ground contact, normal: the Hunt-Crossley damping (with what the clipped force leaves)")   \
  X(Y, ground_tangential, CONTACT, LOSS,                                                       \
    "ground contact, tangential: its damper and Coulomb slider")                               \
  X(Y, ground_elastic, CONTACT, STORE,                                                         \
    "ground contact springs: normal k z^(n+1) / (n+1), tangential k_t s^2 / 2")               \
  X(Y, link_kinetic, LEG, STORE, "kinetic energy of the leg's thigh, shank and foot")          \
  X(Y, link_potential, LEG, STORE, "potential energy of the leg's segments (above y = 0)")     \
  X(Y, trunk_kinetic, SCALAR, STORE, "kinetic energy of the trunk")                            \
  X(Y, trunk_potential, SCALAR, STORE, "potential energy of the trunk (above y = 0)")

/* The rows and columns of each budget shape, and the index of every entry's first element in
 * bb_sim_metrics.budget (BB_BUDGET_name; its elements row by row from there). */
#define BB_BUDGET_ROWS_JOINT BB_NLEG
#define BB_BUDGET_COLS_JOINT BB_NJOINT
#define BB_BUDGET_ROWS_STRUCT BB_NLEG
#define BB_BUDGET_COLS_STRUCT BB_NSTRUCT
#define BB_BUDGET_ROWS_CONTACT BB_NLEG
#define BB_BUDGET_COLS_CONTACT 2
#define BB_BUDGET_ROWS_LEG BB_NLEG
#define BB_BUDGET_COLS_LEG 1
#define BB_BUDGET_ROWS_SCALAR 1
#define BB_BUDGET_COLS_SCALAR 1
#define BB_BUDGET_ENUM_(Y, name, shape, role, doc)                                             \
  BB_BUDGET_##name,                                                                            \
      BB_BUDGET_LAST_##name = BB_BUDGET_##name + BB_BUDGET_ROWS_##shape * BB_BUDGET_COLS_##shape - 1,
enum { BB_SIM_BUDGET(BB_BUDGET_ENUM_, 0) BB_SIM_NBUDGET };
#undef BB_BUDGET_ENUM_

typedef enum bbtBudgetRole {
  BB_BUDGET_INPUT = 0,
  BB_BUDGET_LOSS = 1,
  BB_BUDGET_STORE = 2,
  BB_BUDGET_PART = 3
} bbtBudgetRole;

/* One entry of the budget table: name, role (bbtBudgetRole) and its name ("input", "loss",
 * "store", "part"), meaning, shape and first element. */
typedef struct bb_sim_budget_group {
  const char *name, *role_name, *doc;
  int role, rows, cols, first;
} bb_sim_budget_group;
/* The number of entries, and entry g (NULL when out of range); static storage. */
int bb_sim_nbudget_group(void);
const bb_sim_budget_group *bb_sim_budget_group_at(int g);

/* Every stored energy of state x into the STORE entries of b (BB_SIM_NBUDGET values; the
 * others are left as they are) [J]: their sum is bb_sim_mechanical_energy(m, x) to rounding.
 * BB_ERR_NULL, or BB_ERR_INVALID for a model that is not set up. */
int bb_sim_budget_stores(const bb_sim_model *m, const double *x, double *b);

/* What a run reports: the paper's figures and the integrator's statistics. Time averages
 * leave out the first metrics_skip seconds. */
typedef struct bb_sim_metrics {
  double t_end;                          /* simulated time [s] */
  long nsteps, nrejected, nrhs;          /* accepted and rejected steps, RHS evaluations */
  double energy[BB_NLEG][BB_NJOINT];     /* consumed energy of each motor, eq. (27) with
                                            positive power only [J] */
  double energy_joint[BB_NJOINT];        /* per joint, mean over the legs (Table V) [J] */
  double energy_leg;                     /* hip + knee + ankle of energy_joint [J] */
  double duty_factor[BB_NLEG];           /* fraction of time the leg touches the ground */
  double ground_clearance[BB_NLEG];      /* mean over flight phases of the highest height of
                                            the foot's lowest contact point [m] */
  double hop_height;                     /* mean over flights of apex hip height minus the
                                            standing hip height [m] */
  int nflights;                          /* flight phases of leg 0 counted */
  double peak_grf;                       /* largest total vertical ground force / weight */
  double mean_peak_grf;                  /* mean over contact phases of their peak, / weight */
  double max_voltage[BB_NLEG][BB_NJOINT];   /* largest |u| [V] */
  double time_at_limit[BB_NLEG][BB_NJOINT]; /* time with |u| at the voltage limit [s] */
  double max_abs_voltage;                /* largest of max_voltage [V] (Python: max_voltage) */
  double max_command_voltage;            /* largest |u| the control demands (PD, voltage
                                            input or callback), before saturation [V]:
                                            <= voltage_limit exactly when no motor ever
                                            saturates */
  double standing_height;                /* hip height standing still in the stretched
                                            posture, the reference of hop_height [m] */
  /* Energies of both windows (bbtEnergyWindow), whatever energy_window says [J]. */
  double energy_whole[BB_NLEG][BB_NJOINT];  /* over the whole run */
  double energy_steady[BB_NLEG][BB_NJOINT]; /* after metrics_skip */
  /* The energy budget of the whole run (BB_SIM_BUDGET; element k of entry g at
   * bb_sim_budget_group_at(g)->first + k) [J]: for a flow its integral, for a store its
   * change; budget_start: every store's value at the start (0 for the flows). NaN, both,
   * without the model's energy_budget. */
  double budget[BB_SIM_NBUDGET];
  double budget_start[BB_SIM_NBUDGET];
} bb_sim_metrics;

/* Called about every 20 ms of simulated time (and at least every 256 passes of the
 * integrator's loop) with the current time and the time the call is heading for; a nonzero
 * return stops the run with BB_ERR_INTERRUPTED (how Python's Ctrl-C and progress bars work). */
typedef int (*bb_sim_progress_fn)(void *ctx, double t, double t_end);

/* Length of the state vector of a set-up model (at most BB_SIM_MAXSTATE; 0 when m is not set
 * up). */
#define BB_SIM_MAXSTATE 64
int bb_sim_nstate(const bb_sim_model *m);

/* The initial state: the stretched posture (each leg at its phase of the built-in motion),
 * motors at the built-in motion's set-points, at rest; a free trunk (guide, planar, boom) with
 * trunk_height <= 0 has the lowest contact point on the ground, x = 0 and pitch = 0. */
int bb_sim_initial_state(const bb_sim_model *m, double *x, char *errbuf, size_t errlen);

/* Name of state i of the model, for messages ("q[1][0]" = right hip angle, "z" = hip height,
 * "x" = hip forward position, "pitch" = trunk pitch, "theta[0][2]", "qdot...", "slip[1][heel]"). Returns BB_ERR_RANGE for a bad index and
 * BB_ERR_INVALID for a model that is not set up. */
int bb_sim_state_name(const bb_sim_model *m, int i, char *buf, size_t len);

/* The longest time a run can simulate: the step budget max_steps at the largest step (h_max
 * for the adaptive integrators, h_fixed for the fixed-step ones) [s]. bb_sim_run and
 * bb_sim_step stop at once with BB_ERR_STEPSIZE, the code of a run out of steps, for a longer
 * duration (one that could only run into the budget, after hours for a long one); 0 when m is
 * not set up. */
double bb_sim_max_duration(const bb_sim_model *m);

/* Integrate from the initial state (x0 NULL) or from x0 for `duration` seconds (at most
 * bb_sim_max_duration); the final state goes to x_end (bb_sim_nstate values) if not NULL, so a
 * run can be continued. The motors follow the built-in control. On failure (BB_ERR_DIVERGED,
 * BB_ERR_STEPSIZE, BB_ERR_INTERRUPTED) the message says when and where, and the outputs,
 * metrics and x_end hold what was computed up to then. out, metrics, x_end and progress may be
 * NULL. Equivalent to bb_sim_reset, bb_sim_step(duration) and bb_sim_data_metrics on a data
 * block of its own (it is that loop). */
int bb_sim_run(const bb_sim_model *m, const double *x0, double duration,
               const bb_sim_output *out, bb_sim_metrics *metrics, double *x_end,
               bb_sim_progress_fn progress, void *ctx, char *errbuf, size_t errlen);

/* The state derivative at time t under the built-in control (for tests and custom
 * integrators). BB_ERR_NULL for a NULL argument, BB_ERR_INVALID for a model that is not set
 * up, BB_ERR_DIVERGED for a singular mass matrix. */
int bb_sim_derivative(const bb_sim_model *m, double t, const double *x, double *dxdt);

/* Mechanical energy of the links and rotors: kinetic + gravitational + elastic (every
 * structure's spring) + contact springs [J]. Conserved by a passive, frictionless,
 * contact-free, undamped model (tests/c/sim/test_sim.c). NaN when m is NULL or not set up. */
double bb_sim_mechanical_energy(const bb_sim_model *m, const double *x);

/* ------------------------------------------------------------------------------------------ */
/* Control                                                                                    */
/* ------------------------------------------------------------------------------------------ */

/* How a motor is controlled. Every mode drives the motor through its voltage, saturated at
 * voltage_limit; the demand before saturation is recorded (channel u_command, metric
 * max_command_voltage). The PD law is u = kp (theta_ref - theta) + kd (thetadot_ref -
 * thetadot) with the model's gains (Table IV, read as V/rad and V s/rad). */
typedef enum bbtControl {
  BB_CTRL_BUILTIN = 0,      /* PD on the built-in raised cosine between the two postures'
                               set-points (the paper's experiments; the default) */
  BB_CTRL_TRAJECTORY = 1,   /* PD on the tabulated reference ctrl.trajectory */
  BB_CTRL_SETPOINT = 2,     /* PD on the reference ctrl.theta, ctrl.thetadot, held between
                               writes (zero-order hold) */
  BB_CTRL_INTERPOLATED = 3, /* PD on a stream of points: each written ctrl.theta,
                               ctrl.thetadot is reached at the end of the step that follows,
                               along the cubic Hermite from where the reference was (angle
                               and speed continuous), then followed on at ctrl.thetadot */
  BB_CTRL_VOLTAGE = 4       /* the voltage ctrl.voltage, held between writes */
} bbtControl;

/* Held or interpolated? A PD law with Table IV's hip gains is a stiff loop (the rotor speed
 * settles in 0.1 ms), so a reference speed held for 1 ms and then changed by thetadd dt jumps
 * the voltage by kd thetadd dt every period, and every jump is a current spike: the built-in
 * reference written as held set-points every 1 ms costs 1.8 % more hip energy than the
 * built-in run (5 s of run 3) and five times the integrator steps, every 0.5 ms 0.25 %
 * (tests/c/sim/test_sim_control.c). A stream of points is what BB_CTRL_INTERPOLATED is for, as
 * a motor driver's interpolating position mode: written for the end of each step, the same
 * reference gives the built-in energies within 0.1 %, at 1.1 times the built-in run's steps. */

/* The built-in motion's reference of every motor at time t: the raised cosine between the
 * set-points of the two postures with the cycle `period`, each leg at its `phase` (what
 * BB_CTRL_BUILTIN tracks) [rad, rad/s]. BB_ERR_INVALID for a model that is not set up,
 * BB_ERR_NONFINITE for t NaN or infinite, BB_ERR_RANGE for |t| beyond bb_sim_max_duration
 * (where the phase would lose its digits); the arrays are then left as they were. */
int bb_sim_builtin_reference(const bb_sim_model *m, double t, double theta[BB_NLEG][BB_NJOINT],
                             double thetadot[BB_NLEG][BB_NJOINT]);

/* A tabulated reference theta_desired(t) of every motor: n knots t[i] (strictly increasing)
 * with n rows of BB_NMOTOR motor angles theta[i * BB_NMOTOR + 3 l + j] [rad]. Between knots it
 * is the cubic spline through them (C2, so that the PD law's reference speed, its derivative,
 * is continuous and so is the voltage: a kink in the reference would be a jump of the
 * voltage, which costs the adaptive integrator rejected steps and the energy a spike).
 * period > 0 makes it periodic with that period (the periodic spline; t[n-1] - t[0] <
 * period, the segment from t[n-1] to t[0] + period closes the loop); period = 0 makes it start
 * and end at rest (the clamped spline with zero end slopes) and hold its end values before
 * t[0] and after t[n-1], so that the reference stays C1 there. Like any interpolating spline
 * it can overshoot between widely spaced knots of a steep step: tabulate such steps densely.
 * bb_sim_trajectory_create copies the table (the caller keeps its arrays) and returns NULL
 * with a message for a bad table (fewer than 2 knots, non-increasing or non-finite times or
 * angles, a period too short; times or a period beyond BB_SIM_MAX_TIME, angles beyond
 * BB_MAX_ANGLE, knots so close for their angles that the spline's speed passes BB_MAX_RATE)
 * or when out of memory; bb_sim_trajectory_free releases it. A
 * trajectory is read-only once created: any number of data blocks may share it. */
typedef struct bb_sim_trajectory bb_sim_trajectory;
#define BB_SIM_MAX_TIME 1e12 /* the largest |knot time| and period of a table [s] */
bb_sim_trajectory *bb_sim_trajectory_create(int n, const double *t, const double *theta,
                                            double period, char *errbuf, size_t errlen);
void bb_sim_trajectory_free(bb_sim_trajectory *tr);
/* The reference angles [rad] and speeds [rad/s] at time t; either output may be NULL. */
void bb_sim_trajectory_eval(const bb_sim_trajectory *tr, double t,
                            double theta[BB_NLEG][BB_NJOINT], double thetadot[BB_NLEG][BB_NJOINT]);

/* The control inputs of a data block (the mjData ctrl role), written by the caller between
 * steps; bb_sim_step reads them at its start (an input changed since the last step restarts
 * the integrator there, so held inputs are exact zero-order holds). bb_sim_step and
 * bb_sim_forward refuse bad inputs before the block moves, naming the input: a mode out of
 * range (BB_ERR_RANGE), trajectory mode without a trajectory (BB_ERR_INVALID), a reference or
 * voltage that is not finite (BB_ERR_NONFINITE), a reference beyond the structures' range of
 * tendon.h, BB_MAX_ANGLE or BB_MAX_RATE (BB_ERR_RANGE). */
typedef struct bb_sim_ctrl {
  int mode[BB_NLEG][BB_NJOINT];          /* bbtControl of each motor */
  double theta[BB_NLEG][BB_NJOINT];      /* BB_CTRL_SETPOINT, BB_CTRL_INTERPOLATED: reference
                                            motor angle [rad], |theta| <= BB_MAX_ANGLE */
  double thetadot[BB_NLEG][BB_NJOINT];   /* the same: reference motor speed [rad/s] (0: a pure
                                            set-point), |thetadot| <= BB_MAX_RATE */
  double voltage[BB_NLEG][BB_NJOINT];    /* BB_CTRL_VOLTAGE: demanded voltage [V] */
  const bb_sim_trajectory *trajectory;   /* BB_CTRL_TRAJECTORY: the table (the caller's; it
                                            must outlive its use) */
} bb_sim_ctrl;

/* ------------------------------------------------------------------------------------------ */
/* Step by step: the data block                                                               */
/* ------------------------------------------------------------------------------------------ */

/* The state of one simulation (opaque; the mjData role). It holds no pointer into itself or
 * into the model, so that memcpy of bb_sim_data_size() bytes copies a simulation (a checkpoint
 * that can be resumed) and blocks can sit side by side in one array. */
typedef struct bb_sim_data bb_sim_data;

/* A control callback, called with the data at time k * control_period (k = 0, 1, ...) before
 * the step that starts there. u holds each motor's current input in its mode: the voltage [V]
 * for BB_CTRL_VOLTAGE, the reference angle [rad] for BB_CTRL_SETPOINT and BB_CTRL_INTERPOLATED
 * (the reference speed stays ctrl.thetadot); motors in the other modes ignore it. What the
 * callback writes into u is held until its next call (zero-order hold, as on a real motor
 * driver; an interpolated point is reached at the next call). The callback may also write
 * the block's other inputs through bb_sim_data_ctrl (pass the block itself as `user`): the
 * reference speeds of the points, modes; everything is read after it returns. A nonzero
 * return stops the step with BB_ERR_INTERRUPTED. The data's channels (bb_sim_read) are those
 * of the current instant under the inputs held so far. */
typedef int (*bb_sim_control_fn)(const bb_sim_model *m, const bb_sim_data *d,
                                 double u[BB_NLEG][BB_NJOINT], void *user);

/* The size in bytes of a data block (a multiple of sizeof(double)). */
size_t bb_sim_data_size(void);

/* Make a data block in caller memory (at least bb_sim_data_size() bytes, aligned for double)
 * for the set-up model m and reset it (bb_sim_reset with x0 NULL); *d points to it. Returns
 * BB_ERR_NULL, BB_ERR_INVALID (m not set up, or the memory too small or misaligned) or a code
 * of bb_sim_reset. The block needs no freeing. */
int bb_sim_data_init(const bb_sim_model *m, void *mem, size_t size, bb_sim_data **d,
                     char *errbuf, size_t errlen);
/* The same with memory from malloc: NULL with a message on failure; free it with
 * bb_sim_data_free (which takes NULL). */
bb_sim_data *bb_sim_data_create(const bb_sim_model *m, char *errbuf, size_t errlen);
void bb_sim_data_free(bb_sim_data *d);

/* Start over at time 0 from the initial state (x0 NULL) or from x0 (bb_sim_nstate values):
 * clears the integrator's memory, the metrics and the outputs written; the control inputs,
 * the callbacks and the output buffer stay as set. Evaluates the model there (bb_sim_forward).
 * BB_ERR_DIVERGED for a state that is not finite or out of range (a speed beyond max_speed, a
 * joint or motor angle beyond BB_MAX_ANGLE, the hip height outside [-1, 100] m), the codes of
 * bb_sim_step for control inputs it would refuse; such a failure leaves the block as it was. */
int bb_sim_reset(const bb_sim_model *m, bb_sim_data *d, const double *x0);

/* Advance the simulation by dt > 0 seconds (at most bb_sim_max_duration minus the time
 * already taken by the step budget) with the model's integrator: adaptive sub-steps, the
 * control callback at its instants, outputs and metrics sampled on the way. When every motor
 * follows a smooth reference (built-in or trajectory) the integrator may step beyond t + dt and
 * interpolate there (cubic Hermite, order 3), so a run taken in many small steps takes the
 * same integrator steps, and gives the same states, as one long step; when some input is held
 * (set-point or voltage modes, or a callback) steps end exactly at t + dt and at the control
 * instants. On failure (BB_ERR_DIVERGED, BB_ERR_STEPSIZE, BB_ERR_INTERRUPTED, or a bad input:
 * BB_ERR_RANGE, BB_ERR_NONFINITE, BB_ERR_INVALID naming it) the block holds the last good
 * instant and bb_sim_data_error says what happened. */
int bb_sim_step(const bb_sim_model *m, bb_sim_data *d, double dt);

/* Recompute the derived quantities at the current instant (after writing the inputs, to read
 * the channels they give) without stepping. */
int bb_sim_forward(const bb_sim_model *m, bb_sim_data *d);

/* Every output channel at the current instant (bb_sim_nchannel values, in channel order) as
 * of the last bb_sim_reset, bb_sim_step or bb_sim_forward. */
int bb_sim_read(const bb_sim_model *m, const bb_sim_data *d, double *row);

/* Read access: the current time [s], the current state (bb_sim_nstate values, owned by the
 * block), the message of the last failure ("" after success). */
double bb_sim_data_time(const bb_sim_data *d);
const double *bb_sim_data_state(const bb_sim_data *d);
const char *bb_sim_data_error(const bb_sim_data *d);
/* The control inputs, for writing between steps. */
bb_sim_ctrl *bb_sim_data_ctrl(bb_sim_data *d);
/* The metrics of everything simulated since the reset (as bb_sim_run reports them). */
int bb_sim_data_metrics(const bb_sim_model *m, const bb_sim_data *d, bb_sim_metrics *out);

/* Install (fn NULL: remove) the control callback, the progress callback, or the output
 * buffer (out NULL: none). Outputs are sampled at k / out->rate from time 0 on, written from
 * row *out->nwritten on (the caller sets it, 0 to start) while rows are left. The output's
 * codes: BB_ERR_RANGE for a rate that is negative or not finite, or so high that the index k
 * of the first sample not yet passed, ceil(t rate), exceeds BB_SIM_MAX_SAMPLE; BB_ERR_INVALID
 * for a missing buffer or nwritten, or *nwritten > capacity; the block's output is then
 * unchanged. */
#define BB_SIM_MAX_SAMPLE 9e15 /* the largest sample index (beyond any a run reaches) */
int bb_sim_set_control(bb_sim_data *d, bb_sim_control_fn fn, void *user);
int bb_sim_set_progress(bb_sim_data *d, bb_sim_progress_fn fn, void *ctx);
int bb_sim_set_output(bb_sim_data *d, const bb_sim_output *out);
/* A known end of the simulation (the CVODE tstop role): no integrator step ends beyond
 * t_stop while it lies ahead, so that stepping to it in any increments takes exactly the steps
 * of bb_sim_run over the same time (which sets its duration so). t_stop <= 0 or INFINITY: none
 * (the default; kept by bb_sim_reset). */
int bb_sim_set_stop(bb_sim_data *d, double t_stop);


/* ------------------------------------------------------------------------------------------ */
/* Batches: many runs on many threads (csrc/sim/bb_sim_batch.c)                               */
/* ------------------------------------------------------------------------------------------ */

/* One run of a batch: bb_sim_run's arguments and results in one struct. The caller fills the
 * inputs (model set up by bb_sim_setup; x0, out and x_end may be NULL; out's buffer and
 * x_end belong to the caller and to this job alone), bb_sim_run_many fills the outputs. */
typedef struct bb_sim_job {
  /* inputs */
  const bb_sim_model *model;  /* the model to run (only read; jobs may share one) */
  const double *x0;           /* initial state (bb_sim_nstate values), NULL: the default */
  double duration;            /* simulated seconds, > 0 */
  const bb_sim_output *out;   /* time series of this run, NULL: none */
  double *x_end;              /* final state (bb_sim_nstate values), NULL: not wanted */
  bb_sim_progress_fn progress; /* this run's progress callback (bb_sim_run's), NULL: none;
                                  called from the thread that runs the job, a nonzero return
                                  stops this run with BB_ERR_INTERRUPTED */
  void *progress_ctx;         /* its context */
  /* outputs */
  int rc;                     /* bb_sim_run's result code (BB_ERR_INTERRUPTED: never started,
                                 the batch was stopped) */
  bb_sim_metrics metrics;     /* its metrics (zero for a run that never started) */
  char message[256];          /* its message ("" after success) */
} bb_sim_job;

/* Called after each finished run of a batch (serialised: never by two threads at once) with
 * the number of runs finished so far and the total; a nonzero return stops the batch: runs
 * not yet started are not started (rc BB_ERR_INTERRUPTED), those under way finish unless
 * their own progress callbacks (bb_sim_job.progress) stop them. */
typedef int (*bb_sim_batch_fn)(void *ctx, int done, int n);

/* The most threads bb_sim_run_many uses (more are clamped to it). */
#define BB_SIM_MAX_THREADS 256

/* Run n jobs on `threads` threads (the calling thread and threads - 1 more; at most n and at
 * most BB_SIM_MAX_THREADS are used), each with bb_sim_run (the built-in control). A job's results depend only on its own
 * inputs, never on the thread count or on the other jobs, so they are bit for bit those of
 * one bb_sim_run each; a failed run records its code and message and never stops the others.
 * If a thread cannot be started the batch runs on those that could (the results are the
 * same). Built with BB_NO_THREADS defined, every job runs in the calling thread. progress may
 * be NULL. Returns BB_ERR_NULL (jobs NULL with n > 0), BB_ERR_RANGE (n < 0 or threads < 1) or
 * BB_OK once every job has its rc; the per-job codes say which runs failed. */
int bb_sim_run_many(bb_sim_job *jobs, int n, int threads, bb_sim_batch_fn progress, void *ctx);

#ifdef __cplusplus
}
#endif
#endif /* BIOBIPED_SIM_H */
