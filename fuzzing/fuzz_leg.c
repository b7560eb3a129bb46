/*
 * Harness (b): leg set-up, evaluation and motor set-points (include/biobiped/leg.h,
 * preset.h).
 *
 * Input: an experiment (0..4) and edits of BioBiped1's preset, then edits of the leg's
 * structures and of its enabled mask, then configurations and set-point requests. Checks:
 *   - bb_preset_leg and bb_leg_setup return defined codes with a message, and a refused leg is
 *     unchanged; the unedited presets are valid;
 *   - for an accepted leg and inputs within the documented ranges (tendon.h: any finite joint
 *     angle, |theta|, |q_hip| <= BB_MAX_ANGLE, rates <= BB_MAX_RATE) every output is finite,
 *     each structure's share equals its own kernel's bit for bit, the joint torques are the
 *     sums of the shares and the output stiffness the row sums of the Jacobian;
 *   - bb_leg_setpoint returns a defined code; when it succeeds, theta is finite (>= 0 at knee
 *     and ankle) and the leg at that motor angle gives the requested torque.
 */
#include "fuzz_common.h"

static void mutate_preset(fz_in *in, bb_preset *p) {
  const int what = fz_byte(in) % 9, s = fz_byte(in) % BB_NSTRUCT, i = fz_byte(in);
  switch (what) {
  case 0: p->ap_radius[i % BB_NAP] = fz_near(in, p->ap_radius[i % BB_NAP], 0.05); break;
  case 1: p->r_m = fz_near(in, p->r_m, 0.04); break;
  case 2: p->thigh_length = fz_near(in, p->thigh_length, 0.27); break;
  case 3: p->fixed[s][i & 1] = fz_near(in, p->fixed[s][i & 1], 0.1); break;
  case 4: p->fixed_angle[s] = fz_near(in, p->fixed_angle[s], 1.0); break;
  case 5: p->attach_angle[s] = fz_near(in, p->attach_angle[s], 1.0); break;
  case 6: p->k[s] = fz_near(in, p->k[s], 1e4); break;
  case 7: p->ap[s][i & 1] = (int)(int8_t)fz_byte(in); break;
  default: p->q0[s][i & 1] = fz_near(in, p->q0[s][i & 1], 1.0); break;
  }
}

/* The eight structures of two legs are the same (member by member: bb_leg has padding). */
static int same_leg(const bb_leg *a, const bb_leg *b) {
  return a->enabled == b->enabled && !memcmp(&a->glil, &b->glil, sizeof a->glil) &&
         !memcmp(&a->vas, &b->vas, sizeof a->vas) && !memcmp(&a->sol, &b->sol, sizeof a->sol) &&
         !memcmp(&a->pl, &b->pl, sizeof a->pl) && !memcmp(&a->ta, &b->ta, sizeof a->ta) &&
         !memcmp(&a->gas, &b->gas, sizeof a->gas) && !memcmp(&a->rf, &b->rf, sizeof a->rf) &&
         !memcmp(&a->bf, &b->bf, sizeof a->bf);
}

/* Every number of a leg evaluation. */
static int leg_out_finite(const bb_leg_out *o) {
  return fz_finite(o->tau_joint, BB_NJOINT) && fz_finite(o->tau_motor, BB_NJOINT) &&
         fz_finite(&o->dtau_joint[0][0], 2 * BB_NJOINT * BB_NJOINT) &&
         fz_finite(&o->dtau_motor[0][0], 2 * BB_NJOINT * BB_NJOINT) &&
         fz_finite(o->stiffness_sum, BB_NJOINT) && fz_finite(&o->tau_struct[0][0], 2 * BB_NSTRUCT) &&
         fz_finite(o->tau_struct_motor, BB_NSTRUCT) && fz_finite(o->force_struct, BB_NSTRUCT);
}

