/*
 * BioBiped1 defaults. This file is the one place where the numbers the paper leaves open are
 * chosen; docs/parameters.md explains each of them and must change with it.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/bb_internal.h"
#include "biobiped/biobiped.h"

#define DEG (3.14159265358979323846 / 180.0)
#define N_PER_MM 1000.0

void bb_preset_default(bb_preset *p) {
  int i;
  memset(p, 0, sizeof(*p));
  /* Fig. 3(c): five knee attachment points from 36.4 mm to 66.5 mm; equal spacing assumed,
   * and the same five radii used at every joint. */
  for (i = 0; i < BB_NAP; i++) p->ap_radius[i] = 0.0364 + (0.0665 - 0.0364) * i / 4.0;
  /* Pulley radius: a quarter turn (theta = 90 deg, the range of Fig. 5) takes up the VAS
   * tendon's excursion with AP5 from its Table III rest angle (-60 deg) to full extension,
   * 66 mm: r_m = 66 mm / (pi / 2) = 42 mm. */
  p->r_m = 0.042;
  /* Winter's anthropometric proportions for a 1.1 m tall robot: 0.245 H and 0.246 H. */
  p->thigh_length = 0.245 * 1.1;
  p->shank_length = 0.246 * 1.1;
  /* Fixed points (proximal joint frame: x forward, y up along the proximal segment). */
  p->fixed[BB_VAS][0] = 0.035; /* knee pulley 15 cm above the knee, in front of the thigh */
  p->fixed[BB_VAS][1] = 0.15;
  p->fixed[BB_SOL][0] = -0.035; /* ankle pulley 15 cm above the ankle, behind the shank */
  p->fixed[BB_SOL][1] = 0.15;
  p->fixed[BB_PL][0] = -0.03; /* PL anchor behind the thigh, 10 cm above the knee */
  p->fixed[BB_PL][1] = 0.10;
  p->fixed[BB_TA][0] = 0.03; /* TA anchor in front of the shank, 10 cm above the ankle */
  p->fixed[BB_TA][1] = 0.10;
  /* Bars of the proximal attachment points of the biarticular tendons. */
  p->fixed_angle[BB_GAS] = 150.0 * DEG; /* behind the knee, on the thigh */
  p->fixed_angle[BB_RF] = 30.0 * DEG;   /* in front of the hip, on the trunk */
  p->fixed_angle[BB_BF] = -150.0 * DEG; /* behind and below the hip, on the trunk */
  /* Bars of the distal attachment points (distal joint frame). */
  p->attach_angle[BB_VAS] = 45.0 * DEG;   /* in front of the knee: extensor */
  p->attach_angle[BB_SOL] = -160.0 * DEG; /* heel lever behind the ankle: plantarflexor */
  p->attach_angle[BB_PL] = -135.0 * DEG;  /* behind the knee: flexor */
  p->attach_angle[BB_TA] = -10.0 * DEG;   /* in front of the ankle: dorsiflexor */
  p->attach_angle[BB_GAS] = -160.0 * DEG; /* heel, like SOL */
  p->attach_angle[BB_RF] = 45.0 * DEG;    /* in front of the knee, like VAS */
  p->attach_angle[BB_BF] = -135.0 * DEG;  /* behind the knee, like PL */
  /* Structure defaults: Table III's values where it gives them (experiment 4), our own
   * placeholders for RF and BF, which the paper's runs do not use. */
  p->k[BB_GLIL] = 280.0; /* N m/rad, Section V */
  p->glil_d = 0.2;       /* assumed; the paper gives no value */
  p->k[BB_VAS] = 15.0 * N_PER_MM;
  p->ap[BB_VAS][0] = 5;
  p->q0[BB_VAS][0] = -60.0 * DEG;
  p->k[BB_SOL] = 8.0 * N_PER_MM;
  p->ap[BB_SOL][0] = 4;
  p->q0[BB_SOL][0] = 3.0 * DEG;
  p->k[BB_PL] = 8.0 * N_PER_MM;
  p->ap[BB_PL][0] = 3;
  p->q0[BB_PL][0] = -60.0 * DEG;
  p->k[BB_TA] = 3.0 * N_PER_MM;
  p->ap[BB_TA][0] = 3;
  p->q0[BB_TA][0] = 3.0 * DEG;
  p->k[BB_GAS] = 8.0 * N_PER_MM;
  p->ap[BB_GAS][0] = 1;
  p->ap[BB_GAS][1] = 1;
  p->q0[BB_GAS][0] = -45.0 * DEG;
  p->q0[BB_GAS][1] = -10.0 * DEG;
  p->k[BB_RF] = 5.0 * N_PER_MM;
  p->ap[BB_RF][0] = 3;
  p->ap[BB_RF][1] = 3;
  p->q0[BB_RF][0] = 0.0 * DEG;
  p->q0[BB_RF][1] = -30.0 * DEG;
  p->k[BB_BF] = 5.0 * N_PER_MM;
  p->ap[BB_BF][0] = 3;
  p->ap[BB_BF][1] = 3;
  p->q0[BB_BF][0] = 20.0 * DEG;
  p->q0[BB_BF][1] = -40.0 * DEG;
}

