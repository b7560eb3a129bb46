/*
 * The model file's loader (bb_model_load): JSON text -> a set-up bb_sim_model.
 *
 * One pass in this order, each error naming the JSON path: parse (cJSON, with the buffer's
 * length), apply the variant, the names and references (legs and mirrors, segments and
 * joints, structures and the BB_STRUCTURES row each takes, motors), the topology this
 * version's simulator supports, every field of BB_SIM_FIELDS at its json path, the
 * structures' parameters, the reach of every point, unknown keys (every key the loader did not
 * read), and bb_sim_setup, whose messages are translated from field names to JSON paths.
 * Keys are marked as read in cJSON's type word (bit BBM_USED, above cJSON's own flags).
 */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cjson/cJSON.h"
#include "core/bb_internal.h"
#include "model/bb_model_internal.h"

#define BBM_USED (1 << 12)
#define PATHLEN 160

static const char *const topo =
    "this version's simulator supports only BioBiped1's topology (docs/model-format.md, "
    "\"What this version simulates\")";

typedef struct loader {
  char *err;
  size_t errlen;
  cJSON *doc;
  cJSON *legs[BB_NLEG];       /* the legs, a mirror expanded into a copy of its source */
  cJSON *copies[BB_NLEG];     /* those copies (owned) */
  cJSON *structs[BB_NLEG][BB_NSTRUCT]; /* the structure object of each row, or NULL */
  int spos[BB_NLEG][BB_NSTRUCT];       /* its position in the leg's structures */
  int motor_pos[BB_NLEG][BB_NJOINT];   /* the position of the motor of joint j, -1: none */
  int motor_mode[BB_NLEG][BB_NJOINT];  /* its bbtMotor: by its drives, BB_MOTOR_NONE without */
  bb_model_info info;
} loader;

static int fail(loader *L, int code, const char *fmt, ...) BB_PRINTF(3, 4);
static int fail(loader *L, int code, const char *fmt, ...) {
  va_list ap;
  if (L->err != NULL && L->errlen > 0) {
    va_start(ap, fmt);
    vsnprintf(L->err, L->errlen, fmt, ap);
    va_end(ap);
  }
  return code;
}

static void use(cJSON *item) {
  if (item) item->type |= BBM_USED;
}

static int jtype(const cJSON *item) { return item->type & 0xFF; }

static const char *type_name(const cJSON *item) {
  switch (jtype(item)) {
    case cJSON_False:
    case cJSON_True: return "a boolean";
    case cJSON_NULL: return "null";
    case cJSON_Number: return "a number";
    case cJSON_String: return "a string";
    case cJSON_Array: return "an array";
    case cJSON_Object: return "an object";
    default: return "an invalid value";
  }
}

/* Member key of object obj, marked as read; NULL when absent. A key given twice is refused
 * (cJSON keeps both). */
static int member(loader *L, cJSON *obj, const char *key, const char *path, int required,
                  cJSON **out) {
  cJSON *it, *found = NULL;
  *out = NULL;
  for (it = obj->child; it != NULL; it = it->next) {
    if (it->string == NULL || strcmp(it->string, key) != 0) continue;
    if (found != NULL)
      return fail(L, BB_ERR_INVALID, "%s%s%s: given twice", path, path[0] ? "." : "", key);
    found = it;
  }
  if (found == NULL && required)
    return fail(L, BB_ERR_INVALID, "%s%s%s: missing (required)", path, path[0] ? "." : "", key);
  use(found);
  *out = found;
  return BB_OK;
}

static int want(loader *L, const cJSON *item, int type, const char *path, const char *what) {
  if (jtype(item) == type) return BB_OK;
  return fail(L, BB_ERR_INVALID, "%s: expected %s, got %s", path, what, type_name(item));
}

static int get_number(loader *L, const cJSON *item, const char *path, double *x) {
  int rc;
  if ((rc = want(L, item, cJSON_Number, path, "a number"))) return rc;
  if (!bbu_finite(item->valuedouble))
    return fail(L, BB_ERR_RANGE, "%s: expected a finite number (it overflows a double)", path);
  *x = item->valuedouble;
  return BB_OK;
}

/* An array of n numbers. */
static int get_numbers(loader *L, cJSON *item, int n, const char *path, double *x) {
  cJSON *e;
  int k = 0, rc;
  if (jtype(item) != cJSON_Array)
    return fail(L, BB_ERR_INVALID, "%s: expected %d numbers, got %s", path, n, type_name(item));
  if (cJSON_GetArraySize(item) != n)
    return fail(L, BB_ERR_INVALID, "%s: expected %d numbers, got %d", path, n,
                cJSON_GetArraySize(item));
  for (e = item->child; e != NULL; e = e->next, k++) {
    char p[PATHLEN];
    use(e);
    snprintf(p, sizeof p, "%s[%d]", path, k);
    if ((rc = get_number(L, e, p, &x[k]))) return rc;
  }
  return BB_OK;
}

/* Copy a string into a buffer of len bytes, cut to fit. */
static void copy_text(char *dst, size_t len, const char *src) {
  size_t n = strlen(src);
  if (n >= len) n = len - 1;
  memcpy(dst, src, n);
  dst[n] = '\0';
}

/* Append "sep key" to the path in buf (len bytes), cut to fit. */
static void append(char *buf, size_t len, const char *sep, const char *key) {
  size_t used = strlen(buf);
  copy_text(buf + used, len - used, sep);
  used = strlen(buf);
  copy_text(buf + used, len - used, key);
}

static int valid_name(const char *s) {
  size_t n = strlen(s), i;
  if (n == 0 || n >= BB_MODEL_NAMELEN) return 0;
  for (i = 0; i < n; i++) {
    const char ch = s[i];
    if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
          ch == '_' || ch == '-'))
      return 0;
  }
  return 1;
}

/* The "name" of an element: a valid name, copied to out. */
static int get_name(loader *L, cJSON *obj, const char *path, char out[BB_MODEL_NAMELEN]) {
  cJSON *n;
  char p[PATHLEN];
  int rc;
  if ((rc = member(L, obj, "name", path, 1, &n))) return rc;
  snprintf(p, sizeof p, "%s.name", path);
  if ((rc = want(L, n, cJSON_String, p, "a string"))) return rc;
  if (!valid_name(n->valuestring))
    return fail(L, BB_ERR_INVALID,
                "%s: '%.40s' is not a name (1 to %d letters, digits, '_' or '-')", p,
                n->valuestring, BB_MODEL_NAMELEN - 1);
  copy_text(out, BB_MODEL_NAMELEN, n->valuestring);
  return BB_OK;
}

