/*
 * The model file (csrc/model/): BioBiped1's file and its variants against bb_sim_default,
 * round trips bit for bit, and a refusal of every class of bad input with its JSON path.
 * Run from the repository's root (the Makefile's test-c does): it reads models/biobiped1.json.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bb_test.h"
#include "biobiped/biobiped.h"
#include "cjson/cJSON.h"

#define MODEL "models/biobiped1.json"

static char *read_text(const char *path, size_t *n) {
  FILE *fp = fopen(path, "rb");
  char *buf;
  long len;
  if (fp == NULL) return NULL;
  fseek(fp, 0, SEEK_END);
  len = ftell(fp);
  fseek(fp, 0, SEEK_SET);
  buf = (char *)malloc((size_t)len + 1);
  *n = fread(buf, 1, (size_t)len, fp);
  buf[*n] = '\0';
  fclose(fp);
  return buf;
}

/* Fields (every entry of the field table) and legs equal bit for bit. */
static int same_model(const bb_sim_model *a, const bb_sim_model *b, char *why, size_t len) {
  int i, l;
  for (i = 0; i < bb_sim_nfield(); i++) {
    const bb_sim_field *f = bb_sim_field_at(i);
    const size_t n = f->kind == 'i' ? sizeof(int) : (size_t)(f->rows * f->cols) * sizeof(double);
    if (memcmp((const char *)a + f->offset, (const char *)b + f->offset, n) != 0) {
      snprintf(why, len, "field %s differs", f->name);
      return 0;
    }
  }
  for (l = 0; l < BB_NLEG; l++)
    if (memcmp(&a->legs[l], &b->legs[l], sizeof a->legs[l]) != 0) {
      snprintf(why, len, "legs[%d] differ", l);
      return 0;
    }
  return 1;
}

static void test_variants_are_the_defaults(void) {
  char err[512], why[128] = "", variant[16];
  bb_sim_model m, d, base;
  bb_model_info info;
  int n, rc;
  BB_CHECK_MSG((rc = bb_model_load_file(MODEL, NULL, &base, &info, err, sizeof err)) == BB_OK,
               "%s", err);
  BB_CHECK(base.ready == 1 && strcmp(info.name, "BioBiped1") == 0 && info.mirror[1] == 0);
  BB_CHECK(info.gear_ratio[0][1] == 66.0 && strcmp(info.structure[1][BB_GAS], "gas") == 0);
  for (n = 0; n <= 4; n++) {
    snprintf(variant, sizeof variant, "run%d", n);
    rc = bb_model_load_file(MODEL, variant, &m, NULL, err, sizeof err);
    BB_CHECK_MSG(rc == BB_OK, "%s: %s", variant, err);
    BB_CHECK(bb_sim_default(&d, n, NULL, err, sizeof err) == BB_OK);
    BB_CHECK_MSG(same_model(&m, &d, why, sizeof why), "%s: %s", variant, why);
    /* bb_sim_setup on the default gives the same derived set-points as the loader's. */
    BB_CHECK(bb_sim_setup(&d, err, sizeof err) == BB_OK);
    BB_CHECK(memcmp(m.theta_stretched, d.theta_stretched, sizeof d.theta_stretched) == 0 &&
             memcmp(m.theta_bent, d.theta_bent, sizeof d.theta_bent) == 0);
    if (n == 0) BB_CHECK(same_model(&m, &base, why, sizeof why));
  }
}

