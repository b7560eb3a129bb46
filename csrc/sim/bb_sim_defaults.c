/*
 * BioBiped1's defaults for the simulator (bb_sim_default).
 *
 * The defaults below are the simulator's half of the one place where BioBiped1's open
 * numbers are chosen (the structures' half is bb_preset.c); docs/parameters.md explains each
 * and must change with them.
 */
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

#define DEG (3.14159265358979323846 / 180.0)

/* ---- BioBiped1 defaults ------------------------------------------------------------------ */

/* Body: 1.1 m tall, 10 kg. Segment lengths from Winter's proportions (as bb_preset.c); the
 * mass is not human-like: each joint's motor unit (Maxon RE30 238 g + GP 32 C 194 g) sits on
 * the trunk (hip), the thigh (knee, at its pulley 15 cm above the knee) or the shank (ankle,
 * at its pulley 15 cm above the ankle). Structure masses are our estimates. */
#define H_ROBOT 1.1
#define M_ROBOT 10.0
#define M_MOTOR 0.432
#define M_THIGH_FRAME 0.35
#define M_SHANK_FRAME 0.25
#define M_FOOT 0.12

/* Add a point mass mp at (0, yp) to a rod of mass mr with its centre at (0, yr) and inertia
 * ir about it; returns mass, centre and inertia about the new centre. */
static void add_point_mass(double mr, double yr, double ir, double mp, double yp, double *m,
                           double *y, double *i) {
  *m = mr + mp;
  *y = (mr * yr + mp * yp) / *m;
  *i = ir + mr * (yr - *y) * (yr - *y) + mp * (yp - *y) * (yp - *y);
}

static void default_body(bb_sim_model *m, const bb_preset *p) {
  const double foot_len = 0.152 * H_ROBOT, ankle_h = 0.039 * H_ROBOT;
  int l;
  for (l = 0; l < BB_NLEG; l++) {
    const double lt = p->thigh_length, ls = p->shank_length;
    double mass, y, inertia;
    m->thigh_length[l] = lt;
    m->shank_length[l] = ls;
    /* Thigh: a rod (Winter: centre 0.433 l from the hip, radius of gyration 0.323 l) plus
     * the knee motor at its pulley. */
    add_point_mass(M_THIGH_FRAME, -0.433 * lt, M_THIGH_FRAME * (0.323 * lt) * (0.323 * lt),
                   M_MOTOR, -(lt - p->fixed[BB_VAS][1]), &mass, &y, &inertia);
    m->seg_mass[l][BB_THIGH] = mass;
    m->seg_com_x[l][BB_THIGH] = 0.0;
    m->seg_com_y[l][BB_THIGH] = y;
    m->seg_inertia[l][BB_THIGH] = inertia;
    /* Shank: a rod (0.433 l, 0.302 l) plus the ankle motor at its pulley. */
    add_point_mass(M_SHANK_FRAME, -0.433 * ls, M_SHANK_FRAME * (0.302 * ls) * (0.302 * ls),
                   M_MOTOR, -(ls - p->fixed[BB_SOL][1]), &mass, &y, &inertia);
    m->seg_mass[l][BB_SHANK] = mass;
    m->seg_com_x[l][BB_SHANK] = 0.0;
    m->seg_com_y[l][BB_SHANK] = y;
    m->seg_inertia[l][BB_SHANK] = inertia;
    /* Foot: ankle a quarter of the foot length from the heel, sole at the ankle height;
     * centre of mass mid-foot (Winter 0.5), radius of gyration 0.475 l. */
    m->heel[l][0] = -0.25 * foot_len;
    m->heel[l][1] = -ankle_h;
    m->toe[l][0] = 0.75 * foot_len;
    m->toe[l][1] = -ankle_h;
    m->seg_mass[l][BB_FOOT] = M_FOOT;
    m->seg_com_x[l][BB_FOOT] = 0.25 * foot_len;
    m->seg_com_y[l][BB_FOOT] = -0.5 * ankle_h;
    m->seg_inertia[l][BB_FOOT] = M_FOOT * (0.475 * foot_len) * (0.475 * foot_len);
  }
  m->trunk_mass = M_ROBOT;
  for (l = 0; l < BB_NLEG; l++)
    m->trunk_mass -= m->seg_mass[l][BB_THIGH] + m->seg_mass[l][BB_SHANK] + m->seg_mass[l][BB_FOOT];
  /* Trunk: from the hips to the top of the 1.1 m robot, centre of mass 0.2 m above the hips,
   * inertia of a 0.5 m x 0.2 m box. */
  m->trunk_com[0] = 0.0;
  m->trunk_com[1] = 0.2;
  m->trunk_inertia = m->trunk_mass * (0.5 * 0.5 + 0.2 * 0.2) / 12.0;
  m->gravity = 9.81;
}

