/*
 * Ground contact of the simulator: heel and toe of each foot on a flat ground at height 0.
 *
 * Normal force Hunt-Crossley, f = k z^n (1 + 1.5 alpha zdot) for a penetration z > 0, clipped
 * at 0 so that it never pulls. Tangential force: a spring-damper in series with a Coulomb
 * slider, whose spring deflection s is a state: sticking while the spring-damper's force lies
 * in the friction cone, sliding on the cone otherwise. The right-hand side is continuous, so
 * stiction needs no event and no switching state (docs/simulator.md).
 */
#include <string.h>

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

void bbs_contact_force(const bb_sim_model *m, const double pos[2], const double vel[2],
                       double s, double f[2], double *sdot) {
  double fn = 0.0, ft;
  if (m->ground_enabled && pos[1] < 0.0) {
    const double z = -pos[1], zdot = -vel[1];
    fn = m->ground_stiffness * bbs_ground_zn(m, z) * (1.0 + 1.5 * m->ground_alpha * zdot);
    if (fn < 0.0) fn = 0.0;
  }
  ft = -m->ground_tangent_stiffness * s - m->ground_tangent_damping * vel[0];
  if (fn > 0.0 && fabs(ft) <= m->ground_friction * fn) {
    *sdot = vel[0]; /* sticking: the spring follows the point */
  } else {
    /* sliding (or airborne, fn = 0): the force sits on the cone and the spring relaxes */
    ft = ft > 0.0 ? m->ground_friction * fn : -m->ground_friction * fn;
    *sdot = -(ft + m->ground_tangent_stiffness * s) / m->ground_tangent_damping;
  }
  f[0] = ft;
  f[1] = fn;
}

void bbs_contacts(const bb_sim_model *m, const bbs_tree *t, const double *x, int nleg,
                  bbs_eval *e, double fext[BBS_NBODY][3]) {
  int l, c;
  for (l = 0; l < nleg; l++) {
    const int b = 3 + 3 * l;
    const double cb = t->cphi[b], sb = t->sphi[b];
    for (c = 0; c < 2; c++) {
      const int k = 2 * l + c;
      const double *p = c == 0 ? m->heel[l] : m->toe[l];
      double vel[2], fb[2];
      bbs_point_state(t, b, p, e->contact_pos[k], vel);
      bbs_contact_force(m, e->contact_pos[k], vel, x[bbs_slip(m, l, c)], e->contact_force[k],
                        &e->slipd[k]);
      /* The force as a spatial force on the foot, in foot coordinates. */
      fb[0] = cb * e->contact_force[k][0] + sb * e->contact_force[k][1];
      fb[1] = -sb * e->contact_force[k][0] + cb * e->contact_force[k][1];
      fext[b][0] += p[0] * fb[1] - p[1] * fb[0];
      fext[b][1] += fb[0];
      fext[b][2] += fb[1];
    }
  }
  if (nleg == 1) { /* mirrored legs: leg 1's contacts are leg 0's */
    memcpy(e->contact_pos[2], e->contact_pos[0], 2 * sizeof e->contact_pos[0]);
    memcpy(e->contact_force[2], e->contact_force[0], 2 * sizeof e->contact_force[0]);
    e->slipd[2] = e->slipd[0];
    e->slipd[3] = e->slipd[1]; /* (the dynamics of a mirrored tree read leg 0's fext only) */
  }
}