/* load(save(load(f))) == load(f): fields, legs and names; also saving without names. */
static void test_round_trip(void) {
  char err[512], why[128] = "", variant[16];
  int n;
  for (n = 0; n <= 4; n++) {
    bb_sim_model a, b, c;
    bb_model_info ia, ib;
    char *text = NULL;
    size_t len = 0;
    snprintf(variant, sizeof variant, "run%d", n);
    BB_CHECK(bb_model_load_file(MODEL, variant, &a, &ia, err, sizeof err) == BB_OK);
    BB_CHECK_MSG(bb_model_save(&a, &ia, &text, &len, err, sizeof err) == BB_OK, "%s", err);
    BB_CHECK(text != NULL && len == strlen(text));
    BB_CHECK_MSG(bb_model_load(text, len, NULL, &b, &ib, err, sizeof err) == BB_OK, "%s: %s",
                 variant, err);
    BB_CHECK_MSG(same_model(&a, &b, why, sizeof why), "%s: %s", variant, why);
    BB_CHECK(memcmp(&ia.leg, &ib.leg, sizeof ia.leg) == 0 &&
             memcmp(ia.gear_ratio, ib.gear_ratio, sizeof ia.gear_ratio) == 0 &&
             memcmp(ia.reach, ib.reach, sizeof ia.reach) == 0 && ib.mirror[1] == 0 &&
             memcmp(ia.structure, ib.structure, sizeof ia.structure) == 0);
    bb_model_free(text);
    /* Without names: BioBiped1's, gear ratio 1, reaches from the points. */
    BB_CHECK(bb_model_save(&a, NULL, &text, &len, err, sizeof err) == BB_OK);
    BB_CHECK_MSG(bb_model_load(text, len, NULL, &c, NULL, err, sizeof err) == BB_OK, "%s", err);
    BB_CHECK_MSG(same_model(&a, &c, why, sizeof why), "%s (no info): %s", variant, why);
    bb_model_free(text);
  }
  {
    /* A default model straight from C, never set up. */
    bb_sim_model d, e;
    char *text = NULL;
    BB_CHECK(bb_sim_default(&d, 2, NULL, err, sizeof err) == BB_OK);
    BB_CHECK(bb_model_save(&d, NULL, &text, NULL, err, sizeof err) == BB_OK);
    BB_CHECK_MSG(bb_model_load(text, strlen(text), "", &e, NULL, err, sizeof err) == BB_OK, "%s",
                 err);
    BB_CHECK(same_model(&d, &e, why, sizeof why));
    bb_model_free(text);
  }
}

/* ---- refusals ------------------------------------------------------------------------------ */

static cJSON *leg0(cJSON *doc) { return cJSON_GetArrayItem(cJSON_GetObjectItem(doc, "legs"), 0); }
static cJSON *item(cJSON *doc, const char *list, int i) {
  return cJSON_GetArrayItem(cJSON_GetObjectItem(leg0(doc), list), i);
}
static void set(cJSON *obj, const char *key, cJSON *v) {
  if (cJSON_GetObjectItem(obj, key))
    cJSON_ReplaceItemInObject(obj, key, v);
  else
    cJSON_AddItemToObject(obj, key, v);
}

/* Load the base model after mutation k; expect code and a message containing want. */
static void expect(const char *text, size_t n, void (*mutate)(cJSON *), int code,
                   const char *want) {
  cJSON *doc = cJSON_ParseWithLength(text, n);
  char *out, err[512] = "";
  bb_sim_model m;
  int rc;
  memset(&m, 0x5a, sizeof m);
  mutate(doc);
  out = cJSON_Print(doc);
  rc = bb_model_load(out, strlen(out), NULL, &m, NULL, err, sizeof err);
  BB_CHECK_MSG(rc == code && strstr(err, want) != NULL, "got %d '%s', want %d '%s'", rc, err, code,
               want);
  BB_CHECK(((unsigned char *)&m)[0] == 0x5a); /* nothing written */
  free(out);
  cJSON_Delete(doc);
}

