/*
 * The simulator's metrics: the paper's figures from samples at metrics_rate, and the consumed
 * energy, eq. (27), by quadrature along every step.
 *
 * All time averages leave out the first metrics_skip seconds (the settling from the standing
 * start); the energies are kept for the whole run and for the steady state after
 * metrics_skip (energy_window picks the one reported as energy). Definitions:
 * docs/simulator.md, "Metrics".
 */
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

void bbs_meter_init(const bb_sim_model *m, bbs_meter *mt, bb_sim_metrics *out) {
  double xs[BBS_MAXS];
  int l, j;
  memset(mt, 0, sizeof *mt);
  mt->dt = 1.0 / m->metrics_rate;
  mt->skip = m->metrics_skip;
  mt->weight = m->trunk_mass;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NSEG; j++) mt->weight += m->seg_mass[l][j];
  mt->weight *= m->gravity > 0.0 ? m->gravity : 9.81;
  /* Reference of the hop height: standing in the stretched posture, lowest point on the
   * ground (with the trunk free: on the guide, the boom or planar, upright). */
  out->standing_height = 0.0;
  if (m->trunk_mode != BB_TRUNK_FIXED) {
    bb_sim_model stand = *m;
    stand.trunk_height = 0.0;
    for (l = 0; l < BB_NLEG; l++) stand.phase[l] = 0.0;
    if (bb_sim_initial_state(&stand, xs, NULL, 0) == BB_OK) out->standing_height = xs[0];
  }
}

void bbs_meter_sample(bbs_meter *mt, bb_sim_metrics *out, double t, const bbs_obs *o) {
  double grf = 0.0;
  int l, j, c, any = 0;
  for (c = 0; c < BBS_NCONTACT; c++) grf += o->fn[c];
  grf /= mt->weight;
  if (grf > out->peak_grf) out->peak_grf = grf;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const double au = fabs(o->u[l][j]);
      if (au > out->max_voltage[l][j]) out->max_voltage[l][j] = au;
      if (au > out->max_abs_voltage) out->max_abs_voltage = au;
      if (fabs(o->u_command[l][j]) > out->max_command_voltage)
        out->max_command_voltage = fabs(o->u_command[l][j]);
    }
  if (t < mt->skip) return;
  mt->nsamp++;
  for (l = 0; l < BB_NLEG; l++) {
    const int touch = o->fn[2 * l] > 0.0 || o->fn[2 * l + 1] > 0.0;
    const double foot = fmin(o->height[2 * l], o->height[2 * l + 1]);
    any |= touch;
    for (j = 0; j < BB_NJOINT; j++)
      if (o->saturated[l][j]) out->time_at_limit[l][j] += mt->dt;
    if (touch) mt->contact[l]++;
    /* A flight phase counts once it has begun after the transient and when it ends. */
    if (!touch) {
      if (!mt->airborne[l]) {
        mt->airborne[l] = 1;
        mt->counting[l] = t > mt->skip + 0.5 * mt->dt;
        mt->foot_max[l] = foot;
        if (l == 0) mt->hip_max = o->hip_height;
      }
      if (foot > mt->foot_max[l]) mt->foot_max[l] = foot;
      if (l == 0 && o->hip_height > mt->hip_max) mt->hip_max = o->hip_height;
    } else if (mt->airborne[l]) {
      mt->airborne[l] = 0;
      if (mt->counting[l]) {
        mt->clear_sum[l] += mt->foot_max[l];
        mt->nclear[l]++;
        if (l == 0) {
          mt->apex_sum += mt->hip_max;
          mt->nflight++;
        }
      }
    }
  }
  /* Contact phases of the robot: their peak vertical force. */
  if (any) {
    if (!mt->in_contact) {
      mt->in_contact = 1;
      mt->counting_contact = t > mt->skip + 0.5 * mt->dt;
      mt->grf_peak_cur = 0.0;
    }
    if (grf > mt->grf_peak_cur) mt->grf_peak_cur = grf;
  } else if (mt->in_contact) {
    mt->in_contact = 0;
    if (mt->counting_contact) {
      mt->grf_peak_sum += mt->grf_peak_cur;
      mt->ngrf++;
    }
  }
}

void bbs_meter_finish(const bbs_meter *mt, bb_sim_metrics *out) {
  int l;
  for (l = 0; l < BB_NLEG; l++) {
    out->duty_factor[l] = mt->nsamp ? (double)mt->contact[l] / (double)mt->nsamp : 0.0;
    out->ground_clearance[l] = mt->nclear[l] ? mt->clear_sum[l] / mt->nclear[l] : 0.0;
  }
  out->nflights = mt->nflight;
  out->hop_height = mt->nflight ? mt->apex_sum / mt->nflight - out->standing_height : 0.0;
  out->mean_peak_grf = mt->ngrf ? mt->grf_peak_sum / mt->ngrf : 0.0;
}

static const double gauss_node[2] = {0.5 - 0.28867513459481287, 0.5 + 0.28867513459481287};

/* Add the consumed energy's terms of one node, weight w, to e1 and, when it is not NULL, to e2
 * (the same terms, so that both sums see the same rounding). */