/* Maxon RE30 24 V (catalogue: 0.611 Ohm, 25.9 mN m/A, 369 rpm/V, rotor 33.5 g cm^2, no-load
 * current 85.5 mA) with a GP 32 C 66:1 (3 stages, about 70 %, 0.8 g cm^2 assumed), reflected
 * to the joint side. Friction only in the u-SEAs' motors and joints, as in the paper: the
 * rotor's Coulomb friction is the no-load friction torque k_t I_0 reflected (0.146 N m). */
static void default_motors(bb_sim_model *m) {
  const double N = 66.0, kt = 0.0259, kv = 60.0 / (2.0 * 3.14159265358979323846 * 369.0);
  const double rotor = (33.5 + 0.8) * 1e-7;
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const int usea = j != BB_HIP;
      m->motor_resistance[l][j] = 0.611;
      m->motor_kt[l][j] = kt * N;
      m->motor_kv[l][j] = kv * N;
      m->motor_inertia[l][j] = rotor * N * N;
      m->motor_damping[l][j] = usea ? 0.005 : 0.0;
      m->motor_coulomb[l][j] = usea ? kt * 0.0855 * N : 0.0;
      m->motor_efficiency[l][j] = 0.7;
      m->joint_damping[l][j] = usea ? 0.01 : 0.0;
      m->joint_coulomb[l][j] = usea ? 0.05 : 0.0;
      /* Table IV. */
      m->kp[l][j] = j == BB_HIP ? 200.0 : 30.0;
      m->kd[l][j] = j == BB_HIP ? 50.0 : (j == BB_KNEE ? 8.0 : 4.0);
      m->limit_lo[l][j] = (j == BB_HIP ? -60.0 : j == BB_KNEE ? -150.0 : -60.0) * DEG;
      m->limit_hi[l][j] = (j == BB_HIP ? 120.0 : j == BB_KNEE ? 5.0 : 45.0) * DEG;
    }
  /* A gear that cannot create energy; eq. (2) as printed is BB_GEAR_PAPER. */
  m->gear_model = BB_GEAR_PHYSICAL;
  m->gain_unit = BB_GAIN_VOLTAGE;
  /* 0.3 deg: 0.1 mm of tendon on the 42 mm pulley (docs/simulator.md measures what it
   * changes). */
  m->winding_band = 0.005;
  m->voltage_limit = 24.0;
  m->friction_speed = 0.05;
  m->limits_enabled = 0;
  m->mirror_legs = 1;
  m->limit_stiffness = 500.0;
  m->limit_damping = 5.0;
}

/* Desired motion: oscillation between the stretched and the bent posture every 0.4 s; the
 * hip between 3 and 20 deg (Section V). The knee and ankle postures are ours (the paper gives
 * none), chosen to fit the vertical guide: the foot's contact point straight under the hip in
 * both postures, so that the ground's force has no lever on the hip and its spring does not
 * fight the ground in stance. SOL's rest angle is 3 deg (Table III), so every ankle set-point
 * lies below it and the foot is pitched toe down: the contact point is the toe, and given the
 * knee the ankle follows from the constraint (bb_sim_guide_ankle). Knees: stretched -10 deg,
 * bent -52 deg (8 deg short of VAS's and PL's rest angle -60 deg, so that the VAS motor keeps
 * its tendon wound, theta > 0, away from the reversal of the winding at theta = 0); ankles
 * then -55.9 and -16.4 deg. The set-points follow each motor's own tendon equilibrium at these
 * postures, the same in every run. docs/parameters.md, "Simulator: control and motion". */
