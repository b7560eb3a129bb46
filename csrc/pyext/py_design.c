/*
 * Design-optimization bindings of biobiped._core (NLopt problems, docs/design.md).
 *
 *   fit(structure, quantity, q, b, target, weights, vary, lower, upper, x0, attach_radius,
 *       options) -> dict      the curve fit, pure C, run with the GIL released
 *   minimize(fun, x0, lower, upper, m, gradient, names, options) -> dict
 *                             any problem given as a Python callable
 *   opt_statuses() -> {code: (name, meaning)};  opt_algorithms() -> [(name, description)]
 *   param_names(kind) -> names of a structure kind's parameters (0 u-SEA, 1 passive, 2 biart)
 *
 * bbpy_opt_run (py_design.h) is the shared runner: options, history, progress, the result.
 */
#include <string.h>

#include "py_design.h"

void bbpy_exc_store(bbpy_exc *e) {
  if (e->type == NULL) {
    PyErr_Fetch(&e->type, &e->value, &e->tb);
  } else {
    PyErr_Clear();
  }
}

/* ---- the runner ------------------------------------------------------------------------------ */

/* What the progress callback of a run keeps: the history (grown with PyMem_Raw*, which needs
 * no GIL), the Python callable and the exception it may raise. */
typedef struct run_ctx {
  PyObject *progress;
  bbpy_exc exc;
  size_t n, m, len, cap;
  double *hx, *hf, *hc;
  int nomem;
  unsigned tick;
} run_ctx;

static int grow(run_ctx *c) {
  const size_t cap = c->cap ? 2 * c->cap : 64;
  double *hx = (double *)PyMem_RawRealloc(c->hx, cap * c->n * sizeof(double));
  double *hf, *hc;
  if (hx == NULL) return -1;
  c->hx = hx;
  hf = (double *)PyMem_RawRealloc(c->hf, cap * sizeof(double));
  if (hf == NULL) return -1;
  c->hf = hf;
  if (c->m > 0) {
    hc = (double *)PyMem_RawRealloc(c->hc, cap * c->m * sizeof(double));
    if (hc == NULL) return -1;
    c->hc = hc;
  }
  c->cap = cap;
  return 0;
}

/* After every evaluation: record it; call the Python progress callable, or every 256
 * evaluations at least look for Ctrl-C, both with the GIL taken for the moment. */
static int run_progress(const bb_opt_record *r, void *data) {
  run_ctx *c = (run_ctx *)data;
  int stop = 0;
  if (c->len == c->cap && grow(c) < 0) {
    c->nomem = 1;
    return 1;
  }
  memcpy(c->hx + c->len * c->n, r->x, c->n * sizeof(double));
  c->hf[c->len] = r->f;
  if (c->m > 0) memcpy(c->hc + c->len * c->m, r->c, c->m * sizeof(double));
  c->len++;
  if (c->progress != NULL || (++c->tick & 255u) == 0) {
    PyGILState_STATE g = PyGILState_Ensure();
    if (PyErr_CheckSignals() < 0) {
      bbpy_exc_store(&c->exc);
      stop = 1;
    } else if (c->progress != NULL) {
      PyObject *res = PyObject_CallFunction(c->progress, "nndddd" "d", (Py_ssize_t)r->index,
                                            (Py_ssize_t)r->budget, r->f, r->best_f, r->violation,
                                            r->best_violation, r->seconds);
      if (res == NULL || (stop = PyObject_IsTrue(res)) < 0) {
        bbpy_exc_store(&c->exc);
        stop = 1;
      }
      Py_XDECREF(res);
    }
    PyGILState_Release(g);
  }
  return stop;
}

/* Options: each key optional; unknown keys are refused. */
typedef struct run_options {
  const char *algorithm, *local_algorithm;
  double xtol_rel, ftol_rel, ftol_abs, stopval, maxtime, ctol;
  long long maxeval, seed, population;
  int set_xtol_rel, set_ftol_rel, set_ftol_abs, set_stopval, set_maxtime, set_ctol;
  int set_maxeval, set_seed, set_population;
  PyObject *progress;
} run_options;