static int get_string(loader *L, cJSON *obj, const char *key, const char *path, int required,
                      char *out, size_t len) {
  cJSON *s;
  char p[PATHLEN];
  int rc;
  if ((rc = member(L, obj, key, path, required, &s)) || s == NULL) return rc;
  snprintf(p, sizeof p, "%s%s%s", path, path[0] ? "." : "", key);
  if ((rc = want(L, s, cJSON_String, p, "a string"))) return rc;
  if (strlen(s->valuestring) >= len)
    return fail(L, BB_ERR_RANGE, "%s: longer than %d bytes", p, (int)len - 1);
  snprintf(out, len, "%s", s->valuestring);
  return BB_OK;
}

/* A length [m] in (0, BB_MAX_LENGTH]. */
static int get_length(loader *L, cJSON *obj, const char *key, const char *path, int required,
                      double *x) {
  cJSON *v;
  char p[PATHLEN];
  int rc;
  if ((rc = member(L, obj, key, path, required, &v)) || v == NULL) return rc;
  snprintf(p, sizeof p, "%s.%s", path, key);
  if ((rc = get_number(L, v, p, x))) return rc;
  if (!(*x > 0.0 && *x <= BB_MAX_LENGTH))
    return fail(L, BB_ERR_RANGE, "%s: must be > 0 and <= %g m (got %g)", p, BB_MAX_LENGTH, *x);
  return BB_OK;
}

/* ---- the document: parse, variants --------------------------------------------------------- */

static int parse(loader *L, const char *text, size_t len, cJSON **out) {
  const char *end = NULL;
  cJSON *doc;
  size_t i, line = 1, col = 1, pos;
  if (len == 0) return fail(L, BB_ERR_INVALID, "model: empty document");
  doc = cJSON_ParseWithLengthOpts(text, len, &end, 0);
  if (doc != NULL) {
    /* Only white space (or a NUL) may follow the document. */
    for (pos = (size_t)(end - text); pos < len; pos++)
      if (!(text[pos] == ' ' || text[pos] == '\t' || text[pos] == '\n' || text[pos] == '\r'))
        break;
    if (pos == len || text[pos] == '\0') {
      *out = doc;
      return BB_OK;
    }
    cJSON_Delete(doc);
    end = text + pos;
  }
  pos = end != NULL && end >= text && (size_t)(end - text) <= len ? (size_t)(end - text) : 0;
  for (i = 0; i < pos; i++) {
    if (text[i] == '\n') {
      line++;
      col = 1;
    } else {
      col++;
    }
  }
  return fail(L, BB_ERR_INVALID, "model: not valid JSON at line %lu, column %lu (byte %lu)",
              (unsigned long)line, (unsigned long)col, (unsigned long)pos);
}

/* 1 when every element of array a is an object with a string "name". */
static int named_array(const cJSON *a) {
  const cJSON *e;
  if (jtype(a) != cJSON_Array || a->child == NULL) return 0;
  for (e = a->child; e != NULL; e = e->next) {
    const cJSON *n = jtype(e) == cJSON_Object ? cJSON_GetObjectItemCaseSensitive(e, "name") : NULL;
    if (n == NULL || jtype(n) != cJSON_String) return 0;
  }
  return 1;
}

static cJSON *find_named(cJSON *a, const char *name) {
  cJSON *e;
  for (e = a->child; e != NULL; e = e->next) {
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(e, "name");
    if (strcmp(n->valuestring, name) == 0) return e;
  }
  return NULL;
}

/* Overlay patch on target (docs/model-format.md, "Variants"): objects merge key by key, null
 * deletes a key, arrays of named objects merge element by element by name (a new name is
 * appended), anything else replaces. */
static int merge(cJSON *target, const cJSON *patch) {
  const cJSON *p;
  for (p = patch->child; p != NULL; p = p->next) {
    cJSON *t = cJSON_GetObjectItemCaseSensitive(target, p->string);
    if (jtype(p) == cJSON_NULL) {
      cJSON_DeleteItemFromObjectCaseSensitive(target, p->string);
    } else if (t != NULL && jtype(p) == cJSON_Object && jtype(t) == cJSON_Object) {
      if (merge(t, p)) return BB_ERR_NOMEM;
    } else if (t != NULL && named_array(p) && named_array(t)) {
      const cJSON *e;
      for (e = p->child; e != NULL; e = e->next) {
        cJSON *match = find_named(t, cJSON_GetObjectItemCaseSensitive(e, "name")->valuestring);
        if (match != NULL) {
          if (merge(match, e)) return BB_ERR_NOMEM;
        } else {
          cJSON *d = cJSON_Duplicate(e, 1);
          if (d == NULL || !cJSON_AddItemToArray(t, d)) {
            cJSON_Delete(d);
            return BB_ERR_NOMEM;
          }
        }
      }
    } else {
      cJSON *d = cJSON_Duplicate(p, 1);
      if (d == NULL) return BB_ERR_NOMEM;
      if (t != NULL) {
        if (!cJSON_ReplaceItemInObjectCaseSensitive(target, p->string, d)) {
          cJSON_Delete(d);
          return BB_ERR_NOMEM;
        }
      } else if (!cJSON_AddItemToObject(target, p->string, d)) {
        cJSON_Delete(d);
        return BB_ERR_NOMEM;
      }
    }
  }
  return BB_OK;
}

static int apply_variant(loader *L, const char *variant) {
  cJSON *vs = NULL, *v, *e;
  char names[200] = "";
  size_t used = 0;
  int rc;
  if (jtype(L->doc) != cJSON_Object)
    return fail(L, BB_ERR_INVALID, "model: expected an object, got %s", type_name(L->doc));
  if ((rc = member(L, L->doc, "variants", "", 0, &vs))) return rc;
  if (vs != NULL && (rc = want(L, vs, cJSON_Object, "variants", "an object"))) return rc;
  if (variant == NULL || variant[0] == '\0') return BB_OK;
  v = NULL;
  for (e = vs ? vs->child : NULL; e != NULL; e = e->next) {
    if (strcmp(e->string, variant) == 0) v = e;
    if (used + 1 < sizeof names)
      used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", used ? ", " : "",
                               e->string);
  }
  if (v == NULL)
    return fail(L, BB_ERR_INVALID, "variants: no variant '%.40s' (the file has: %s)", variant,
                used ? names : "none");
  if ((rc = want(L, v, cJSON_Object, "variants", "an object for each variant"))) return rc;
  /* The variant applies to the base without its variants. */
  v = cJSON_DetachItemViaPointer(vs, v);
  cJSON_DeleteItemFromObjectCaseSensitive(L->doc, "variants");
  rc = merge(L->doc, v);
  cJSON_Delete(v);
  if (rc) return fail(L, BB_ERR_NOMEM, "variants: out of memory");
  return BB_OK;
}

/* ---- names, references and topology --------------------------------------------------------- */

