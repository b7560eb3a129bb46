/*
 * Simulator bindings of biobiped._core (docs/simulator.md; the Python API is biobiped.sim).
 *
 *   sim_fields()                      the model's field table: (name, kind, rows, cols, unit, doc)
 *   sim_channels()                    output channels: (name, unit)
 *   sim_channel_groups()              channel groups: (name, alias, unit, doc, rows, cols, first)
 *   sim_options()                     named values of the option fields: (field, name, value, doc)
 *   sim_defaults(experiment, preset)  (fields dict, legs) of an experiment
 *   sim_run(fields, legs, duration, rate, x0, progress) -> dict with rc, message, data,
 *       metrics, setpoints: the run happens without the GIL; progress(t, t_end) is called
 *       about ten times a second of wall time, and Ctrl-C stops the run cleanly.
 *   sim_run_many(items, duration, rate, threads, progress) -> list: sim_run's dict (or the
 *       configuration's exception) per (fields, legs) item, the runs on `threads` threads
 *       without the GIL (bb_sim_run_many); progress(done, n).
 *   Simulator(fields, legs, rate, groups)   a model and one bb_sim_data block (the type behind
 *       biobiped.Simulator): reset, advance(t) without the GIL, set_control, set_trajectory,
 *       set_stop, observe, result, builtin_reference, time, state, max_duration. One thread
 *       at a time per object (a second call during a step is refused).
 */
#include <limits.h>
#include <stdarg.h>
#include <string.h>
#include <time.h>

#include "py_common.h"

static PyObject *field_value(const bb_sim_model *m, const bb_sim_field *f) {
  const char *base = (const char *)m + f->offset;
  if (f->kind == 'i') return PyLong_FromLong(*(const int *)base);
  if (f->rows == 1 && f->cols == 1) return PyFloat_FromDouble(*(const double *)base);
  {
    const npy_intp dims[2] = {f->rows > 1 ? f->rows : f->cols, f->cols};
    return bbpy_array_copy(f->rows > 1 ? 2 : 1, dims, (const double *)base);
  }
}

static int set_field(bb_sim_model *m, const bb_sim_field *f, PyObject *v) {
  char *base = (char *)m + f->offset;
  if (f->kind == 'i') {
    PyObject *iv;
    long long x;
    int overflow = 0;
    /* Any integer (numpy's too, through __index__), never a float or a bool's look-alike;
     * a value outside C int is refused, never truncated (2**32 + 2 is not 2). */
    if (PyFloat_Check(v) || (iv = PyNumber_Index(v)) == NULL) {
      PyErr_Clear();
      PyErr_Format(PyExc_TypeError, "%s: expected an int, got %s", f->name, Py_TYPE(v)->tp_name);
      return -1;
    }
    x = PyLong_AsLongLongAndOverflow(iv, &overflow);
    Py_DECREF(iv);
    if (x == -1 && PyErr_Occurred()) return -1;
    if (overflow || x < INT_MIN || x > INT_MAX) {
      PyErr_Format(PyExc_ValueError, "%s: %S is out of range (a C int, %d to %d)", f->name, v,
                   INT_MIN, INT_MAX);
      return -1;
    }
    *(int *)base = (int)x;
    return 0;
  }
  {
    PyArrayObject *a = bbpy_as_double_array(v, f->name);
    const npy_intp want = (npy_intp)f->rows * f->cols;
    if (a == NULL) return -1;
    if (PyArray_SIZE(a) != want ||
        (f->rows > 1 && !(PyArray_NDIM(a) == 2 && PyArray_DIM(a, 0) == f->rows)) ||
        (f->rows == 1 && f->cols == 1 && PyArray_NDIM(a) != 0)) {
      if (f->rows == 1 && f->cols == 1)
        PyErr_Format(PyExc_ValueError, "%s: expected a number", f->name);
      else if (f->rows == 1)
        PyErr_Format(PyExc_ValueError, "%s: expected %d numbers", f->name, f->cols);
      else
        PyErr_Format(PyExc_ValueError, "%s: expected an array of shape (%d, %d) (leg, %s)",
                     f->name, f->rows, f->cols, f->cols == 3 ? "joint" : "component");
      Py_DECREF(a);
      return -1;
    }
    memcpy(base, PyArray_DATA(a), (size_t)want * sizeof(double));
    Py_DECREF(a);
    return 0;
  }
}

/* A list of one item per field (BB_SIM_FIELDS' order), each built by item (NULL: an error). */
static PyObject *field_list(PyObject *(*item)(const bb_sim_field *f)) {
  PyObject *list = PyList_New(0);
  int i;
  if (list == NULL) return NULL;
  for (i = 0; i < bb_sim_nfield(); i++)
    if (bbpy_append(list, item(bb_sim_field_at(i))) < 0) {
      Py_DECREF(list);
      return NULL;
    }
  return list;
}

static PyObject *field_item(const bb_sim_field *f) {
  return Py_BuildValue("(sCiiss)", f->name, f->kind, f->rows, f->cols, f->unit, f->doc);
}

static PyObject *sim_fields(PyObject *self, PyObject *noargs) {
  (void)self;
  (void)noargs;
  return field_list(field_item);
}

/* sim_field_rules() -> [(name, rule, lo, hi, json), ...]: each field's valid range and its
 * place in a model file (BB_SIM_FIELDS' columns; rule "any", "pos", "nonneg" or "unit"). */
static PyObject *field_rule_item(const bb_sim_field *f) {
  static const char *const rules[] = {"any", "pos", "nonneg", "unit"};
  return Py_BuildValue("(ssdds)", f->name, rules[f->rule & 3], f->lo, f->hi, f->json);
}

static PyObject *sim_field_rules(PyObject *self, PyObject *noargs) {
  (void)self;
  (void)noargs;
  return field_list(field_rule_item);
}

static PyObject *sim_channels(PyObject *self, PyObject *noargs) {
  PyObject *list = PyList_New(0);
  int i;
  (void)self;
  (void)noargs;
  if (list == NULL) return NULL;
  for (i = 0; i < bb_sim_nchannel(); i++) {
    char name[64];
    const char *unit = "";
    bb_sim_channel(i, name, sizeof name, &unit);
    if (bbpy_append(list, Py_BuildValue("(ss)", name, unit)) < 0) {
      Py_DECREF(list);
      return NULL;
    }
  }
  return list;
}

static PyObject *sim_channel_groups(PyObject *self, PyObject *noargs) {
  PyObject *list = PyList_New(0);
  int g;
  (void)self;
  (void)noargs;
  if (list == NULL) return NULL;
  for (g = 0; g < bb_sim_nchannel_group(); g++) {
    const bb_sim_channel_group *c = bb_sim_channel_group_at(g);
    if (bbpy_append(list, Py_BuildValue("(ssssiii)", c->name, c->alias, c->unit, c->doc,
                                        c->rows, c->cols, c->first)) < 0) {
      Py_DECREF(list);
      return NULL;
    }
  }
  return list;
}

static PyObject *sim_options(PyObject *self, PyObject *noargs) {
  PyObject *list = PyList_New(0);
  int i;
  (void)self;
  (void)noargs;
  if (list == NULL) return NULL;
  for (i = 0; i < bb_sim_noption(); i++) {
    const bb_sim_option *o = bb_sim_option_at(i);
    if (bbpy_append(list, Py_BuildValue("(ssis)", o->field, o->name, o->value, o->doc)) < 0) {
      Py_DECREF(list);
      return NULL;
    }
  }
  return list;
}

PyObject *bbpy_model_fields_dict(const bb_sim_model *m) {
  PyObject *d = PyDict_New();
  int i;
  if (d == NULL) return NULL;
  for (i = 0; i < bb_sim_nfield(); i++) {
    const bb_sim_field *f = bb_sim_field_at(i);
    if (bbpy_set_item(d, f->name, field_value(m, f)) < 0) {
      Py_DECREF(d);
      return NULL;
    }
  }
  return d;
}

