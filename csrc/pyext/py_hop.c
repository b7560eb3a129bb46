/*
 * The hop-energy problem's binding (include/biobiped/hop.h; the Python API is
 * biobiped.design.optimize_hop_energy).
 *
 *   hop_optimize(fields, legs, names, lower, upper, x0, duration, limits, options) -> dict
 *       limits = (duty_max, clearance_min, voltage_max), each a float, or None for the
 *       default: the start design's own duty factor (largest of the legs) and ground
 *       clearance (smallest), and the model's voltage_limit. Every simulation, the start's
 *       and the answer's fresh one included, runs with the GIL released. The dict is
 *       bbpy_opt_run's plus: limits, failure_objective, start_metrics, answer_metrics,
 *       answer_objective, answer_constraints, answer_code, answer_message.
 *   hop_variables() -> every valid variable name, e.g. "gas.k"
 */
#include <string.h>

#include "py_design.h"

/* The start design's own duty factor is the default limit; one that never touches the ground
 * (after metrics_skip) gives none to keep. The multi-start (design/hop_problem.py) says the
 * same. */
#define NO_STANCE                                                                           \
  "duty_max: the start design never touches the ground in the run (duty factor 0), so it "  \
  "gives no duty-factor limit to keep; set duty_max (1: none), or a longer duration"

static int real_or_none(PyObject *v, const char *name, double *out, int *given) {
  *given = 0;
  if (v == Py_None) return 0;
  *out = PyFloat_AsDouble(v);
  if (*out == -1.0 && PyErr_Occurred()) {
    PyErr_Format(PyExc_TypeError, "%s: expected a number or None, got %s", name,
                 Py_TYPE(v)->tp_name);
    return -1;
  }
  *given = 1;
  return 0;
}

/* n doubles from a sequence; errors name the argument. Not checked for finiteness here:
 * bb_hop_setup refuses bounds and a start that are not finite. */
static int doubles(PyObject *obj, const char *name, double *out, size_t n) {
  PyObject *seq = PySequence_Fast(obj, name);
  Py_ssize_t i;
  if (seq == NULL) return -1;
  if ((size_t)PySequence_Fast_GET_SIZE(seq) != n) {
    PyErr_Format(PyExc_ValueError, "%s: expected %zu values, got %zd", name, n,
                 PySequence_Fast_GET_SIZE(seq));
    Py_DECREF(seq);
    return -1;
  }
  for (i = 0; i < (Py_ssize_t)n; i++) {
    out[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, i));
    if (out[i] == -1.0 && PyErr_Occurred()) {
      Py_DECREF(seq);
      return -1;
    }
  }
  Py_DECREF(seq);
  return 0;
}

/* The design variables named by the sequence names into h (h->n, h->var). 0 or -1. */
static int parse_vars(PyObject *names, bb_hop *h) {
  char msg[BBPY_ERRLEN] = "";
  PyObject *seq = PySequence_Fast(names, "vary: expected a sequence of names");
  Py_ssize_t n, j;
  int rc;
  if (seq == NULL) return -1;
  n = PySequence_Fast_GET_SIZE(seq);
  if (n > BB_HOP_MAXVAR) {
    PyErr_Format(PyExc_ValueError, "vary: %zd variables, at most %d", n, (int)BB_HOP_MAXVAR);
    Py_DECREF(seq);
    return -1;
  }
  h->n = (size_t)n;
  for (j = 0; j < n; j++) {
    PyObject *item = PySequence_Fast_GET_ITEM(seq, j);
    const char *name = PyUnicode_Check(item) ? PyUnicode_AsUTF8(item) : NULL;
    if (name == NULL) {
      PyErr_Format(PyExc_TypeError, "vary[%zd]: expected a name like 'gas.k', got %s", j,
                   Py_TYPE(item)->tp_name);
      Py_DECREF(seq);
      return -1;
    }
    if ((rc = bb_hop_var_parse(name, &h->var[j], msg, sizeof msg)) != BB_OK) {
      bbpy_raise(rc, "vary: ", msg);
      Py_DECREF(seq);
      return -1;
    }
  }
  Py_DECREF(seq);
  return 0;
}

/* A fresh simulation of the answer d["x"], independent of the optimizer's record, and the
 * problem's limits and start, into the result dict d. 0 or -1. */
static int add_answer(PyObject *d, const bb_hop *h, bb_hop_point *answer) {
  char msg[BBPY_ERRLEN] = "";
  double xa[BB_HOP_MAXVAR];
  PyArrayObject *xarr = (PyArrayObject *)PyDict_GetItemString(d, "x");
  int rc;
  memcpy(xa, PyArray_DATA(xarr), h->n * sizeof(double));
  Py_BEGIN_ALLOW_THREADS;
  rc = bb_hop_measure(h, xa, answer, msg, sizeof msg);
  Py_END_ALLOW_THREADS;
  if (rc != BB_OK) {
    bbpy_raise(rc, "answer: ", msg);
    return -1;
  }
  if (bbpy_set_item(d, "limits", Py_BuildValue("(ddd)", h->duty_max, h->clearance_min,
                                               h->voltage_max)) < 0 ||
      bbpy_set_item(d, "failure_objective", PyFloat_FromDouble(h->failure_objective)) < 0 ||
      bbpy_set_item(d, "start_metrics", bbpy_metrics_dict(&h->start.metrics)) < 0 ||
      bbpy_set_item(d, "answer_metrics", bbpy_metrics_dict(&answer->metrics)) < 0 ||
      bbpy_set_item(d, "answer_objective", PyFloat_FromDouble(answer->f)) < 0 ||
      bbpy_set_item(d, "answer_constraints", Py_BuildValue("(ddd)", answer->c[0],
                                                           answer->c[1], answer->c[2])) < 0 ||
      bbpy_set_item(d, "answer_code", PyUnicode_FromString(bb_result_name(answer->rc))) < 0 ||
      bbpy_set_item(d, "answer_message", PyUnicode_FromString(answer->rc == BB_OK ? "" : msg)) < 0)
    return -1;
  return 0;
}