/* The names of the structures of kinds a and b, as "vas, sol, pl, ta". */
static const char *kind_list(int a, int b, char *buf, size_t len) {
  size_t used = 0;
  int s;
  buf[0] = '\0';
  for (s = 0; s < BB_NSTRUCT; s++)
    if ((bb_structure_kind(s) == a || bb_structure_kind(s) == b) && used + 1 < len)
      used += (size_t)snprintf(buf + used, len - used, "%s%s", used ? ", " : "",
                               bb_structure_name(s));
  return buf;
}

static int check_ap(const char *what, int ap, char *errbuf, size_t errlen) {
  if (ap < 1 || ap > BB_NAP)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: attachment number must be 1..%d (got %d)",
                     what, BB_NAP, ap);
  return BB_OK;
}

int bb_preset_mono(const bb_preset *p, int s, int ap, double k, double q0, bb_mono *out,
                   char *errbuf, size_t errlen) {
  bb_mono m;
  double r;
  char list[64];
  int rc;
  if (p == NULL || out == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  if (bb_structure_kind(s) != BB_KIND_USEA && bb_structure_kind(s) != BB_KIND_PASSIVE)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen,
                     "structure: %d is not a monoarticular tendon (%s)", s,
                     kind_list(BB_KIND_USEA, BB_KIND_PASSIVE, list, sizeof list));
  if ((rc = check_ap("ap", ap, errbuf, errlen))) return rc;
  r = p->ap_radius[ap - 1];
  m.k = k;
  m.r_m = bb_structure_kind(s) == BB_KIND_USEA ? p->r_m : 0.0;
  m.fixed[0] = p->fixed[s][0];
  m.fixed[1] = p->fixed[s][1];
  m.attach[0] = r * cos(p->attach_angle[s]);
  m.attach[1] = r * sin(p->attach_angle[s]);
  m.q0 = q0;
  m.length0 = 0.0;
  if ((rc = bb_mono_setup(&m, errbuf, errlen))) return rc;
  *out = m;
  return BB_OK;
}

int bb_preset_biart(const bb_preset *p, int s, int ap1, int ap2, double k, double q10,
                    double q20, bb_biart *out, char *errbuf, size_t errlen) {
  bb_biart b;
  double r1, r2;
  char list[64];
  int rc, j1;
  if (p == NULL || out == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  if (bb_structure_kind(s) != BB_KIND_BIART)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "structure: %d is not a biarticular tendon (%s)",
                     s, kind_list(BB_KIND_BIART, BB_KIND_BIART, list, sizeof list));
  if ((rc = check_ap("ap1", ap1, errbuf, errlen))) return rc;
  if ((rc = check_ap("ap2", ap2, errbuf, errlen))) return rc;
  r1 = p->ap_radius[ap1 - 1];
  r2 = p->ap_radius[ap2 - 1];
  b.k = k;
  b.fixed[0] = r1 * cos(p->fixed_angle[s]);
  b.fixed[1] = r1 * sin(p->fixed_angle[s]);
  /* The offset is the distal joint in the middle segment's frame: straight down it, along the
   * thigh (from the hip) or the shank (from the knee). */
  bb_structure_joints(s, &j1, NULL);
  b.offset[0] = 0.0;
  b.offset[1] = j1 == BB_HIP ? -p->thigh_length : -p->shank_length;
  b.attach[0] = r2 * cos(p->attach_angle[s]);
  b.attach[1] = r2 * sin(p->attach_angle[s]);
  b.q0[0] = q10;
  b.q0[1] = q20;
  b.length0 = 0.0;
  if ((rc = bb_biart_setup(&b, errbuf, errlen))) return rc;
  *out = b;
  return BB_OK;
}