/* sim_defaults(experiment, preset=None) -> fields dict */
static PyObject *sim_defaults(PyObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"experiment", "preset", NULL};
  int experiment, rc;
  PyObject *pd = Py_None;
  bb_preset p;
  bb_sim_model m;
  char msg[BBPY_ERRLEN];
  (void)self;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "i|O", kw, &experiment, &pd)) return NULL;
  if (bbpy_preset_from_dict(pd, &p) < 0) return NULL;
  if ((rc = bb_sim_default(&m, experiment, &p, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    return NULL;
  }
  return bbpy_model_fields_dict(&m);
}

/* ---- running --------------------------------------------------------------------------- */

typedef struct progress_ctx {
  PyObject *callback; /* or NULL */
  double next_wall;
  int interrupted;
} progress_ctx;

static double wall_now(void) {
  struct timespec ts;
  timespec_get(&ts, TIME_UTC);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* From a thread without the GIL: take it, look for Ctrl-C, then call callback (NULL: none)
 * with the arguments Py_BuildValue makes of fmt. Returns 1 to stop the C loop: on a signal or
 * an exception (which stays set, and *interrupted is set), or, with obey, on a true return
 * value. Shared by the progress shims of one run and of a batch. */
static int poll_python(PyObject *callback, int *interrupted, int obey, const char *fmt, ...) {
  PyGILState_STATE g = PyGILState_Ensure();
  int stop = 0;
  if (PyErr_CheckSignals() < 0) {
    stop = *interrupted = 1;
  } else if (callback) {
    PyObject *args, *r = NULL;
    va_list ap;
    va_start(ap, fmt);
    args = Py_VaBuildValue(fmt, ap);
    va_end(ap);
    if (args != NULL) r = PyObject_CallObject(callback, args);
    Py_XDECREF(args);
    if (r == NULL) {
      stop = *interrupted = 1;
    } else {
      stop = obey && PyObject_IsTrue(r) == 1;
      Py_DECREF(r);
    }
  }
  PyGILState_Release(g);
  return stop;
}

/* Called from the run without the GIL: take it about every 0.1 s of wall time to look for
 * Ctrl-C and to report progress. */
static int progress_shim(void *vctx, double t, double t_end) {
  progress_ctx *c = (progress_ctx *)vctx;
  const double now = wall_now();
  if (now < c->next_wall) return 0;
  c->next_wall = now + 0.1;
  /* a true return value stops the run */
  return poll_python(c->callback, &c->interrupted, 1, "(dd)", t, t_end);
}

/* With the GIL, after a run or a step that was not interrupted: the callback once more at the
 * time reached, so that it sees every run end, however short (its return value no longer
 * matters). -1 with its exception set if it raises. */
static int progress_final(const progress_ctx *c, double t, double t_end) {
  PyObject *r;
  if (c->callback == NULL || c->interrupted) return 0;
  if ((r = PyObject_CallFunction(c->callback, "dd", t, t_end)) == NULL) return -1;
  Py_DECREF(r);
  return 0;
}

static int set_double_item(PyObject *d, const char *k, double v) {
  return bbpy_set_item(d, k, PyFloat_FromDouble(v));
}

/* A (2, 3) array from a leg x joint table, given by its first element (C99 does not convert
 * double (*)[3] to const double (*)[3] implicitly). */
static PyObject *matrix23(const double *a) {
  const npy_intp dims[2] = {BB_NLEG, BB_NJOINT};
  return bbpy_array_copy(2, dims, a);
}

static PyObject *imatrix23(const int *a) {
  npy_intp dims[2] = {BB_NLEG, BB_NJOINT};
  PyArrayObject *o = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_BOOL);
  int l, j;
  if (o)
    for (l = 0; l < BB_NLEG; l++)
      for (j = 0; j < BB_NJOINT; j++)
        ((npy_bool *)PyArray_DATA(o))[l * BB_NJOINT + j] = (npy_bool)(a[l * BB_NJOINT + j] != 0);
  return (PyObject *)o;
}

/* The energy budget of a run into d, generated from the budget table (BB_SIM_BUDGET): "budget"
 * and "budget_start", arrays of BB_SIM_NBUDGET values (every entry's elements in table order:
 * a flow's integral, a store's change; a store's value at the start, 0 for a flow), and
 * "budget_roles", each entry's role name in table order. Plain arrays and a tuple, so that
 * generic comparisons of metrics keep working. None of them for a run without the budget
 * (the model's energy_budget 0, the C metrics NaN): absent, never NaN or zeros. */
static int add_budget(PyObject *d, const bb_sim_metrics *me) {
  const npy_intp n = BB_SIM_NBUDGET;
  PyObject *roles;
  int g;
  if (isnan(me->budget[0])) return 0;
  roles = PyTuple_New(bb_sim_nbudget_group());
  if (roles == NULL) return -1;
  for (g = 0; g < bb_sim_nbudget_group(); g++) {
    PyObject *r = PyUnicode_FromString(bb_sim_budget_group_at(g)->role_name);
    if (r == NULL) {
      Py_DECREF(roles);
      return -1;
    }
    PyTuple_SET_ITEM(roles, g, r);
  }
  if (bbpy_set_item(d, "budget_roles", roles) < 0 ||
      bbpy_set_item(d, "budget", bbpy_array_copy(1, &n, me->budget)) < 0 ||
      bbpy_set_item(d, "budget_start", bbpy_array_copy(1, &n, me->budget_start)) < 0)
    return -1;
  return 0;
}

PyObject *bbpy_metrics_dict(const bb_sim_metrics *me) {
  PyObject *d = PyDict_New();
  if (d == NULL) return NULL;
  if (add_budget(d, me) < 0) {
    Py_DECREF(d);
    return NULL;
  }
  if (set_double_item(d, "t_end", me->t_end) < 0 ||
      bbpy_set_item(d, "nsteps", PyLong_FromLong(me->nsteps)) < 0 ||
      bbpy_set_item(d, "nrejected", PyLong_FromLong(me->nrejected)) < 0 ||
      bbpy_set_item(d, "nrhs", PyLong_FromLong(me->nrhs)) < 0 ||
      bbpy_set_item(d, "energy_motors", matrix23(&me->energy[0][0])) < 0 ||
      bbpy_set_item(d, "energy_whole", matrix23(&me->energy_whole[0][0])) < 0 ||
      bbpy_set_item(d, "energy_steady", matrix23(&me->energy_steady[0][0])) < 0 ||
      bbpy_set_item(d, "energy_joint", Py_BuildValue("(ddd)", me->energy_joint[0],
                                                      me->energy_joint[1], me->energy_joint[2])) < 0 ||
      set_double_item(d, "energy_leg", me->energy_leg) < 0 ||
      bbpy_set_item(d, "duty_factor", Py_BuildValue("(dd)", me->duty_factor[0],
                                                     me->duty_factor[1])) < 0 ||
      bbpy_set_item(d, "ground_clearance", Py_BuildValue("(dd)", me->ground_clearance[0],
                                                          me->ground_clearance[1])) < 0 ||
      set_double_item(d, "hop_height", me->hop_height) < 0 ||
      bbpy_set_item(d, "nflights", PyLong_FromLong(me->nflights)) < 0 ||
      set_double_item(d, "peak_grf", me->peak_grf) < 0 ||
      set_double_item(d, "mean_peak_grf", me->mean_peak_grf) < 0 ||
      bbpy_set_item(d, "max_voltage_motors", matrix23(&me->max_voltage[0][0])) < 0 ||
      bbpy_set_item(d, "time_at_limit", matrix23(&me->time_at_limit[0][0])) < 0 ||
      set_double_item(d, "max_voltage", me->max_abs_voltage) < 0 ||
      set_double_item(d, "max_abs_voltage", me->max_abs_voltage) < 0 ||
      set_double_item(d, "max_command_voltage", me->max_command_voltage) < 0 ||
      set_double_item(d, "standing_height", me->standing_height) < 0) {
    Py_DECREF(d);
    return NULL;
  }
  return d;
}

int bbpy_model_from_python(PyObject *fields, PyObject *legs, bb_sim_model *m) {
  PyObject *key, *value;
  Py_ssize_t pos = 0;
  char msg[BBPY_ERRLEN];
  int l, rc;
  if (!PyDict_Check(fields)) {
    PyErr_SetString(PyExc_TypeError, "fields: expected a dict");
    return -1;
  }
  if (!PyTuple_Check(legs) || PyTuple_GET_SIZE(legs) != BB_NLEG) {
    PyErr_SetString(PyExc_TypeError, "legs: expected a pair of structure tuples");
    return -1;
  }
  if ((rc = bb_sim_default(m, 0, NULL, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    return -1;
  }
  while (PyDict_Next(fields, &pos, &key, &value)) {
    const char *name = PyUnicode_Check(key) ? PyUnicode_AsUTF8(key) : NULL;
    const bb_sim_field *f = name ? bb_sim_field_find(name) : NULL;
    if (f == NULL) {
      PyErr_Format(PyExc_ValueError, "unknown simulation parameter %R", key);
      return -1;
    }
    if (set_field(m, f, value) < 0) return -1;
  }
  for (l = 0; l < BB_NLEG; l++) {
    if (bbpy_leg_from_tuple(PyTuple_GET_ITEM(legs, l), &m->legs[l]) < 0) {
      PyObject *type, *val, *tb;
      PyErr_Fetch(&type, &val, &tb);
      PyErr_Format(type ? type : PyExc_ValueError, "legs[%d]: %S", l, val ? val : Py_None);
      Py_XDECREF(type);
      Py_XDECREF(val);
      Py_XDECREF(tb);
      return -1;
    }
  }
  if ((rc = bb_sim_setup(m, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    return -1;
  }
  return 0;
}

/* Issue 10, defect 6: a duration the step budget cannot reach, or whose output would not fit
 * in memory, is refused before anything runs (naming it and the rule). */
static int check_duration(const bb_sim_model *m, double duration) {
  const double most = bb_sim_max_duration(m);
  const int adaptive = m->integrator == BB_INT_ROSW || m->integrator == BB_INT_DP5;
  char msg[BBPY_ERRLEN];
  if (duration > most) {
    snprintf(msg, sizeof msg,
             "duration: %g s cannot finish within max_steps = %d steps of at most %s = %g s "
             "(at most %g s; raise max_steps to run longer)", duration, m->max_steps,
             adaptive ? "h_max" : "h_fixed", adaptive ? m->h_max : m->h_fixed, most);
    PyErr_SetString(PyExc_ValueError, msg);
    return -1;
  }
  return 0;
}

/* The output of `runs` runs of `duration` s at `rate` Hz must fit in max_bytes (the Python
 * API's biobiped.sim.MAX_OUTPUT_BYTES, 8 GiB by default): checked before anything is
 * allocated, with the size and the limit in the message. 0, or -1 with ValueError. */
#define DEFAULT_MAX_BYTES 8589934592.0
static int check_rows(double duration, double rate, double runs, double max_bytes) {
  const double rows = rate > 0.0 ? floor(duration * rate + 1e-9) + 2.0 : 0.0;
  const double bytes = runs * rows * (double)bb_sim_nchannel() * (double)sizeof(double);
  char msg[BBPY_ERRLEN];
  if (!(max_bytes >= 0.0)) {
    PyErr_SetString(PyExc_ValueError, "max_bytes: must be a number of bytes >= 0");
    return -1;
  }
  if (bytes > max_bytes) {
    snprintf(msg, sizeof msg,
             "duration: %g s at rate = %g Hz%s gives %.3g rows of %d channels, %.3g GiB of "
             "output, more than the limit of %.3g GiB (biobiped.sim.MAX_OUTPUT_BYTES; lower the "
             "rate, or rate = 0 for the metrics only)", duration, rate,
             runs > 1.0 ? " in every run" : "", runs * rows, bb_sim_nchannel(),
             bytes / 1073741824.0, max_bytes / 1073741824.0);
    PyErr_SetString(PyExc_ValueError, msg);
    return -1;
  }
  return 0;
}

/* x0 (None: *have = 0) into x: the model's number of finite state values. 0 or -1. */
static int parse_x0(PyObject *ox0, const bb_sim_model *m, double *x, int *have) {
  PyArrayObject *a;
  *have = 0;
  if (ox0 == Py_None) return 0;
  a = bbpy_as_double_array(ox0, "x0");
  if (a == NULL) return -1;
  if (PyArray_SIZE(a) != m->nstate) {
    PyErr_Format(PyExc_ValueError, "x0: expected %d state values, got %zd", m->nstate,
                 (Py_ssize_t)PyArray_SIZE(a));
    Py_DECREF(a);
    return -1;
  }
  if (bbpy_check_finite(a, "x0") < 0) {
    Py_DECREF(a);
    return -1;
  }
  memcpy(x, PyArray_DATA(a), (size_t)m->nstate * sizeof(double));
  Py_DECREF(a);
  *have = 1;
  return 0;
}

/* What a run gives Python: its rows (data, the first nwritten rows of all), rc, code and
 * message, the metrics, the set-points and the final state. NULL with an exception set. */
static PyObject *run_result(const bb_sim_model *m, PyObject *data, size_t nwritten, int rc,
                            const char *msg, const bb_sim_metrics *me, const double *x_end) {
  const npy_intp n = m->nstate;
  PyObject *r = PyDict_New();
  if (r == NULL || bbpy_set_item(r, "data", PySequence_GetSlice(data, 0, (Py_ssize_t)nwritten)) < 0 ||
      bbpy_set_item(r, "rc", PyLong_FromLong(rc)) < 0 ||
      bbpy_set_item(r, "code", PyUnicode_FromString(bb_result_name(rc))) < 0 ||
      bbpy_set_item(r, "message", PyUnicode_FromString(msg)) < 0 ||
      bbpy_set_item(r, "metrics", bbpy_metrics_dict(me)) < 0 ||
      bbpy_set_item(r, "theta_stretched", matrix23(&m->theta_stretched[0][0])) < 0 ||
      bbpy_set_item(r, "theta_bent", matrix23(&m->theta_bent[0][0])) < 0 ||
      bbpy_set_item(r, "clamped_stretched", imatrix23(&m->clamped_stretched[0][0])) < 0 ||
      bbpy_set_item(r, "clamped_bent", imatrix23(&m->clamped_bent[0][0])) < 0 ||
      bbpy_set_item(r, "x_end", bbpy_array_copy(1, &n, x_end)) < 0) {
    Py_XDECREF(r);
    return NULL;
  }
  return r;
}

static PyObject *sim_run(PyObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"fields", "legs", "duration", "rate", "x0", "progress", "max_bytes", NULL};
  PyObject *fields, *legs, *ox0 = Py_None, *cb = Py_None, *result, *data;
  double duration, rate, x0[BB_SIM_MAXSTATE], x_end[BB_SIM_MAXSTATE];
  double max_bytes = DEFAULT_MAX_BYTES;
  bb_sim_model m;
  bb_sim_metrics me;
  bb_sim_output out;
  progress_ctx pc;
  size_t nwritten = 0;
  npy_intp dims[2];
  char msg[BBPY_ERRLEN];
  int rc, have_x0;
  (void)self;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOdd|OOd", kw, &fields, &legs, &duration, &rate,
                                   &ox0, &cb, &max_bytes))
    return NULL;
  if (!(duration > 0.0) || !isfinite(duration)) {
    PyErr_Format(PyExc_ValueError, "duration: must be a finite number of seconds > 0 (got %R)",
                 PyTuple_GET_ITEM(args, 2));
    return NULL;
  }
  if (!(rate >= 0.0) || !isfinite(rate)) {
    PyErr_Format(PyExc_ValueError, "rate: must be a finite number of Hz >= 0 (got %R)",
                 PyTuple_GET_ITEM(args, 3));
    return NULL;
  }
  if (check_rows(duration, rate, 1.0, max_bytes) < 0 || bbpy_model_from_python(fields, legs, &m) < 0 ||
      check_duration(&m, duration) < 0 || parse_x0(ox0, &m, x0, &have_x0) < 0)
    return NULL;
  dims[0] = rate > 0.0 ? (npy_intp)(duration * rate + 1e-9) + 1 : 0;
  dims[1] = bb_sim_nchannel();
  if ((data = PyArray_ZEROS(2, dims, NPY_DOUBLE, 0)) == NULL) return NULL;
  out.rate = rate;
  out.buffer = (double *)PyArray_DATA((PyArrayObject *)data);
  out.capacity = (size_t)dims[0];
  out.nwritten = &nwritten;
  pc.callback = cb == Py_None ? NULL : cb;
  pc.next_wall = wall_now() + 0.1;
  pc.interrupted = 0;
  msg[0] = '\0';
  Py_BEGIN_ALLOW_THREADS;
  rc = bb_sim_run(&m, have_x0 ? x0 : NULL, duration, rate > 0.0 ? &out : NULL, &me, x_end,
                  progress_shim, &pc, msg, sizeof msg);
  Py_END_ALLOW_THREADS;
  /* KeyboardInterrupt or the progress callback's exception: raised as it is. */
  result = (pc.interrupted && PyErr_Occurred()) || progress_final(&pc, me.t_end, duration) < 0
               ? NULL
               : run_result(&m, data, nwritten, rc, msg, &me, x_end);
  Py_DECREF(data);
  return result;
}

/* ---- batches (docs/batch.md) ------------------------------------------------------------ */

/* The exception now set, taken out as a value (for a batch slot). */
static PyObject *fetch_exception_value(void) {
  PyObject *type, *val, *tb;
  PyErr_Fetch(&type, &val, &tb);
  PyErr_NormalizeException(&type, &val, &tb);
  if (val != NULL && tb != NULL) PyException_SetTraceback(val, tb);
  Py_XDECREF(type);
  Py_XDECREF(tb);
  return val;
}

/* A batch's polling state, shared by its threads; every field is read and written with the
 * GIL held. Signal handlers run in the main thread only, so the calling thread (which runs
 * jobs too) is the one that sees Ctrl-C; the other threads see `interrupted` at their next
 * poll. An exception raised on a worker thread is kept in exc and raised by the caller. */
typedef struct batch_ctx {
  PyObject *callback; /* progress(done, n), or NULL */
  double next_wall;
  int interrupted;
  PyObject *exc;      /* the first exception raised while polling, or NULL */
} batch_ctx;

/* With the GIL: Ctrl-C (in the main thread), then callback (NULL: none) with args; 1 to stop
 * (the exception kept in c->exc), else 0. */
static int batch_poll_gil(batch_ctx *c, PyObject *args) {
  int failed = 0;
  if (c->interrupted) return 1;
  if (PyErr_CheckSignals() < 0) {
    failed = 1;
  } else if (c->callback && args) {
    PyObject *r = PyObject_CallObject(c->callback, args);
    if (r == NULL) failed = 1;
    Py_XDECREF(r);
  }
  if (failed) {
    c->interrupted = 1;
    if (c->exc == NULL)
      c->exc = fetch_exception_value();
    else
      PyErr_Clear();
  }
  return c->interrupted;
}

/* Called by bb_sim_run_many after each finished run (from whichever thread ran it, never two
 * at once): take the GIL about every 0.1 s of wall time (and after the last run) to look for
 * Ctrl-C and to report progress. */
static int batch_shim(void *vctx, int done, int n) {
  batch_ctx *c = (batch_ctx *)vctx;
  const double now = wall_now();
  PyGILState_STATE g;
  PyObject *args;
  int stop;
  if (now < c->next_wall && done < n) return 0;
  c->next_wall = now + 0.1;
  g = PyGILState_Ensure();
  args = c->callback ? Py_BuildValue("(ii)", done, n) : NULL;
  if (c->callback && args == NULL) PyErr_Clear();
  stop = batch_poll_gil(c, args);
  Py_XDECREF(args);
  PyGILState_Release(g);
  return stop;
}

/* One job's polling within its run (the runs' progress callback, bb_sim_job.progress): about
 * every 0.1 s of wall time, the GIL, to see Ctrl-C or a stop of the batch, so that a batch
 * of long runs stops within a fraction of a second. */
typedef struct job_poll {
  batch_ctx *batch;
  double next_wall;
} job_poll;

static int job_shim(void *vctx, double t, double t_end) {
  job_poll *p = (job_poll *)vctx;
  const double now = wall_now();
  PyGILState_STATE g;
  int stop;
  (void)t;
  (void)t_end;
  if (now < p->next_wall) return 0;
  p->next_wall = now + 0.1;
  g = PyGILState_Ensure();
  stop = batch_poll_gil(p->batch, NULL);
  PyGILState_Release(g);
  return stop;
}


/* sim_run_many(items, duration, rate, threads, progress=None) -> list: items are (fields,
 * legs) pairs; each slot of the list is sim_run's dict for that item, or the exception its
 * configuration raised (ValueError, TypeError: it was not run). The runs happen on `threads`
 * threads without the GIL (bb_sim_run_many); progress(done, n) is called about ten times a
 * second; Ctrl-C stops the batch and raises KeyboardInterrupt. */
/* The arrays of one batch call: one model, job, output and final state per run that could be
 * set up (njob of them), and job_of[i], run i's job or -1 (its slot holds its error). */
typedef struct batch_arrays {
  bb_sim_model *models;
  bb_sim_job *jobs;
  bb_sim_output *outs;
  size_t *nwritten;
  double *x_end;
  int *job_of;
  job_poll *polls;
  int njob;
} batch_arrays;

static void batch_free(batch_arrays *b) {
  PyMem_Free(b->models);
  PyMem_Free(b->jobs);
  PyMem_Free(b->outs);
  PyMem_Free(b->nwritten);
  PyMem_Free(b->x_end);
  PyMem_Free(b->job_of);
  PyMem_Free(b->polls);
}

/* Allocate b for n runs: 0, or -1 with MemoryError. */
static int batch_alloc(batch_arrays *b, Py_ssize_t n) {
  const size_t m = (size_t)n + 1;
  memset(b, 0, sizeof *b);
  b->models = (bb_sim_model *)PyMem_Calloc(m, sizeof *b->models);
  b->jobs = (bb_sim_job *)PyMem_Calloc(m, sizeof *b->jobs);
  b->outs = (bb_sim_output *)PyMem_Calloc(m, sizeof *b->outs);
  b->nwritten = (size_t *)PyMem_Calloc(m, sizeof *b->nwritten);
  b->x_end = (double *)PyMem_Calloc(m * BB_SIM_MAXSTATE, sizeof *b->x_end);
  b->job_of = (int *)PyMem_Calloc(m, sizeof *b->job_of);
  b->polls = (job_poll *)PyMem_Calloc(m, sizeof *b->polls);
  if (!b->models || !b->jobs || !b->outs || !b->nwritten || !b->x_end || !b->job_of ||
      !b->polls) {
    PyErr_NoMemory();
    return -1;
  }
  return 0;
}

/* Set up every run of seq with the GIL: a job for each one that can be set up (its samples go
 * to a fresh dims-shaped array in datas), its error in slots for each one that cannot. 0, or
 * -1 with an exception (an item that is not a (fields, legs) pair, no memory). */
static int batch_prepare(PyObject *seq, double duration, double rate, const npy_intp dims[2],
                         PyObject *slots, PyObject *datas, batch_arrays *b, batch_ctx *bc) {
  const Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
  Py_ssize_t i;
  for (i = 0; i < n; i++) {
    PyObject *item = PySequence_Fast_GET_ITEM(seq, i), *data;
    const int k = b->njob;
    Py_INCREF(Py_None);
    PyList_SET_ITEM(datas, i, Py_None);
    b->job_of[i] = -1;
    if (!PyTuple_Check(item) || PyTuple_GET_SIZE(item) != 2) {
      PyErr_Format(PyExc_TypeError, "items[%zd]: expected a (fields, legs) pair", i);
      return -1;
    }
    if (bbpy_model_from_python(PyTuple_GET_ITEM(item, 0), PyTuple_GET_ITEM(item, 1),
                               &b->models[k]) < 0 ||
        check_duration(&b->models[k], duration) < 0) {
      PyObject *e = fetch_exception_value();
      if (e == NULL) return -1;
      PyList_SET_ITEM(slots, i, e);
      continue;
    }
    if ((data = PyArray_ZEROS(2, (npy_intp *)dims, NPY_DOUBLE, 0)) == NULL) return -1;
    PyList_SetItem(datas, i, data);
    b->outs[k].rate = rate;
    b->outs[k].buffer = (double *)PyArray_DATA((PyArrayObject *)data);
    b->outs[k].capacity = (size_t)dims[0];
    b->outs[k].nwritten = &b->nwritten[k];
    b->jobs[k].model = &b->models[k];
    b->jobs[k].duration = duration;
    b->jobs[k].out = rate > 0.0 ? &b->outs[k] : NULL;
    b->jobs[k].x_end = &b->x_end[(size_t)k * BB_SIM_MAXSTATE];
    b->polls[k].batch = bc;
    b->polls[k].next_wall = 0.0;
    b->jobs[k].progress = job_shim;
    b->jobs[k].progress_ctx = &b->polls[k];
    b->job_of[i] = b->njob++;
  }
  return 0;
}

/* The finished runs' results into their slots. 0, or -1 with an exception. */
static int batch_collect(const batch_arrays *b, Py_ssize_t n, PyObject *slots, PyObject *datas) {
  Py_ssize_t i;
  for (i = 0; i < n; i++) {
    const int j = b->job_of[i];
    PyObject *r;
    if (j < 0) continue;
    r = run_result(&b->models[j], PyList_GET_ITEM(datas, i), b->nwritten[j], b->jobs[j].rc,
                   b->jobs[j].message, &b->jobs[j].metrics, b->jobs[j].x_end);
    if (r == NULL) return -1;
    PyList_SET_ITEM(slots, i, r);
  }
  return 0;
}

static PyObject *sim_run_many(PyObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"items", "duration", "rate", "threads", "progress", "max_bytes", NULL};
  PyObject *items, *seq = NULL, *cb = Py_None, *slots = NULL, *datas = NULL, *result = NULL;
  double duration, rate, max_bytes = DEFAULT_MAX_BYTES;
  int threads, rc;
  Py_ssize_t n;
  batch_arrays b;
  batch_ctx bc;
  npy_intp dims[2];
  (void)self;
  memset(&b, 0, sizeof b);
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "Oddi|Od", kw, &items, &duration, &rate, &threads,
                                   &cb, &max_bytes))
    return NULL;
  if (!(duration > 0.0) || !isfinite(duration)) {
    PyErr_Format(PyExc_ValueError, "duration: must be a finite number of seconds > 0 (got %R)",
                 PyTuple_GET_ITEM(args, 1));
    return NULL;
  }
  if (!(rate >= 0.0) || !isfinite(rate)) {
    PyErr_Format(PyExc_ValueError, "rate: must be a finite number of Hz >= 0 (got %R)",
                 PyTuple_GET_ITEM(args, 2));
    return NULL;
  }
  if (threads < 1) {
    PyErr_Format(PyExc_ValueError, "threads: must be >= 1 (got %d)", threads);
    return NULL;
  }
  if ((seq = PySequence_Fast(items, "items: expected a sequence of (fields, legs)")) == NULL)
    return NULL;
  n = PySequence_Fast_GET_SIZE(seq);
  if (n > 1000000) {
    PyErr_SetString(PyExc_ValueError, "items: at most 1,000,000 runs per call");
    goto done;
  }
  if (check_rows(duration, rate, (double)n, max_bytes) < 0) goto done;
  dims[0] = rate > 0.0 ? (npy_intp)(duration * rate + 1e-9) + 1 : 0;
  dims[1] = bb_sim_nchannel();
  bc.callback = cb == Py_None ? NULL : cb;
  bc.next_wall = wall_now() + 0.1;
  bc.interrupted = 0;
  bc.exc = NULL;
  if ((slots = PyList_New(n)) == NULL || (datas = PyList_New(n)) == NULL ||
      batch_alloc(&b, n) < 0 ||
      batch_prepare(seq, duration, rate, dims, slots, datas, &b, &bc) < 0)
    goto done;
  Py_BEGIN_ALLOW_THREADS;
  rc = bb_sim_run_many(b.jobs, b.njob, threads, batch_shim, &bc);
  Py_END_ALLOW_THREADS;
  /* Ctrl-C, or the progress callback's exception (from whichever thread saw it). */
  if (bc.exc != NULL) {
    PyObject *type = (PyObject *)Py_TYPE(bc.exc);
    Py_INCREF(type);
    PyErr_Restore(type, bc.exc, PyException_GetTraceback(bc.exc));
    bc.exc = NULL;
    goto done;
  }
  if (bc.interrupted && PyErr_Occurred()) goto done;
  if (rc != BB_OK) {
    bbpy_raise(rc, "sim_run_many: ", "bad arguments");
    goto done;
  }
  if (batch_collect(&b, n, slots, datas) < 0) goto done;
  result = slots;
  slots = NULL;