static int legs_and_mirrors(loader *L) {
  cJSON *legs, *e;
  char names[8][BB_MODEL_NAMELEN];
  int n, i, k, rc, mirror[8];
  if ((rc = member(L, L->doc, "legs", "", 1, &legs))) return rc;
  if ((rc = want(L, legs, cJSON_Array, "legs", "an array of legs"))) return rc;
  n = cJSON_GetArraySize(legs);
  if (n == 0) return fail(L, BB_ERR_INVALID, "legs: a model needs at least one leg");
  if (n > 8) return fail(L, BB_ERR_RANGE, "legs: %d legs; at most 8 (and %s: two legs)", n, topo);
  for (i = 0, e = legs->child; e != NULL; e = e->next, i++) {
    char path[PATHLEN];
    cJSON *mv;
    use(e);
    snprintf(path, sizeof path, "legs[%d]", i);
    if ((rc = want(L, e, cJSON_Object, path, "an object"))) return rc;
    if ((rc = get_name(L, e, path, names[i]))) return rc;
    for (k = 0; k < i; k++)
      if (strcmp(names[k], names[i]) == 0)
        return fail(L, BB_ERR_INVALID, "%s.name: '%s' names legs[%d] already", path, names[i], k);
    mirror[i] = -1;
    if ((rc = member(L, e, "mirror", path, 0, &mv))) return rc;
    if (mv != NULL) {
      snprintf(path, sizeof path, "legs[%d].mirror", i);
      if ((rc = want(L, mv, cJSON_String, path, "the name of a leg"))) return rc;
      mirror[i] = -2; /* resolved below, when every name is known */
    }
  }
  for (i = 0, e = legs->child; e != NULL; e = e->next, i++) {
    const cJSON *mv = cJSON_GetObjectItemCaseSensitive(e, "mirror");
    if (mirror[i] != -2) continue;
    for (k = 0; k < n; k++)
      if (strcmp(names[k], mv->valuestring) == 0) mirror[i] = k;
    if (mirror[i] < 0)
      return fail(L, BB_ERR_INVALID, "legs[%d].mirror: no leg named '%.40s'", i, mv->valuestring);
    if (mirror[i] == i)
      return fail(L, BB_ERR_INVALID, "legs[%d].mirror: a leg cannot mirror itself", i);
  }
  for (i = 0; i < n; i++)
    if (mirror[i] >= 0 && mirror[mirror[i]] >= 0)
      return fail(L, BB_ERR_INVALID, "legs[%d].mirror: '%s' is a mirror itself; name the leg it "
                  "mirrors", i, names[mirror[i]]);
  if (n != BB_NLEG)
    return fail(L, BB_ERR_RANGE, "legs: %d leg%s; %s: two legs", n, n == 1 ? "" : "s", topo);
  for (i = 0, e = legs->child; i < BB_NLEG; e = e->next, i++) {
    copy_text(L->info.leg[i], BB_MODEL_NAMELEN, names[i]);
    L->info.mirror[i] = mirror[i];
    L->legs[i] = e;
  }
  /* A mirror is a copy of its source with its own name and, if it gives one, phase. */
  for (i = 0; i < BB_NLEG; i++) {
    cJSON *src, *copy, *it, *phase = NULL;
    if (mirror[i] < 0) continue;
    src = L->legs[mirror[i]];
    for (it = L->legs[i]->child; it != NULL; it = it->next)
      if (strcmp(it->string, "name") != 0 && strcmp(it->string, "mirror") != 0 &&
          strcmp(it->string, "phase") != 0)
        return fail(L, BB_ERR_INVALID, "legs[%d].%s: a mirror leg takes only name, mirror and "
                    "phase (everything else is its source's)", i, it->string);
    if ((rc = member(L, L->legs[i], "phase", "", 0, &phase))) return rc;
    copy = cJSON_Duplicate(src, 1);
    if (copy == NULL) return fail(L, BB_ERR_NOMEM, "legs: out of memory");
    L->copies[i] = copy;
    cJSON_DeleteItemFromObjectCaseSensitive(copy, "name");
    cJSON_AddItemToObject(copy, "name", cJSON_CreateString(names[i]));
    if (phase != NULL) {
      cJSON *d = cJSON_Duplicate(phase, 0);
      if (d == NULL) return fail(L, BB_ERR_NOMEM, "legs: out of memory");
      cJSON_DeleteItemFromObjectCaseSensitive(copy, "phase");
      cJSON_AddItemToObject(copy, "phase", d);
    }
    L->legs[i] = copy;
  }
  return BB_OK;
}

/* The index of joint `name` of leg l, or -1. */
static int joint_index(const loader *L, int l, const char *name) {
  int j;
  for (j = 0; j < BB_NJOINT; j++)
    if (strcmp(L->info.joint[l][j], name) == 0) return j;
  return -1;
}

static int segments(loader *L, int l) {
  cJSON *segs, *e;
  char path[PATHLEN];
  int n, s, k, rc;
  snprintf(path, sizeof path, "legs[%d]", l);
  if ((rc = member(L, L->legs[l], "segments", path, 1, &segs))) return rc;
  snprintf(path, sizeof path, "legs[%d].segments", l);
  if ((rc = want(L, segs, cJSON_Array, path, "an array of segments"))) return rc;
  n = cJSON_GetArraySize(segs);
  if (n != BB_NSEG)
    return fail(L, BB_ERR_RANGE, "%s: %d segments; %s: three (thigh, shank, foot)", path, n, topo);
  for (s = 0, e = segs->child; e != NULL; e = e->next, s++) {
    cJSON *joint, *contacts, *len;
    use(e);
    snprintf(path, sizeof path, "legs[%d].segments[%d]", l, s);
    if ((rc = want(L, e, cJSON_Object, path, "an object"))) return rc;
    if ((rc = get_name(L, e, path, L->info.segment[l][s]))) return rc;
    for (k = 0; k < s; k++)
      if (strcmp(L->info.segment[l][k], L->info.segment[l][s]) == 0)
        return fail(L, BB_ERR_INVALID, "%s.name: '%s' names segments[%d] already", path,
                    L->info.segment[l][s], k);
    if ((rc = member(L, e, "joint", path, 1, &joint))) return rc;
    snprintf(path, sizeof path, "legs[%d].segments[%d].joint", l, s);
    if ((rc = want(L, joint, cJSON_Object, path, "an object (the segment's proximal joint)")) ||
        (rc = get_name(L, joint, path, L->info.joint[l][s])))
      return rc;
    for (k = 0; k < s; k++)
      if (strcmp(L->info.joint[l][k], L->info.joint[l][s]) == 0)
        return fail(L, BB_ERR_INVALID, "%s.name: '%s' names segments[%d].joint already", path,
                    L->info.joint[l][s], k);
    snprintf(path, sizeof path, "legs[%d].segments[%d]", l, s);
    if (s == BB_NSEG - 1) {
      /* The last segment has no distal joint: its reach is its size. */
      if ((rc = member(L, e, "length", path, 0, &len))) return rc;
      if (len != NULL)
        return fail(L, BB_ERR_INVALID, "%s.length: the last segment of a leg has no distal "
                    "joint, so no length; its reach gives its size", path);
      if ((rc = get_length(L, e, "reach", path, 1, &L->info.reach[l][s]))) return rc;
    } else {
      cJSON *lv = cJSON_GetObjectItemCaseSensitive(e, "length");
      L->info.reach[l][s] = lv && jtype(lv) == cJSON_Number ? lv->valuedouble : 0.0;
      if ((rc = get_length(L, e, "reach", path, 0, &L->info.reach[l][s]))) return rc;
    }
    if ((rc = member(L, e, "contacts", path, 0, &contacts))) return rc;
    if (contacts != NULL) {
      cJSON *c;
      snprintf(path, sizeof path, "legs[%d].segments[%d].contacts", l, s);
      if ((rc = want(L, contacts, cJSON_Object, path, "an object of named points"))) return rc;
      if (s != BB_NSEG - 1)
        return fail(L, BB_ERR_RANGE, "%s: contact points on segment '%s'; %s: heel and toe on "
                    "the last segment only", path, L->info.segment[l][s], topo);
      for (c = contacts->child; c != NULL; c = c->next)
        if (strcmp(c->string, "heel") != 0 && strcmp(c->string, "toe") != 0)
          return fail(L, BB_ERR_RANGE, "%s.%.40s: %s: two contact points named heel and toe",
                      path, c->string, topo);
    }
  }
  return BB_OK;
}

