/*
 * The model file's writer (bb_model_save): a bb_sim_model -> JSON text that loads back to it
 * bit for bit. The skeleton (names, segments, motors, structures) is written here; every field
 * of BB_SIM_FIELDS goes to its json path, like the loader reads it.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cjson/cJSON.h"
#include "core/bb_internal.h"
#include "model/bb_model_internal.h"

typedef struct writer {
  const bb_sim_model *m;
  bb_model_info info;
  cJSON *doc, *legs[BB_NLEG];
  int mirror[BB_NLEG];             /* leg l written as the mirror of this leg, or -1 */
  double gear[BB_NLEG][BB_NJOINT]; /* the gear ratio written for each motor */
  int motor_pos[BB_NLEG][BB_NJOINT]; /* the position of the motor of joint j, -1: none */
  int oom;
} writer;

/* The fewest significant digits (15 to 17) that read back to x's bits; "-0" for -0.0. */
static void format_number(double x, char buf[40]) {
  int p;
  char *c;
  if (x == 0.0) {
    snprintf(buf, 40, "%s", signbit(x) ? "-0" : "0");
    return;
  }
  for (p = 15; p <= 17; p++) {
    snprintf(buf, 40, "%.*g", p, x);
    if (strtod(buf, NULL) == x) break;
  }
  /* JSON's decimal point, whatever the locale's. */
  for (c = buf; *c; c++)
    if (*c == ',') *c = '.';
}

static cJSON *number(writer *W, double x) {
  char buf[40];
  cJSON *n;
  format_number(x, buf);
  n = cJSON_CreateRaw(buf);
  if (n == NULL) W->oom = 1;
  return n;
}

static cJSON *add(writer *W, cJSON *obj, const char *key, cJSON *v) {
  if (v == NULL || !cJSON_AddItemToObject(obj, key, v)) {
    cJSON_Delete(v);
    W->oom = 1;
    return NULL;
  }
  return v;
}

static cJSON *pair(writer *W, double a, double b) {
  cJSON *arr = cJSON_CreateArray();
  cJSON *x = number(W, a), *y = number(W, b);
  if (arr == NULL || x == NULL || y == NULL || !cJSON_AddItemToArray(arr, x)) {
    cJSON_Delete(arr);
    cJSON_Delete(x);
    cJSON_Delete(y);
    W->oom = 1;
    return NULL;
  }
  if (!cJSON_AddItemToArray(arr, y)) {
    cJSON_Delete(arr);
    cJSON_Delete(y);
    W->oom = 1;
    return NULL;
  }
  return arr;
}

/* Put v at key of obj (replacing), or at element idx of obj (an array) when key is NULL. */
static void put(writer *W, cJSON *obj, const char *key, int idx, cJSON *v) {
  if (v == NULL) {
    W->oom = 1;
    return;
  }
  if (key != NULL) {
    if (cJSON_GetObjectItemCaseSensitive(obj, key) != NULL) {
      if (!cJSON_ReplaceItemInObjectCaseSensitive(obj, key, v)) {
        cJSON_Delete(v);
        W->oom = 1;
      }
    } else {
      add(W, obj, key, v);
    }
  } else if (!cJSON_ReplaceItemInArray(obj, idx, v)) {
    cJSON_Delete(v);
    W->oom = 1;
  }
}

/* The value v at a concrete path; objects on the way are made, number arrays at the end are
 * pairs (leftover, or the path's own last index, selects the element). */