done:
  Py_XDECREF(slots);
  Py_XDECREF(datas);
  Py_XDECREF(seq);
  batch_free(&b);
  return result;
}

/* sim_state(fields, legs) -> (initial state, state names): for tests and custom runs. */
static PyObject *sim_state(PyObject *self, PyObject *args) {
  PyObject *fields, *legs, *names = NULL;
  bb_sim_model m;
  npy_intp n;
  PyArrayObject *x;
  char msg[BBPY_ERRLEN];
  int i, rc;
  (void)self;
  if (!PyArg_ParseTuple(args, "OO", &fields, &legs)) return NULL;
  if (bbpy_model_from_python(fields, legs, &m) < 0) return NULL;
  n = m.nstate;
  x = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_DOUBLE);
  if (x == NULL) return NULL;
  if ((rc = bb_sim_initial_state(&m, (double *)PyArray_DATA(x), msg, sizeof msg)) != BB_OK) {
    Py_DECREF(x);
    bbpy_raise(rc, "", msg);
    return NULL;
  }
  names = PyList_New(0);
  for (i = 0; names && i < m.nstate; i++) {
    char nm[64];
    bb_sim_state_name(&m, i, nm, sizeof nm);
    if (bbpy_append(names, PyUnicode_FromString(nm)) < 0) Py_CLEAR(names); /* ends the loop */
  }
  if (names == NULL) {
    Py_DECREF(x);
    return NULL;
  }
  return Py_BuildValue("(NN)", (PyObject *)x, names);
}

