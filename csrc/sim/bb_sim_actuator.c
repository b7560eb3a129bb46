/*
 * Joints and motors of the simulator.
 *
 * Joints: the structures' torques (the core kernel's bb_leg, generalized forces on the joint
 * coordinates), viscous and smoothed Coulomb friction c tanh(v / friction_speed), and optional
 * limits as one-sided spring-dampers. Motors (one per joint, reflected to the joint side):
 * eq. (1) without inductance, i = (u - k_v thetadot) / R_a with the voltage saturated at the
 * supply, tau_m = k_t i; the rotor, eq. (2), I_m thetadd = tau_m - d_m thetadot
 * - c_m tanh(thetadot / v_s) + g(Q), with Q the structure's generalized force on the rotor and
 * g the gear (docs/simulator.md). motor_mode (bbtMotor) removes a motor (none) or gears it
 * rigidly to its joint (direct).
 */
#include "core/bb_internal.h"
#include "core/bb_math.h"
#include "sim/bb_sim_internal.h"

static inline int limit_hit(const bb_sim_model *m, int l, int j, double q) {
  return m->limits_enabled && (q > m->limit_hi[l][j] || q < m->limit_lo[l][j]);
}

void bbs_joints(const bb_sim_model *m, int l, const double ql[BB_NJOINT],
                const double qdl[BB_NJOINT], int jacobian, bbs_eval *e, double *tau) {
  int j;
  for (j = 0; j < BB_NJOINT; j++) {
    const int d = bbs_q(m, l, j);
    const double v = qdl[j], vs = m->friction_speed;
    const double tv = m->joint_coulomb[l][j] > 0.0 ? bbu_tanh(v / vs) : 0.0;
    double tj = e->leg[l].tau_joint[j], damp = m->joint_damping[l][j];
    /* Joint friction (the paper: u-SEA joints only, by default) and optional limits. */
    tj -= m->joint_damping[l][j] * v + m->joint_coulomb[l][j] * tv;
    if (m->limits_enabled) {
      if (ql[j] > m->limit_hi[l][j])
        tj -= m->limit_stiffness * (ql[j] - m->limit_hi[l][j]) + m->limit_damping * v;
      else if (ql[j] < m->limit_lo[l][j])
        tj -= m->limit_stiffness * (ql[j] - m->limit_lo[l][j]) + m->limit_damping * v;
    }
    tau[d] = tj;
    if (!jacobian) continue;
    {
      const int hit = limit_hit(m, l, j, ql[j]);
      damp += m->joint_coulomb[l][j] / vs * (1.0 - tv * tv);
      if (j == BB_HIP && (m->legs[l].enabled & BB_MASK(BB_GLIL))) damp += m->legs[l].glil.d;
      if (hit) damp += m->limit_damping;
      e->link_damping[d] = damp;
      e->link_stiffness[d] = -e->leg[l].dtau_joint[j][j] + (hit ? m->limit_stiffness : 0.0);
    }
  }
}

/* The elastic load on motor j of leg l, the generalized force -dV/dtheta on the rotor
 * (docs/conventions.md), and minus its derivative with respect to theta. */
static inline void motor_load(const bb_sim_model *m, int l, int j, const bb_leg_out *o,
                              double w1, double w2, double *load, double *dload) {
  const int s = bbu_motor_structure(j);
  *load = 0.0;
  *dload = 0.0;
  if (m->legs[l].enabled & BB_MASK(s)) {
    const double tm = o->tau_struct_motor[s], dtm = o->dtau_motor[j][3 + j];
    if (j == BB_HIP) {
      *load = -tm;
      *dload = dtm;
    } else {
      /* tau_M is the generalized force on the winding w: on theta it is w' tau_M. */
      *load = tm * w1;
      *dload = -(dtm * w1 * w1 + tm * w2);
    }
  }
}