static void m_unknown(cJSON *d) { set(d, "gravty", cJSON_CreateNumber(1)); }
static void m_unknown_deep(cJSON *d) { set(item(d, "segments", 1), "masss", cJSON_CreateNumber(1)); }
static void m_type(cJSON *d) { set(d, "gravity", cJSON_CreateString("9.81")); }
static void m_attach3(cJSON *d) {
  cJSON_AddItemToArray(cJSON_GetObjectItem(item(d, "structures", 3), "attach"),
                       cJSON_CreateNumber(0));
}
static void m_span(cJSON *d) {
  cJSON *j = cJSON_GetObjectItem(item(d, "structures", 5), "joints");
  cJSON_ReplaceItemInArray(j, 0, cJSON_CreateString("hip"));
}
static void m_motor_passive(cJSON *d) {
  set(cJSON_GetObjectItem(item(d, "motors", 1), "drives"), "structure", cJSON_CreateString("pl"));
}
static void m_two_motors(cJSON *d) {
  set(cJSON_GetObjectItem(item(d, "motors", 2), "drives"), "structure", cJSON_CreateString("vas"));
}
static void m_reach(cJSON *d) {
  cJSON_ReplaceItemInArray(cJSON_GetObjectItem(item(d, "structures", 1), "fixed"), 0,
                           cJSON_CreateNumber(0.5));
}
static void m_mass0(cJSON *d) { set(item(d, "segments", 0), "mass", cJSON_CreateNumber(0)); }
static void m_mass_neg(cJSON *d) {
  set(cJSON_GetObjectItem(d, "root"), "mass", cJSON_CreateNumber(-1));
}
static void m_mirror(cJSON *d) {
  set(cJSON_GetArrayItem(cJSON_GetObjectItem(d, "legs"), 1), "mirror", cJSON_CreateString("lft"));
}
static void m_three_legs(cJSON *d) {
  cJSON *leg = cJSON_CreateObject();
  cJSON_AddStringToObject(leg, "name", "third");
  cJSON_AddStringToObject(leg, "mirror", "left");
  cJSON_AddItemToArray(cJSON_GetObjectItem(d, "legs"), leg);
}
static void m_four_segments(cJSON *d) {
  cJSON_AddItemToArray(cJSON_GetObjectItem(leg0(d), "segments"),
                       cJSON_Duplicate(item(d, "segments", 1), 1));
}
static void m_no_row(cJSON *d) {
  cJSON_ReplaceItemInArray(cJSON_GetObjectItem(item(d, "structures", 0), "joints"), 0,
                           cJSON_CreateString("knee"));
}
static void m_direct(cJSON *d) {
  cJSON *dr = cJSON_GetObjectItem(item(d, "motors", 0), "drives");
  cJSON_DeleteItemFromObject(dr, "structure");
  cJSON_AddStringToObject(dr, "joint", "hip");
}
static void m_no_motor(cJSON *d) { cJSON_DeleteItemFromArray(cJSON_GetObjectItem(leg0(d), "motors"), 2); }
static void m_direct_alone(cJSON *d) {
  m_direct(d);
  set(item(d, "structures", 0), "enabled", cJSON_CreateFalse());
}

/* Load text mutated by mutate into m (and info). */
static int load_mutated(const char *text, size_t n, void (*mutate)(cJSON *), bb_sim_model *m,
                        bb_model_info *info, char *err, size_t errlen) {
  cJSON *doc = cJSON_ParseWithLength(text, n);
  char *out;
  int rc;
  mutate(doc);
  out = cJSON_Print(doc);
  rc = bb_model_load(out, strlen(out), NULL, m, info, err, errlen);
  free(out);
  cJSON_Delete(doc);
  return rc;
}

/* A joint without a motor (motor_mode none) and a motor geared directly to its joint (direct)
 * load, round-trip bit for bit and run. */