/* sim_energy(fields, legs, x) -> mechanical energy [J] */
static PyObject *sim_energy(PyObject *self, PyObject *args) {
  PyObject *fields, *legs, *ox;
  PyArrayObject *a;
  bb_sim_model m;
  double e;
  (void)self;
  if (!PyArg_ParseTuple(args, "OOO", &fields, &legs, &ox)) return NULL;
  if (bbpy_model_from_python(fields, legs, &m) < 0) return NULL;
  a = bbpy_as_double_array(ox, "x");
  if (a == NULL) return NULL;
  if (PyArray_SIZE(a) != m.nstate) {
    PyErr_Format(PyExc_ValueError, "x: expected %d state values", m.nstate);
    Py_DECREF(a);
    return NULL;
  }
  e = bb_sim_mechanical_energy(&m, (const double *)PyArray_DATA(a));
  Py_DECREF(a);
  return PyFloat_FromDouble(e);
}


/* ---- the stepping simulator: _core.Simulator ----------------------------------------------- */

/* A model, one data block on it, an optional trajectory and a growing output buffer. */
typedef struct {
  PyObject_HEAD bb_sim_model m;
  bb_sim_data *d;
  PyObject *traj;     /* a capsule of the bb_sim_trajectory the controls use, or NULL; copies
                         share it (a table is read-only once created) */
  PyArrayObject *buf; /* cap x nchannel rows of output, or NULL */
  size_t nwritten, cap;
  double rate, max_bytes;
  PyObject *groups; /* tuple of (key, first, rows, cols) for observe() */
  int busy;         /* a step runs without the GIL: no second call meanwhile */
} BBSimObject;