/* The gearhead's factor on the load: eq. (2) scales it by mu; the dissipative gear loses
 * (1 - mu) of the power in the direction it flows (smoothed over GEAR_BAND W). Also its
 * derivative with respect to the power p = load w, which the W-matrix needs: within the band
 * the factor changes by (1/mu - mu) over 0.2 W, a stiff damping load^2 |dfactor/dp| on the
 * rotor. */
#define GEAR_BAND 0.1
static inline double gear_factor(const bb_sim_model *m, int l, int j, double load, double w,
                                 double *dfactor_dp) {
  if (m->gear_model == BB_GEAR_PAPER) {
    *dfactor_dp = 0.0;
    return m->motor_efficiency[l][j];
  }
  {
    const double mu = m->motor_efficiency[l][j], th = bbu_tanh(load * w / GEAR_BAND);
    *dfactor_dp = 0.5 * (mu - 1.0 / mu) * (1.0 - th * th) / GEAR_BAND;
    return 0.5 * (mu + 1.0 / mu) + 0.5 * (mu - 1.0 / mu) * th;
  }
}

double bbs_gear_power(const bb_sim_model *m, int l, int j, double tau_motor, double w1,
                      double thetadot, double *factor) {
  /* motor_load's load (tau_motor is 0 where the structure is disabled: load 0 there too). */
  const double load = j == BB_HIP ? -tau_motor : tau_motor * w1;
  double dfactor;
  *factor = gear_factor(m, l, j, load, thetadot, &dfactor);
  return load * thetadot;
}

/* A none motor: no rotor, no current, no power; its rotor states stay where they are. */
static void motor_absent(int l, int j, int jacobian, bbs_eval *e) {
  e->saturated[l][j] = 0;
  e->u[l][j] = e->current[l][j] = e->tau_m[l][j] = e->power[l][j] = 0.0;
  e->thdd[l][j] = 0.0;
  if (!jacobian) return;
  e->rotor_a[l][j] = e->rotor_b[l][j] = 0.0;
}

/* A direct motor at joint speed w with its voltage, current and torque in e: the rotor's
 * friction taken from k_t i, the rest through the gear to the joint (the four-quadrant gear on
 * the power drive w it transmits: mu drive when the motor drives the joint, drive / mu when
 * the joint drives the motor); the rotor's inertia is the joint's armature (bbs_tree_dynamics).
 * The W-matrix's stiff part goes to the joint: the gear's share of the control law's gains,
 * back-EMF and the rotor's friction, as a SEA rotor's own (rotor_a, rotor_b) would be. */
static void motor_direct(const bb_sim_model *m, int l, int j, double w, int sat,
                         const bbs_command *cmd, int jacobian, bbs_eval *e, double *tau) {
  const int d = bbs_q(m, l, j);
  const double vs = m->friction_speed, kt_r = m->motor_kt[l][j] / m->motor_resistance[l][j];
  const double tw = m->motor_coulomb[l][j] > 0.0 ? bbu_tanh(w / vs) : 0.0;
  const double drive =
      e->tau_m[l][j] - m->motor_damping[l][j] * w - m->motor_coulomb[l][j] * tw;
  double dfactor;
  const double factor = gear_factor(m, l, j, drive, w, &dfactor);
  tau[d] += factor * drive;
  e->thdd[l][j] = 0.0;
  if (!jacobian) return;
  e->rotor_a[l][j] = e->rotor_b[l][j] = 0.0;
  e->link_stiffness[d] += factor * (sat ? 0.0 : kt_r * cmd->kp);
  e->link_damping[d] += factor * (kt_r * ((sat ? 0.0 : cmd->kd) + m->motor_kv[l][j]) +
                                  m->motor_damping[l][j] +
                                  m->motor_coulomb[l][j] / vs * (1.0 - tw * tw));
}

/* Motor j of leg l at motor speed w under the command cmd, with the structure's winding
 * derivatives w1, w2; mode is its bbtMotor (BB_MOTOR_SEA for every motor of an all-sea model,
 * whose loop then runs the code it ran before motor_mode existed). */