/* Each structure's kind and span, and the BB_STRUCTURES row it takes: first the row of its
 * name among the rows of its kind and span, then the first free one. */
static int structures(loader *L, int l) {
  cJSON *list, *e;
  char path[PATHLEN];
  int n, i, k, rc, kinds[32], j1s[32], j2s[32];
  cJSON *objs[32];
  char names[32][BB_MODEL_NAMELEN];
  snprintf(path, sizeof path, "legs[%d]", l);
  if ((rc = member(L, L->legs[l], "structures", path, 1, &list))) return rc;
  snprintf(path, sizeof path, "legs[%d].structures", l);
  if ((rc = want(L, list, cJSON_Array, path, "an array of structures"))) return rc;
  n = cJSON_GetArraySize(list);
  if (n > BB_NSTRUCT)
    return fail(L, BB_ERR_RANGE, "%s: %d structures; %s: at most %d, one per row of "
                "BB_STRUCTURES", path, n, topo, BB_NSTRUCT);
  for (i = 0, e = list->child; e != NULL; e = e->next, i++) {
    cJSON *kind, *joints, *jn;
    int nj, q;
    use(e);
    objs[i] = e;
    snprintf(path, sizeof path, "legs[%d].structures[%d]", l, i);
    if ((rc = want(L, e, cJSON_Object, path, "an object"))) return rc;
    if ((rc = get_name(L, e, path, names[i]))) return rc;
    for (k = 0; k < i; k++)
      if (strcmp(names[k], names[i]) == 0)
        return fail(L, BB_ERR_INVALID, "%s.name: '%s' names structures[%d] already", path,
                    names[i], k);
    if ((rc = member(L, e, "kind", path, 1, &kind))) return rc;
    kinds[i] = -1;
    if (jtype(kind) == cJSON_String)
      for (k = 0; k < 4; k++)
        if (strcmp(kind->valuestring, bbm_kind_names[k]) == 0) kinds[i] = k;
    if (kinds[i] < 0)
      return fail(L, BB_ERR_INVALID, "%s.kind: must be \"bsea\", \"usea\", \"passive\" or "
                  "\"biarticular\"", path);
    if ((rc = member(L, e, "joints", path, 1, &joints))) return rc;
    snprintf(path, sizeof path, "legs[%d].structures[%d].joints", l, i);
    nj = kinds[i] == BB_KIND_BIART ? 2 : 1;
    if (jtype(joints) != cJSON_Array || cJSON_GetArraySize(joints) != nj)
      return fail(L, BB_ERR_INVALID, "%s: a %s structure spans %s, given as an array of %d "
                  "joint name%s", path, bbm_kind_names[kinds[i]],
                  nj == 2 ? "two adjacent joints" : "one joint", nj, nj == 2 ? "s" : "");
    for (q = 0, jn = joints->child; jn != NULL; jn = jn->next, q++) {
      int j;
      use(jn);
      if (jtype(jn) != cJSON_String)
        return fail(L, BB_ERR_INVALID, "%s[%d]: expected a joint name, got %s", path, q,
                    type_name(jn));
      if ((j = joint_index(L, l, jn->valuestring)) < 0)
        return fail(L, BB_ERR_INVALID, "%s[%d]: leg '%s' has no joint '%.40s'", path, q,
                    L->info.leg[l], jn->valuestring);
      if (q == 0) j1s[i] = j; else j2s[i] = j;
    }
    if (nj == 1) j2s[i] = -1;
    if (nj == 2 && j2s[i] != j1s[i] + 1)
      return fail(L, BB_ERR_INVALID, "%s: a biarticular tendon spans two adjacent joints, "
                  "proximal first; '%s' and '%s' are not", path, L->info.joint[l][j1s[i]],
                  L->info.joint[l][j2s[i]]);
  }
  memset(L->structs[l], 0, sizeof L->structs[l]);
  for (k = 0; k < 2; k++) /* pass 0: by name; pass 1: the first free row */
    for (i = 0; i < n; i++) {
      int s, placed = 0;
      for (s = 0; s < BB_NSTRUCT; s++)
        if (L->structs[l][s] == objs[i]) placed = 1;
      for (s = 0; s < BB_NSTRUCT && !placed; s++) {
        int a, b;
        bb_structure_joints(s, &a, &b);
        if (bb_structure_kind(s) != kinds[i] || a != j1s[i] || b != j2s[i] ||
            L->structs[l][s] != NULL || (k == 0 && strcmp(bb_structure_name(s), names[i]) != 0))
          continue;
        L->structs[l][s] = objs[i];
        L->spos[l][s] = i;
        copy_text(L->info.structure[l][s], BB_MODEL_NAMELEN, names[i]);
        placed = 1;
      }
      if (k == 1 && !placed)
        return fail(L, BB_ERR_RANGE, "legs[%d].structures[%d]: a %s at %s%s%s maps to no free "
                    "row of BB_STRUCTURES; %s (glil: bsea at the hip; vas, sol: usea at the knee "
                    "and the ankle; pl, ta: passive at the knee and the ankle; gas: biarticular "
                    "knee-ankle; rf, bf: biarticular hip-knee)", l, i, bbm_kind_names[kinds[i]],
                    L->info.joint[l][j1s[i]], j2s[i] >= 0 ? "-" : "",
                    j2s[i] >= 0 ? L->info.joint[l][j2s[i]] : "", topo);
    }
  return BB_OK;
}

