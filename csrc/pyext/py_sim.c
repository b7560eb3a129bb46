/*
 * Simulator bindings of biobiped._core (docs/simulator.md; the Python API is biobiped.sim).
 *
 *   sim_fields()                      the model's field table: (name, kind, rows, cols, unit, doc)
 *   sim_channels()                    output channels: (name, unit)
 *   sim_channel_groups()              channel groups: (name, alias, unit, doc, rows, cols, first)
 *   sim_defaults(experiment, preset)  (fields dict, legs) of an experiment
 *   sim_run(fields, legs, duration, rate, x0, progress) -> dict with rc, message, data,
 *       metrics, setpoints: the run happens without the GIL; progress(t, t_end) is called
 *       about ten times a second of wall time, and Ctrl-C stops the run cleanly.
 */
#include <string.h>
#include <time.h>

#include "py_common.h"

#define ERRLEN 512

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
    long x;
    if (PyFloat_Check(v) || !PyNumber_Check(v)) {
      PyErr_Format(PyExc_TypeError, "%s: expected an int, got %s", f->name, Py_TYPE(v)->tp_name);
      return -1;
    }
    x = PyLong_AsLong(v);
    if (x == -1 && PyErr_Occurred()) {
      PyErr_Clear();
      PyErr_Format(PyExc_TypeError, "%s: expected an int, got %s", f->name, Py_TYPE(v)->tp_name);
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

static PyObject *sim_fields(PyObject *self, PyObject *noargs) {
  PyObject *list = PyList_New(0);
  int i;
  (void)self;
  (void)noargs;
  if (list == NULL) return NULL;
  for (i = 0; i < bb_sim_nfield(); i++) {
    const bb_sim_field *f = bb_sim_field_at(i);
    if (bbpy_append(list, Py_BuildValue("(sCiiss)", f->name, f->kind, f->rows, f->cols, f->unit,
                                        f->doc)) < 0) {
      Py_DECREF(list);
      return NULL;
    }
  }
  return list;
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

static PyObject *model_fields_dict(const bb_sim_model *m) {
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
  char msg[ERRLEN];
  (void)self;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "i|O", kw, &experiment, &pd)) return NULL;
  if (bbpy_preset_from_dict(pd, &p) < 0) return NULL;
  if ((rc = bb_sim_default(&m, experiment, &p, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    return NULL;
  }
  return model_fields_dict(&m);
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

/* Called from the run without the GIL: take it about every 0.1 s of wall time to look for
 * Ctrl-C and to report progress. */
static int progress_shim(void *vctx, double t, double t_end) {
  progress_ctx *c = (progress_ctx *)vctx;
  PyGILState_STATE g;
  const double now = wall_now();
  int stop = 0;
  if (now < c->next_wall) return 0;
  c->next_wall = now + 0.1;
  g = PyGILState_Ensure();
  if (PyErr_CheckSignals() < 0) {
    stop = 1;
    c->interrupted = 1;
  } else if (c->callback) {
    PyObject *r = PyObject_CallFunction(c->callback, "dd", t, t_end);
    if (r == NULL) {
      stop = 1;
      c->interrupted = 1;
    } else {
      stop = PyObject_IsTrue(r) == 1; /* a true return value stops the run */
      Py_DECREF(r);
    }
  }
  PyGILState_Release(g);
  return stop;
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

PyObject *bbpy_metrics_dict(const bb_sim_metrics *me) {
  PyObject *d = PyDict_New();
  if (d == NULL) return NULL;
  if (set_double_item(d, "t_end", me->t_end) < 0 ||
      bbpy_set_item(d, "nsteps", PyLong_FromLong(me->nsteps)) < 0 ||
      bbpy_set_item(d, "nrejected", PyLong_FromLong(me->nrejected)) < 0 ||
      bbpy_set_item(d, "nrhs", PyLong_FromLong(me->nrhs)) < 0 ||
      bbpy_set_item(d, "energy_motors", matrix23(&me->energy[0][0])) < 0 ||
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
  char msg[ERRLEN];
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

static PyObject *sim_run(PyObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"fields", "legs", "duration", "rate", "x0", "progress", NULL};
  PyObject *fields, *legs, *ox0 = Py_None, *cb = Py_None, *result = NULL, *data = NULL;
  double duration, rate;
  bb_sim_model m;
  bb_sim_metrics me;
  bb_sim_output out;
  progress_ctx pc;
  double x0[BB_SIM_MAXSTATE], x_end[BB_SIM_MAXSTATE];
  size_t nwritten = 0, cap = 0;
  char msg[ERRLEN];
  int rc, nch = bb_sim_nchannel(), have_x0 = 0;
  (void)self;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOdd|OO", kw, &fields, &legs, &duration, &rate,
                                   &ox0, &cb))
    return NULL;
  if (!(duration > 0.0) || !isfinite(duration)) {
    PyErr_Format(PyExc_ValueError, "duration: must be a finite number of seconds > 0 (got %R)",
                 PyTuple_GET_ITEM(args, 2));
    return NULL;
  }
  if (!(rate >= 0.0) || !isfinite(rate) || duration * rate > 5e7) {
    PyErr_SetString(PyExc_ValueError, "rate: must be >= 0 Hz and give at most 5e7 samples");
    return NULL;
  }
  if (bbpy_model_from_python(fields, legs, &m) < 0) return NULL;
  if (ox0 != Py_None) {
    PyArrayObject *a = bbpy_as_double_array(ox0, "x0");
    if (a == NULL) return NULL;
    if (PyArray_SIZE(a) != m.nstate) {
      PyErr_Format(PyExc_ValueError, "x0: expected %d state values, got %zd", m.nstate,
                   (Py_ssize_t)PyArray_SIZE(a));
      Py_DECREF(a);
      return NULL;
    }
    if (bbpy_check_finite(a, "x0") < 0) {
      Py_DECREF(a);
      return NULL;
    }
    memcpy(x0, PyArray_DATA(a), (size_t)m.nstate * sizeof(double));
    Py_DECREF(a);
    have_x0 = 1;
  }
  if (rate > 0.0) cap = (size_t)(duration * rate + 1e-9) + 1;
  {
    npy_intp dims[2];
    dims[0] = (npy_intp)cap;
    dims[1] = nch;
    data = PyArray_ZEROS(2, dims, NPY_DOUBLE, 0);
    if (data == NULL) return NULL;
  }
  out.rate = rate;
  out.buffer = (double *)PyArray_DATA((PyArrayObject *)data);
  out.capacity = cap;
  out.nwritten = &nwritten;
  pc.callback = cb == Py_None ? NULL : cb;
  pc.next_wall = wall_now() + 0.1;
  pc.interrupted = 0;
  msg[0] = '\0';
  Py_BEGIN_ALLOW_THREADS;
  rc = bb_sim_run(&m, have_x0 ? x0 : NULL, duration, rate > 0.0 ? &out : NULL, &me, x_end,
                  progress_shim, &pc, msg, sizeof msg);
  Py_END_ALLOW_THREADS;
  if (pc.interrupted && PyErr_Occurred()) {
    Py_DECREF(data);
    return NULL; /* KeyboardInterrupt or the progress callback's exception */
  }
  result = PyDict_New();
  if (result == NULL) goto fail;
  {
    /* Keep only the rows written. */
    PyObject *rows = PySequence_GetSlice(data, 0, (Py_ssize_t)nwritten);
    if (bbpy_set_item(result, "data", rows) < 0) goto fail;
  }
  if (bbpy_set_item(result, "rc", PyLong_FromLong(rc)) < 0 ||
      bbpy_set_item(result, "code", PyUnicode_FromString(bb_result_name(rc))) < 0 ||
      bbpy_set_item(result, "message", PyUnicode_FromString(msg)) < 0 ||
      bbpy_set_item(result, "metrics", bbpy_metrics_dict(&me)) < 0 ||
      bbpy_set_item(result, "theta_stretched", matrix23(&m.theta_stretched[0][0])) < 0 ||
      bbpy_set_item(result, "theta_bent", matrix23(&m.theta_bent[0][0])) < 0 ||
      bbpy_set_item(result, "clamped_stretched", imatrix23(&m.clamped_stretched[0][0])) < 0 ||
      bbpy_set_item(result, "clamped_bent", imatrix23(&m.clamped_bent[0][0])) < 0)
    goto fail;
  {
    const npy_intp n = m.nstate;
    if (bbpy_set_item(result, "x_end", bbpy_array_copy(1, &n, x_end)) < 0) goto fail;
  }
  Py_DECREF(data);
  return result;
fail:
  Py_XDECREF(result);
  Py_XDECREF(data);
  return NULL;
}

/* sim_state(fields, legs) -> (initial state, state names): for tests and custom runs. */
static PyObject *sim_state(PyObject *self, PyObject *args) {
  PyObject *fields, *legs, *names = NULL;
  bb_sim_model m;
  npy_intp n;
  PyArrayObject *x;
  char msg[ERRLEN];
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

static PyMethodDef sim_methods[] = {
    {"sim_fields", (PyCFunction)sim_fields, METH_NOARGS,
     "The simulation model's fields: (name, kind, rows, cols, unit, doc)."},
    {"sim_channels", (PyCFunction)sim_channels, METH_NOARGS, "Output channels: (name, unit)."},
    {"sim_channel_groups", (PyCFunction)sim_channel_groups, METH_NOARGS,
     "Channel groups: (name, alias, unit, doc, rows, cols, first channel)."},
    {"sim_defaults", (PyCFunction)(void (*)(void))sim_defaults, METH_VARARGS | METH_KEYWORDS,
     "sim_defaults(experiment, preset=None) -> fields dict"},
    {"sim_run", (PyCFunction)(void (*)(void))sim_run, METH_VARARGS | METH_KEYWORDS,
     "sim_run(fields, legs, duration, rate, x0=None, progress=None) -> dict"},
    {"sim_state", (PyCFunction)sim_state, METH_VARARGS,
     "sim_state(fields, legs) -> (initial state, state names)"},
    {"sim_energy", (PyCFunction)sim_energy, METH_VARARGS,
     "sim_energy(fields, legs, x) -> mechanical energy [J]"},
    {NULL, NULL, 0, NULL}};

int bbpy_sim_init(PyObject *module) { return PyModule_AddFunctions(module, sim_methods); }
