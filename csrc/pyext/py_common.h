/*
 * Shared declarations of the CPython extension biobiped._core (not part of libbiobiped).
 */
#ifndef BIOBIPED_PY_COMMON_H
#define BIOBIPED_PY_COMMON_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#ifndef BB_PY_MAIN_MODULE /* only coremodule.c owns the numpy API table */
#define NO_IMPORT_ARRAY
#endif
#define PY_ARRAY_UNIQUE_SYMBOL biobiped_ARRAY_API
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include "biobiped/biobiped.h"

/* The size of the extension's message buffers (a C error message and its context). */
#define BBPY_ERRLEN 512

/* ---- the result object (py_eval.c) -------------------------------------------------------- */

extern PyTypeObject BBEvaluation_Type;
/* A new, empty Evaluation of the given broadcast shape (a tuple; reference stolen). */
PyObject *bbpy_evaluation_new(PyObject *shape);
/* Set an attribute; steals the reference to value. Returns 0 or -1. */
int bbpy_evaluation_set(PyObject *ev, const char *name, PyObject *value);
int bbpy_evaluation_set_key(PyObject *ev, PyObject *key, PyObject *value);

/* ---- vectorised evaluation engine (py_engine.c) -------------------------------------------- */

#define BBPY_MAXIN 4
#define BBPY_MAXSLOT 16
#define BBPY_COPY(c) (-2 - (c)) /* a component copied from component c after the loop */

/* One named output of an evaluate() call: ncomp components (1, 2 or 4 = 2x2), each written
 * by one kernel slot or copied from another component. A slot that an earlier output of the
 * same call already writes is copied from it (an output under a second name). */
typedef struct bbpy_outspec {
  const char *name;
  int ncomp;
  int slot[4];
  int is_default; /* part of the default outputs */
  int motor;      /* only structures with a motor have it */
} bbpy_outspec;

typedef void (*bbpy_eval_n_fn)(const void *params, size_t n, const double *const *in,
                               const ptrdiff_t *in_stride, double *const *slot);
typedef void (*bbpy_eval_grid_fn)(const void *params, size_t na, const double *a, ptrdiff_t as,
                                  size_t nb, const double *b, ptrdiff_t bs, ptrdiff_t rs,
                                  ptrdiff_t cs, double *const *slot);

typedef struct bbpy_engine {
  const char *type_name; /* for messages, e.g. "USEA" */
  int nin;
  const char *const *in_names;
  int nslot;
  const bbpy_outspec *outs;
  int nout; /* at most BBPY_MAXOUT */
  bbpy_eval_n_fn eval_n;
  bbpy_eval_grid_fn eval_grid; /* NULL: no grid path */
  PyObject **keys;             /* nout interned output names, filled by bbpy_engine_init */
  unsigned allowed, defaults;  /* bit masks over outs, filled by bbpy_engine_init */
} bbpy_engine;

#define BBPY_MAXOUT 16

/* Intern the output names of an engine and derive its masks (once, at module import): every
 * output is allowed, except the motor outputs when no_motor is set. */
int bbpy_engine_init(bbpy_engine *eng, int no_motor);

/* Evaluate params over the broadcast of the input objects (nin of them, NULL = 0.0).
 * outputs: None or an iterable of names; out: None or a dict name -> array (arrays that
 * overlap each other are refused; one that overlaps an input is written correctly). threads:
 * how many threads may run the kernels (0: as many as pay off, from 65536 elements per
 * thread). */
PyObject *bbpy_engine_run(const bbpy_engine *eng, const void *params, PyObject *const *inputs,
                          PyObject *outputs, PyObject *out, int threads);

/* The engine of a structure kind ("usea", "passive", "biarticular", "bsea"), or NULL
 * (py_struct.c). */
const bbpy_engine *bbpy_struct_engine(const char *kind);

/* 1 if the memory of arrays a and b overlaps (numpy's exact test, after a bounds check), 0 if
 * not, -1 with an exception set. */
int bbpy_arrays_overlap(PyArrayObject *a, PyArrayObject *b);

/* Convert obj to a C-contiguous float64 array, with a TypeError naming the argument. */
PyArrayObject *bbpy_as_double_array(PyObject *obj, const char *name);

/* Raise ValueError unless every element is finite. Returns 0 or -1. */
int bbpy_check_finite(PyArrayObject *a, const char *name);

/* Raise the Python exception that matches a C result code, with message "prefix: msg". */
void bbpy_raise(int code, const char *prefix, const char *msg);