static int motors(loader *L, int l) {
  cJSON *list, *e;
  char path[PATHLEN];
  int n, i, k, rc, j;
  snprintf(path, sizeof path, "legs[%d]", l);
  if ((rc = member(L, L->legs[l], "motors", path, 1, &list))) return rc;
  snprintf(path, sizeof path, "legs[%d].motors", l);
  if ((rc = want(L, list, cJSON_Array, path, "an array of motors"))) return rc;
  n = cJSON_GetArraySize(list);
  for (j = 0; j < BB_NJOINT; j++) {
    L->motor_pos[l][j] = -1;
    L->motor_mode[l][j] = BB_MOTOR_NONE;
  }
  for (i = 0, e = list->child; e != NULL; e = e->next, i++) {
    cJSON *drives, *target, *gear;
    char name[BB_MODEL_NAMELEN];
    int s, row = -1;
    use(e);
    snprintf(path, sizeof path, "legs[%d].motors[%d]", l, i);
    if ((rc = want(L, e, cJSON_Object, path, "an object"))) return rc;
    if ((rc = get_name(L, e, path, name))) return rc;
    for (k = 0; k < BB_NJOINT; k++)
      if (L->motor_pos[l][k] >= 0 && strcmp(L->info.motor[l][k], name) == 0)
        return fail(L, BB_ERR_INVALID, "%s.name: '%s' names motors[%d] already", path, name,
                    L->motor_pos[l][k]);
    if ((rc = member(L, e, "drives", path, 1, &drives))) return rc;
    snprintf(path, sizeof path, "legs[%d].motors[%d].drives", l, i);
    if ((rc = want(L, drives, cJSON_Object, path, "an object"))) return rc;
    if (cJSON_GetArraySize(drives) != 1 ||
        (cJSON_GetObjectItemCaseSensitive(drives, "structure") == NULL &&
         cJSON_GetObjectItemCaseSensitive(drives, "joint") == NULL))
      return fail(L, BB_ERR_INVALID, "%s: must be {\"structure\": NAME} (a u-SEA or b-SEA) or "
                  "{\"joint\": NAME} (geared directly to the joint)", path);
    target = drives->child;
    use(target);
    if (jtype(target) != cJSON_String)
      return fail(L, BB_ERR_INVALID, "%s.%s: expected a name, got %s", path, target->string,
                  type_name(target));
    if (strcmp(target->string, "joint") == 0) {
      if ((j = joint_index(L, l, target->valuestring)) < 0)
        return fail(L, BB_ERR_INVALID, "%s.joint: leg '%s' has no joint '%.40s'", path,
                    L->info.leg[l], target->valuestring);
      row = -1;
    } else {
      cJSON *list2 = cJSON_GetObjectItemCaseSensitive(L->legs[l], "structures");
      cJSON *so = NULL;
      int pos = 0;
      for (so = list2 ? list2->child : NULL; so != NULL; so = so->next, pos++) {
        const cJSON *nm = cJSON_GetObjectItemCaseSensitive(so, "name");
        if (nm && jtype(nm) == cJSON_String && strcmp(nm->valuestring, target->valuestring) == 0)
          break;
      }
      if (so == NULL)
        return fail(L, BB_ERR_INVALID, "%s.structure: leg '%s' has no structure '%.40s'", path,
                    L->info.leg[l], target->valuestring);
      for (s = 0; s < BB_NSTRUCT; s++)
        if (L->structs[l][s] == so) row = s;
      if (bb_structure_kind(row) == BB_KIND_PASSIVE || bb_structure_kind(row) == BB_KIND_BIART)
        return fail(L, BB_ERR_INVALID, "%s.structure: '%s' (legs[%d].structures[%d]) is a "
                    "passive tendon; a motor drives a u-SEA or a b-SEA, or a joint directly",
                    path, target->valuestring, l, pos);
      bb_structure_joints(row, &j, &k);
    }
    if (L->motor_pos[l][j] >= 0)
      return fail(L, BB_ERR_INVALID, "legs[%d].motors[%d]: a second motor on joint '%s' "
                  "(legs[%d].motors[%d] drives it already)", l, i, L->info.joint[l][j], l,
                  L->motor_pos[l][j]);
    L->motor_mode[l][j] = row < 0 ? BB_MOTOR_DIRECT : BB_MOTOR_SEA;
    L->motor_pos[l][j] = i;
    copy_text(L->info.motor[l][j], BB_MODEL_NAMELEN, name);
    snprintf(path, sizeof path, "legs[%d].motors[%d]", l, i);
    if ((rc = member(L, e, "gear_ratio", path, 1, &gear))) return rc;
    snprintf(path, sizeof path, "legs[%d].motors[%d].gear_ratio", l, i);
    if ((rc = get_number(L, gear, path, &L->info.gear_ratio[l][j]))) return rc;
    if (!(L->info.gear_ratio[l][j] > 0.0 && L->info.gear_ratio[l][j] <= 1e6))
      return fail(L, BB_ERR_RANGE, "%s: must be > 0 and <= 1e+06 (got %g)", path,
                  L->info.gear_ratio[l][j]);
  }
  (void)n;
  /* A joint without a motor (BB_MOTOR_NONE): no name, gear ratio 1 (bbm_info_default). */
  for (j = 0; j < BB_NJOINT; j++)
    if (L->motor_pos[l][j] < 0) L->info.motor[l][j][0] = '\0';
  return BB_OK;
}

static int root(loader *L) {
  cJSON *r, *attach;
  char path[PATHLEN];
  int l, rc;
  if ((rc = member(L, L->doc, "root", "", 1, &r))) return rc;
  if ((rc = want(L, r, cJSON_Object, "root", "an object"))) return rc;
  if ((rc = get_length(L, r, "reach", "root", 1, &L->info.root_reach))) return rc;
  for (l = 0; l < BB_NLEG; l++) {
    double a[2];
    snprintf(path, sizeof path, "legs[%d]", l);
    if ((rc = member(L, L->legs[l], "attach", path, 1, &attach))) return rc;
    snprintf(path, sizeof path, "legs[%d].attach", l);
    if ((rc = get_numbers(L, attach, 2, path, a))) return rc;
    if (hypot(a[0], a[1]) > L->info.root_reach)
      return fail(L, BB_ERR_GEOMETRY, "%s: (%g, %g) lies beyond the root's reach %g m", path,
                  a[0], a[1], L->info.root_reach);
    if (a[0] != 0.0 || a[1] != 0.0)
      return fail(L, BB_ERR_RANGE, "%s: (%g, %g); %s: every leg on the hip axis, [0, 0]", path,
                  a[0], a[1], topo);
  }
  return BB_OK;
}

/* ---- the fields ------------------------------------------------------------------------ */

/* The item at a concrete path ("legs[0].segments[1].mass"), every item on the way marked as
 * read; legs[l] is the resolved leg. */
