/*
 * biobiped/model.h - the model file: a robot described in JSON, loaded into a bb_sim_model
 * and written from one (docs/model-format.md; the JSON Schema is models/schema.json).
 *
 * Part of the public API; include <biobiped/biobiped.h> rather than this file.
 *
 * The format describes any planar tree of a root and chains of segments (legs) with hinge
 * joints, structures of the four kinds and motors, every element named and referred to by
 * name. This version's simulator (sim.h) is BioBiped1's topology: a fixed or vertical root,
 * two legs on the hip axis of three segments each, heel and toe contacts on the last one,
 * the structures of BB_STRUCTURES (each user-named structure takes the row of its kind and
 * span) and at most one motor per joint: driving that joint's b-SEA or u-SEA (motor_mode sea),
 * or geared directly to the joint (direct); a joint without one is motor_mode none (its
 * b-SEA or u-SEA, if any, then anchored; docs/simulator.md). A file that describes
 * anything else is refused with a message naming its JSON path and saying so.
 *
 * Loading validates everything once, before anything runs: the JSON syntax (line and column),
 * unknown keys, types, names and references, spans, motors, the reach of every point and every
 * field's range (the ranges of BB_SIM_FIELDS), and finally bb_sim_setup. Each error returns a
 * result code with a message that starts with the JSON path and states the rule, for example
 * "legs[0].structures[3].attach: expected 2 numbers, got 3". Nothing is kept between calls.
 */
#ifndef BIOBIPED_MODEL_H
#define BIOBIPED_MODEL_H

#include <stddef.h>

#include "sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The value of the "format" key of every model file of this version. */
#define BB_MODEL_FORMAT "biobiped-model/1"
/* Names of legs, segments, joints, structures and motors: 1 to BB_MODEL_NAMELEN - 1
 * characters, each a letter, digit, '_' or '-'. */
#define BB_MODEL_NAMELEN 32
/* The model's name and description: at most BB_MODEL_TEXTLEN - 1 bytes. */
#define BB_MODEL_TEXTLEN 256
/* The largest model file bb_model_load_file reads [bytes]. */
#define BB_MODEL_MAXFILE (16u << 20)

/* What a model file says that bb_sim_model does not hold: the names, the gear ratios (the
 * model holds the motor constants reflected to the joint), the reach of each body and which
 * leg mirrors which. bb_model_load fills it; bb_model_save uses it to write the names and the
 * motors' own constants back (NULL: BioBiped1's structure names, gear ratio 1). A plain struct
 * with no pointers: copy it, keep it beside its model. */
typedef struct bb_model_info {
  char name[BB_MODEL_TEXTLEN];                   /* the model's name */
  char description[BB_MODEL_TEXTLEN];            /* "" when the file gives none */
  double root_reach;                             /* [m] */
  char leg[BB_NLEG][BB_MODEL_NAMELEN];           /* leg l's name */
  int mirror[BB_NLEG];                           /* the leg l was declared the mirror of, -1 */
  char segment[BB_NLEG][BB_NSEG][BB_MODEL_NAMELEN];
  char joint[BB_NLEG][BB_NJOINT][BB_MODEL_NAMELEN];
  double reach[BB_NLEG][BB_NSEG];                /* [m] */
  char structure[BB_NLEG][BB_NSTRUCT][BB_MODEL_NAMELEN]; /* "" where the file declares none */
  char motor[BB_NLEG][BB_NJOINT][BB_MODEL_NAMELEN];      /* the motor of joint j ("" when
                                                            the joint has none) */
  double gear_ratio[BB_NLEG][BB_NJOINT];         /* of the motor of joint j, > 0 */
} bb_model_info;

/* Load the model in text[0..len) (UTF-8 JSON; it need not end with a NUL) into *m, set up
 * (bb_sim_setup has succeeded: m->ready is 1), and its names into *info (NULL: not wanted).
 * variant NULL or "" loads the base model; else the named entry of the file's "variants",
 * applied to the base as an overlay (docs/model-format.md, "Variants"). On failure *m and
 * *info are left unchanged and the code is BB_ERR_NULL, BB_ERR_NOMEM, BB_ERR_INVALID (syntax,
 * unknown keys, wrong types, missing keys, bad names or references, non-adjacent spans, a
 * motor on a passive tendon, two motors on a joint), BB_ERR_RANGE (a value out of its range,
 * or a model this version's simulator cannot represent), BB_ERR_GEOMETRY (a point beyond its
 * body's reach, a tendon too short) or another code of bb_sim_setup, with the message in
 * errbuf (errlen bytes, NUL-terminated). The library allocates while loading (cJSON) and frees
 * everything before it returns. */
int bb_model_load(const char *text, size_t len, const char *variant, bb_sim_model *m,
                  bb_model_info *info, char *errbuf, size_t errlen);

/* The same from the file at path (at most BB_MODEL_MAXFILE bytes). */
int bb_model_load_file(const char *path, const char *variant, bb_sim_model *m,
                       bb_model_info *info, char *errbuf, size_t errlen);

/* Write model m (set up or not; every value must be finite) as a model file: *text receives
 * a NUL-terminated JSON document of *len bytes (len may be NULL), allocated with malloc and
 * owned by the caller, who frees it with bb_model_free. Every double is written with the
 * fewest significant digits (at most 17) that read back to the same bits, so that
 * bb_model_load(bb_model_save(m)) gives m's fields and legs bit for bit. info gives the
 * names, gear ratios and reaches (NULL: BioBiped1's names, gear ratio 1, and each body's
 * reach the farthest of its points). A motor constant that no value times the motor's gear
 * ratio reproduces exactly is written with gear ratio 1 for that motor (the file then holds
 * the joint-side values). Right legs are written as mirrors when info says so and the legs
 * are equal. Codes: BB_ERR_NULL, BB_ERR_NONFINITE (naming the field), BB_ERR_NOMEM. */
int bb_model_save(const bb_sim_model *m, const bb_model_info *info, char **text, size_t *len,
                  char *errbuf, size_t errlen);

/* bb_model_save into the file at path (replaced). */
int bb_model_save_file(const char *path, const bb_sim_model *m, const bb_model_info *info,
                       char *errbuf, size_t errlen);

/* Release a document of bb_model_save (NULL is allowed). */
void bb_model_free(char *text);

#ifdef __cplusplus
}
#endif
#endif /* BIOBIPED_MODEL_H */
