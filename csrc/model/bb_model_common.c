/*
 * What the loader and the writer of the model file share: the field paths of BB_SIM_FIELDS'
 * json column, the file names of option values and BioBiped1's names.
 */
#include <stdio.h>
#include <string.h>

#include "model/bb_model_internal.h"

const char *const bbm_kind_names[4] = {"bsea", "usea", "passive", "biarticular"};

void bbm_template(const bb_sim_field *f, char *buf, size_t len, int *scale) {
  const char *x = strstr(f->json, " x ");
  size_t n = x ? (size_t)(x - f->json) : strlen(f->json);
  if (n >= len) n = len - 1;
  memcpy(buf, f->json, n);
  buf[n] = '\0';
  *scale = x == NULL ? 0 : (strstr(x, "^2") ? 2 : 1);
}

void bbm_path(const bb_sim_field *f, int r, int c, const int (*motor_pos)[BB_NJOINT],
              const char (*names)[BB_NJOINT][BB_MODEL_NAMELEN], char *buf, size_t len,
              int *leftover) {
  static const char *const joints[BB_NJOINT] = {"hip", "knee", "ankle"};
  char tpl[128];
  const char *p;
  int idx[2], nidx = 0, next = 0, scale, leg = 0;
  size_t used = 0;
  if (f->rows > 1) {
    idx[nidx++] = r;
    idx[nidx++] = c;
  } else if (f->cols > 1) {
    idx[nidx++] = c;
  }
  bbm_template(f, tpl, sizeof tpl, &scale);
  buf[0] = '\0';
  for (p = tpl; *p && used + 1 < len; p++) {
    if (p[0] == '[' && p[1] == ']' && next < nidx) {
      int v = idx[next++];
      if (next == 1) leg = v;
      if (next == 2 && motor_pos != NULL && p - tpl >= 6 && strncmp(p - 6, "motors", 6) == 0)
        v = motor_pos[leg][v];
      used += (size_t)snprintf(buf + used, len - used, "[%d]", v);
      p++;
    } else if (strncmp(p, "<joint>", 7) == 0 && next < nidx) {
      int j = idx[next++];
      const char *name = names ? names[leg][j] : joints[j];
      used += (size_t)snprintf(buf + used, len - used, "%s", name);
      p += 6;
    } else {
      buf[used++] = *p;
      buf[used] = '\0';
    }
  }
  *leftover = next < nidx ? idx[next] : -1;
}

/* Option values whose file name differs from the option table's. */
static const struct {
  const char *field, *option, *file;
} aliases[] = {{"trunk_mode", "guide", "vertical"}};

const char *bbm_option_name(const bb_sim_field *f, int v) {
  const char *name = bb_sim_option_name(f->name, v);
  size_t i;
  if (name == NULL) return NULL;
  for (i = 0; i < sizeof aliases / sizeof aliases[0]; i++)
    if (strcmp(aliases[i].field, f->name) == 0 && strcmp(aliases[i].option, name) == 0)
      return aliases[i].file;
  return name;
}

int bbm_option_value(const bb_sim_field *f, const char *name) {
  size_t i;
  int k, value = -1;
  for (i = 0; i < sizeof aliases / sizeof aliases[0]; i++) {
    if (strcmp(aliases[i].field, f->name) != 0) continue;
    if (strcmp(aliases[i].option, name) == 0) return -1; /* only the file's name */
    if (strcmp(aliases[i].file, name) == 0) name = aliases[i].option;
  }
  for (k = 0; k < bb_sim_noption(); k++) {
    const bb_sim_option *o = bb_sim_option_at(k);
    if (strcmp(o->field, f->name) == 0 && strcmp(o->name, name) == 0) value = o->value;
  }
  return value;
}

double bbm_neutral(const bb_sim_field *f) {
  const double x = (f->rule == BB_RULE_POS || f->rule == BB_RULE_UNIT) ? 1.0 : 0.0;
  return x > 0.0 && x < f->lo ? f->lo : (x > f->hi ? f->hi : x);
}

void bbm_info_default(bb_model_info *info) {
  static const char *const legs[BB_NLEG] = {"left", "right"};
  static const char *const segs[BB_NSEG] = {"thigh", "shank", "foot"};
  static const char *const joints[BB_NJOINT] = {"hip", "knee", "ankle"};
  int l, k;
  memset(info, 0, sizeof *info);
  snprintf(info->name, sizeof info->name, "model");
  for (l = 0; l < BB_NLEG; l++) {
    snprintf(info->leg[l], BB_MODEL_NAMELEN, "%s", legs[l]);
    info->mirror[l] = -1;
    for (k = 0; k < BB_NSEG; k++) snprintf(info->segment[l][k], BB_MODEL_NAMELEN, "%s", segs[k]);
    for (k = 0; k < BB_NJOINT; k++) {
      snprintf(info->joint[l][k], BB_MODEL_NAMELEN, "%s", joints[k]);
      snprintf(info->motor[l][k], BB_MODEL_NAMELEN, "%s_motor", joints[k]);
      info->gear_ratio[l][k] = 1.0;
    }
    for (k = 0; k < BB_NSTRUCT; k++)
      snprintf(info->structure[l][k], BB_MODEL_NAMELEN, "%s", bb_structure_name(k));
  }
}