static int walk(loader *L, const char *path, cJSON **out) {
  char key[64], sofar[PATHLEN] = "";
  const char *p = path;
  cJSON *cur = L->doc;
  int rc;
  while (*p) {
    size_t n = strcspn(p, ".[");
    cJSON *next;
    if (n >= sizeof key) n = sizeof key - 1;
    memcpy(key, p, n);
    key[n] = '\0';
    p += n;
    if (jtype(cur) != cJSON_Object)
      return fail(L, BB_ERR_INVALID, "%s: expected an object, got %s", sofar, type_name(cur));
    if ((rc = member(L, cur, key, sofar, 1, &next))) return rc;
    append(sofar, sizeof sofar, sofar[0] ? "." : "", key);
    cur = next;
    while (*p == '[') {
      int idx = atoi(p + 1);
      p = strchr(p, ']') + 1;
      if (strcmp(sofar, "legs") == 0) {
        cur = L->legs[idx];
      } else {
        if (jtype(cur) != cJSON_Array)
          return fail(L, BB_ERR_INVALID, "%s: expected an array, got %s", sofar, type_name(cur));
        /* A number array at the end of a path is a point or a pair: 2 numbers. */
        if (*p == '\0' && cJSON_GetArraySize(cur) != 2)
          return fail(L, BB_ERR_INVALID, "%s: expected 2 numbers, got %d", sofar,
                      cJSON_GetArraySize(cur));
        cur = cJSON_GetArrayItem(cur, idx);
        if (cur == NULL) return fail(L, BB_ERR_INVALID, "%s[%d]: missing", sofar, idx);
      }
      use(cur);
      {
        char ix[16];
        snprintf(ix, sizeof ix, "[%d]", idx);
        append(sofar, sizeof sofar, "", ix);
      }
    }
    if (*p == '.') p++;
  }
  *out = cur;
  return BB_OK;
}

static int fill_int(loader *L, bb_sim_model *m, const bb_sim_field *f, const char *path,
                    cJSON *v) {
  int *dst = (int *)((char *)m + f->offset), rc, x;
  char list[200] = "";
  if (bb_sim_option_name(f->name, 0) != NULL || bb_sim_option_name(f->name, 1) != NULL) {
    int k;
    size_t used = 0;
    for (k = 0; k < bb_sim_noption(); k++) {
      const bb_sim_option *o = bb_sim_option_at(k);
      if (strcmp(o->field, f->name) == 0 && used + 1 < sizeof list)
        used += (size_t)snprintf(list + used, sizeof list - used, "%s\"%s\"", used ? ", " : "",
                                 bbm_option_name(f, o->value));
    }
    if (jtype(v) != cJSON_String)
      return fail(L, BB_ERR_INVALID, "%s: expected one of %s, got %s", path, list, type_name(v));
    if ((x = bbm_option_value(f, v->valuestring)) < 0) {
      return fail(L, BB_ERR_INVALID, "%s: must be one of %s (got \"%.40s\")", path, list,
                  v->valuestring);
    }
    *dst = x;
    return BB_OK;
  }
  if (f->lo == 0.0 && f->hi == 1.0) {
    if (jtype(v) != cJSON_True && jtype(v) != cJSON_False)
      return fail(L, BB_ERR_INVALID, "%s: expected true or false, got %s", path, type_name(v));
    *dst = jtype(v) == cJSON_True;
    return BB_OK;
  }
  if ((rc = want(L, v, cJSON_Number, path, "an integer"))) return rc;
  if (!(v->valuedouble >= f->lo && v->valuedouble <= f->hi) ||
      v->valuedouble != floor(v->valuedouble))
    return fail(L, BB_ERR_RANGE, "%s: must be an integer from %.0f to %.0f (got %g)", path, f->lo,
                f->hi, v->valuedouble);
  *dst = (int)v->valuedouble;
  return BB_OK;
}

static int fill_fields(loader *L, bb_sim_model *m) {
  int k, r, c, rc;
  for (k = 0; k < bb_sim_nfield(); k++) {
    const bb_sim_field *f = bb_sim_field_at(k);
    for (r = 0; r < f->rows; r++)
      for (c = 0; c < f->cols; c++) {
        char path[PATHLEN], tpl[128];
        cJSON *v = NULL;
        int left, scale;
        double x = 0.0;
        /* The motor's mode is what its drives say (motors()); a joint without a motor has
         * none of the motor's constants: neutral values that pass set-up and that nothing
         * reads (docs/model-format.md, "Motors"). */
        if (strcmp(f->name, "motor_mode") == 0) {
          ((double *)((char *)m + f->offset))[r * f->cols + c] = L->motor_mode[r][c];
          continue;
        }
        if (strncmp(f->json, "legs[].motors[]", 15) == 0 && L->motor_pos[r][c] < 0) {
          ((double *)((char *)m + f->offset))[r * f->cols + c] = bbm_neutral(f);
          continue;
        }
        bbm_path(f, r, c, (const int(*)[BB_NJOINT])L->motor_pos,
                 (const char(*)[BB_NJOINT][BB_MODEL_NAMELEN])L->info.joint, path, sizeof path,
                 &left);
        if ((rc = walk(L, path, &v))) return rc;
        if (f->kind == 'i') {
          if ((rc = fill_int(L, m, f, path, v))) return rc;
          continue;
        }
        if (left >= 0) {
          double two[2]; /* every number array of the format is a point or a pair */
          if ((rc = get_numbers(L, v, 2, path, two))) return rc;
          x = two[left];
        } else if ((rc = get_number(L, v, path, &x))) {
          return rc;
        }
        bbm_template(f, tpl, sizeof tpl, &scale);
        if (scale > 0) {
          const double g = L->info.gear_ratio[r][c];
          x = scale == 2 ? x * g * g : x * g;
        }
        ((double *)((char *)m + f->offset))[r * f->cols + c] = x;
      }
  }
  return BB_OK;
}

/* ---- structures' parameters and reach ----------------------------------------------------- */

static int param(loader *L, cJSON *obj, const char *key, const char *path, int n, double *x) {
  cJSON *v;
  char p[PATHLEN];
  int rc;
  if ((rc = member(L, obj, key, path, 1, &v))) return rc;
  copy_text(p, sizeof p, path);
  append(p, sizeof p, ".", key);
  return n == 1 ? get_number(L, v, p, x) : get_numbers(L, v, n, p, x);
}