static void set_path(writer *W, const char *path, int leftover, cJSON *v) {
  char key[64];
  const char *p = path;
  cJSON *cur = W->doc;
  while (*p && !W->oom) {
    size_t n = strcspn(p, ".[");
    cJSON *next;
    int last;
    if (n >= sizeof key) n = sizeof key - 1;
    memcpy(key, p, n);
    key[n] = '\0';
    p += n;
    last = *p == '\0';
    if (last && leftover < 0) {
      put(W, cur, key, 0, v);
      return;
    }
    next = cJSON_GetObjectItemCaseSensitive(cur, key);
    if (*p == '[' && cur == W->doc && strcmp(key, "legs") == 0) {
      cur = W->legs[atoi(p + 1)];
      p = strchr(p, ']') + 1;
    } else if (*p == '[' || last) {
      /* A number array: a pair (com[0]), or an element array of the skeleton (segments[1]). */
      const int idx = last ? leftover : atoi(p + 1);
      if (!last) p = strchr(p, ']') + 1;
      if (next == NULL) next = add(W, cur, key, pair(W, 0.0, 0.0));
      if (next == NULL) break;
      if (*p == '\0') {
        put(W, next, NULL, idx, v);
        return;
      }
      cur = cJSON_GetArrayItem(next, idx);
    } else {
      if (next == NULL) next = add(W, cur, key, cJSON_CreateObject());
      cur = next;
    }
    if (cur == NULL) break;
    if (*p == '.') p++;
  }
  cJSON_Delete(v);
  W->oom = 1;
}

/* A motor-side value x with x g (x g g for scale 2) equal to R bit for bit, searched a few
 * units in the last place about R / g; 0 when there is none. */
static int exact(double t, double R, double g, int scale) {
  const double back = scale == 2 ? t * g * g : t * g;
  return memcmp(&back, &R, sizeof R) == 0;
}

static int motor_side(double R, double g, int scale, double *x) {
  const double c = scale == 2 ? R / g / g : R / g;
  double up = c, down = c;
  int k;
  if (exact(c, R, g, scale)) {
    *x = c;
    return 1;
  }
  for (k = 0; k < 8; k++) {
    up = nextafter(up, INFINITY);
    down = nextafter(down, -INFINITY);
    if (exact(up, R, g, scale)) {
      *x = up;
      return 1;
    }
    if (exact(down, R, g, scale)) {
      *x = down;
      return 1;
    }
  }
  return 0;
}

/* The gear ratio each motor is written with: info's, unless one of its constants cannot be
 * written exactly with it (then 1: the joint-side values). */
static void choose_gears(writer *W) {
  int l, j, k;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      double g = W->info.gear_ratio[l][j], x;
      if (!(g > 0.0 && bbu_finite(g))) g = 1.0;
      for (k = 0; k < bb_sim_nfield() && g != 1.0; k++) {
        const bb_sim_field *f = bb_sim_field_at(k);
        char tpl[128];
        int scale;
        bbm_template(f, tpl, sizeof tpl, &scale);
        if (scale > 0 &&
            !motor_side(((const double *)((const char *)W->m + f->offset))[l * f->cols + j], g,
                        scale, &x))
          g = 1.0;
      }
      W->gear[l][j] = g;
    }
}

/* 1 when leg l can be written as a mirror of leg k: every per-leg value, the structures and
 * the names equal (the phase may differ). */
static int legs_equal(const writer *W, int l, int k) {
  const char *base = (const char *)W->m;
  const bb_model_info *I = &W->info;
  int i;
  for (i = 0; i < bb_sim_nfield(); i++) {
    const bb_sim_field *f = bb_sim_field_at(i);
    size_t row;
    if (f->kind != 'd' || strncmp(f->json, "legs[]", 6) != 0 || strcmp(f->name, "phase") == 0)
      continue;
    row = (size_t)(f->rows == BB_NLEG ? f->cols : 1) * sizeof(double);
    if (memcmp(base + f->offset + (size_t)l * row, base + f->offset + (size_t)k * row, row))
      return 0;
  }
  return memcmp(&W->m->legs[l], &W->m->legs[k], sizeof W->m->legs[l]) == 0 &&
         memcmp(I->segment[l], I->segment[k], sizeof I->segment[l]) == 0 &&
         memcmp(I->joint[l], I->joint[k], sizeof I->joint[l]) == 0 &&
         memcmp(I->structure[l], I->structure[k], sizeof I->structure[l]) == 0 &&
         memcmp(I->motor[l], I->motor[k], sizeof I->motor[l]) == 0 &&
         memcmp(W->gear[l], W->gear[k], sizeof W->gear[l]) == 0 &&
         memcmp(I->reach[l], I->reach[k], sizeof I->reach[l]) == 0;
}

