/*
 * The energy budget of the simulator (BB_SIM_BUDGET in include/biobiped/sim.h; docs/energy.md):
 * the integrands of its flows at one instant (bbs_budget_rates, at the consumed energy's
 * quadrature nodes) and its stored energies (bbs_budget_stores, at samples and at the ends).
 *
 * Every term of the equations of motion, as power [W]:
 *   motor (eq. (1)):  u i = R_a i^2 + k_v i thetadot
 *   rotor (eq. (2)):  k_t i thetadot = d/dt (I_m thetadot^2 / 2) + d_m thetadot^2
 *                     + c_m tanh(thetadot / v_s) thetadot + p (1 - g) - p,
 *                     p = Q thetadot the power of the structure's generalized force Q on the
 *                     rotor, g the gear's factor (the rotor feels g Q): the gear delivers -p
 *                     into the structure and loses p (1 - g)
 *   structures:       -p (all motors of a leg) = d/dt V + d (thetadot_hip - qdot_hip)^2
 *                     + tau_struct . qdot (V: their elastic energy; the b-SEA's damper)
 *   links:            tau_struct . qdot = d/dt (T + U) + joint friction + joint limits
 *                     + ground (normal: elastic and damping; tangential: spring, damper and
 *                     slider); the guide's force is normal to the trunk's only motion and the
 *                     fixed trunk does not move, so neither does work.
 * Summed, the electrical input is the losses plus the change of the stores.
 */
#include <string.h>

#include "core/bb_internal.h"
#include "core/bb_math.h"
#include "sim/bb_sim_internal.h"

/* ---- the table --------------------------------------------------------------------------- */