static void trajectory_capsule_free(PyObject *cap) {
  bb_sim_trajectory_free((bb_sim_trajectory *)PyCapsule_GetPointer(cap, "bb_sim_trajectory"));
}

static void simobj_dealloc(BBSimObject *self) {
  bb_sim_data_free(self->d);
  Py_XDECREF(self->traj);
  Py_XDECREF(self->buf);
  Py_XDECREF(self->groups);
  Py_TYPE(self)->tp_free((PyObject *)self);
}

static int simobj_ready(BBSimObject *self) {
  if (self->d == NULL) {
    PyErr_SetString(PyExc_RuntimeError, "Simulator: not initialised");
    return -1;
  }
  if (self->busy) {
    PyErr_SetString(PyExc_RuntimeError, "Simulator: a step is running (one thread at a time)");
    return -1;
  }
  return 0;
}

/* Room for the rows sampled up to time t_end (the buffer grows by doubling). */
static int simobj_reserve(BBSimObject *self, double t_end) {
  const int nch = bb_sim_nchannel();
  size_t need, cap;
  npy_intp dims[2];
  PyArrayObject *nb;
  bb_sim_output out;
  if (!(self->rate > 0.0)) return 0;
  if (check_rows(t_end, self->rate, 1.0, self->max_bytes) < 0) return -1;
  need = (size_t)floor(t_end * self->rate + 1e-9) + 2;
  if (self->buf && need <= self->cap) return 0;
  cap = self->cap ? self->cap : 256;
  while (cap < need) cap *= 2;
  dims[0] = (npy_intp)cap;
  dims[1] = nch;
  nb = (PyArrayObject *)PyArray_ZEROS(2, dims, NPY_DOUBLE, 0);
  if (nb == NULL) return -1;
  if (self->buf && self->nwritten)
    memcpy(PyArray_DATA(nb), PyArray_DATA(self->buf), self->nwritten * (size_t)nch * sizeof(double));
  Py_XDECREF(self->buf);
  self->buf = nb;
  self->cap = cap;
  out.rate = self->rate;
  out.buffer = (double *)PyArray_DATA(nb);
  out.capacity = cap;
  out.nwritten = &self->nwritten;
  if (bb_sim_set_output(self->d, &out) != BB_OK) {
    PyErr_SetString(PyExc_RuntimeError, "Simulator: the output buffer was refused");
    return -1;
  }
  return 0;
}

/* The channel groups observe() reads: (key, first, rows, cols) tuples whose channels
 * first .. first + rows * cols - 1 all exist. 0, or -1 with an error naming the entry. */