/* 1 when structure s of leg l is written: attached, or declared with parameters (a row left
 * all zero, as the Python layer leaves the absent ones, is not declared). */
static int declared(const writer *W, int l, int s) {
  const bb_leg *leg = &W->m->legs[l];
  const unsigned char *p;
  size_t n, i;
  if (leg->enabled & BB_MASK(s)) return 1;
  if (bb_structure_kind(s) == BB_KIND_BSEA) {
    p = (const unsigned char *)&leg->glil;
    n = sizeof leg->glil;
  } else if (bb_structure_kind(s) == BB_KIND_BIART) {
    p = (const unsigned char *)bbu_leg_biart_const(leg, s);
    n = sizeof(bb_biart);
  } else {
    p = (const unsigned char *)bbu_leg_mono_const(leg, s);
    n = sizeof(bb_mono);
  }
  for (i = 0; i < n; i++)
    if (p[i]) return 1;
  return 0;
}

/* Each body's reach: info's where > 0, else the farthest of its points from its axis. */
static void choose_reach(writer *W) {
  const bb_sim_model *m = W->m;
  int l, s;
  double root = hypot(m->trunk_com[0], m->trunk_com[1]);
  for (l = 0; l < BB_NLEG; l++) {
    const double len[BB_NSEG] = {m->thigh_length[l], m->shank_length[l], 0.0};
    double r[BB_NSEG];
    for (s = 0; s < BB_NSEG; s++) {
      const double y = m->seg_com_y[l][s], t = y > 0 ? 0 : (y < -len[s] ? -len[s] : y);
      r[s] = hypot(m->seg_com_x[l][s], y - t);
    }
    r[2] = fmax(r[2], fmax(hypot(m->heel[l][0], m->heel[l][1]), hypot(m->toe[l][0], m->toe[l][1])));
    for (s = 0; s < BB_NSTRUCT; s++) {
      const bb_mono *u = bbu_leg_mono_const(&m->legs[l], s);
      const bb_biart *b = bbu_leg_biart_const(&m->legs[l], s);
      const double *fx = u ? u->fixed : (b ? b->fixed : NULL);
      const double *at = u ? u->attach : (b ? b->attach : NULL);
      int j1, j2;
      if (fx == NULL || !declared(W, l, s)) continue;
      bb_structure_joints(s, &j1, &j2);
      if (j2 < 0) j2 = j1;
      if (j1 == 0) {
        root = fmax(root, hypot(fx[0], fx[1]));
      } else {
        const double y = fx[1] - len[j1 - 1];
        const double t = y > 0 ? 0 : (y < -len[j1 - 1] ? -len[j1 - 1] : y);
        r[j1 - 1] = fmax(r[j1 - 1], hypot(fx[0], y - t));
      }
      {
        const double y = at[1], t = y > 0 ? 0 : (y < -len[j2] ? -len[j2] : y);
        r[j2] = fmax(r[j2], hypot(at[0], y - t));
      }
    }
    for (s = 0; s < BB_NSEG; s++)
      if (!(W->info.reach[l][s] > 0.0))
        W->info.reach[l][s] = fmin(fmax(r[s], 1e-3), BB_MAX_LENGTH);
  }
  if (!(W->info.root_reach > 0.0)) W->info.root_reach = fmin(fmax(root, 1e-3), BB_MAX_LENGTH);
}