static void test_motor_modes(void) {
  static void (*const mutate[2])(cJSON *) = {m_no_motor, m_direct_alone};
  const int joint[2] = {BB_ANKLE, BB_HIP}, mode[2] = {BB_MOTOR_NONE, BB_MOTOR_DIRECT};
  size_t n;
  char *text = read_text(MODEL, &n), err[512], why[128] = "";
  int k, l;
  BB_CHECK(text != NULL);
  if (text == NULL) return;
  for (k = 0; k < 2; k++) {
    bb_sim_model a, b;
    bb_model_info ia, ib;
    char *saved = NULL, *again = NULL;
    int rc = load_mutated(text, n, mutate[k], &a, &ia, err, sizeof err);
    BB_CHECK_MSG(rc == BB_OK, "%s", err);
    if (rc != BB_OK) continue;
    for (l = 0; l < BB_NLEG; l++) /* the right leg mirrors the left */
      BB_CHECK(a.motor_mode[l][joint[k]] == mode[k] && a.motor_mode[l][BB_KNEE] == BB_MOTOR_SEA);
    BB_CHECK((ia.motor[0][joint[k]][0] == '\0') == (mode[k] == BB_MOTOR_NONE));
    BB_CHECK(bb_model_save(&a, &ia, &saved, NULL, err, sizeof err) == BB_OK);
    BB_CHECK_MSG(bb_model_load(saved, strlen(saved), NULL, &b, &ib, err, sizeof err) == BB_OK,
                 "%s", err);
    BB_CHECK_MSG(same_model(&a, &b, why, sizeof why), "%s", why);
    BB_CHECK(bb_model_save(&b, &ib, &again, NULL, err, sizeof err) == BB_OK);
    BB_CHECK(saved && again && strcmp(saved, again) == 0);
    if (mode[k] == BB_MOTOR_NONE)
      BB_CHECK(saved && strstr(saved, "\"ankle_motor\"") == NULL);
    else
      BB_CHECK(saved && strstr(saved, "\"joint\"") != NULL);
    rc = bb_sim_run(&a, NULL, 0.5, NULL, NULL, NULL, NULL, NULL, err, sizeof err);
    BB_CHECK_MSG(rc == BB_OK, "%s", err);
    bb_model_free(saved);
    bb_model_free(again);
  }
  free(text);
}

/* Every shipped model loads (each variant) and runs 1 s. */
static void test_shipped_models(void) {
  static const char *const files[] = {"models/biobiped1.json",
                                      "models/biobiped1_no_ankle_motors.json",
                                      "models/biobiped1_rigid.json",
                                      "models/biobiped1_planar.json"};
  size_t i;
  for (i = 0; i < sizeof files / sizeof files[0]; i++) {
    bb_sim_model m;
    bb_sim_metrics met;
    char err[512];
    int rc = bb_model_load_file(files[i], NULL, &m, NULL, err, sizeof err);
    BB_CHECK_MSG(rc == BB_OK, "%s", err);
    if (rc != BB_OK) continue;
    rc = bb_sim_run(&m, NULL, 1.0, NULL, &met, NULL, NULL, NULL, err, sizeof err);
    BB_CHECK_MSG(rc == BB_OK, "%s: %s", files[i], err);
    printf("  %s: 1 s, %ld steps, energy per leg %.2f J\n", files[i], met.nsteps, met.energy_leg);
  }
}
static void m_planar(cJSON *d) { set(cJSON_GetObjectItem(d, "root"), "type", cJSON_CreateString("planar")); }
static void m_boom(cJSON *d) { set(cJSON_GetObjectItem(d, "root"), "type", cJSON_CreateString("boom")); }

/* The planar and boom roots load into trunk_mode 2 and 3 and run. */
static void test_free_roots(void) {
  static void (*const mutate[2])(cJSON *) = {m_planar, m_boom};
  const int mode[2] = {BB_TRUNK_PLANAR, BB_TRUNK_BOOM};
  size_t n;
  char *text = read_text(MODEL, &n);
  int k;
  for (k = 0; k < 2; k++) {
    cJSON *doc = cJSON_ParseWithLength(text, n);
    char *out, err[512] = "";
    bb_sim_model m;
    bb_sim_metrics me;
    mutate[k](doc);
    out = cJSON_Print(doc);
    BB_CHECK_MSG(bb_model_load(out, strlen(out), "run3", &m, NULL, err, sizeof err) == BB_OK,
                 "%s", err);
    BB_CHECK(m.trunk_mode == mode[k]);
    BB_CHECK_MSG(bb_sim_run(&m, NULL, 0.05, NULL, &me, NULL, NULL, NULL, err, sizeof err) == BB_OK,
                 "%s", err);
    free(out);
    cJSON_Delete(doc);
  }
  free(text);
}
static void m_kt(cJSON *d) { set(item(d, "motors", 1), "kt", cJSON_CreateNumber(1e-12)); }
static void m_rm(cJSON *d) { set(item(d, "structures", 3), "r_m", cJSON_CreateNumber(0.04)); }
static void m_missing(cJSON *d) { cJSON_DeleteItemFromObject(cJSON_GetObjectItem(d, "ground"), "alpha"); }
static void m_format(cJSON *d) { set(d, "format", cJSON_CreateString("biobiped-model/0")); }
static void m_posture(cJSON *d) {
  set(cJSON_GetObjectItem(cJSON_GetObjectItem(leg0(d), "postures"), "bent"), "knee",
      cJSON_CreateNumber(10));
}
static void m_hmin(cJSON *d) {
  set(cJSON_GetObjectItem(d, "integrator"), "h_min", cJSON_CreateNumber(0.01));
}
static void m_limits(cJSON *d) {
  set(cJSON_GetObjectItem(item(d, "segments", 1), "joint"), "limits", cJSON_CreateNumber(1));
}
static void m_mirror_extra(cJSON *d) {
  set(cJSON_GetArrayItem(cJSON_GetObjectItem(d, "legs"), 1), "segments", cJSON_CreateArray());
}
static void m_tendon(cJSON *d) { set(item(d, "structures", 3), "k", cJSON_CreateNumber(-5)); }