static PyObject *hop_optimize(PyObject *self, PyObject *args) {
  PyObject *fields, *legs, *names, *lower, *upper, *x0, *limits, *options;
  PyObject *d = NULL, *lim[3];
  double duration, x0v[BB_HOP_MAXVAR], lim_v[3] = {0, 0, 0};
  int given[3], rc, objective = -1;
  char msg[BBPY_ERRLEN] = "";
  bb_sim_model model;
  bb_hop *h = NULL;
  bb_hop_point *answer = NULL;
  bb_opt_problem p;
  Py_ssize_t j;
  (void)self;
  if (!PyArg_ParseTuple(args, "OOOOOOdOO|i", &fields, &legs, &names, &lower, &upper, &x0,
                        &duration, &limits, &options, &objective))
    return NULL;
  if (bbpy_model_from_python(fields, legs, &model) < 0) return NULL;
  if (!PyTuple_Check(limits) || PyTuple_GET_SIZE(limits) != 3) {
    PyErr_SetString(PyExc_TypeError, "limits: expected (duty_max, clearance_min, voltage_max)");
    return NULL;
  }
  for (j = 0; j < 3; j++) lim[j] = PyTuple_GET_ITEM(limits, j);
  if (real_or_none(lim[0], "duty_max", &lim_v[0], &given[0]) < 0 ||
      real_or_none(lim[1], "clearance_min", &lim_v[1], &given[1]) < 0 ||
      real_or_none(lim[2], "voltage_max", &lim_v[2], &given[2]) < 0)
    return NULL;
  h = (bb_hop *)PyMem_Malloc(sizeof *h);
  answer = (bb_hop_point *)PyMem_Malloc(sizeof *answer);
  if (h == NULL || answer == NULL) {
    PyErr_NoMemory();
    goto done;
  }
  bb_hop_init(h, &model, NULL, 0);
  h->duration = duration;
  h->objective = objective;
  if (parse_vars(names, h) < 0) goto done;
  if (doubles(lower, "lower", h->lower, h->n) < 0 ||
      doubles(upper, "upper", h->upper, h->n) < 0 || doubles(x0, "x0", x0v, h->n) < 0)
    goto done;
  if (given[0]) h->duty_max = lim_v[0];
  if (given[1]) h->clearance_min = lim_v[1];
  if (given[2]) h->voltage_max = lim_v[2];
  Py_BEGIN_ALLOW_THREADS;
  rc = bb_hop_setup(h, x0v, msg, sizeof msg);
  Py_END_ALLOW_THREADS;
  if (rc != BB_OK) {
    bbpy_raise(rc == BB_ERR_DIVERGED || rc == BB_ERR_STEPSIZE ? BB_ERR_INVALID : rc, "", msg);
    goto done;
  }
  if (!given[0]) h->duty_max = bb_hop_duty(&h->start.metrics);
  if (!given[1]) h->clearance_min = bb_hop_clearance(&h->start.metrics);
  if (!given[0] && !(h->duty_max > 0.0)) {
    PyErr_SetString(PyExc_ValueError, NO_STANCE);
    goto done;
  }
  if ((rc = bb_hop_problem(h, &p, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    goto done;
  }
  d = bbpy_opt_run(&p, x0v, options, 1, NULL);
  if (d == NULL) goto done;
  if (add_answer(d, h, answer) < 0) Py_CLEAR(d);
done:
  PyMem_Free(h);
  PyMem_Free(answer);
  return d;
}

static PyObject *hop_variables(PyObject *self, PyObject *noargs) {
  PyObject *out = PyList_New(0);
  int s, p;
  (void)self;
  (void)noargs;
  if (out == NULL) return NULL;
  for (s = 0; s < BB_NSTRUCT; s++)
    for (p = 0; p < BB_BIART_NPARAM; p++) {
      bb_hop_var v;
      char name[32];
      v.structure = s;
      v.param = p;
      if (bb_hop_var_name(&v, name, sizeof name) != BB_OK) continue;
      if (bb_hop_var_parse(name, &v, NULL, 0) != BB_OK) continue; /* not a variable */
      if (bbpy_append(out, PyUnicode_FromString(name)) < 0) {
        Py_DECREF(out);
        return NULL;
      }
    }
  return out;
}

static PyMethodDef hop_methods[] = {
    {"hop_optimize", (PyCFunction)hop_optimize, METH_VARARGS,
     "hop_optimize(fields, legs, names, lower, upper, x0, duration, limits, options) -> dict "
     "(see biobiped.design.optimize_hop_energy)"},
    {"hop_variables", (PyCFunction)hop_variables, METH_NOARGS,
     "hop_variables() -> the design variables of the hop problem, e.g. 'gas.k'"},
    {NULL, NULL, 0, NULL}};

int bbpy_hop_init(PyObject *module) { return PyModule_AddFunctions(module, hop_methods); }
