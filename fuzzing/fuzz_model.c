/*
 * Harness (e): the model file (include/biobiped/model.h).
 *
 * Input: the bytes of a model file, loaded as they are (the buffer and its length, no NUL
 * added) as the base model and as its variant "run2". Checks:
 *   - bb_model_load returns a defined code; on failure with a message that fits its buffer
 *     and leaves the model and the names as they were (nothing written);
 *   - a model that loads round-trips bit for bit: bb_model_save with its names, loaded again,
 *     gives the same fields (each entry of the field table, memcmp), legs, derived set-points
 *     and names; saved without names (BioBiped1's names, gear ratio 1), the same fields and
 *     legs;
 *   - no crash, leak (ASan's leak check at exit), or hang (libFuzzer's -timeout) on any input:
 *     truncated, huge numbers, deep nesting, invalid UTF-8, NULs inside.
 */
#include "fuzz_common.h"

static int same_fields(const bb_sim_model *a, const bb_sim_model *b) {
  int i, l;
  for (i = 0; i < bb_sim_nfield(); i++) {
    const bb_sim_field *f = bb_sim_field_at(i);
    const size_t n = f->kind == 'i' ? sizeof(int) : (size_t)(f->rows * f->cols) * sizeof(double);
    if (memcmp((const char *)a + f->offset, (const char *)b + f->offset, n) != 0) return 0;
  }
  for (l = 0; l < BB_NLEG; l++)
    if (memcmp(&a->legs[l], &b->legs[l], sizeof a->legs[l]) != 0) return 0;
  return 1;
}

static void one(const uint8_t *data, size_t size, const char *variant) {
  static bb_sim_model m, again, sentinel;
  static bb_model_info info, info2, isent;
  char err[512], *text = NULL;
  size_t len = 0;
  int rc;
  memset(&m, 0xa5, sizeof m);
  memset(&info, 0xa5, sizeof info);
  sentinel = m;
  isent = info;
  memset(err, 'x', sizeof err);
  rc = bb_model_load((const char *)data, size, variant, &m, &info, err, sizeof err);
  FZ_CHECK(fz_known_code(rc), "bb_model_load: undefined code %d", rc);
  FZ_CHECK(memchr(err, '\0', sizeof err) != NULL, "message not terminated");
  if (rc != BB_OK) {
    FZ_CHECK(err[0] != '\0', "a refusal without a message (code %d)", rc);
    FZ_CHECK(memcmp(&m, &sentinel, sizeof m) == 0 && memcmp(&info, &isent, sizeof info) == 0,
             "a refused load wrote its outputs: %s", err);
    return;
  }
  FZ_CHECK(m.ready == 1, "a loaded model is not set up");
  rc = bb_model_save(&m, &info, &text, &len, err, sizeof err);
  FZ_CHECK(rc == BB_OK && text != NULL && strlen(text) == len, "save failed: %s", err);
  rc = bb_model_load(text, len, NULL, &again, &info2, err, sizeof err);
  FZ_CHECK(rc == BB_OK, "the saved model does not load: %s\n%s", err, text);
  FZ_CHECK(same_fields(&m, &again), "round trip changed the model:\n%s", text);
  FZ_CHECK(memcmp(m.theta_stretched, again.theta_stretched, sizeof m.theta_stretched) == 0 &&
               memcmp(m.theta_bent, again.theta_bent, sizeof m.theta_bent) == 0,
           "round trip changed the set-points");
  FZ_CHECK(memcmp(info.leg, info2.leg, sizeof info.leg) == 0 &&
               memcmp(info.structure, info2.structure, sizeof info.structure) == 0 &&
               memcmp(info.motor, info2.motor, sizeof info.motor) == 0 &&
               memcmp(info.joint, info2.joint, sizeof info.joint) == 0 &&
               memcmp(info.reach, info2.reach, sizeof info.reach) == 0 &&
               info.root_reach == info2.root_reach,
           "round trip changed the names or reaches:\n%s", text);
  bb_model_free(text);
  text = NULL;
  rc = bb_model_save(&m, NULL, &text, &len, err, sizeof err);
  FZ_CHECK(rc == BB_OK, "save without names failed: %s", err);
  rc = bb_model_load(text, len, NULL, &again, NULL, err, sizeof err);
  FZ_CHECK(rc == BB_OK && same_fields(&m, &again), "round trip without names: %s\n%s", err, text);
  bb_model_free(text);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  one(data, size, NULL);
  one(data, size, "run2");
  return 0;
}