static int check_groups(PyObject *groups) {
  const long nch = bb_sim_nchannel();
  Py_ssize_t g;
  for (g = 0; g < PyTuple_GET_SIZE(groups); g++) {
    PyObject *item = PyTuple_GET_ITEM(groups, g);
    long v[3];
    int k;
    if (!PyTuple_Check(item) || PyTuple_GET_SIZE(item) != 4 ||
        !PyUnicode_Check(PyTuple_GET_ITEM(item, 0))) {
      PyErr_Format(PyExc_TypeError, "groups[%zd]: expected a (name, first, rows, cols) tuple", g);
      return -1;
    }
    for (k = 0; k < 3; k++) {
      PyObject *o = PyTuple_GET_ITEM(item, k + 1);
      int overflow = 0;
      v[k] = PyLong_Check(o) ? PyLong_AsLongAndOverflow(o, &overflow) : -1;
      if (!PyLong_Check(o) || overflow || (v[k] == -1 && PyErr_Occurred())) {
        PyErr_Clear();
        PyErr_Format(PyExc_TypeError, "groups[%zd]: first, rows and cols must be ints", g);
        return -1;
      }
    }
    if (v[0] < 0 || v[1] < 1 || v[2] < 1 || v[1] > nch || v[2] > nch || v[0] > nch - v[1] * v[2]) {
      PyErr_Format(PyExc_ValueError, "groups[%zd]: channels %ld .. %ld + %ld x %ld lie outside the "
                   "%ld channels", g, v[0], v[0], v[1], v[2], nch);
      return -1;
    }
  }
  return 0;
}

/* _core.Simulator(fields, legs, rate, groups) */
static int simobj_init(BBSimObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"fields", "legs", "rate", "groups", "max_bytes", NULL};
  PyObject *fields, *legs, *groups;
  double rate, max_bytes = DEFAULT_MAX_BYTES;
  char msg[BBPY_ERRLEN];
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOdO!|d", kw, &fields, &legs, &rate,
                                   &PyTuple_Type, &groups, &max_bytes))
    return -1;
  if (self->d) {
    PyErr_SetString(PyExc_RuntimeError, "Simulator: already initialised");
    return -1;
  }
  if (!(rate >= 0.0) || !isfinite(rate)) {
    PyErr_SetString(PyExc_ValueError, "rate: must be a finite number of Hz >= 0");
    return -1;
  }
  if (check_groups(groups) < 0 || bbpy_model_from_python(fields, legs, &self->m) < 0) return -1;
  self->d = bb_sim_data_create(&self->m, msg, sizeof msg);
  if (self->d == NULL) {
    bbpy_raise(BB_ERR_INVALID, "", msg);
    return -1;
  }
  self->rate = rate;
  self->max_bytes = max_bytes;
  Py_INCREF(groups);
  self->groups = groups;
  return simobj_reserve(self, 0.0);
}

/* reset(x0=None) */
static PyObject *simobj_reset(BBSimObject *self, PyObject *args) {
  PyObject *ox0 = Py_None;
  double x0[BB_SIM_MAXSTATE];
  int rc, have;
  if (!PyArg_ParseTuple(args, "|O", &ox0) || simobj_ready(self) < 0 ||
      parse_x0(ox0, &self->m, x0, &have) < 0)
    return NULL;
  if ((rc = bb_sim_reset(&self->m, self->d, have ? x0 : NULL)) != BB_OK) {
    bbpy_raise(rc, have ? "x0: " : "", bb_sim_data_error(self->d));
    return NULL;
  }
  Py_RETURN_NONE;
}

/* A time argument t of the Simulator's methods: finite. 0, or -1 with ValueError. */
static int check_time(double t) {
  if (isfinite(t)) return 0;
  PyErr_SetString(PyExc_ValueError, isnan(t) ? "t: must be a finite time [s] (got nan)"
                                             : "t: must be a finite time [s] (got inf)");
  return -1;
}

/* advance(t) -> (rc, code, message): step to time t without the GIL; Ctrl-C and a progress
 * callable (t, t_end) -> stop? are honoured about ten times a second. */
static PyObject *simobj_advance(BBSimObject *self, PyObject *args) {
  PyObject *cb = Py_None;
  double target, dt;
  progress_ctx pc;
  int rc;
  if (!PyArg_ParseTuple(args, "d|O", &target, &cb) || simobj_ready(self) < 0) return NULL;
  if (check_time(target) < 0) return NULL;
  dt = target - bb_sim_data_time(self->d);
  if (!(dt > 0.0)) return Py_BuildValue("(iss)", 0, "BB_OK", "");
  if (simobj_reserve(self, target) < 0) return NULL;
  pc.callback = cb == Py_None ? NULL : cb;
  pc.next_wall = wall_now() + 0.1;
  pc.interrupted = 0;
  bb_sim_set_progress(self->d, progress_shim, &pc);
  self->busy = 1;
  Py_BEGIN_ALLOW_THREADS;
  rc = bb_sim_step(&self->m, self->d, dt);
  Py_END_ALLOW_THREADS;
  self->busy = 0;
  bb_sim_set_progress(self->d, NULL, NULL);
  if (pc.interrupted && PyErr_Occurred()) return NULL;
  if (progress_final(&pc, bb_sim_data_time(self->d), target) < 0) return NULL;
  return Py_BuildValue("(iss)", rc, bb_result_name(rc), bb_sim_data_error(self->d));
}

/* reserve(t_end): room for the rows up to t_end, or the size error before any step. */
static PyObject *simobj_reserve_py(BBSimObject *self, PyObject *args) {
  double t_end;
  if (!PyArg_ParseTuple(args, "d", &t_end) || simobj_ready(self) < 0) return NULL;
  if (!isfinite(t_end) || simobj_reserve(self, t_end) < 0) {
    if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "t_end: must be finite");
    return NULL;
  }
  Py_RETURN_NONE;
}

/* A (2, 3) float64 array from obj (None: NULL), or -1 with an error naming it. */
static int parse23(PyObject *obj, const char *name, PyArrayObject **out) {
  *out = NULL;
  if (obj == Py_None) return 0;
  *out = bbpy_as_double_array(obj, name);
  if (*out == NULL) return -1;
  if (PyArray_NDIM(*out) != 2 || PyArray_DIM(*out, 0) != BB_NLEG || PyArray_DIM(*out, 1) != BB_NJOINT) {
    PyObject *shape = PyObject_GetAttrString((PyObject *)*out, "shape");
    PyErr_Format(PyExc_ValueError, "%s: expected an array of shape (2, 3) (leg, joint), got %S",
                 name, shape ? shape : Py_None);
    Py_XDECREF(shape);
    Py_CLEAR(*out);
    return -1;
  }
  return 0;
}

/* The modes and inputs of set_control from the (2, 3) arrays (NaN: not for this motor). */
static int fill_ctrl(bb_sim_ctrl *out, const double *v, const double *th, const double *thd,
                     int interpolate, int keep_trajectory) {
  /* Filled in a copy and written back only when every motor's input is valid: a refused
   * call leaves the inputs as they were. */
  bb_sim_ctrl copy = *out, *c = &copy;
  int l, j;
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++) {
      const int k = BB_NJOINT * l + j;
      const int hv = v && !isnan(v[k]), ht = th && !isnan(th[k]);
      if ((v && isinf(v[k])) || (th && isinf(th[k])) || (thd && isinf(thd[k]))) {
        PyErr_Format(PyExc_ValueError, "%s[%d][%d]: must be finite or NaN (not this motor)",
                     v && isinf(v[k]) ? "voltage" : th && isinf(th[k]) ? "theta_desired"
                                                                       : "thetadot_desired", l, j);
        return -1;
      }
      if ((ht && fabs(th[k]) > BB_MAX_ANGLE) || (thd && fabs(thd[k]) > BB_MAX_RATE)) {
        char msg[BBPY_ERRLEN];
        const int angle = ht && fabs(th[k]) > BB_MAX_ANGLE;
        snprintf(msg, sizeof msg, "%s[%d][%d]: must lie within +-%g %s (got %g)",
                 angle ? "theta_desired" : "thetadot_desired", l, j,
                 angle ? BB_MAX_ANGLE : BB_MAX_RATE, angle ? "rad" : "rad/s",
                 angle ? th[k] : thd[k]);
        PyErr_SetString(PyExc_ValueError, msg);
        return -1;
      }
      if (hv && ht) {
        PyErr_Format(PyExc_ValueError, "voltage[%d][%d], theta_desired[%d][%d]: a motor takes "
                     "a voltage or a reference angle, not both (NaN in one of them)", l, j, l, j);
        return -1;
      }
      if (thd && isnan(thd[k]) && ht) {
        PyErr_Format(PyExc_ValueError, "thetadot_desired[%d][%d]: NaN for a motor with "
                     "theta_desired (give its reference speed, 0 to hold)", l, j);
        return -1;
      }
      if (thd && !isnan(thd[k]) && !ht) {
        PyErr_Format(PyExc_ValueError, "thetadot_desired[%d][%d]: given for a motor without "
                     "theta_desired", l, j);
        return -1;
      }
      c->voltage[l][j] = hv ? v[k] : 0.0;
      c->theta[l][j] = ht ? th[k] : 0.0;
      c->thetadot[l][j] = ht && thd ? thd[k] : 0.0;
      if (hv)
        c->mode[l][j] = BB_CTRL_VOLTAGE;
      else if (ht)
        c->mode[l][j] = interpolate ? BB_CTRL_INTERPOLATED : BB_CTRL_SETPOINT;
      else
        c->mode[l][j] = keep_trajectory && c->mode[l][j] == BB_CTRL_TRAJECTORY ? BB_CTRL_TRAJECTORY
                                                                               : BB_CTRL_BUILTIN;
    }
  *out = copy;
  return 0;
}