static int opt_real(PyObject *v, const char *key, double *out, int *set) {
  if (v == Py_None) return 0;
  if (bbpy_parse_real(v, key, out) < 0) return -1;
  *set = 1;
  return 0;
}

static int opt_int(PyObject *v, const char *key, long long *out, int *set) {
  if (v == Py_None) return 0;
  if (!PyLong_Check(v) || PyBool_Check(v)) {
    PyErr_Format(PyExc_TypeError, "%s: expected an int, got %s", key, Py_TYPE(v)->tp_name);
    return -1;
  }
  *out = PyLong_AsLongLong(v);
  if (*out == -1 && PyErr_Occurred()) return -1;
  if (*out < 0) {
    PyErr_Format(PyExc_ValueError, "%s: must be >= 0 (got %lld)", key, *out);
    return -1;
  }
  *set = 1;
  return 0;
}

static int opt_str(PyObject *v, const char *key, const char **out) {
  if (v == Py_None) return 0;
  if (!PyUnicode_Check(v)) {
    PyErr_Format(PyExc_TypeError, "%s: expected an NLopt algorithm name (str), got %s", key,
                 Py_TYPE(v)->tp_name);
    return -1;
  }
  *out = PyUnicode_AsUTF8(v);
  return *out == NULL ? -1 : 0;
}