/* Parse a real number: anything PyFloat_AsDouble takes (a float, an int, an object with
 * __float__ or __index__), else TypeError "name: expected a real number, got T". 0 or -1. */
int bbpy_parse_real(PyObject *obj, const char *name, double *out);

/* Parse a pair of finite numbers (fixed, attach, offset, q0). Returns 0 or -1. */
int bbpy_parse_pair(PyObject *obj, const char *name, double out[2]);

/* A new float64 array of the given shape holding a copy of data (C order), or NULL. */
PyObject *bbpy_array_copy(int nd, const npy_intp *dims, const double *data);

/* d[key] = v, stealing the reference to v (NULL v: its error is already set). 0 or -1. */
static inline int bbpy_set_item(PyObject *d, const char *key, PyObject *v) {
  int rc;
  if (v == NULL) return -1;
  rc = PyDict_SetItemString(d, key, v);
  Py_DECREF(v);
  return rc;
}

/* Append v to the list l, stealing the reference to v (NULL v: its error is already set).
 * 0 or -1. */
static inline int bbpy_append(PyObject *l, PyObject *v) {
  int rc;
  if (v == NULL) return -1;
  rc = PyList_Append(l, v);
  Py_DECREF(v);
  return rc;
}

/* ---- structure types (py_struct.c) --------------------------------------------------------- */

/* ready is 0 until the object's parameters have passed set-up once (an object made by
 * __new__ alone, a subclass that skips __init__, a pickle that bypasses it): such an object
 * refuses to evaluate and cannot join a Leg. */
typedef struct {
  PyObject_HEAD bb_mono m;
  int passive;
  int ready;
} BBMonoObject;

typedef struct {
  PyObject_HEAD bb_biart b;
  int ready;
} BBBiartObject;

typedef struct {
  PyObject_HEAD bb_bsea s;
  int ready;
} BBBseaObject;

/* 0 if the structure object passed set-up (or is no structure), else -1 with ValueError
 * "name: this USEA was never set up ..." (name: the argument, for example "Leg.vas"). */
int bbpy_struct_ready(PyObject *obj, const char *name);

extern PyTypeObject BBMono_Type, BBBiart_Type, BBBsea_Type;

/* Intern the output names of the structure engines (module import). Returns 0 or -1. */
int bbpy_structs_init(void);

/* Module-level functions of py_struct.c and py_leg.c. */
PyObject *bbpy_leg_eval(PyObject *self, PyObject *args, PyObject *kwds);
PyObject *bbpy_leg_setpoint(PyObject *self, PyObject *args);
PyObject *bbpy_preset_default(PyObject *self, PyObject *noargs);
PyObject *bbpy_preset_leg(PyObject *self, PyObject *args, PyObject *kwds);
PyObject *bbpy_preset_structure(PyObject *self, PyObject *args, PyObject *kwds);
PyObject *bbpy_structure_table(PyObject *self, PyObject *noargs);
PyObject *bbpy_output_table(PyObject *self, PyObject *kind);

/* Build a bb_leg from a tuple of BB_NSTRUCT structure objects (or None), in bbtStructure order.
 * Returns 0 or -1 with an exception set. */
int bbpy_leg_from_tuple(PyObject *structs, bb_leg *leg);
/* A leg as preset_leg's dict: {"enabled": [names], name: parameters dict, ...}. */
PyObject *bbpy_leg_to_dict(const bb_leg *leg);

/* Per-area registration, called by the module's init: each adds its functions and types to
 * the module (py_sim.c, py_design.c). Return 0 or -1 with an exception set. */
int bbpy_sim_init(PyObject *module);
int bbpy_design_init(PyObject *module);

/* The simulator's converters (py_sim.c): build and set up a model from a fields dict and a
 * pair of structure tuples (0, or -1 with an exception naming the field); a metrics dict. */
int bbpy_model_from_python(PyObject *fields, PyObject *legs, bb_sim_model *m);
PyObject *bbpy_metrics_dict(const bb_sim_metrics *me);
/* Every field of a model as a dict name -> int, float or numpy array. */
PyObject *bbpy_model_fields_dict(const bb_sim_model *m);
/* The model file's functions (py_model.c). */
int bbpy_model_init(PyObject *module);
int bbpy_hop_init(PyObject *module);

/* Build a preset from a dict of overrides (None: the defaults). Returns 0 or -1. */
int bbpy_preset_from_dict(PyObject *dict, bb_preset *p);

#endif /* BIOBIPED_PY_COMMON_H */