/* set_control(voltage, theta_desired, thetadot_desired, interpolate) */
static PyObject *simobj_set_control(BBSimObject *self, PyObject *args) {
  PyObject *ov, *oth, *othd;
  PyArrayObject *v = NULL, *th = NULL, *thd = NULL;
  int interpolate, rc = -1;
  if (!PyArg_ParseTuple(args, "OOOp", &ov, &oth, &othd, &interpolate) || simobj_ready(self) < 0)
    return NULL;
  if (parse23(ov, "voltage", &v) == 0 && parse23(oth, "theta_desired", &th) == 0 &&
      parse23(othd, "thetadot_desired", &thd) == 0)
    rc = fill_ctrl(bb_sim_data_ctrl(self->d), v ? (const double *)PyArray_DATA(v) : NULL,
                   th ? (const double *)PyArray_DATA(th) : NULL,
                   thd ? (const double *)PyArray_DATA(thd) : NULL, interpolate, 1);
  Py_XDECREF(v);
  Py_XDECREF(th);
  Py_XDECREF(thd);
  if (rc < 0) return NULL;
  Py_RETURN_NONE;
}

/* set_trajectory(t, theta (n x 6), period, mask (6 ints: 1 follows it)) or set_trajectory(None) */
static PyObject *simobj_set_trajectory(BBSimObject *self, PyObject *args) {
  PyObject *ot, *oth = Py_None, *omask = Py_None;
  PyArrayObject *t = NULL, *th = NULL, *mask = NULL;
  double period = 0.0;
  bb_sim_trajectory *tr = NULL;
  PyObject *cap = NULL;
  bb_sim_ctrl *c;
  char msg[BBPY_ERRLEN];
  int l, j;
  if (!PyArg_ParseTuple(args, "O|OdO", &ot, &oth, &period, &omask) || simobj_ready(self) < 0)
    return NULL;
  c = bb_sim_data_ctrl(self->d);
  if (ot != Py_None) {
    t = bbpy_as_double_array(ot, "trajectory t");
    th = t ? bbpy_as_double_array(oth, "trajectory theta_desired") : NULL;
    mask = th ? (PyArrayObject *)PyArray_FROM_OTF(omask, NPY_INT, NPY_ARRAY_IN_ARRAY) : NULL;
    if (mask == NULL || PyArray_SIZE(mask) != BB_NMOTOR ||
        PyArray_SIZE(th) != PyArray_SIZE(t) * BB_NMOTOR) {
      if (!PyErr_Occurred())
        PyErr_SetString(PyExc_ValueError, "trajectory: theta_desired must have shape (len(t), 2, 3)");
      goto fail;
    }
    tr = bb_sim_trajectory_create((int)PyArray_SIZE(t), (const double *)PyArray_DATA(t),
                                  (const double *)PyArray_DATA(th), period, msg, sizeof msg);
    if (tr == NULL) {
      PyErr_Format(PyExc_ValueError, "trajectory: %s", msg);
      goto fail;
    }
    if ((cap = PyCapsule_New(tr, "bb_sim_trajectory", trajectory_capsule_free)) == NULL) {
      bb_sim_trajectory_free(tr);
      goto fail;
    }
  }
  for (l = 0; l < BB_NLEG; l++)
    for (j = 0; j < BB_NJOINT; j++)
      if (tr && ((const int *)PyArray_DATA(mask))[BB_NJOINT * l + j])
        c->mode[l][j] = BB_CTRL_TRAJECTORY;
      else if (c->mode[l][j] == BB_CTRL_TRAJECTORY)
        c->mode[l][j] = BB_CTRL_BUILTIN;
  c->trajectory = tr;
  /* The old table may still be the front's until the next step restarts with the new one: the
   * step starts anew at once, so it can go. */
  bb_sim_forward(&self->m, self->d);
  Py_XSETREF(self->traj, cap);
  Py_XDECREF(t);
  Py_XDECREF(th);
  Py_XDECREF(mask);
  Py_RETURN_NONE;
fail:
  Py_XDECREF(t);
  Py_XDECREF(th);
  Py_XDECREF(mask);
  return NULL;
}

/* set_stop(t) */
static PyObject *simobj_set_stop(BBSimObject *self, PyObject *args) {
  double t;
  if (!PyArg_ParseTuple(args, "d", &t) || simobj_ready(self) < 0) return NULL;
  if (bb_sim_set_stop(self->d, t) != BB_OK) {
    PyErr_SetString(PyExc_ValueError, "stop: must not be NaN");
    return NULL;
  }
  Py_RETURN_NONE;
}

/* observe() -> dict of the channel groups at the current instant */
static PyObject *simobj_observe(BBSimObject *self, PyObject *noargs) {
  double row[1024];
  PyObject *d;
  Py_ssize_t g, n;
  (void)noargs;
  if (simobj_ready(self) < 0) return NULL;
  if (bb_sim_nchannel() > 1024) {
    PyErr_SetString(PyExc_RuntimeError, "observe: too many channels");
    return NULL;
  }
  bb_sim_read(&self->m, self->d, row);
  d = PyDict_New();
  n = PyTuple_GET_SIZE(self->groups);
  for (g = 0; d && g < n; g++) {
    PyObject *item = PyTuple_GET_ITEM(self->groups, g), *v;
    const long first = PyLong_AsLong(PyTuple_GET_ITEM(item, 1));
    const long rows = PyLong_AsLong(PyTuple_GET_ITEM(item, 2)), cols = PyLong_AsLong(PyTuple_GET_ITEM(item, 3));
    if (rows == 1 && cols == 1) {
      v = PyFloat_FromDouble(row[first]);
    } else {
      const npy_intp dims[2] = {rows, cols};
      v = bbpy_array_copy(2, dims, row + first);
    }
    if (v == NULL || PyDict_SetItem(d, PyTuple_GET_ITEM(item, 0), v) < 0) Py_CLEAR(d);
    Py_XDECREF(v);
  }
  return d;
}

static PyObject *simobj_get_time(BBSimObject *self, void *closure) {
  (void)closure;
  if (self->d == NULL) return PyFloat_FromDouble(NAN);
  return PyFloat_FromDouble(bb_sim_data_time(self->d));
}

static PyObject *simobj_get_state(BBSimObject *self, void *closure) {
  const npy_intp n = self->m.nstate;
  (void)closure;
  if (simobj_ready(self) < 0) return NULL;
  return bbpy_array_copy(1, &n, bb_sim_data_state(self->d));
}

/* result() -> dict as sim_run's: the rows so far, metrics, set-points, final state */
static PyObject *simobj_result(BBSimObject *self, PyObject *noargs) {
  bb_sim_metrics me;
  PyObject *r, *rows;
  const npy_intp n = self->m.nstate;
  (void)noargs;
  if (simobj_ready(self) < 0) return NULL;
  bb_sim_data_metrics(&self->m, self->d, &me);
  if (self->buf) {
    rows = PySequence_GetSlice((PyObject *)self->buf, 0, (Py_ssize_t)self->nwritten);
    if (rows) Py_SETREF(rows, PyArray_NewCopy((PyArrayObject *)rows, NPY_CORDER));
  } else {
    const npy_intp dims[2] = {0, bb_sim_nchannel()};
    rows = PyArray_ZEROS(2, dims, NPY_DOUBLE, 0);
  }
  r = PyDict_New();
  if (r == NULL || bbpy_set_item(r, "data", rows) < 0 ||
      bbpy_set_item(r, "metrics", bbpy_metrics_dict(&me)) < 0 ||
      bbpy_set_item(r, "theta_stretched", matrix23(&self->m.theta_stretched[0][0])) < 0 ||
      bbpy_set_item(r, "theta_bent", matrix23(&self->m.theta_bent[0][0])) < 0 ||
      bbpy_set_item(r, "clamped_stretched", imatrix23(&self->m.clamped_stretched[0][0])) < 0 ||
      bbpy_set_item(r, "clamped_bent", imatrix23(&self->m.clamped_bent[0][0])) < 0 ||
      bbpy_set_item(r, "x_end", bbpy_array_copy(1, &n, bb_sim_data_state(self->d))) < 0) {
    Py_XDECREF(r);
    return NULL;
  }
  return r;
}