static int parse_options(PyObject *options, run_options *o) {
  Py_ssize_t pos = 0;
  PyObject *k, *v;
  memset(o, 0, sizeof *o);
  if (options == Py_None) return 0;
  if (!PyDict_Check(options)) {
    PyErr_SetString(PyExc_TypeError, "options: expected a dict");
    return -1;
  }
  while (PyDict_Next(options, &pos, &k, &v)) {
    const char *key = PyUnicode_Check(k) ? PyUnicode_AsUTF8(k) : NULL;
    int rc;
    if (key == NULL) {
      PyErr_SetString(PyExc_TypeError, "options: keys must be str");
      return -1;
    }
#define REAL(name)                                                                             \
  else if (strcmp(key, #name) == 0) rc = opt_real(v, key, &o->name, &o->set_##name);
#define INT(name)                                                                              \
  else if (strcmp(key, #name) == 0) rc = opt_int(v, key, &o->name, &o->set_##name);
    if (strcmp(key, "algorithm") == 0) rc = opt_str(v, key, &o->algorithm);
    else if (strcmp(key, "local_algorithm") == 0) rc = opt_str(v, key, &o->local_algorithm);
    REAL(xtol_rel) REAL(ftol_rel) REAL(ftol_abs) REAL(stopval) REAL(maxtime) REAL(ctol)
    INT(maxeval) INT(seed) INT(population)
    else if (strcmp(key, "progress") == 0) {
      if (v != Py_None && !PyCallable_Check(v)) {
        PyErr_Format(PyExc_TypeError, "progress: expected a callable or None, got %s",
                     Py_TYPE(v)->tp_name);
        return -1;
      }
      o->progress = v == Py_None ? NULL : v;
      rc = 0;
    } else {
      PyErr_Format(PyExc_TypeError, "unknown option '%s'", key);
      return -1;
    }
#undef REAL
#undef INT
    if (rc < 0) return -1;
  }
  return 0;
}

/* Apply parsed options to a handle; ValueError naming the option on a refusal. */
static int apply_options(bb_opt *h, const run_options *o) {
  char msg[BBPY_ERRLEN];
  int rc;
#define SET(flag, call, name)                                                                    \
  if (flag && (call) != BB_OK) {                                                               \
    PyErr_SetString(PyExc_ValueError, name ": must be a finite number >= 0");                  \
    return -1;                                                                                 \
  }
  if (o->algorithm && (rc = bb_opt_set_algorithm(h, o->algorithm, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    return -1;
  }
  if (o->local_algorithm &&
      (rc = bb_opt_set_local_algorithm(h, o->local_algorithm, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    return -1;
  }
  SET(o->set_xtol_rel, bb_opt_set_xtol_rel(h, o->xtol_rel), "xtol_rel")
  SET(o->set_ftol_rel, bb_opt_set_ftol_rel(h, o->ftol_rel), "ftol_rel")
  SET(o->set_ftol_abs, bb_opt_set_ftol_abs(h, o->ftol_abs), "ftol_abs")
  SET(o->set_maxtime, bb_opt_set_maxtime(h, o->maxtime), "maxtime")
  SET(o->set_ctol, bb_opt_set_ctol(h, o->ctol), "ctol")
#undef SET
  if (o->set_stopval && bb_opt_set_stopval(h, o->stopval) != BB_OK) {
    PyErr_SetString(PyExc_ValueError, "stopval: must be a number below +inf");
    return -1;
  }
  if (o->set_maxeval) bb_opt_set_maxeval(h, (size_t)o->maxeval);
  if (o->set_seed) bb_opt_set_seed(h, (unsigned long)o->seed);
  if (o->set_population) {
    if (o->population > 0xFFFFFFFFLL) {
      PyErr_SetString(PyExc_ValueError, "population: too large");
      return -1;
    }
    bb_opt_set_population(h, (unsigned)o->population);
  }
  return 0;
}

static PyObject *str_or_none(const char *s) {
  if (s == NULL) Py_RETURN_NONE;
  return PyUnicode_FromString(s);
}

PyObject *bbpy_opt_run(const bb_opt_problem *p, const double *x0, PyObject *options,
                       int release_gil, bbpy_exc *exc) {
  run_options opts;
  run_ctx ctx;
  bb_opt *h = NULL;
  bb_opt_result res;
  char msg[BBPY_ERRLEN];
  double *x = NULL;
  PyObject *d = NULL;
  int rc;
  memset(&ctx, 0, sizeof ctx);
  msg[0] = '\0';
  if (parse_options(options, &opts) < 0) return NULL;
  if ((rc = bb_opt_create(p, &h, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    return NULL;
  }
  if (apply_options(h, &opts) < 0) goto done;
  ctx.progress = opts.progress;
  ctx.n = p->n;
  ctx.m = p->m;
  bb_opt_set_progress(h, run_progress, &ctx);
  x = (double *)PyMem_Malloc(p->n * sizeof(double));
  if (x == NULL) {
    PyErr_NoMemory();
    goto done;
  }
  memcpy(x, x0, p->n * sizeof(double));
  if (release_gil) {
    Py_BEGIN_ALLOW_THREADS;
    rc = bb_opt_run(h, x, &res, msg, sizeof msg);
    Py_END_ALLOW_THREADS;
  } else {
    rc = bb_opt_run(h, x, &res, msg, sizeof msg);
  }
  /* An exception from a callback wins: the problem's first, then the progress one. */
  if ((exc && exc->type) || ctx.exc.type) {
    bbpy_exc *e = exc && exc->type ? exc : &ctx.exc;
    PyErr_Restore(e->type, e->value, e->tb);
    e->type = e->value = e->tb = NULL;
    goto done;
  }
  if (ctx.nomem || rc == BB_ERR_NOMEM) {
    PyErr_NoMemory();
    goto done;
  }
  if (res.algorithm == NULL) { /* refused before any evaluation: a bad start or budget */
    bbpy_raise(rc, "", msg);
    goto done;
  }
  {
    const npy_intp nx = (npy_intp)p->n, ne = (npy_intp)ctx.len;
    const npy_intp dx[2] = {ne, nx}, dc[2] = {ne, (npy_intp)p->m};
    d = PyDict_New();
    if (d == NULL || bbpy_set_item(d, "x", bbpy_array_copy(1, &nx, x)) < 0 ||
        bbpy_set_item(d, "objective", PyFloat_FromDouble(res.f)) < 0 ||
        bbpy_set_item(d, "violation", PyFloat_FromDouble(res.violation)) < 0 ||
        bbpy_set_item(d, "feasible", PyBool_FromLong(res.feasible)) < 0 ||
        bbpy_set_item(d, "objective_start", PyFloat_FromDouble(res.f_start)) < 0 ||
        bbpy_set_item(d, "violation_start", PyFloat_FromDouble(res.violation_start)) < 0 ||
        bbpy_set_item(d, "evaluations", PyLong_FromSize_t(res.evaluations)) < 0 ||
        bbpy_set_item(d, "seconds", PyFloat_FromDouble(res.seconds)) < 0 ||
        bbpy_set_item(d, "status", PyUnicode_FromString(bb_opt_status_name(res.status))) < 0 ||
        bbpy_set_item(d, "status_message",
                      PyUnicode_FromString(bb_opt_status_string(res.status))) < 0 ||
        bbpy_set_item(d, "code", PyUnicode_FromString(bb_result_name(rc))) < 0 ||
        bbpy_set_item(d, "message",
                      PyUnicode_FromString(rc == BB_OK ? bb_opt_status_string(res.status)
                                                       : msg)) < 0 ||
        bbpy_set_item(d, "algorithm", str_or_none(res.algorithm)) < 0 ||
        bbpy_set_item(d, "local_algorithm", str_or_none(res.local_algorithm)) < 0 ||
        bbpy_set_item(d, "history_x", bbpy_array_copy(2, dx, ctx.hx)) < 0 ||
        bbpy_set_item(d, "history_f", bbpy_array_copy(1, &ne, ctx.hf)) < 0 ||
        bbpy_set_item(d, "history_c", bbpy_array_copy(2, dc, ctx.hc)) < 0)
      Py_CLEAR(d);
  }
done:
  bb_opt_free(h);
  PyMem_Free(x);
  PyMem_RawFree(ctx.hx);
  PyMem_RawFree(ctx.hf);
  PyMem_RawFree(ctx.hc);
  Py_XDECREF(ctx.exc.type);
  Py_XDECREF(ctx.exc.value);
  Py_XDECREF(ctx.exc.tb);
  return d;
}

/* ---- helpers --------------------------------------------------------------------------------- */

/* A copy of obj as a C-contiguous float64 array of exactly `size` elements (any shape; size
 * < 0: any number), with finite values; errors name the argument. */
static PyArrayObject *copy_array(PyObject *obj, const char *name, npy_intp size) {
  PyArrayObject *a = bbpy_as_double_array(obj, name), *c;
  if (a == NULL) return NULL;
  if (size >= 0 && PyArray_SIZE(a) != size) {
    PyErr_Format(PyExc_ValueError, "%s: expected %zd values, got %zd", name, (Py_ssize_t)size,
                 (Py_ssize_t)PyArray_SIZE(a));
    Py_DECREF(a);
    return NULL;
  }
  /* A private copy: the user's array may change while the GIL is released. */
  c = (PyArrayObject *)PyArray_NewCopy(a, NPY_CORDER);
  Py_DECREF(a);
  if (c == NULL) return NULL;
  if (bbpy_check_finite(c, name) < 0) {
    Py_DECREF(c);
    return NULL;
  }
  return c;
}

/* A sequence of `n` ints (parameter indices). */
static int int_seq(PyObject *obj, const char *name, int *out, size_t n) {
  PyObject *seq = PySequence_Fast(obj, name);
  Py_ssize_t i;
  if (seq == NULL) return -1;
  if ((size_t)PySequence_Fast_GET_SIZE(seq) != n) {
    PyErr_Format(PyExc_ValueError, "%s: expected %zu entries", name, n);
    Py_DECREF(seq);
    return -1;
  }
  for (i = 0; i < (Py_ssize_t)n; i++) {
    long v = PyLong_AsLong(PySequence_Fast_GET_ITEM(seq, i));
    if (v == -1 && PyErr_Occurred()) {
      Py_DECREF(seq);
      return -1;
    }
    out[i] = (int)v;
  }
  Py_DECREF(seq);
  return 0;
}

/* ---- fit ------------------------------------------------------------------------------------- */

/* The fitted curve at the answer d["x"] and at the start x0, shape (npoint, ncomp), into the
 * result dict d as "fitted" and "start_values". 0 or -1. */
static int add_fitted(PyObject *d, const bb_fit *fit, const double *x0) {
  const npy_intp dims[2] = {(npy_intp)fit->npoint, (npy_intp)fit->ncomp};
  PyObject *xa = PyDict_GetItemString(d, "x");
  PyObject *fitted = PyArray_SimpleNew(2, (npy_intp *)dims, NPY_DOUBLE);
  PyObject *start = PyArray_SimpleNew(2, (npy_intp *)dims, NPY_DOUBLE);
  if (fitted == NULL || start == NULL ||
      bb_fit_values(fit, (const double *)PyArray_DATA((PyArrayObject *)xa),
                    (double *)PyArray_DATA((PyArrayObject *)fitted)) != BB_OK ||
      bb_fit_values(fit, x0, (double *)PyArray_DATA((PyArrayObject *)start)) != BB_OK) {
    Py_XDECREF(fitted);
    Py_XDECREF(start);
    if (!PyErr_Occurred()) PyErr_SetString(PyExc_RuntimeError, "fit: evaluating the answer failed");
    return -1;
  }
  return bbpy_set_item(d, "fitted", fitted) < 0 || bbpy_set_item(d, "start_values", start) < 0
             ? -1
             : 0;
}

static PyObject *design_fit(PyObject *self, PyObject *args) {
  PyObject *ostruct, *oq, *ob, *otarget, *oweights, *ovary, *olo, *ohi, *ox0, *orad, *options;
  PyArrayObject *q = NULL, *b = NULL, *target = NULL, *weights = NULL, *lo = NULL, *hi = NULL;
  PyArrayObject *x0 = NULL;
  PyObject *d = NULL;
  int quantity, vary[BB_FIT_MAXVARY], rc;
  Py_ssize_t nvary;
  npy_intp npoint;
  bb_fit fit;
  bb_opt_problem prob;
  char msg[BBPY_ERRLEN];
  (void)self;
  if (!PyArg_ParseTuple(args, "OiOOOOOOOOOO", &ostruct, &quantity, &oq, &ob, &otarget, &oweights,
                        &ovary, &olo, &ohi, &ox0, &orad, &options))
    return NULL;
  memset(&fit, 0, sizeof fit);
  if (bbpy_struct_ready(ostruct, "structure") < 0) return NULL;
  if (PyObject_TypeCheck(ostruct, &BBMono_Type)) {
    fit.kind = ((BBMonoObject *)ostruct)->passive ? BB_FIT_PASSIVE : BB_FIT_USEA;
    fit.mono = ((BBMonoObject *)ostruct)->m;
  } else if (PyObject_TypeCheck(ostruct, &BBBiart_Type)) {
    fit.kind = BB_FIT_BIART;
    fit.biart = ((BBBiartObject *)ostruct)->b;
  } else {
    PyErr_Format(PyExc_TypeError, "structure: expected a USEA, Passive or Biarticular, got %s",
                 Py_TYPE(ostruct)->tp_name);
    return NULL;
  }
  nvary = PySequence_Size(ovary);
  if (nvary < 0) return NULL;
  if (nvary > BB_FIT_MAXVARY) {
    PyErr_SetString(PyExc_ValueError, "vary: too many parameters");
    return NULL;
  }
  if (int_seq(ovary, "vary", vary, (size_t)nvary) < 0) return NULL;
  q = copy_array(oq, "q", -1);
  if (q == NULL) goto done;
  npoint = PyArray_SIZE(q);
  if (ob != Py_None &&
      (b = copy_array(ob, fit.kind == BB_FIT_BIART ? "q2" : "theta", npoint)) == NULL)
    goto done;
  fit.quantity = quantity;
  fit.ncomp = fit.kind != BB_FIT_BIART ? 1 : quantity == BB_FIT_TAU_JOINT ? 2 : 3;
  if ((target = copy_array(otarget, "target", npoint * (npy_intp)fit.ncomp)) == NULL) goto done;
  if (oweights != Py_None &&
      (weights = copy_array(oweights, "weights", npoint * (npy_intp)fit.ncomp)) == NULL)
    goto done;
  if ((lo = copy_array(olo, "lower bounds", nvary)) == NULL ||
      (hi = copy_array(ohi, "upper bounds", nvary)) == NULL ||
      (x0 = copy_array(ox0, "x0", nvary)) == NULL)
    goto done;
  if (orad != Py_None && bbpy_parse_pair(orad, "attach_radius", fit.attach_radius) < 0) goto done;
  fit.npoint = (size_t)npoint;
  fit.q = (const double *)PyArray_DATA(q);
  fit.b = b ? (const double *)PyArray_DATA(b) : NULL;
  fit.target = (const double *)PyArray_DATA(target);
  fit.weight = weights ? (const double *)PyArray_DATA(weights) : NULL;
  fit.nvary = (size_t)nvary;
  fit.vary = vary;
  fit.lower = (const double *)PyArray_DATA(lo);
  fit.upper = (const double *)PyArray_DATA(hi);
  if ((rc = bb_fit_setup(&fit, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    goto done;
  }
  bb_fit_problem(&fit, &prob);
  d = bbpy_opt_run(&prob, (const double *)PyArray_DATA(x0), options, 1, NULL);
  if (d == NULL) goto done;
  if (add_fitted(d, &fit, (const double *)PyArray_DATA(x0)) < 0) Py_CLEAR(d);
done:
  Py_XDECREF(q);
  Py_XDECREF(b);
  Py_XDECREF(target);
  Py_XDECREF(weights);
  Py_XDECREF(lo);
  Py_XDECREF(hi);
  Py_XDECREF(x0);
  return d;
}

/* ---- minimize: a problem given as a Python callable ------------------------------------------ */

typedef struct pyfun {
  PyObject *fun;
  int gradient;
  bbpy_exc exc;
} pyfun;

/* Copy a result item into out (n values) or fail with a message naming it. */
static int take(PyObject *obj, const char *what, double *out, size_t n) {
  PyArrayObject *a = bbpy_as_double_array(obj, what);
  if (a == NULL) return -1;
  if ((size_t)PyArray_SIZE(a) != n) {
    PyErr_Format(PyExc_ValueError, "fun: %s has %zd values, expected %zu", what,
                 (Py_ssize_t)PyArray_SIZE(a), n);
    Py_DECREF(a);
    return -1;
  }
  memcpy(out, PyArray_DATA(a), n * sizeof(double));
  Py_DECREF(a);
  return 0;
}

/* fun(x) returns f; (f, c) with m constraints; (f, grad) with gradients; (f, grad, c, jac). */
static int pyfun_eval(size_t n, const double *x, double *f, double *grad, size_t m, double *c,
                      double *cgrad, void *data) {
  pyfun *pf = (pyfun *)data;
  PyGILState_STATE g = PyGILState_Ensure();
  const npy_intp nx = (npy_intp)n;
  PyObject *xa = bbpy_array_copy(1, &nx, x), *r = NULL;
  int ok = 0;
  const size_t want = 1u + (pf->gradient ? 1u : 0u) + (m > 0 ? (pf->gradient ? 2u : 1u) : 0u);
  if (xa == NULL) goto done;
  r = PyObject_CallFunctionObjArgs(pf->fun, xa, NULL);
  if (r == NULL) goto done;
  if (want == 1) {
    *f = PyFloat_AsDouble(r);
    ok = !(*f == -1.0 && PyErr_Occurred());
  } else {
    PyObject *items[4];
    size_t i;
    if (!PyTuple_Check(r) || (size_t)PyTuple_GET_SIZE(r) != want) {
      PyErr_Format(PyExc_ValueError, "fun: must return a tuple of %zu items (%s), got %s", want,
                   want == 2 ? (pf->gradient ? "f, grad" : "f, c") : "f, grad, c, jac",
                   Py_TYPE(r)->tp_name);
      goto done;
    }
    for (i = 0; i < want; i++) items[i] = PyTuple_GET_ITEM(r, (Py_ssize_t)i);
    *f = PyFloat_AsDouble(items[0]);
    if (*f == -1.0 && PyErr_Occurred()) goto done;
    i = 1;
    if (pf->gradient) {
      if (grad && take(items[i], "grad", grad, n) < 0) goto done;
      i++;
    }
    if (m > 0) {
      if (take(items[i], "c", c, m) < 0) goto done;
      if (pf->gradient && cgrad && take(items[i + 1], "jac", cgrad, m * n) < 0) goto done;
    }
    ok = 1;
  }
done:
  if (!ok) bbpy_exc_store(&pf->exc);
  Py_XDECREF(xa);
  Py_XDECREF(r);
  PyGILState_Release(g);
  return ok ? BB_OK : BB_ERR_INVALID;
}

#define COPY (NPY_ARRAY_IN_ARRAY | NPY_ARRAY_ENSURECOPY)

static PyObject *design_minimize(PyObject *self, PyObject *args) {
  PyObject *fun, *ox0, *olo, *ohi, *onames, *options, *names_seq = NULL, *d = NULL;
  PyArrayObject *x0 = NULL, *lo = NULL, *hi = NULL;
  Py_ssize_t m, i;
  int gradient;
  npy_intp n;
  const char **names = NULL;
  pyfun pf;
  bb_opt_problem p;
  (void)self;
  if (!PyArg_ParseTuple(args, "OOOOnpOO", &fun, &ox0, &olo, &ohi, &m, &gradient, &onames, &options))
    return NULL;
  if (!PyCallable_Check(fun)) {
    PyErr_SetString(PyExc_TypeError, "fun: expected a callable");
    return NULL;
  }
  if (m < 0) {
    PyErr_SetString(PyExc_ValueError, "constraints: must be >= 0");
    return NULL;
  }
  x0 = (PyArrayObject *)PyArray_FROM_OTF(ox0, NPY_DOUBLE, COPY);
  if (x0 == NULL) return NULL;
  n = PyArray_SIZE(x0);
  /* Bounds may be infinite: only NaN is refused, by the layer. */
  lo = (PyArrayObject *)PyArray_FROM_OTF(olo, NPY_DOUBLE, COPY);
  hi = (PyArrayObject *)PyArray_FROM_OTF(ohi, NPY_DOUBLE, COPY);
  if (lo == NULL || hi == NULL) goto done;
  if (PyArray_SIZE(lo) != n || PyArray_SIZE(hi) != n) {
    PyErr_Format(PyExc_ValueError, "bounds: expected %zd (low, high) pairs", (Py_ssize_t)n);
    goto done;
  }
  if (onames != Py_None) {
    names_seq = PySequence_Fast(onames, "names: expected a sequence of str");
    if (names_seq == NULL) goto done;
    if (PySequence_Fast_GET_SIZE(names_seq) != n) {
      PyErr_Format(PyExc_ValueError, "names: expected %zd names", (Py_ssize_t)n);
      goto done;
    }
    names = (const char **)PyMem_Malloc((size_t)(n > 0 ? n : 1) * sizeof(char *));
    if (names == NULL) {
      PyErr_NoMemory();
      goto done;
    }
    for (i = 0; i < n; i++) {
      names[i] = PyUnicode_AsUTF8(PySequence_Fast_GET_ITEM(names_seq, i));
      if (names[i] == NULL) goto done;
    }
  }
  memset(&pf, 0, sizeof pf);
  pf.fun = fun;
  pf.gradient = gradient;
  p.n = (size_t)n;
  p.names = names;
  p.lower = (const double *)PyArray_DATA(lo);
  p.upper = (const double *)PyArray_DATA(hi);
  p.m = (size_t)m;
  p.eval = pyfun_eval;
  p.data = &pf;
  p.gradient = gradient;
  d = bbpy_opt_run(&p, (const double *)PyArray_DATA(x0), options, 1, &pf.exc);
  Py_XDECREF(pf.exc.type);
  Py_XDECREF(pf.exc.value);
  Py_XDECREF(pf.exc.tb);
done:
  PyMem_Free(names);
  Py_XDECREF(names_seq);
  Py_XDECREF(x0);
  Py_XDECREF(lo);
  Py_XDECREF(hi);
  return d;
}

/* ---- tables ---------------------------------------------------------------------------------- */

static PyObject *design_statuses(PyObject *self, PyObject *noargs) {
  PyObject *d = PyDict_New();
  int s;
  (void)self;
  (void)noargs;
  if (d == NULL) return NULL;
  for (s = BB_OPT_FORCED_STOP; s <= BB_OPT_MAXTIME_REACHED; s++) {
    PyObject *k, *v;
    int rc;
    if (s == 0) continue;
    k = PyLong_FromLong(s);
    v = Py_BuildValue("(ss)", bb_opt_status_name(s), bb_opt_status_string(s));
    rc = k && v ? PyDict_SetItem(d, k, v) : -1;
    Py_XDECREF(k);
    Py_XDECREF(v);
    if (rc < 0) {
      Py_DECREF(d);
      return NULL;
    }
  }
  return d;
}

static PyObject *design_algorithms(PyObject *self, PyObject *noargs) {
  PyObject *l = PyList_New(0);
  const char *name, *desc;
  int i;
  (void)self;
  (void)noargs;
  if (l == NULL) return NULL;
  for (i = 0; (name = bb_opt_algorithm_name(i, &desc)) != NULL; i++) {
    if (bbpy_append(l, Py_BuildValue("(ss)", name, desc)) < 0) {
      Py_DECREF(l);
      return NULL;
    }
  }
  return l;
}

static PyObject *design_param_names(PyObject *self, PyObject *arg) {
  long kind = PyLong_AsLong(arg);
  PyObject *t;
  int i, np;
  (void)self;
  if (kind == -1 && PyErr_Occurred()) return NULL;
  if (kind < BB_FIT_USEA || kind > BB_FIT_BIART) {
    PyErr_SetString(PyExc_ValueError, "kind: 0 (u-SEA), 1 (passive) or 2 (biarticular)");
    return NULL;
  }
  /* A passive tendon has the monoarticular parameters up to r_m, which comes last. */
  np = kind == BB_FIT_BIART ? BB_BIART_NPARAM : kind == BB_FIT_PASSIVE ? BB_MONO_R_M
                                                                       : BB_MONO_NPARAM;
  t = PyTuple_New(np);
  if (t == NULL) return NULL;
  for (i = 0; i < np; i++) {
    PyObject *s = PyUnicode_FromString(kind == BB_FIT_BIART ? bb_biart_param_name(i)
                                                            : bb_mono_param_name(i));
    if (s == NULL) {
      Py_DECREF(t);
      return NULL;
    }
    PyTuple_SET_ITEM(t, i, s);
  }
  return t;
}

static PyMethodDef design_methods[] = {
    {"fit", (PyCFunction)design_fit, METH_VARARGS,
     "fit(structure, quantity, q, b, target, weights, vary, lower, upper, x0, attach_radius, "
     "options) -> dict (see biobiped.design.fit_torque_curve)"},
    {"minimize", (PyCFunction)design_minimize, METH_VARARGS,
     "minimize(fun, x0, lower, upper, m, gradient, names, options) -> dict "
     "(see biobiped.design.minimize)"},
    {"opt_statuses", (PyCFunction)design_statuses, METH_NOARGS,
     "NLopt's result codes: {code: (name, meaning)}"},
    {"opt_algorithms", (PyCFunction)design_algorithms, METH_NOARGS,
     "NLopt's algorithms: [(name, description)]"},
    {"param_names", (PyCFunction)design_param_names, METH_O,
     "param_names(kind) -> parameter names of kind 0 (u-SEA), 1 (passive), 2 (biarticular)"},
    {NULL, NULL, 0, NULL}};

int bbpy_design_init(PyObject *module) {
  return PyModule_AddFunctions(module, design_methods);
}