static void skeleton(writer *W) {
  cJSON *root, *legs;
  int l, s, j;
  add(W, W->doc, "format", cJSON_CreateString(BB_MODEL_FORMAT));
  add(W, W->doc, "name", cJSON_CreateString(W->info.name[0] ? W->info.name : "model"));
  if (W->info.description[0])
    add(W, W->doc, "description", cJSON_CreateString(W->info.description));
  root = add(W, W->doc, "root", cJSON_CreateObject());
  if (root == NULL) return;
  add(W, root, "type", cJSON_CreateNull());
  add(W, W->doc, "gravity", cJSON_CreateNull());
  legs = add(W, W->doc, "legs", cJSON_CreateArray());
  if (legs == NULL) return;
  for (l = 0; l < BB_NLEG; l++) {
    cJSON *leg = cJSON_CreateObject(), *segs, *motors;
    if (leg == NULL || !cJSON_AddItemToArray(legs, leg)) {
      cJSON_Delete(leg);
      W->oom = 1;
      return;
    }
    W->legs[l] = leg;
    add(W, leg, "name", cJSON_CreateString(W->info.leg[l]));
    if (W->mirror[l] >= 0) {
      add(W, leg, "mirror", cJSON_CreateString(W->info.leg[W->mirror[l]]));
      continue;
    }
    add(W, leg, "attach", pair(W, 0.0, 0.0));
    add(W, leg, "phase", cJSON_CreateNull());
    segs = add(W, leg, "segments", cJSON_CreateArray());
    if (segs == NULL) return;
    for (s = 0; s < BB_NSEG; s++) {
      cJSON *seg = cJSON_CreateObject(), *joint;
      if (seg == NULL || !cJSON_AddItemToArray(segs, seg)) {
        cJSON_Delete(seg);
        W->oom = 1;
        return;
      }
      add(W, seg, "name", cJSON_CreateString(W->info.segment[l][s]));
      if (s < BB_NSEG - 1) add(W, seg, "length", cJSON_CreateNull());
      add(W, seg, "reach", number(W, W->info.reach[l][s]));
      add(W, seg, "mass", cJSON_CreateNull());
      add(W, seg, "com", pair(W, 0.0, 0.0));
      add(W, seg, "inertia", cJSON_CreateNull());
      if (s == BB_NSEG - 1) add(W, seg, "contacts", cJSON_CreateObject());
      joint = add(W, seg, "joint", cJSON_CreateObject());
      if (joint) add(W, joint, "name", cJSON_CreateString(W->info.joint[l][s]));
    }
    add(W, leg, "structures", cJSON_CreateArray());
    motors = add(W, leg, "motors", cJSON_CreateArray());
    if (motors == NULL) return;
    for (j = 0; j < BB_NJOINT; j++) {
      const double mm = W->m->motor_mode[l][j]; /* (set up or not: no cast of any double) */
      const int mode = mm == BB_MOTOR_NONE ? BB_MOTOR_NONE
                       : mm == BB_MOTOR_DIRECT ? BB_MOTOR_DIRECT : BB_MOTOR_SEA;
      const int st = bb_motor_structure(j);
      cJSON *mo, *drives;
      char name[BB_MODEL_NAMELEN];
      if (mode == BB_MOTOR_NONE) continue; /* a joint without a motor */
      mo = cJSON_CreateObject();
      if (mo == NULL || !cJSON_AddItemToArray(motors, mo)) {
        cJSON_Delete(mo);
        W->oom = 1;
        return;
      }
      W->motor_pos[l][j] = cJSON_GetArraySize(motors) - 1;
      snprintf(name, sizeof name, "%s_motor", W->info.joint[l][j]);
      add(W, mo, "name", cJSON_CreateString(W->info.motor[l][j][0] ? W->info.motor[l][j] : name));
      drives = add(W, mo, "drives", cJSON_CreateObject());
      if (drives && mode == BB_MOTOR_DIRECT)
        add(W, drives, "joint", cJSON_CreateString(W->info.joint[l][j]));
      else if (drives)
        add(W, drives, "structure", cJSON_CreateString(W->info.structure[l][st][0]
                                                           ? W->info.structure[l][st]
                                                           : bb_structure_name(st)));
      add(W, mo, "gear_ratio", number(W, W->gear[l][j]));
    }
    add(W, leg, "postures", cJSON_CreateObject());
  }
  add(W, root, "reach", number(W, W->info.root_reach));
}