/* builtin_reference(t) -> (theta, thetadot), each (2, 3): the built-in motion at time t */
static PyObject *simobj_builtin_reference(BBSimObject *self, PyObject *args) {
  double t, th[BB_NLEG][BB_NJOINT], thd[BB_NLEG][BB_NJOINT];
  if (!PyArg_ParseTuple(args, "d", &t) || simobj_ready(self) < 0) return NULL;
  if (check_time(t) < 0) return NULL;
  if (bb_sim_builtin_reference(&self->m, t, th, thd) != BB_OK) {
    char msg[BBPY_ERRLEN];
    snprintf(msg, sizeof msg, "t: must lie within +-%g s, the longest run of this model "
             "(got %g)", bb_sim_max_duration(&self->m), t);
    PyErr_SetString(PyExc_ValueError, msg);
    return NULL;
  }
  return Py_BuildValue("(NN)", matrix23(&th[0][0]), matrix23(&thd[0][0]));
}

/* copy() -> a new Simulator at the same instant with its own data block (a memcpy of the
 * block, the documented checkpoint), its own copy of the rows written so far, and the same
 * trajectory table (read-only, shared). Stepping either leaves the other unchanged. */
static PyObject *simobj_copy(BBSimObject *self, PyObject *noargs) {
  BBSimObject *c;
  char msg[BBPY_ERRLEN];
  (void)noargs;
  if (simobj_ready(self) < 0) return NULL;
  c = (BBSimObject *)Py_TYPE(self)->tp_alloc(Py_TYPE(self), 0);
  if (c == NULL) return NULL;
  c->m = self->m;
  if ((c->d = bb_sim_data_create(&c->m, msg, sizeof msg)) == NULL) {
    Py_DECREF(c);
    bbpy_raise(BB_ERR_INVALID, "", msg);
    return NULL;
  }
  memcpy(c->d, self->d, bb_sim_data_size());
  /* What the block points to: the trajectory (shared), callbacks (none between calls: the
   * progress shim is installed per advance), the output buffer (the copy's own below). */
  bb_sim_set_progress(c->d, NULL, NULL);
  Py_XINCREF(self->traj);
  c->traj = self->traj;
  Py_INCREF(self->groups);
  c->groups = self->groups;
  c->rate = self->rate;
  c->max_bytes = self->max_bytes;
  c->nwritten = self->nwritten;
  c->cap = self->cap;
  if (self->buf) {
    bb_sim_output out;
    if ((c->buf = (PyArrayObject *)PyArray_NewCopy(self->buf, NPY_CORDER)) == NULL) {
      Py_DECREF(c);
      return NULL;
    }
    out.rate = c->rate;
    out.buffer = (double *)PyArray_DATA(c->buf);
    out.capacity = c->cap;
    out.nwritten = &c->nwritten;
    if (bb_sim_set_output(c->d, &out) != BB_OK) {
      Py_DECREF(c);
      PyErr_SetString(PyExc_RuntimeError, "Simulator: the output buffer was refused");
      return NULL;
    }
  }
  return (PyObject *)c;
}

static PyObject *simobj_deepcopy(BBSimObject *self, PyObject *memo) {
  (void)memo;
  return simobj_copy(self, NULL);
}

static PyObject *simobj_reduce(BBSimObject *self, PyObject *noargs) {
  (void)self;
  (void)noargs;
  PyErr_SetString(PyExc_TypeError,
                  "Simulator: cannot be pickled (it holds a C data block). Within a process, "
                  "copy.copy(sim) is a checkpoint that can be resumed; across processes, pickle "
                  "sim.config and the control inputs, and step a new Simulator to the same time "
                  "(the same inputs give the same states, bit for bit)");
  return NULL;
}

static PyMethodDef simobj_methods[] = {
    {"copy", (PyCFunction)simobj_copy, METH_NOARGS, "copy() -> an independent Simulator"},
    {"reserve", (PyCFunction)simobj_reserve_py, METH_VARARGS,
     "reserve(t_end): room for the output up to t_end (the size checked)"},
    {"__copy__", (PyCFunction)simobj_copy, METH_NOARGS, "copy.copy: see copy()"},
    {"__deepcopy__", (PyCFunction)simobj_deepcopy, METH_O, "copy.deepcopy: see copy()"},
    {"__reduce__", (PyCFunction)simobj_reduce, METH_NOARGS, "refused: see the message"},
    {"__reduce_ex__", (PyCFunction)simobj_reduce, METH_O, "refused: see the message"},
    {"reset", (PyCFunction)simobj_reset, METH_VARARGS, "reset(x0=None)"},
    {"advance", (PyCFunction)simobj_advance, METH_VARARGS,
     "advance(t, progress=None) -> (rc, code, message)"},
    {"set_control", (PyCFunction)simobj_set_control, METH_VARARGS,
     "set_control(voltage, theta_desired, thetadot_desired, interpolate)"},
    {"set_trajectory", (PyCFunction)simobj_set_trajectory, METH_VARARGS,
     "set_trajectory(t, theta, period, mask) or set_trajectory(None)"},
    {"set_stop", (PyCFunction)simobj_set_stop, METH_VARARGS, "set_stop(t)"},
    {"observe", (PyCFunction)simobj_observe, METH_NOARGS, "observe() -> dict"},
    {"result", (PyCFunction)simobj_result, METH_NOARGS, "result() -> dict"},
    {"builtin_reference", (PyCFunction)simobj_builtin_reference, METH_VARARGS,
     "builtin_reference(t) -> (theta, thetadot)"},
    {NULL, NULL, 0, NULL}};

static PyObject *simobj_get_max_duration(BBSimObject *self, void *closure) {
  (void)closure;
  return PyFloat_FromDouble(bb_sim_max_duration(&self->m));
}

static PyGetSetDef simobj_getset[] = {
    {"max_duration", (getter)simobj_get_max_duration, NULL, "bb_sim_max_duration [s]", NULL},
    {"time", (getter)simobj_get_time, NULL, "current time [s]", NULL},
    {"state", (getter)simobj_get_state, NULL, "a copy of the current state", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyTypeObject BBSim_Type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "biobiped._core.Simulator",
    .tp_basicsize = sizeof(BBSimObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A model and one bb_sim_data block (C core); use biobiped.Simulator.",
    .tp_methods = simobj_methods,
    .tp_getset = simobj_getset,
    .tp_init = (initproc)simobj_init,
    .tp_new = PyType_GenericNew,
    .tp_dealloc = (destructor)simobj_dealloc,
};

static PyMethodDef sim_methods[] = {
    {"sim_fields", (PyCFunction)sim_fields, METH_NOARGS,
     "The simulation model's fields: (name, kind, rows, cols, unit, doc)."},
    {"sim_field_rules", (PyCFunction)sim_field_rules, METH_NOARGS,
     "Each field's range and model-file path: (name, rule, lo, hi, json)."},
    {"sim_channels", (PyCFunction)sim_channels, METH_NOARGS, "Output channels: (name, unit)."},
    {"sim_channel_groups", (PyCFunction)sim_channel_groups, METH_NOARGS,
     "Channel groups: (name, alias, unit, doc, rows, cols, first channel)."},
    {"sim_options", (PyCFunction)sim_options, METH_NOARGS,
     "Named values of the option fields: (field, name, value, doc)."},
    {"sim_defaults", (PyCFunction)(void (*)(void))sim_defaults, METH_VARARGS | METH_KEYWORDS,
     "sim_defaults(experiment, preset=None) -> fields dict"},
    {"sim_run", (PyCFunction)(void (*)(void))sim_run, METH_VARARGS | METH_KEYWORDS,
     "sim_run(fields, legs, duration, rate, x0=None, progress=None) -> dict"},
    {"sim_run_many", (PyCFunction)(void (*)(void))sim_run_many, METH_VARARGS | METH_KEYWORDS,
     "sim_run_many(items, duration, rate, threads, progress=None) -> list of dicts or errors"},
    {"sim_state", (PyCFunction)sim_state, METH_VARARGS,
     "sim_state(fields, legs) -> (initial state, state names)"},
    {"sim_energy", (PyCFunction)sim_energy, METH_VARARGS,
     "sim_energy(fields, legs, x) -> mechanical energy [J]"},
    {NULL, NULL, 0, NULL}};

int bbpy_sim_init(PyObject *module) {
  if (PyType_Ready(&BBSim_Type) < 0) return -1;
  Py_INCREF(&BBSim_Type);
  if (PyModule_AddObject(module, "Simulator", (PyObject *)&BBSim_Type) < 0) {
    Py_DECREF(&BBSim_Type);
    return -1;
  }
  return PyModule_AddFunctions(module, sim_methods);
}