static int structure_params(loader *L, bb_sim_model *m, int l) {
  int s, rc;
  m->legs[l].enabled = 0;
  for (s = 0; s < BB_NSTRUCT; s++) {
    cJSON *o = L->structs[l][s], *en;
    char path[PATHLEN], msg[256] = "";
    const int kind = bb_structure_kind(s);
    if (o == NULL) continue;
    snprintf(path, sizeof path, "legs[%d].structures[%d]", l, L->spos[l][s]);
    if ((rc = member(L, o, "enabled", path, 0, &en))) return rc;
    if (en != NULL && jtype(en) != cJSON_True && jtype(en) != cJSON_False)
      return fail(L, BB_ERR_INVALID, "%s.enabled: expected true or false, got %s", path,
                  type_name(en));
    if (en == NULL || jtype(en) == cJSON_True) m->legs[l].enabled |= BB_MASK(s);
    if (kind == BB_KIND_BSEA) {
      bb_bsea *b = bb_leg_bsea(&m->legs[l], s);
      if ((rc = param(L, o, "k", path, 1, &b->k)) || (rc = param(L, o, "d", path, 1, &b->d)))
        return rc;
      rc = bb_bsea_setup(b, msg, sizeof msg);
    } else if (kind == BB_KIND_BIART) {
      bb_biart *b = bb_leg_biart(&m->legs[l], s);
      int j1, j2;
      if ((rc = param(L, o, "k", path, 1, &b->k)) ||
          (rc = param(L, o, "fixed", path, 2, b->fixed)) ||
          (rc = param(L, o, "attach", path, 2, b->attach)) ||
          (rc = param(L, o, "q0", path, 2, b->q0)))
        return rc;
      /* The offset is the middle segment: its distal joint, straight down its frame. */
      bb_structure_joints(s, &j1, &j2);
      b->offset[0] = 0.0;
      b->offset[1] = j1 == BB_HIP ? -m->thigh_length[l] : -m->shank_length[l];
      rc = bb_biart_setup(b, msg, sizeof msg);
    } else {
      bb_mono *u = bb_leg_mono(&m->legs[l], s);
      u->r_m = 0.0;
      if ((rc = param(L, o, "k", path, 1, &u->k)) ||
          (kind == BB_KIND_USEA && (rc = param(L, o, "r_m", path, 1, &u->r_m))) ||
          (rc = param(L, o, "fixed", path, 2, u->fixed)) ||
          (rc = param(L, o, "attach", path, 2, u->attach)) ||
          (rc = param(L, o, "q0", path, 1, &u->q0)))
        return rc;
      if (kind == BB_KIND_USEA && !(u->r_m > 0.0))
        return fail(L, BB_ERR_RANGE, "%s.r_m: a u-SEA's pulley radius must be > 0 (got %g)", path,
                    u->r_m);
      rc = bb_mono_setup(u, msg, sizeof msg);
    }
    if (rc) return fail(L, rc, "%s.%s", path, msg);
  }
  return BB_OK;
}

/* Distance of point (x, y) of a body's own frame from its axis, the piece from its proximal
 * joint (0, 0) to its distal joint (0, -len). */
static double axis_distance(double x, double y, double len) {
  const double t = y > 0.0 ? 0.0 : (y < -len ? -len : y);
  return hypot(x, y - t);
}

/* Point p of a body, given in a frame whose origin is (0, -shift) of the body's own frame
 * (the body's distal joint for a fixed point of a tendon on it, else 0), within reach of the
 * body's axis of length len. */
static int reach_check(loader *L, const char *path, const char *body, const double p[2],
                       double shift, double len, double reach) {
  const double d = axis_distance(p[0], p[1] - shift, len);
  if (d <= reach) return BB_OK;
  return fail(L, BB_ERR_GEOMETRY, "%s: (%g, %g) lies beyond the reach of %s (%g m from its axis, "
              "more than its reach %g m)", path, p[0], p[1], body, d, reach);
}

/* Every point of leg l within its body's reach: centres of mass, contacts, and each
 * structure's fixed point (on the body proximal to its first joint, in that joint's frame) and
 * attachment (on the body distal to its last joint, in that joint's frame). */
static int reaches(loader *L, const bb_sim_model *m, int l) {
  const double len[BB_NSEG] = {m->thigh_length[l], m->shank_length[l], 0.0};
  char path[PATHLEN], body[64];
  int s, rc;
  if ((rc = reach_check(L, "root.com", "the root", m->trunk_com, 0.0, 0.0, L->info.root_reach)))
    return rc;
  for (s = 0; s < BB_NSEG; s++) {
    snprintf(path, sizeof path, "legs[%d].segments[%d].com", l, s);
    snprintf(body, sizeof body, "segment '%s'", L->info.segment[l][s]);
    {
      const double com[2] = {m->seg_com_x[l][s], m->seg_com_y[l][s]};
      if ((rc = reach_check(L, path, body, com, 0.0, len[s], L->info.reach[l][s]))) return rc;
    }
  }
  snprintf(body, sizeof body, "segment '%s'", L->info.segment[l][BB_FOOT]);
  snprintf(path, sizeof path, "legs[%d].segments[2].contacts.heel", l);
  if ((rc = reach_check(L, path, body, m->heel[l], 0.0, 0.0, L->info.reach[l][2])))
    return rc;
  snprintf(path, sizeof path, "legs[%d].segments[2].contacts.toe", l);
  if ((rc = reach_check(L, path, body, m->toe[l], 0.0, 0.0, L->info.reach[l][2])))
    return rc;
  for (s = 0; s < BB_NSTRUCT; s++) {
    const bb_mono *u = bbu_leg_mono_const(&m->legs[l], s);
    const bb_biart *b = bbu_leg_biart_const(&m->legs[l], s);
    const double *fixed = u ? u->fixed : (b ? b->fixed : NULL);
    const double *attach = u ? u->attach : (b ? b->attach : NULL);
    int j1, j2, pb, db;
    if (L->structs[l][s] == NULL || fixed == NULL) continue;
    bb_structure_joints(s, &j1, &j2);
    if (j2 < 0) j2 = j1;
    pb = j1 - 1; /* the body proximal to joint j1: segment j1 - 1, or the root */
    db = j2;     /* the body distal to joint j2 */
    snprintf(path, sizeof path, "legs[%d].structures[%d].fixed", l, L->spos[l][s]);
    if (pb < 0) {
      rc = reach_check(L, path, "the root", fixed, 0.0, 0.0, L->info.root_reach);
    } else {
      snprintf(body, sizeof body, "segment '%s'", L->info.segment[l][pb]);
      rc = reach_check(L, path, body, fixed, len[pb], len[pb], L->info.reach[l][pb]);
    }
    if (rc) return rc;
    snprintf(path, sizeof path, "legs[%d].structures[%d].attach", l, L->spos[l][s]);
    snprintf(body, sizeof body, "segment '%s'", L->info.segment[l][db]);
    if ((rc = reach_check(L, path, body, attach, 0.0, len[db], L->info.reach[l][db])))
      return rc;
  }
  return BB_OK;
}

/* ---- unknown keys and set-up ---------------------------------------------------------------- */

static int unknown_keys(loader *L, const cJSON *item, const char *path) {
  const cJSON *c;
  int k = 0, rc;
  if (jtype(item) != cJSON_Object && jtype(item) != cJSON_Array) return BB_OK;
  for (c = item->child; c != NULL; c = c->next, k++) {
    char p[PATHLEN];
    if (jtype(item) == cJSON_Object)
      snprintf(p, sizeof p, "%s%s%.60s", path, path[0] ? "." : "", c->string);
    else
      snprintf(p, sizeof p, "%s[%d]", path, k);
    if (!(c->type & BBM_USED))
      return fail(L, BB_ERR_INVALID, "%s: unknown key (docs/model-format.md lists the keys)", p);
    if (jtype(item) == cJSON_Object && path[0] == '\0' && strcmp(c->string, "variants") == 0)
      continue; /* a variant is checked when it is loaded */
    if ((rc = unknown_keys(L, c, p))) return rc;
  }
  return BB_OK;
}