static int fields(writer *W, char *errbuf, size_t errlen) {
  int k, r, c;
  for (k = 0; k < bb_sim_nfield() && !W->oom; k++) {
    const bb_sim_field *f = bb_sim_field_at(k);
    const char *base = (const char *)W->m + f->offset;
    for (r = 0; r < f->rows; r++)
      for (c = 0; c < f->cols; c++) {
        char path[160], tpl[128];
        int left, scale, leg;
        cJSON *v;
        /* The motor's mode is its drives (skeleton); a joint without a motor has no
         * constants to write. */
        if (strcmp(f->name, "motor_mode") == 0) continue;
        if (strncmp(f->json, "legs[].motors[]", 15) == 0 && W->motor_pos[r][c] < 0) continue;
        bbm_path(f, r, c, (const int(*)[BB_NJOINT])W->motor_pos, NULL, path, sizeof path, &left);
        bbm_template(f, tpl, sizeof tpl, &scale);
        /* The names of the joints in postures, as the skeleton wrote them. */
        if (strstr(f->json, "<joint>"))
          bbm_path(f, r, c, NULL, (const char(*)[BB_NJOINT][BB_MODEL_NAMELEN])W->info.joint, path,
                   sizeof path, &left);
        leg = strncmp(f->json, "legs[]", 6) == 0 ? (f->rows > 1 ? r : c) : -1;
        if (leg >= 0 && W->mirror[leg] >= 0 && strcmp(f->name, "phase") != 0) continue;
        if (f->kind == 'i') {
          const int x = *(const int *)base;
          const char *name = bbm_option_name(f, x);
          if (name != NULL)
            v = cJSON_CreateString(name);
          else if (f->lo == 0.0 && f->hi == 1.0 && bb_sim_option_name(f->name, 0) == NULL)
            v = cJSON_CreateBool(x != 0);
          else
            v = cJSON_CreateNumber((double)x);
        } else {
          double x = ((const double *)base)[r * f->cols + c];
          if (!bbu_finite(x))
            return bbu_error(BB_ERR_NONFINITE, errbuf, errlen, "%s: %g cannot be written (a "
                             "model file holds finite numbers)", f->name, x);
          if (scale > 0) {
            double y = x;
            if (motor_side(x, W->gear[r][c], scale, &y)) x = y;
          }
          v = number(W, x);
        }
        set_path(W, path, left, v);
      }
  }
  return BB_OK;
}

static void structures(writer *W) {
  int l, s;
  for (l = 0; l < BB_NLEG; l++) {
    cJSON *list;
    if (W->mirror[l] >= 0) continue;
    list = cJSON_GetObjectItemCaseSensitive(W->legs[l], "structures");
    for (s = 0; s < BB_NSTRUCT && list != NULL; s++) {
      const bb_leg *leg = &W->m->legs[l];
      const int kind = bb_structure_kind(s);
      cJSON *o, *joints;
      int j1, j2;
      if (!declared(W, l, s)) continue;
      o = cJSON_CreateObject();
      if (o == NULL || !cJSON_AddItemToArray(list, o)) {
        cJSON_Delete(o);
        W->oom = 1;
        return;
      }
      add(W, o, "name", cJSON_CreateString(W->info.structure[l][s][0] ? W->info.structure[l][s]
                                                                        : bb_structure_name(s)));
      add(W, o, "kind", cJSON_CreateString(bbm_kind_names[kind]));
      bb_structure_joints(s, &j1, &j2);
      joints = add(W, o, "joints", cJSON_CreateArray());
      if (joints) {
        cJSON_AddItemToArray(joints, cJSON_CreateString(W->info.joint[l][j1]));
        if (j2 >= 0) cJSON_AddItemToArray(joints, cJSON_CreateString(W->info.joint[l][j2]));
      }
      add(W, o, "enabled", cJSON_CreateBool((leg->enabled & BB_MASK(s)) != 0));
      if (kind == BB_KIND_BSEA) {
        add(W, o, "k", number(W, leg->glil.k));
        add(W, o, "d", number(W, leg->glil.d));
      } else if (kind == BB_KIND_BIART) {
        const bb_biart *b = bbu_leg_biart_const(leg, s);
        add(W, o, "k", number(W, b->k));
        add(W, o, "fixed", pair(W, b->fixed[0], b->fixed[1]));
        add(W, o, "attach", pair(W, b->attach[0], b->attach[1]));
        add(W, o, "q0", pair(W, b->q0[0], b->q0[1]));
      } else {
        const bb_mono *u = bbu_leg_mono_const(leg, s);
        add(W, o, "k", number(W, u->k));
        if (kind == BB_KIND_USEA) add(W, o, "r_m", number(W, u->r_m));
        add(W, o, "fixed", pair(W, u->fixed[0], u->fixed[1]));
        add(W, o, "attach", pair(W, u->attach[0], u->attach[1]));
        add(W, o, "q0", number(W, u->q0));
      }
    }
  }
}