static void test_refusals(void) {
  size_t n = 0;
  char *text = read_text(MODEL, &n);
  BB_CHECK(text != NULL);
  if (text == NULL) return;
  expect(text, n, m_unknown, BB_ERR_INVALID, "gravty: unknown key");
  expect(text, n, m_unknown_deep, BB_ERR_INVALID, "legs[0].segments[1].masss: unknown key");
  expect(text, n, m_type, BB_ERR_INVALID, "gravity: expected a number, got a string");
  expect(text, n, m_attach3, BB_ERR_INVALID, "legs[0].structures[3].attach: expected 2 numbers, got 3");
  expect(text, n, m_span, BB_ERR_INVALID, "legs[0].structures[5].joints: a biarticular tendon spans two adjacent joints");
  expect(text, n, m_motor_passive, BB_ERR_INVALID, "legs[0].motors[1].drives.structure: 'pl' (legs[0].structures[3]) is a passive tendon");
  expect(text, n, m_two_motors, BB_ERR_INVALID, "legs[0].motors[2]: a second motor on joint 'knee'");
  expect(text, n, m_reach, BB_ERR_GEOMETRY, "legs[0].structures[1].fixed: (0.5, 0.15) lies beyond the reach of segment 'thigh'");
  expect(text, n, m_mass0, BB_ERR_RANGE, "legs[0].segments[0].mass (seg_mass[0][0]): must be > 0 (got 0)");
  expect(text, n, m_mass_neg, BB_ERR_RANGE, "root.mass (trunk_mass): must be > 0 (got -1)");
  expect(text, n, m_mirror, BB_ERR_INVALID, "legs[1].mirror: no leg named 'lft'");
  expect(text, n, m_three_legs, BB_ERR_RANGE, "legs: 3 legs; this version's simulator supports only BioBiped1's topology");
  expect(text, n, m_four_segments, BB_ERR_RANGE, "legs[0].segments: 4 segments; this version's simulator supports only BioBiped1's topology");
  expect(text, n, m_no_row, BB_ERR_RANGE, "legs[0].structures[0]: a bsea at knee maps to no free row of BB_STRUCTURES; this version's simulator");
  /* A direct motor beside its joint's b-SEA (still attached): the b-SEA would have no motor. */
  expect(text, n, m_direct, BB_ERR_INVALID, "legs[0].motors[0].drives (motor_mode[0][0]): a direct motor drives the hip itself, without series elasticity; detach its b-SEA glil");
  expect(text, n, m_kt, BB_ERR_RANGE, "legs[0].motors[1].kt x gear_ratio (motor_kt[0][1]): must be >= 1e-06");
  expect(text, n, m_rm, BB_ERR_INVALID, "legs[0].structures[3].r_m: unknown key");
  expect(text, n, m_missing, BB_ERR_INVALID, "ground.alpha: missing (required)");
  expect(text, n, m_format, BB_ERR_INVALID, "format: must be \"biobiped-model/1\"");
  expect(text, n, m_posture, BB_ERR_RANGE, "legs[0].postures.bent.knee (posture_bent[0][1]): must be within +- 6.3 rad (got 10)");
  expect(text, n, m_hmin, BB_ERR_RANGE, "integrator.h_min (h_min): must be < h_max");
  expect(text, n, m_limits, BB_ERR_INVALID, "legs[0].segments[1].joint.limits: expected an array");
  expect(text, n, m_mirror_extra, BB_ERR_INVALID, "legs[1].segments: a mirror leg takes only name, mirror and phase");
  expect(text, n, m_tendon, BB_ERR_NEGATIVE, "legs[0].structures[3].k: must be >= 0");
  free(text);
}