/* bb_sim_setup's message names a field element ("seg_mass[0][1]: ..."): put its JSON path in
 * front of it. */
static void translate(loader *L, const char *msg) {
  char name[64], path[PATHLEN];
  int idx[2] = {0, 0}, n = 0, k;
  size_t len = strcspn(msg, "[:");
  const bb_sim_field *f;
  const char *p = msg + len;
  if (len >= sizeof name) len = sizeof name - 1;
  memcpy(name, msg, len);
  name[len] = '\0';
  f = bb_sim_field_find(name);
  while (*p == '[' && n < 2) {
    idx[n++] = atoi(p + 1);
    p = strchr(p, ']');
    if (p == NULL) break;
    p++;
  }
  if (f == NULL || p == NULL || (f->rows > 1 ? 2 : (f->cols > 1 ? 1 : 0)) != n) {
    fail(L, BB_ERR_INVALID, "model: %s", msg);
    return;
  }
  if (n == 1) {
    idx[1] = idx[0];
    idx[0] = 0;
  }
  for (k = 0; k < 2; k++)
    if (idx[k] < 0 || idx[k] >= (k == 0 ? f->rows : f->cols)) idx[k] = 0;
  bbm_path(f, idx[0], idx[1], (const int(*)[BB_NJOINT])L->motor_pos,
           (const char(*)[BB_NJOINT][BB_MODEL_NAMELEN])L->info.joint, path, sizeof path, &k);
  if (k >= 0)
    snprintf(path + strlen(path), sizeof path - strlen(path), "[%d]", k);
  fail(L, BB_ERR_INVALID, "%s%s (%.*s)%s", path,
       strstr(f->json, " x ") ? strstr(f->json, " x ") : "", (int)(p - msg), msg, p);
}

static int load(loader *L, const char *variant, bb_sim_model *m) {
  char msg[512];
  cJSON *fmt;
  int l, rc;
  if ((rc = apply_variant(L, variant))) return rc;
  if ((rc = member(L, L->doc, "format", "", 1, &fmt))) return rc;
  if (jtype(fmt) != cJSON_String || strcmp(fmt->valuestring, BB_MODEL_FORMAT) != 0)
    return fail(L, BB_ERR_INVALID, "format: must be \"%s\" (this version's model files)",
                BB_MODEL_FORMAT);
  if ((rc = get_string(L, L->doc, "name", "", 1, L->info.name, sizeof L->info.name)) ||
      (rc = get_string(L, L->doc, "description", "", 0, L->info.description,
                       sizeof L->info.description)) ||
      (rc = get_string(L, L->doc, "$schema", "", 0, msg, sizeof msg)))
    return rc;
  if ((rc = legs_and_mirrors(L))) return rc;
  for (l = 0; l < BB_NLEG; l++)
    if ((rc = segments(L, l)) || (rc = structures(L, l)) || (rc = motors(L, l))) return rc;
  if ((rc = root(L))) return rc;
  memset(m, 0, sizeof *m);
  if ((rc = fill_fields(L, m))) return rc;
  for (l = 0; l < BB_NLEG; l++)
    if ((rc = structure_params(L, m, l)) || (rc = reaches(L, m, l))) return rc;
  if ((rc = unknown_keys(L, L->doc, ""))) return rc;
  if ((rc = bb_sim_setup(m, msg, sizeof msg))) {
    translate(L, msg);
    return rc;
  }
  return BB_OK;
}

int bb_model_load(const char *text, size_t len, const char *variant, bb_sim_model *m,
                  bb_model_info *info, char *errbuf, size_t errlen) {
  loader *L;
  bb_sim_model *tmp;
  int rc, l;
  if (errbuf && errlen) errbuf[0] = '\0';
  if (text == NULL || m == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  L = (loader *)calloc(1, sizeof *L);
  tmp = (bb_sim_model *)calloc(1, sizeof *tmp);
  if (L == NULL || tmp == NULL) {
    free(L);
    free(tmp);
    return bbu_error(BB_ERR_NOMEM, errbuf, errlen, "model: out of memory");
  }
  L->err = errbuf;
  L->errlen = errlen;
  bbm_info_default(&L->info);
  memset(L->info.structure, 0, sizeof L->info.structure);
  rc = parse(L, text, len, &L->doc);
  if (rc == BB_OK) {
    rc = load(L, variant, tmp);
    if (rc != BB_OK && errbuf && errlen && variant && variant[0]) {
      char prefix[BB_MODEL_NAMELEN + 32];
      snprintf(prefix, sizeof prefix, "(variant %.40s) ", variant);
      bbu_error_prefix(errbuf, errlen, prefix);
    }
  }
  if (rc == BB_OK) {
    *m = *tmp;
    if (info) *info = L->info;
  }
  for (l = 0; l < BB_NLEG; l++) cJSON_Delete(L->copies[l]);
  cJSON_Delete(L->doc);
  free(L);
  free(tmp);
  return rc;
}

int bb_model_load_file(const char *path, const char *variant, bb_sim_model *m,
                       bb_model_info *info, char *errbuf, size_t errlen) {
  FILE *fp;
  char *buf;
  size_t n = 0, cap = 1u << 16;
  int rc;
  if (path == NULL || m == NULL) return bbu_error(BB_ERR_NULL, errbuf, errlen, "NULL argument");
  if ((fp = fopen(path, "rb")) == NULL)
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "%s: cannot open the file", path);
  buf = (char *)malloc(cap);
  while (buf != NULL) {
    size_t got = fread(buf + n, 1, cap - n, fp);
    n += got;
    if (n < cap) break;
    if (cap >= BB_MODEL_MAXFILE) {
      free(buf);
      fclose(fp);
      return bbu_error(BB_ERR_RANGE, errbuf, errlen, "%s: larger than %u bytes", path,
                       (unsigned)BB_MODEL_MAXFILE);
    }
    {
      char *bigger = (char *)realloc(buf, cap * 2);
      if (bigger == NULL) free(buf);
      buf = bigger;
      cap *= 2;
    }
  }
  if (buf == NULL) {
    fclose(fp);
    return bbu_error(BB_ERR_NOMEM, errbuf, errlen, "%s: out of memory", path);
  }
  if (ferror(fp)) {
    free(buf);
    fclose(fp);
    return bbu_error(BB_ERR_INVALID, errbuf, errlen, "%s: read error", path);
  }
  fclose(fp);
  rc = bb_model_load(buf, n, variant, m, info, errbuf, errlen);
  free(buf);
  if (rc != BB_OK) {
    char prefix[PATHLEN];
    snprintf(prefix, sizeof prefix, "%.100s: ", path);
    bbu_error_prefix(errbuf, errlen, prefix);
  }
  return rc;
}