int bb_model_save(const bb_sim_model *m, const bb_model_info *info, char **text, size_t *len,
                  char *errbuf, size_t errlen) {
  writer *W;
  char *out;
  int l, rc;
  if (errbuf && errlen) errbuf[0] = '\0';
  if (m == NULL || text == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  *text = NULL;
  if (len) *len = 0;
  if ((W = (writer *)calloc(1, sizeof *W)) == NULL)
    return bbu_error(BB_ERR_NOMEM, errbuf, errlen, "model: out of memory");
  W->m = m;
  if (info) {
    W->info = *info;
    W->info.name[BB_MODEL_TEXTLEN - 1] = W->info.description[BB_MODEL_TEXTLEN - 1] = '\0';
  } else {
    bbm_info_default(&W->info);
  }
  for (l = 0; l < BB_NLEG; l++) {
    int j;
    for (j = 0; j < BB_NJOINT; j++) W->motor_pos[l][j] = -1;
  }
  choose_gears(W);
  choose_reach(W);
  for (l = 0; l < BB_NLEG; l++) {
    const int k = info ? info->mirror[l] : -1;
    W->mirror[l] = (k >= 0 && k < BB_NLEG && k != l && info->mirror[k] < 0 && legs_equal(W, l, k))
                       ? k
                       : -1;
  }
  W->doc = cJSON_CreateObject();
  if (W->doc == NULL) W->oom = 1;
  rc = BB_OK;
  if (!W->oom) skeleton(W);
  if (!W->oom) rc = fields(W, errbuf, errlen);
  if (rc == BB_OK && !W->oom) structures(W);
  out = rc == BB_OK && !W->oom ? cJSON_Print(W->doc) : NULL;
  cJSON_Delete(W->doc);
  if (rc == BB_OK && out == NULL) rc = bbu_error(BB_ERR_NOMEM, errbuf, errlen, "model: out of memory");
  free(W);
  if (rc != BB_OK) {
    free(out);
    return rc;
  }
  *text = out;
  if (len) *len = strlen(out);
  return BB_OK;
}

void bb_model_free(char *text) { free(text); }

int bb_model_save_file(const char *path, const bb_sim_model *m, const bb_model_info *info,
                       char *errbuf, size_t errlen) {
  char *text;
  size_t n;
  FILE *fp;
  int rc;
  if (path == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  if ((rc = bb_model_save(m, info, &text, &n, errbuf, errlen))) return rc;
  if ((fp = fopen(path, "wb")) == NULL) {
    free(text);
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "%s: cannot open the file for writing", path);
  }
  rc = fwrite(text, 1, n, fp) == n && fputc('\n', fp) != EOF ? BB_OK : BB_ERR_INVALID;
  if (fclose(fp) != 0) rc = BB_ERR_INVALID;
  free(text);
  if (rc) return bbu_error(rc, errbuf, errlen, "%s: write error", path);
  return BB_OK;
}