static inline void energy_terms(const double power[BB_NLEG][BB_NJOINT], double w,
                                double e1[BB_NLEG][BB_NJOINT], double e2[BB_NLEG][BB_NJOINT]) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      if (power[l][j] > 0.0) {
        const double de = w * power[l][j];
        e1[l][j] += de;
        if (e2) e2[l][j] += de;
      }
}

/* The quadrature of the consumed energy over [sa, sb] of a step, added to e1 and e2
 * (energy_terms). */

/* A direct motor turns with its joint: its entries of the interpolated motor block mot at
 * fraction s of the step are its joint's angle and speed. */
static BBS_NOINLINE void direct_motors(const bb_sim_model *m, double h, double s,
                                       const double *x0, const double *f0, const double *x1,
                                       const double *f1, double *mot) {
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      if (m->motor_kind[l][j] == BB_MOTOR_DIRECT) {
        const int a = bbs_q(m, l, j), v = bbs_qd(m, l, j), k = BB_NJOINT * l + j;
        bbs_hermite(1, h, s, x0 + a, f0 + a, x1 + a, f1 + a, mot + k);
        bbs_hermite(1, h, s, x0 + v, f0 + v, x1 + v, f1 + v, mot + BB_NMOTOR + k);
      }
}

/* The quadrature of the consumed energy over [sa, sb] of a step, added to e1 and, when it is
 * not NULL, to e2 (the same terms, so that both sums see the same rounding). */
static void energy_quadrature(const bb_sim_model *m, const bbs_inputs *in, double t0, double h,
                              double sa, double sb, const double *x0, const double *f0,
                              const double *x1, const double *f1, double e1[BB_NLEG][BB_NJOINT],
                              double e2[BB_NLEG][BB_NJOINT]) {
  /* The power depends on the motors' states alone (a direct motor's are its joint's):
   * interpolate those. */
  const int mo = bbs_th(m, 0, 0), nmo = 2 * BB_NLEG * BB_NJOINT;
  double mot[2 * BB_NLEG * BB_NJOINT];
  int g;
  for (g = 0; g < 2; g++) {
    const double sg = sa + (sb - sa) * gauss_node[g];
    double power[BB_NLEG][BB_NJOINT];
    bbs_hermite(nmo, h, sg, x0 + mo, f0 + mo, x1 + mo, f1 + mo, mot);
    if (!m->all_sea) direct_motors(m, h, sg, x0, f0, x1, f1, mot);
    bbs_power(m, in, t0 + sg * h, mot, power);
    energy_terms((const double(*)[BB_NJOINT])power, 0.5 * (sb - sa) * h, e1, e2);
  }
}

/* The same quadrature with the budget's flows on the same nodes, added to budget (the power
 * then comes from bbs_budget_rates, the same bits as bbs_power's, so e1 and e2 get the same
 * terms as energy_quadrature's). */
static void budget_quadrature(const bb_sim_model *m, const bbs_inputs *in, double t0, double h,
                              double sa, double sb, const double *x0, const double *f0,
                              const double *x1, const double *f1, double e1[BB_NLEG][BB_NJOINT],
                              double e2[BB_NLEG][BB_NJOINT], double *budget) {
  double xs[BBS_MAXS], rate[BB_SIM_NBUDGET];
  int g, k;
  for (g = 0; g < 2; g++) {
    const double sg = sa + (sb - sa) * gauss_node[g], w = 0.5 * (sb - sa) * h;
    double power[BB_NLEG][BB_NJOINT];
    bbs_hermite(m->nstate, h, sg, x0, f0, x1, f1, xs);
    bbs_budget_rates(m, in, t0 + sg * h, xs, power, rate);
#define FLOW_ADD(Y, name, shape, role, doc)                                                    \
  if (BB_BUDGET_##role != BB_BUDGET_STORE)                                                     \
    for (k = BB_BUDGET_##name; k <= BB_BUDGET_LAST_##name; k++) budget[k] += w * rate[k];
    BB_SIM_BUDGET(FLOW_ADD, 0)
#undef FLOW_ADD
    energy_terms((const double(*)[BB_NJOINT])power, w, e1, e2);
  }
}

void bbs_energy_add(const bb_sim_model *m, const bbs_inputs *in, double t0, double h, double sa,
                    double sb, const double *x0, const double *f0, const double *x1,
                    const double *f1, double energy[BB_NLEG][BB_NJOINT],
                    double steady[BB_NLEG][BB_NJOINT], double *budget) {
  const double skip = m->metrics_skip, ta = t0 + sa * h, tb = t0 + sb * h;
  /* The whole run's energy is the same quadrature whatever the window; the steady state's
   * shares its terms after metrics_skip and integrates the piece of the step that straddles
   * it on its own. */
  if (budget)
    budget_quadrature(m, in, t0, h, sa, sb, x0, f0, x1, f1, energy, ta >= skip ? steady : NULL,
                      budget);
  else
    energy_quadrature(m, in, t0, h, sa, sb, x0, f0, x1, f1, energy, ta >= skip ? steady : NULL);
  if (steady && ta < skip && tb > skip)
    energy_quadrature(m, in, t0, h, (skip - t0) / h, sb, x0, f0, x1, f1, steady, NULL);
}
