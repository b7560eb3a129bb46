/*
 * Internal helpers of the model file layer (csrc/model/): shared by the loader
 * (bb_model_load.c) and the writer (bb_model_save.c); not installed.
 */
#ifndef BIOBIPED_MODEL_INTERNAL_H
#define BIOBIPED_MODEL_INTERNAL_H

#include "biobiped/biobiped.h"
#include "biobiped/model.h"

/* A field's file path template (BB_SIM_FIELDS' json column) without its scale suffix, into
 * buf; *scale receives the power of the gear ratio the file's value is multiplied by (0, 1 or
 * 2). */
void bbm_template(const bb_sim_field *f, char *buf, size_t len, int *scale);

/* The concrete path of element (r, c) of field f (indices as bb_sim_field's rows x cols):
 * each "[]" of the template takes the next index, "motors[]" the file position motor_pos[l][j]
 * of the motor of joint j (NULL: j), "<joint>" the joint's name (names NULL: hip, knee,
 * ankle). *leftover receives the index left for the number array found at the path, or -1. */
void bbm_path(const bb_sim_field *f, int r, int c, const int (*motor_pos)[BB_NJOINT],
              const char (*names)[BB_NJOINT][BB_MODEL_NAMELEN], char *buf, size_t len,
              int *leftover);

/* The file name of value v of option field f ("vertical" for trunk_mode's "guide"), NULL for
 * none; and the value of a file name (-1: none). */
const char *bbm_option_name(const bb_sim_field *f, int v);
int bbm_option_value(const bb_sim_field *f, const char *name);

/* The value of element of a motor's field f (a path under "legs[].motors[]") at a joint without
 * a motor, which nothing reads: 1 for a field that must be > 0, else 0 (within f's range). */
double bbm_neutral(const bb_sim_field *f);

/* The structure kinds as the file names them ("bsea", "usea", "passive", "biarticular"). */
extern const char *const bbm_kind_names[4];

/* BioBiped1's names (legs left and right, segments thigh, shank, foot, joints hip, knee,
 * ankle, structures as BB_STRUCTURES, motors hip_motor, ...), gear ratio 1, no mirror, reach
 * 0 (the writer computes them). */
void bbm_info_default(bb_model_info *info);

#endif /* BIOBIPED_MODEL_INTERNAL_H */