/* Each enabled structure's share against its own kernel, bit for bit; the sums. */
static void check_shares(const bb_leg *leg, const double q[3], const double th[3],
                         const double *qd, const double *td, const bb_leg_out *o) {
  static const int mono_s[4] = {BB_VAS, BB_SOL, BB_PL, BB_TA};
  const bb_mono *mono[4];
  const bb_biart *bi[3];
  double sum[BB_NJOINT] = {0.0, 0.0, 0.0}, mag[BB_NJOINT] = {0.0, 0.0, 0.0};
  int i, j;
  mono[0] = &leg->vas, mono[1] = &leg->sol, mono[2] = &leg->pl, mono[3] = &leg->ta;
  bi[0] = &leg->gas, bi[1] = &leg->rf, bi[2] = &leg->bf;
  if (leg->enabled & BB_MASK(BB_GLIL)) {
    bb_bsea_out r;
    bb_bsea_eval(&leg->glil, q[0], th[0], qd ? qd[0] : 0.0, td ? td[0] : 0.0, &r);
    FZ_CHECK(o->tau_struct[BB_GLIL][0] == r.tau_joint, "glil share differs");
  }
  for (i = 0; i < 4; i++) {
    const int s = mono_s[i], jt = i % 2 ? BB_ANKLE : BB_KNEE;
    bb_mono_out r;
    if (!(leg->enabled & BB_MASK(s))) continue;
    bb_mono_eval(mono[i], q[jt], i < 2 ? th[jt] : 0.0, &r);
    FZ_CHECK(o->tau_struct[s][0] == r.tau_joint && o->force_struct[s] == r.force &&
                 o->tau_struct_motor[s] == r.tau_motor,
             "%s share differs from bb_mono_eval", bb_structure_name(s));
  }
  for (i = 0; i < 3; i++) {
    const int s = BB_GAS + i;
    int j1, j2;
    bb_biart_out r;
    if (!(leg->enabled & BB_MASK(s))) continue;
    bb_structure_joints(s, &j1, &j2);
    bb_biart_eval(bi[i], q[j1], q[j2], &r);
    FZ_CHECK(o->tau_struct[s][0] == r.tau_joint[0] && o->tau_struct[s][1] == r.tau_joint[1] &&
                 o->force_struct[s] == r.force,
             "%s share differs from bb_biart_eval", bb_structure_name(s));
  }
  for (i = 0; i < BB_NSTRUCT; i++) {
    int j1, j2;
    bb_structure_joints(i, &j1, &j2);
    sum[j1] += o->tau_struct[i][0];
    mag[j1] += fabs(o->tau_struct[i][0]);
    if (j2 >= 0) {
      sum[j2] += o->tau_struct[i][1];
      mag[j2] += fabs(o->tau_struct[i][1]);
    }
  }
  for (j = 0; j < BB_NJOINT; j++) {
    double row = 0.0, rmag = 0.0;
    int c;
    FZ_CHECK(fabs(o->tau_joint[j] - sum[j]) <= 1e-12 * mag[j] + 1e-290, "joint %d torque %.17g is not "
             "the sum of the shares %.17g", j, o->tau_joint[j], sum[j]);
    for (c = 0; c < 2 * BB_NJOINT; c++) {
      row += o->dtau_joint[j][c];
      rmag += fabs(o->dtau_joint[j][c]);
    }
    FZ_CHECK(fabs(o->stiffness_sum[j] - row) <= 1e-12 * rmag + 1e-290, "stiffness sum %d", j);
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fz_in in;
  bb_preset pre;
  bb_leg leg, before;
  char msg[256];
  int rc, experiment, i, n;
  in.p = data;
  in.n = size;
  experiment = fz_byte(&in) % (BB_NEXPERIMENT + 1);
  bb_preset_default(&pre);
  n = fz_byte(&in) % 4;
  for (i = 0; i < n; i++) mutate_preset(&in, &pre);
  msg[0] = '\0';
  rc = bb_preset_leg(&pre, experiment, &leg, msg, sizeof msg);
  FZ_CHECK(fz_known_code(rc) && (rc == BB_OK || msg[0]), "bb_preset_leg: code %d '%s'", rc, msg);
  FZ_CHECK(n > 0 || rc == BB_OK, "the preset of experiment %d is refused: %s", experiment, msg);
  if (rc != BB_OK) return 0;
  /* Edit the structures and the enabled mask, then set up again. */
  n = fz_byte(&in) % 6;
  for (i = 0; i < n; i++) fz_mutate_leg(&in, &leg);
  if ((fz_byte(&in) & 3) == 0) leg.enabled ^= fz_byte(&in);
  if ((fz_byte(&in) & 15) == 0) leg.enabled |= 1u << (fz_byte(&in) % 32);
  before = leg;
  msg[0] = '\0';
  rc = bb_leg_setup(&leg, msg, sizeof msg);
  FZ_CHECK(fz_known_code(rc) && (rc == BB_OK || msg[0]), "bb_leg_setup: code %d '%s'", rc, msg);
  FZ_CHECK(rc == BB_OK || same_leg(&leg, &before), "a refused leg changed: %s", msg);
  if (rc != BB_OK) return 0;
  /* Evaluations and set-points. */
  n = 1 + fz_byte(&in) % 8;
  for (i = 0; i < n; i++) {
    double q[3], th[3], qd[3], td[3], tau;
    const int rates = fz_byte(&in) & 1, joint = fz_byte(&in) % BB_NJOINT;
    int valid = 1, j;
    bb_leg_out o;
    for (j = 0; j < 3; j++) {
      q[j] = fz_real(&in, 1.5);
      th[j] = fz_real(&in, 1.5);
      qd[j] = rates ? fz_real(&in, 10.0) : 0.0;
      td[j] = rates ? fz_real(&in, 10.0) : 0.0;
      valid = valid && isfinite(q[j]) && fabs(th[j]) <= BB_MAX_ANGLE &&
              fabs(qd[j]) <= BB_MAX_RATE && fabs(td[j]) <= BB_MAX_RATE;
    }
    valid = valid && fabs(q[BB_HIP]) <= BB_MAX_ANGLE;
    bb_leg_eval(&leg, q, th, rates ? qd : NULL, rates ? td : NULL, &o);
    if (valid) {
      FZ_CHECK(leg_out_finite(&o), "leg (experiment %d) not finite at q=(%.17g, %.17g, %.17g) "
               "theta=(%.17g, %.17g, %.17g)", experiment, q[0], q[1], q[2], th[0], th[1], th[2]);
      check_shares(&leg, q, th, rates ? qd : NULL, rates ? td : NULL, &o);
    }
    /* The set-point of one joint's motor for a torque. */
    tau = fz_real(&in, 20.0);
    {
      double theta = -12345.0;
      msg[0] = '\0';
      rc = bb_leg_setpoint(&leg, joint, q, tau, &theta, msg, sizeof msg);
      FZ_CHECK(fz_known_code(rc) && (rc == BB_OK || msg[0]), "setpoint: code %d", rc);
      if (rc != BB_OK || !valid || !(fabs(tau) <= 1e6)) continue;
      FZ_CHECK(isfinite(theta) && (joint == BB_HIP || theta >= 0.0),
               "setpoint of joint %d for %.17g N m at q=(%.17g, %.17g, %.17g) is %.17g", joint,
               tau, q[0], q[1], q[2], theta);
      {
        /* The torque at the set-point, to rounding in theta and the structures' torques. */
        double t2[3];
        bb_leg_out at;
        double scale = fabs(tau);
        int s;
        memcpy(t2, th, sizeof t2);
        t2[joint] = theta;
        bb_leg_eval(&leg, q, t2, NULL, NULL, &at);
        for (s = 0; s < BB_NSTRUCT; s++) scale += fabs(at.tau_struct[s][0]) + fabs(at.tau_struct[s][1]);
        /* Rounding of theta and of the elongation it takes up: k |m| (|dl(theta = 0)| +
         * r_m |theta|) for a u-SEA, k (|theta| + |q|) for the b-SEA. */
        if (joint == BB_HIP) {
          scale += leg.glil.k * (fabs(theta) + fabs(q[joint]));
        } else {
          const bb_mono *u = joint == BB_KNEE ? &leg.vas : &leg.sol;
          bb_mono_out r;
          bb_mono_eval(u, q[joint], 0.0, &r);
          scale += u->k * fabs(r.moment_arm) * (fabs(r.elongation) + u->r_m * fabs(theta));
        }
        FZ_CHECK(fabs(at.tau_joint[joint] - tau) <= 1e-9 * scale + 1e-290,
                 "joint %d at its set-point %.17g gives %.17g N m, not %.17g (q = %.17g, "
                 "%.17g, %.17g)", joint, theta, at.tau_joint[joint], tau, q[0], q[1], q[2]);
      }
    }
  }
  return 0;
}