static int default_motion(bb_sim_model *m, char *errbuf, size_t errlen) {
  static const double hip[2] = {3.0 * DEG, 20.0 * DEG}, knee[2] = {-10.0 * DEG, -52.0 * DEG};
  int l, k, rc;
  m->period = 0.4;
  m->trajectory_skew = 0.5;
  m->setpoint_rule = BB_SETPOINT_OWN;
  m->stance_load = 0.5; /* standing: each leg carries half the weight */
  for (l = 0; l < BB_NLEG; l++) {
    m->phase[l] = 0.0;
    for (k = 0; k < 2; k++) {
      double *q = k == 0 ? m->posture_stretched[l] : m->posture_bent[l];
      q[BB_HIP] = hip[k];
      q[BB_KNEE] = knee[k];
      if ((rc = bb_sim_guide_ankle(m, l, hip[k], knee[k], &q[BB_ANKLE], errbuf, errlen))) {
        bbu_error_prefix(errbuf, errlen, k == 0 ? "posture_stretched: " : "posture_bent: ");
        return rc;
      }
    }
  }
  return BB_OK;
}

/* Compliant ground (Hunt and Crossley 1975, Marhefka and Orin 1999): n = 1.5, alpha = 0.2 s/m;
 * k gives 2 mm of static penetration per contact point for a quarter of the robot's weight.
 * Tangential spring-damper in the Coulomb cone, mu = 0.8 (rubber soles on a floor). */
static void default_ground(bb_sim_model *m) {
  m->ground_enabled = 1;
  m->ground_stiffness = 2.7e5;
  m->ground_exponent = 1.5;
  m->ground_alpha = 0.2;
  m->ground_friction = 0.8;
  m->ground_tangent_stiffness = 2.0e4;
  m->ground_tangent_damping = 50.0;
}

static void default_numerics(bb_sim_model *m) {
  m->integrator = BB_INT_ROSW;
  /* 1e-4: with the four-quadrant gear the hop on the ground needs it (at 1e-3 run 4's leg
   * energy is 7 % above its converged value; docs/simulator.md, "Numerics"). */
  m->rtol = 1e-4;
  m->atol = 1e-6;
  m->atol_rate = 10.0;
  m->h_fixed = 1e-3; /* converged for ROS34PW2 (tests/c/sim/test_sim.c); RK4 needs about 1e-4 s */
  m->h_max = 5e-3;
  m->h_min = 1e-10;
  m->max_steps = 20000000;
  m->metrics_rate = 1000.0;
  m->metrics_skip = 0.8;
  m->energy_window = BB_ENERGY_WHOLE;
  m->energy_budget = 0;
  m->max_speed = 1e3;
  /* A control callback at 1 kHz, the rate of a typical motor driver's command interface. */
  m->control_period = 1e-3;
}

int bb_sim_default(bb_sim_model *m, int experiment, const bb_preset *preset, char *errbuf,
                   size_t errlen) {
  bb_preset p;
  int l, rc;
  if (m == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "model: NULL");
  if (experiment < 0 || experiment > BB_NEXPERIMENT)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "experiment: must be 0..%d (got %d)",
                     BB_NEXPERIMENT, experiment);
  if (preset)
    p = *preset;
  else
    bb_preset_default(&p);
  memset(m, 0, sizeof(*m));
  for (l = 0; l < BB_NLEG; l++)
    if ((rc = bb_preset_leg(&p, experiment, &m->legs[l], errbuf, errlen))) return rc;
  default_body(m, &p);
  default_motors(m);
  if ((rc = default_motion(m, errbuf, errlen))) return rc;
  default_ground(m);
  default_numerics(m);
  /* Runs 1 and 2: the robot held in the air, feet well clear of the (absent) ground. */
  if (experiment == 1 || experiment == 2) {
    m->trunk_mode = BB_TRUNK_FIXED;
    m->trunk_height = 0.8;
    m->ground_enabled = 0;
  } else {
    m->trunk_mode = BB_TRUNK_VERTICAL;
    m->trunk_height = 0.0;
  }
  return BB_OK;
}