BB_INLINE void motor(const bb_sim_model *m, int l, int j, int mode, double w, double w1,
                     double w2, const bbs_command *cmd, int jacobian, bbs_eval *e,
                     double *tau) {
  const double vs = m->friction_speed;
  const double R = m->motor_resistance[l][j], kt = m->motor_kt[l][j];
  const double Im = m->motor_inertia[l][j];
  const double tw = m->motor_coulomb[l][j] > 0.0 ? bbu_tanh(w / vs) : 0.0;
  double u, load, dload, factor, dfactor, a_el, b_el;
  int sat;
  /* The control's demand, saturated at the supply; eq. (1). */
  e->theta_des[l][j] = cmd->theta_ref;
  e->thetadot_des[l][j] = cmd->thetadot_ref;
  e->u_command[l][j] = cmd->u;
  e->law_kp[l][j] = cmd->kp;
  e->law_kd[l][j] = cmd->kd;
  if (mode == BB_MOTOR_NONE) {
    motor_absent(l, j, jacobian, e);
    return;
  }
  u = bbs_saturate(cmd->u, m->voltage_limit, &sat);
  e->saturated[l][j] = sat;
  e->u[l][j] = u;
  e->current[l][j] = (u - m->motor_kv[l][j] * w) / R;
  e->tau_m[l][j] = kt * e->current[l][j];
  e->power[l][j] = u * e->current[l][j];
  if (mode == BB_MOTOR_DIRECT) {
    motor_direct(m, l, j, w, sat, cmd, jacobian, e, tau);
    return;
  }
  motor_load(m, l, j, &e->leg[l], w1, w2, &load, &dload);
  factor = gear_factor(m, l, j, load, w, &dfactor);
  /* Rotor, eq. (2). */
  e->thdd[l][j] = (e->tau_m[l][j] - m->motor_damping[l][j] * w - m->motor_coulomb[l][j] * tw +
                   factor * load) / Im;
  if (!jacobian) return;
  /* Its stiff diagonal part, for the Rosenbrock-W step: the control law's partials (none
   * while saturated), back-EMF, friction and the geared elastic load: -d(factor load)/dtheta
   * and -d(factor load)/dthetadot, with factor a function of the power load thetadot. */
  a_el = dload * (factor + dfactor * load * w);
  {
    /* The hip's b-SEA damping makes the load depend on the rotor speed too. */
    const double dload_dw =
        j == BB_HIP && (m->legs[l].enabled & BB_MASK(BB_GLIL)) ? -m->legs[l].glil.d : 0.0;
    b_el = -(dfactor * load * (load + w * dload_dw) + factor * dload_dw);
  }
  e->rotor_a[l][j] = ((sat ? 0.0 : kt / R * cmd->kp) + a_el) / Im;
  e->rotor_b[l][j] = (kt / R * ((sat ? 0.0 : cmd->kd) + m->motor_kv[l][j]) +
                      m->motor_damping[l][j] + m->motor_coulomb[l][j] / vs * (1.0 - tw * tw) +
                      b_el) / Im;
  if (e->rotor_a[l][j] < 0.0) e->rotor_a[l][j] = 0.0;
}

void bbs_motors(const bb_sim_model *m, int l, const double thetadot[BB_NJOINT],
                const double w1[BB_NJOINT], const double w2[BB_NJOINT],
                const bbs_command cmd[BB_NJOINT], int jacobian, bbs_eval *e) {
  int j;
  for (j = 0; j < BB_NJOINT; j++)
    motor(m, l, j, BB_MOTOR_SEA, thetadot[j], w1[j], w2[j], &cmd[j], jacobian, e, NULL);
}

void bbs_motors_by_mode(const bb_sim_model *m, int l, const double thetadot[BB_NJOINT],
                        const double w1[BB_NJOINT], const double w2[BB_NJOINT],
                        const bbs_command cmd[BB_NJOINT], int jacobian, bbs_eval *e,
                        double *tau) {
  int j;
  for (j = 0; j < BB_NJOINT; j++)
    motor(m, l, j, m->motor_kind[l][j], thetadot[j], w1[j], w2[j], &cmd[j], jacobian, e, tau);
}