/* Syntax, size and variant errors of the text itself. */
static void test_bad_text(void) {
  size_t n = 0;
  char *text = read_text(MODEL, &n), err[512];
  bb_sim_model m;
  int rc;
  if (text == NULL) return;
  rc = bb_model_load(text, n / 2, NULL, &m, NULL, err, sizeof err);
  BB_CHECK_MSG(rc == BB_ERR_INVALID && strstr(err, "model: not valid JSON at line"), "%s", err);
  rc = bb_model_load(text, n, "run9", &m, NULL, err, sizeof err);
  BB_CHECK_MSG(rc == BB_ERR_INVALID && strstr(err, "variants: no variant 'run9' (the file has: "
                                                   "run0, run1, run2, run3, run4)"), "%s", err);
  rc = bb_model_load("{} x", 4, NULL, &m, NULL, err, sizeof err);
  BB_CHECK_MSG(rc == BB_ERR_INVALID && strstr(err, "line 1, column 4"), "%s", err);
  rc = bb_model_load("{\"format\": 1e999}", 17, NULL, &m, NULL, err, sizeof err);
  BB_CHECK_MSG(rc == BB_ERR_INVALID && strstr(err, "format: must be"), "%s", err);
  {
    const char *dup = "{\"format\": \"biobiped-model/1\", \"name\": \"a\", \"name\": \"b\"}";
    rc = bb_model_load(dup, strlen(dup), NULL, &m, NULL, err, sizeof err);
  }
  BB_CHECK_MSG(rc == BB_ERR_INVALID && strstr(err, "name: given twice"), "%s", err);
  rc = bb_model_load("", 0, NULL, &m, NULL, err, sizeof err);
  BB_CHECK(rc == BB_ERR_INVALID);
  BB_CHECK(bb_model_load(NULL, 3, NULL, &m, NULL, err, sizeof err) == BB_ERR_NULL);
  {
    /* Deep nesting: cJSON's limit, a syntax error, no crash. */
    char deep[4002];
    memset(deep, '[', 2000);
    memset(deep + 2000, ']', 2000);
    rc = bb_model_load(deep, 4000, NULL, &m, NULL, err, sizeof err);
    BB_CHECK(rc == BB_ERR_INVALID);
  }
  {
    /* A number beyond a double: strtod's infinity, refused by name. */
    char *big = (char *)malloc(n + 8), *at = strstr(text, "\"gravity\": 9.81");
    BB_CHECK(at != NULL);
    if (at != NULL) {
      memcpy(big, text, (size_t)(at - text));
      strcpy(big + (at - text), "\"gravity\": 1e999");
      strcat(big, at + strlen("\"gravity\": 9.81"));
      rc = bb_model_load(big, strlen(big), NULL, &m, NULL, err, sizeof err);
      BB_CHECK_MSG(rc == BB_ERR_RANGE && strstr(err, "gravity: expected a finite number"), "%s", err);
    }
    free(big);
  }
  BB_CHECK(bb_model_load_file("models/no-such-file.json", NULL, &m, NULL, err, sizeof err) ==
           BB_ERR_INVALID);
  free(text);
}

int main(void) {
  BB_RUN(test_variants_are_the_defaults);
  BB_RUN(test_round_trip);
  BB_RUN(test_refusals);
  BB_RUN(test_free_roots);
  BB_RUN(test_motor_modes);
  BB_RUN(test_shipped_models);
  BB_RUN(test_bad_text);
  return tst_summary("test_model");
}