/* Table III. A row per experiment and structure that it attaches. */
typedef struct exp_row {
  int experiment, structure;
  double k_n_per_mm;
  int ap1, ap2;
  double q10_deg, q20_deg;
} exp_row;

static const exp_row table3[] = {
    {1, BB_VAS, 15.0, 5, 0, -60.0, 0.0}, {1, BB_SOL, 8.0, 4, 0, 3.0, 0.0},
    {2, BB_VAS, 15.0, 5, 0, -60.0, 0.0}, {2, BB_PL, 8.0, 1, 0, -60.0, 0.0},
    {2, BB_SOL, 8.0, 4, 0, 3.0, 0.0},    {2, BB_TA, 3.0, 3, 0, 3.0, 0.0},
    {3, BB_VAS, 15.0, 5, 0, -60.0, 0.0}, {3, BB_PL, 8.0, 3, 0, -60.0, 0.0},
    {3, BB_SOL, 8.0, 4, 0, 3.0, 0.0},    {3, BB_TA, 3.0, 3, 0, 3.0, 0.0},
    {4, BB_VAS, 15.0, 5, 0, -60.0, 0.0}, {4, BB_PL, 8.0, 3, 0, -60.0, 0.0},
    {4, BB_GAS, 8.0, 1, 1, -45.0, -10.0}, {4, BB_SOL, 8.0, 4, 0, 3.0, 0.0},
    {4, BB_TA, 3.0, 3, 0, 3.0, 0.0},
};

/* Structure s of leg from the preset; a b-SEA takes k and the preset's damping. */
static int build(const bb_preset *p, bb_leg *leg, int s, double k, int ap1, int ap2,
                 double q10, double q20, char *errbuf, size_t errlen) {
  bb_mono *mono = bb_leg_mono(leg, s);
  bb_bsea *bsea = bb_leg_bsea(leg, s);
  if (bsea) {
    bsea->k = k;
    bsea->d = p->glil_d;
    return BB_OK;
  }
  if (mono) return bb_preset_mono(p, s, ap1, k, q10, mono, errbuf, errlen);
  return bb_preset_biart(p, s, ap1, ap2, k, q10, q20, bb_leg_biart(leg, s), errbuf, errlen);
}

int bb_preset_leg(const bb_preset *p, int experiment, bb_leg *leg, char *errbuf, size_t errlen) {
  bb_leg l;
  size_t i;
  int s, rc;
  if (p == NULL || leg == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  if (experiment < 0 || experiment > BB_NEXPERIMENT)
    return bbu_error(BB_ERR_RANGE, errbuf, errlen, "experiment: must be 0..%d (got %d)",
                     BB_NEXPERIMENT, experiment);
  memset(&l, 0, sizeof(l));
  /* Every structure is built from the defaults so that a user can switch one on later. */
  for (s = 0; s < BB_NSTRUCT; s++)
    if ((rc = build(p, &l, s, p->k[s], p->ap[s][0], p->ap[s][1], p->q0[s][0], p->q0[s][1],
                    errbuf, errlen)))
      return rc;
  /* The hip's b-SEA is part of every experiment (Section V). */
  l.enabled = BB_MASK(BB_GLIL);
  if (experiment == 0) {
    l.enabled = BB_MASK_ALL;
  } else {
    for (i = 0; i < sizeof(table3) / sizeof(table3[0]); i++) {
      const exp_row *r = &table3[i];
      if (r->experiment != experiment) continue;
      if ((rc = build(p, &l, r->structure, r->k_n_per_mm * N_PER_MM, r->ap1,
                      r->ap2 ? r->ap2 : r->ap1, r->q10_deg * DEG, r->q20_deg * DEG, errbuf,
                      errlen)))
        return rc;
      l.enabled |= BB_MASK(r->structure);
    }
  }
  if ((rc = bb_leg_setup(&l, errbuf, errlen))) return rc;
  *leg = l;
  return BB_OK;
}