#define ROLE_NAME_INPUT "input"
#define ROLE_NAME_LOSS "loss"
#define ROLE_NAME_STORE "store"
#define ROLE_NAME_PART "part"
#define BBS_BGROUP(Y, name, shape, role, doc)                                                  \
  {#name, ROLE_NAME_##role, doc, BB_BUDGET_##role, BB_BUDGET_ROWS_##shape,                      \
   BB_BUDGET_COLS_##shape, BB_BUDGET_##name},
static const bb_sim_budget_group groups[] = {BB_SIM_BUDGET(BBS_BGROUP, 0)};
#undef BBS_BGROUP
enum { NGROUP = (int)(sizeof groups / sizeof groups[0]) };

int bb_sim_nbudget_group(void) { return NGROUP; }

const bb_sim_budget_group *bb_sim_budget_group_at(int g) {
  return (g >= 0 && g < NGROUP) ? &groups[g] : NULL;
}

#define STORE_MASK(Y, name, shape, role, doc)                                                  \
  for (k = 0; k < BB_BUDGET_ROWS_##shape * BB_BUDGET_COLS_##shape; k++)                        \
    mask[BB_BUDGET_##name + k] = BB_BUDGET_##role == BB_BUDGET_STORE;

void bbs_budget_store_mask(unsigned char mask[BB_SIM_NBUDGET]) {
  int k;
  BB_SIM_BUDGET(STORE_MASK, 0)
}
#undef STORE_MASK

/* Element indices: per leg and joint, structure, contact point, leg. */
#define IJ(name, l, j) (BB_BUDGET_##name + BB_NJOINT * (l) + (j))
#define IS(name, l, s) (BB_BUDGET_##name + BB_NSTRUCT * (l) + (s))
#define IC(name, l, c) (BB_BUDGET_##name + 2 * (l) + (c))
#define IL(name, l) (BB_BUDGET_##name + (l))

/* ---- flows ------------------------------------------------------------------------------- */

/* The elastic part k z^n of the normal contact force at height y (0 above the ground). */
static inline double normal_spring(const bb_sim_model *m, double y) {
  if (!(m->ground_enabled && y < 0.0)) return 0.0;
  return m->ground_stiffness * bbs_ground_zn(m, -y);
}

void bbs_budget_rates(const bb_sim_model *m, const bbs_inputs *in, double t, const double *x,
                      double power[BB_NLEG][BB_NJOINT], double *r) {
  const int nleg = bbs_mirrored(m, in, x) ? 1 : BB_NLEG;
  const double vs = m->friction_speed;
  int l, j, c;
  for (l = 0; l < nleg; l++) {
    double q[BB_NJOINT], qd[BB_NJOINT], th[BB_NJOINT], thd[BB_NJOINT], wind[BB_NJOINT];
    double w1[BB_NJOINT], tm[BB_NJOINT];
    bbs_command cmd[BB_NJOINT];
    bbs_foot foot;
    /* The feet's points only where a ground is (without one the tangential springs relax on
     * their own); their kinematics give cos q and sin q, else computed here. */
    if (m->ground_enabled) bbs_foot_kinematics(m, x, l, &foot);
    for (j = 0; j < BB_NJOINT; j++) {
      double d2;
      q[j] = x[bbs_q(m, l, j)];
      qd[j] = x[bbs_qd(m, l, j)];
      th[j] = x[bbs_th(m, l, j)];
      thd[j] = x[bbs_thd(m, l, j)];
      if (j == BB_HIP) {
        wind[j] = th[j];
        w1[j] = 1.0;
      } else {
        wind[j] = bbs_winding(th[j], m->winding_band, &w1[j], &d2);
      }
      if (!m->ground_enabled) bbu_sincos_fast(q[j], &foot.sq[j], &foot.cq[j]);
    }
    /* The gear's terms need each motor's own structure only (b-SEA, VAS, SOL). */
    bbu_leg_motor_torques(&m->legs[l], q, foot.cq, foot.sq, wind, qd, thd, tm);
    bbs_control_leg(m, in, l, t, th, thd, cmd);
    for (j = 0; j < BB_NJOINT; j++) {
      const double R = m->motor_resistance[l][j], kv = m->motor_kv[l][j], w = thd[j], v = qd[j];
      double u, i, p, factor, P, lim = 0.0;
      int sat;
      u = bbs_saturate(cmd[j].u, m->voltage_limit, &sat);
      i = (u - kv * w) / R;
      P = u * (u - kv * w) / R; /* bbs_power's expression: the same bits */
      power[l][j] = P;
      r[IJ(electrical, l, j)] = P;
      r[IJ(electrical_positive, l, j)] = P > 0.0 ? P : 0.0;
      r[IJ(electrical_negative, l, j)] = P < 0.0 ? P : 0.0;
      r[IJ(copper, l, j)] = R * i * i;
      r[IJ(conversion, l, j)] = (kv - m->motor_kt[l][j]) * i * w;
      r[IJ(rotor_viscous, l, j)] = m->motor_damping[l][j] * w * w;
      r[IJ(rotor_coulomb, l, j)] =
          m->motor_coulomb[l][j] > 0.0 ? m->motor_coulomb[l][j] * bbu_tanh(w / vs) * w : 0.0;
      p = bbs_gear_power(m, l, j, tm[j], w1[j], w, &factor);
      r[IJ(gear, l, j)] = p * (1.0 - factor);
      r[IJ(structure_work, l, j)] = -p;
      r[IJ(joint_friction, l, j)] =
          m->joint_damping[l][j] * v * v +
          (m->joint_coulomb[l][j] > 0.0 ? m->joint_coulomb[l][j] * bbu_tanh(v / vs) * v : 0.0);
      if (m->limits_enabled && (q[j] > m->limit_hi[l][j] || q[j] < m->limit_lo[l][j]))
        lim = m->limit_damping * v * v;
      r[IJ(limit_damping, l, j)] = lim;
    }
    r[IL(bsea_damping, l)] = 0.0;
    if (m->legs[l].enabled & BB_MASK(BB_GLIL)) {
      const double dv = thd[BB_HIP] - qd[BB_HIP];
      r[IL(bsea_damping, l)] = m->legs[l].glil.d * dv * dv;
    }
    for (c = 0; c < 2; c++) {
      const double s = x[bbs_slip(m, l, c)], ks = m->ground_tangent_stiffness;
      if (m->ground_enabled) {
        double pos[2], vel[2], f[2], sdot;
        bbs_frame_point(foot.c, foot.s, foot.o, foot.v, c == 0 ? m->heel[l] : m->toe[l], pos,
                        vel);
        bbs_contact_force(m, pos, vel, s, f, &sdot);
        /* Into the ground: what the normal force takes beyond its spring's share, and the
         * tangential force's power beyond the tangential spring's. */
        r[IC(ground_damping, l, c)] = (normal_spring(m, pos[1]) - f[1]) * vel[1];
        r[IC(ground_tangential, l, c)] = -f[0] * vel[0] - ks * s * sdot;
      } else {
        /* No normal force: no tangential force, the spring relaxes through its damper. */
        r[IC(ground_damping, l, c)] = 0.0;
        r[IC(ground_tangential, l, c)] = ks * s * (ks * s) / m->ground_tangent_damping;
      }
    }
  }
  if (nleg == 1) { /* mirrored legs: leg 1's flows are leg 0's */
    int k;
    memcpy(power[1], power[0], sizeof power[0]);
#define MIRROR(Y, name, shape, role, doc)                                                      \
  if (BB_BUDGET_ROWS_##shape == BB_NLEG && BB_BUDGET_##role != BB_BUDGET_STORE)                \
    for (k = 0; k < BB_BUDGET_COLS_##shape; k++)                                               \
      r[BB_BUDGET_##name + BB_BUDGET_COLS_##shape + k] = r[BB_BUDGET_##name + k];
    BB_SIM_BUDGET(MIRROR, 0)
#undef MIRROR
  }
}

/* ---- stores ------------------------------------------------------------------------------ */

/* Kinetic and potential energy of body i of a tree. */
static void body_energy(const bb_sim_model *m, const bbs_tree *t, int i, double *T, double *U) {
  const bbs_inertia *I = &t->I[i];
  const double w = t->v[i][0], vx = t->v[i][1], vy = t->v[i][2];
  *T = 0.5 * (w * (I->io * w - I->hy * vx + I->hx * vy) + vx * (-I->hy * w + I->m * vx) +
              vy * (I->hx * w + I->m * vy));
  *U = m->gravity * (I->m * t->o[i][1] + t->sphi[i] * I->hx + t->cphi[i] * I->hy);
}

void bbs_budget_stores(const bb_sim_model *m, const double *x, double *b) {
  bbs_tree tr;
  int l, j, s, c;
  bbs_tree_kinematics(m, x, BB_NLEG, &tr);
  for (l = 0; l < BB_NLEG; l++) {
    double q[BB_NJOINT], wind[BB_NJOINT], T, U;
    bb_leg_out o;
    for (j = 0; j < BB_NJOINT; j++) {
      const double w = x[bbs_thd(m, l, j)];
      double d1, d2, lim = 0.0;
      q[j] = x[bbs_q(m, l, j)];
      wind[j] = j == BB_HIP ? x[bbs_th(m, l, j)]
                            : bbs_winding(x[bbs_th(m, l, j)], m->winding_band, &d1, &d2);
      b[IJ(rotor_kinetic, l, j)] = 0.5 * m->motor_inertia[l][j] * w * w;
      if (m->limits_enabled) {
        const double over = q[j] > m->limit_hi[l][j]   ? q[j] - m->limit_hi[l][j]
                            : q[j] < m->limit_lo[l][j] ? q[j] - m->limit_lo[l][j]
                                                       : 0.0;
        lim = 0.5 * m->limit_stiffness * over * over;
      }
      b[IJ(limit_elastic, l, j)] = lim;
    }
    bb_leg_eval(&m->legs[l], q, wind, NULL, NULL, &o);
    for (s = 0; s < BB_NSTRUCT; s++) {
      const bb_mono *mono = bbu_leg_mono_const(&m->legs[l], s);
      const bb_biart *bi = bbu_leg_biart_const(&m->legs[l], s);
      const double kk = mono ? mono->k : bi ? bi->k : 0.0;
      double E = 0.0;
      if (m->legs[l].enabled & BB_MASK(s)) {
        if (s == BB_GLIL) {
          const double d = wind[BB_HIP] - q[BB_HIP];
          E = 0.5 * m->legs[l].glil.k * d * d;
        } else if (kk > 0.0) {
          E = o.force_struct[s] * o.force_struct[s] / (2.0 * kk);
        }
      }
      b[IS(elastic, l, s)] = E;
    }
    for (c = 0; c < 2; c++) {
      const double sl = x[bbs_slip(m, l, c)];
      double pos[2], E = 0.5 * m->ground_tangent_stiffness * sl * sl;
      bbs_point_state(&tr, 3 + 3 * l, c == 0 ? m->heel[l] : m->toe[l], pos, NULL);
      E += bbs_ground_elastic(m, pos[1]);
      b[IC(ground_elastic, l, c)] = E;
    }
    b[IL(link_kinetic, l)] = b[IL(link_potential, l)] = 0.0;
    for (j = 0; j < BB_NSEG; j++) {
      body_energy(m, &tr, 1 + BB_NSEG * l + j, &T, &U);
      b[IL(link_kinetic, l)] += T;
      b[IL(link_potential, l)] += U;
    }
  }
  body_energy(m, &tr, 0, &b[BB_BUDGET_trunk_kinetic], &b[BB_BUDGET_trunk_potential]);
}

int bb_sim_budget_stores(const bb_sim_model *m, const double *x, double *b) {
  if (m == NULL || x == NULL || b == NULL) return BB_ERR_NULL;
  if (!m->ready) return BB_ERR_INVALID;
  bbs_budget_stores(m, x, b);
  return BB_OK;
}
