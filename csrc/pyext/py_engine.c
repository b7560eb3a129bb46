/*
 * The vectorised evaluate() engine shared by every structure type.
 *
 * It converts the inputs (numbers, lists, any numeric dtype, any memory order) to float64,
 * broadcasts them like numpy, allocates or validates the outputs, releases the GIL and calls
 * the C kernels: the grid kernel for an outer product of two 1-D axes, one flat call when
 * every input is full-size or a scalar, and otherwise one call per row of the broadcast.
 * Vector and matrix outputs are stored component-major, so the kernels write contiguous
 * arrays, and returned as views with the component axes last.
 */
#include <pthread.h>
#include <string.h>
#include <unistd.h>

#include "py_common.h"

PyArrayObject *bbpy_as_double_array(PyObject *obj, const char *name) {
  PyArrayObject *a;
  /* Already what the kernels need: no conversion, no copy. */
  if (PyArray_CheckExact(obj)) {
    a = (PyArrayObject *)obj;
    if (PyArray_TYPE(a) == NPY_DOUBLE && PyArray_ISCARRAY_RO(a) && PyArray_ISNOTSWAPPED(a)) {
      Py_INCREF(obj);
      return a;
    }
  }
  if (obj == Py_None) {
    PyErr_Format(PyExc_TypeError, "%s: expected a number or an array of numbers, got None", name);
    return NULL;
  }
  if (PyUnicode_Check(obj) || PyBytes_Check(obj)) {
    PyErr_Format(PyExc_TypeError, "%s: expected a number or an array of numbers, got %s", name,
                 Py_TYPE(obj)->tp_name);
    return NULL;
  }
  a = (PyArrayObject *)PyArray_FROM_OTF(obj, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
  if (a == NULL) {
    PyObject *type, *value, *tb;
    PyErr_Fetch(&type, &value, &tb);
    PyErr_Format(PyExc_TypeError, "%s: expected real numbers (a float, an int or an array of "
                 "them), got %s (%S)", name, Py_TYPE(obj)->tp_name, value ? value : Py_None);
    Py_XDECREF(type);
    Py_XDECREF(value);
    Py_XDECREF(tb);
    return NULL;
  }
  return a;
}

int bbpy_check_finite(PyArrayObject *a, const char *name) {
  const double *d = (const double *)PyArray_DATA(a);
  const npy_intp n = PyArray_SIZE(a);
  npy_intp i;
  int bad = 0;
  for (i = 0; i < n; i++) bad |= !isfinite(d[i]);
  if (!bad) return 0;
  for (i = 0; i < n; i++)
    if (!isfinite(d[i])) break;
  {
    char v[32];
    PyOS_snprintf(v, sizeof v, "%g", d[i]);
    PyErr_Format(PyExc_ValueError, "%s: must be finite, but element %zd (flat index) is %s",
                 name, (Py_ssize_t)i, v);
  }
  return -1;
}

void bbpy_raise(int code, const char *prefix, const char *msg) {
  PyObject *exc = PyExc_ValueError;
  if (code == BB_ERR_NOMEM) {
    PyErr_NoMemory();
    return;
  }
  if (code == BB_ERR_NULL) exc = PyExc_TypeError;
  if (code == BB_ERR_DIVERGED || code == BB_ERR_STEPSIZE || code == BB_ERR_OPTIMIZER ||
      code == BB_ERR_NOSOLUTION)
    exc = PyExc_RuntimeError;
  if (code == BB_ERR_INTERRUPTED) exc = PyExc_KeyboardInterrupt;
  if (prefix && prefix[0])
    PyErr_Format(exc, "%s%s", prefix, msg && msg[0] ? msg : bb_result_string(code));
  else
    PyErr_SetString(exc, msg && msg[0] ? msg : bb_result_string(code));
}

int bbpy_parse_real(PyObject *obj, const char *name, double *out) {
  *out = PyFloat_AsDouble(obj);
  if (*out == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    PyErr_Format(PyExc_TypeError, "%s: expected a real number, got %s", name,
                 Py_TYPE(obj)->tp_name);
    return -1;
  }
  return 0;
}

int bbpy_parse_pair(PyObject *obj, const char *name, double out[2]) {
  PyArrayObject *a = bbpy_as_double_array(obj, name);
  const double *d;
  if (a == NULL) return -1;
  if (PyArray_SIZE(a) != 2 || PyArray_NDIM(a) != 1) {
    PyErr_Format(PyExc_ValueError, "%s: expected a pair of numbers (x, y), got %zd number%s in "
                 "%d dimension%s", name, (Py_ssize_t)PyArray_SIZE(a),
                 PyArray_SIZE(a) == 1 ? "" : "s", PyArray_NDIM(a), PyArray_NDIM(a) == 1 ? "" : "s");
    Py_DECREF(a);
    return -1;
  }
  d = (const double *)PyArray_DATA(a);
  out[0] = d[0];
  out[1] = d[1];
  Py_DECREF(a);
  if (!isfinite(out[0]) || !isfinite(out[1])) {
    PyErr_Format(PyExc_ValueError, "%s: both components must be finite", name);
    return -1;
  }
  return 0;
}

PyObject *bbpy_array_copy(int nd, const npy_intp *dims, const double *data) {
  PyObject *a = PyArray_SimpleNew(nd, (npy_intp *)dims, NPY_DOUBLE);
  npy_intp size = 1;
  int i;
  if (a == NULL) return NULL;
  for (i = 0; i < nd; i++) size *= dims[i];
  if (size > 0) memcpy(PyArray_DATA((PyArrayObject *)a), data, (size_t)size * sizeof(double));
  return a;
}

/* ---- output names ---------------------------------------------------------------------------- */

int bbpy_engine_init(bbpy_engine *eng, int no_motor) {
  int i;
  eng->allowed = eng->defaults = 0;
  for (i = 0; i < eng->nout; i++) {
    const unsigned bit = 1u << i;
    eng->keys[i] = PyUnicode_InternFromString(eng->outs[i].name);
    if (eng->keys[i] == NULL) return -1;
    if (no_motor && eng->outs[i].motor) continue;
    eng->allowed |= bit;
    if (eng->outs[i].is_default) eng->defaults |= bit;
  }
  return 0;
}

/* ---- output selection ---------------------------------------------------------------------- */

static int find_output(const bbpy_engine *eng, PyObject *name) {
  int i;
  for (i = 0; i < eng->nout; i++)
    if (name == eng->keys[i]) return i; /* interned: the common case */
  for (i = 0; i < eng->nout; i++)
    if (PyUnicode_CompareWithASCIIString(name, eng->outs[i].name) == 0) return i;
  return -1;
}

/* The bit of the output called name, or 0 with ValueError naming arg and the choices. */
static unsigned output_bit(const bbpy_engine *eng, PyObject *name, const char *arg) {
  char buf[512];
  size_t len = 0;
  int i = PyUnicode_Check(name) ? find_output(eng, name) : -1;
  if (i >= 0 && (eng->allowed & (1u << i))) return 1u << i;
  buf[0] = '\0';
  for (i = 0; i < eng->nout; i++) {
    if (!(eng->allowed & (1u << i))) continue;
    len += (size_t)PyOS_snprintf(buf + len, sizeof buf - len, "%s%s", len ? ", " : "",
                                 eng->outs[i].name);
    if (len >= sizeof buf) break;
  }
  PyErr_Format(PyExc_ValueError, "%s: %R is not an output of %s; choose from %s", arg, name,
               eng->type_name, buf);
  return 0;
}

/* The outputs named by outputs= (None, a name or an iterable of names), or 0 with an error. */
static int outputs_mask(const bbpy_engine *eng, PyObject *outputs, unsigned *mask) {
  PyObject *it, *name;
  unsigned bit;
  if (PyUnicode_Check(outputs)) {
    if ((bit = output_bit(eng, outputs, "outputs")) == 0) return -1;
    *mask |= bit;
    return 0;
  }
  it = PyObject_GetIter(outputs);
  if (it == NULL) {
    PyErr_Format(PyExc_TypeError, "outputs: expected an iterable of output names, got %s",
                 Py_TYPE(outputs)->tp_name);
    return -1;
  }
  while ((name = PyIter_Next(it)) != NULL) {
    bit = output_bit(eng, name, "outputs");
    Py_DECREF(name);
    if (bit == 0) {
      Py_DECREF(it);
      return -1;
    }
    *mask |= bit;
  }
  Py_DECREF(it);
  return PyErr_Occurred() ? -1 : 0;
}

/* Resolve the requested set: outputs (None, a name or an iterable of names) and the keys of
 * out. With neither, the defaults. */
static int requested_mask(const bbpy_engine *eng, PyObject *outputs, PyObject *out,
                          unsigned *mask) {
  unsigned m = 0;
  if (out != NULL && out != Py_None) {
    PyObject *key, *value;
    Py_ssize_t pos = 0;
    if (!PyDict_Check(out)) {
      PyErr_Format(PyExc_TypeError, "out: expected a dict mapping output names to arrays, got %s",
                   Py_TYPE(out)->tp_name);
      return -1;
    }
    while (PyDict_Next(out, &pos, &key, &value)) {
      const unsigned bit = output_bit(eng, key, "out");
      if (bit == 0) return -1;
      m |= bit;
    }
  }
  if (outputs != NULL && outputs != Py_None) {
    if (outputs_mask(eng, outputs, &m) < 0) return -1;
  } else if (m == 0) {
    m = eng->defaults;
  }
  *mask = m;
  return 0;
}

/* ---- memory overlap ------------------------------------------------------------------------ */

/* The byte range [*lo, *hi) that a's elements can occupy. */
static void byte_extent(PyArrayObject *a, char **lo, char **hi) {
  char *l = PyArray_BYTES(a), *h = PyArray_BYTES(a);
  int k;
  if (PyArray_SIZE(a) == 0) {
    *lo = *hi = l;
    return;
  }
  for (k = 0; k < PyArray_NDIM(a); k++) {
    const npy_intp span = (PyArray_DIM(a, k) - 1) * PyArray_STRIDE(a, k);
    if (span < 0)
      l += span;
    else
      h += span;
  }
  *lo = l;
  *hi = h + PyArray_ITEMSIZE(a);
}

/* numpy.shares_memory, looked up once (the extension, unlike the library, may keep this). */
static PyObject *shares_memory_fn = NULL;

int bbpy_arrays_overlap(PyArrayObject *a, PyArrayObject *b) {
  char *alo, *ahi, *blo, *bhi;
  PyObject *r;
  int yes;
  byte_extent(a, &alo, &ahi);
  byte_extent(b, &blo, &bhi);
  if (alo == ahi || blo == bhi || ahi <= blo || bhi <= alo) return 0;
  /* The ranges meet: interleaved views (a[::2] and a[1::2]) may still be disjoint. */
  if (shares_memory_fn == NULL) {
    PyObject *np = PyImport_ImportModule("numpy");
    if (np == NULL) return -1;
    shares_memory_fn = PyObject_GetAttrString(np, "shares_memory");
    Py_DECREF(np);
    if (shares_memory_fn == NULL) return -1;
  }
  r = PyObject_CallFunctionObjArgs(shares_memory_fn, (PyObject *)a, (PyObject *)b, NULL);
  if (r == NULL) {
    PyErr_Clear(); /* too hard to decide: take it as an overlap */
    return 1;
  }
  yes = PyObject_IsTrue(r);
  Py_DECREF(r);
  return yes;
}

/* ---- the engine ---------------------------------------------------------------------------- */

typedef struct out_state {
  PyArrayObject *buf;  /* component-major buffer the kernels write (owned) */
  PyObject *user;      /* caller's array from out= (borrowed) or NULL */
  int copy_back;       /* buf is a temporary: copy into user afterwards */
} out_state;

/* A view of buf with the component axes moved last (new reference). */
static PyObject *components_last(PyArrayObject *buf, int ncomp) {
  PyArray_Dims perm;
  npy_intp p[NPY_MAXDIMS];
  const int nd = PyArray_NDIM(buf), nc = ncomp == 1 ? 0 : (ncomp == 2 ? 1 : 2);
  int i;
  if (nc == 0) {
    Py_INCREF(buf);
    return (PyObject *)buf;
  }
  for (i = 0; i < nd - nc; i++) p[i] = i + nc;
  for (i = 0; i < nc; i++) p[nd - nc + i] = i;
  perm.ptr = p;
  perm.len = nd;
  return PyArray_Transpose(buf, &perm);
}

/* A view of a caller's (..., comps) array with the component axes moved first. */
static PyObject *components_first(PyArrayObject *arr, int ncomp) {
  PyArray_Dims perm;
  npy_intp p[NPY_MAXDIMS];
  const int nd = PyArray_NDIM(arr), nc = ncomp == 1 ? 0 : (ncomp == 2 ? 1 : 2);
  int i;
  for (i = 0; i < nc; i++) p[i] = nd - nc + i;
  for (i = nc; i < nd; i++) p[i] = i - nc;
  perm.ptr = p;
  perm.len = nd;
  return PyArray_Transpose(arr, &perm);
}

/* Check a caller's out= array: a writeable float64 array of the broadcast shape plus the
 * component axes. 0 or -1 with the error naming out['name']. */
static int check_user_output(const bbpy_outspec *spec, int nd, const npy_intp *bshape,
                             PyObject *user) {
  const int nc = spec->ncomp == 1 ? 0 : (spec->ncomp == 2 ? 1 : 2);
  npy_intp want[NPY_MAXDIMS];
  PyArrayObject *ua;
  int i, ok = 1;
  if (!PyArray_Check(user)) {
    PyErr_Format(PyExc_TypeError, "out['%s']: expected a numpy array, got %s", spec->name,
                 Py_TYPE(user)->tp_name);
    return -1;
  }
  ua = (PyArrayObject *)user;
  if (PyArray_TYPE(ua) != NPY_DOUBLE) {
    PyErr_Format(PyExc_TypeError, "out['%s']: must be a float64 array, got dtype %R", spec->name,
                 (PyObject *)PyArray_DESCR(ua));
    return -1;
  }
  if (!PyArray_ISWRITEABLE(ua)) {
    PyErr_Format(PyExc_ValueError, "out['%s']: the array is read-only", spec->name);
    return -1;
  }
  for (i = 0; i < nd; i++) want[i] = bshape[i];
  for (i = 0; i < nc; i++) want[nd + i] = 2;
  if (PyArray_NDIM(ua) != nd + nc) ok = 0;
  for (i = 0; ok && i < nd + nc; i++)
    if (PyArray_DIM(ua, i) != want[i]) ok = 0;
  if (!ok) {
    PyObject *w = PyArray_IntTupleFromIntp(nd + nc, want);
    PyObject *g = PyArray_IntTupleFromIntp(PyArray_NDIM(ua), PyArray_DIMS(ua));
    PyErr_Format(PyExc_ValueError, "out['%s']: must have shape %R (the broadcast shape%s), got %R",
                 spec->name, w, nc ? " plus the component axes" : "", g);
    Py_XDECREF(w);
    Py_XDECREF(g);
    return -1;
  }
  return 0;
}

/* The buffer the kernels write for one output: the caller's memory when it has the layout
 * they need, else a new component-major array (copied into the caller's afterwards). */
static int prepare_output(const bbpy_outspec *spec, int nd, const npy_intp *bshape, PyObject *user,
                          out_state *st) {
  npy_intp dims[NPY_MAXDIMS];
  const int nc = spec->ncomp == 1 ? 0 : (spec->ncomp == 2 ? 1 : 2);
  int i;
  for (i = 0; i < nc; i++) dims[i] = 2;
  for (i = 0; i < nd; i++) dims[nc + i] = bshape[i];
  st->buf = NULL;
  st->user = NULL;
  st->copy_back = 0;
  if (user != NULL) {
    PyObject *view;
    if (check_user_output(spec, nd, bshape, user) < 0) return -1;
    st->user = user;
    view = components_first((PyArrayObject *)user, spec->ncomp);
    if (view == NULL) return -1;
    if (PyArray_IS_C_CONTIGUOUS((PyArrayObject *)view) && PyArray_ISALIGNED((PyArrayObject *)view)) {
      st->buf = (PyArrayObject *)view; /* write straight into the caller's memory */
      return 0;
    }
    Py_DECREF(view);
    st->copy_back = 1;
  }
  st->buf = (PyArrayObject *)PyArray_EMPTY(nd + nc, dims, NPY_DOUBLE, 0);
  return st->buf ? 0 : -1;
}

/* ---- threads ------------------------------------------------------------------------------- */

/* Large calls are split into contiguous chunks run on several threads: the kernels are pure
 * functions of their inputs and write disjoint parts of the outputs, so the chunks need no
 * synchronisation; fresh outputs then also take their page faults in parallel. */
#define BBPY_MAXTHREAD 8
#define BBPY_CHUNK_MIN 65536 /* elements per thread below which threads do not pay */

/* One kernel call: a flat run of n points or a grid of n rows by nb columns. */
typedef struct chunk {
  const bbpy_engine *eng;
  const void *params;
  int grid;
  size_t n, nb;                /* flat: n points; grid: n rows of nb columns */
  const double *in[BBPY_MAXIN];
  ptrdiff_t st[BBPY_MAXIN];
  ptrdiff_t rs, cs;
  double *slot[BBPY_MAXSLOT];
} chunk;

static void exec_chunk(const chunk *c) {
  if (c->grid)
    c->eng->eval_grid(c->params, c->n, c->in[0], 1, c->nb, c->in[1], 1, c->rs, c->cs, c->slot);
  else
    c->eng->eval_n(c->params, c->n, c->in, c->st, c->slot);
}

static void *run_chunk(void *p) { /* a pthread start routine */
  exec_chunk((const chunk *)p);
  return NULL;
}

/* Online processors, read once (the extension, unlike the library, may keep this cache). */
static long ncpu_cached = 0;

/* How many threads for `work` elements: `requested` if > 0, else as many as pay off. */
static int thread_count(int requested, npy_intp work) {
  long ncpu, t;
  if (requested == 1 || (requested <= 0 && work < 2 * BBPY_CHUNK_MIN)) return 1;
  if (ncpu_cached == 0) {
    ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    ncpu_cached = ncpu < 1 ? 1 : ncpu;
  }
  ncpu = ncpu_cached;
  if (requested > 0)
    t = requested;
  else
    t = (long)(work / BBPY_CHUNK_MIN) < ncpu ? (long)(work / BBPY_CHUNK_MIN) : ncpu;
  if (t < 1) t = 1;
  if (t > BBPY_MAXTHREAD) t = BBPY_MAXTHREAD;
  return (int)t;
}

/* Run `whole` (n rows or points) split over nt threads; offsets advance the inputs by st
 * (flat) or by one row value (grid) and the outputs by `out_step` per row/point. */
static void run_split(const chunk *whole, int nt, ptrdiff_t out_step) {
  chunk parts[BBPY_MAXTHREAD];
  pthread_t tid[BBPY_MAXTHREAD];
  int started[BBPY_MAXTHREAD];
  size_t off = 0;
  int c, i;
  if (nt <= 1 || whole->n < (size_t)nt) {
    exec_chunk(whole);
    return;
  }
  for (c = 0; c < nt; c++) {
    const size_t len = whole->n / (size_t)nt + ((size_t)c < whole->n % (size_t)nt ? 1 : 0);
    parts[c] = *whole;
    parts[c].n = len;
    for (i = 0; i < whole->eng->nin; i++)
      parts[c].in[i] = whole->in[i] + (whole->grid ? (i == 0 ? (ptrdiff_t)off : 0)
                                                   : (ptrdiff_t)off * whole->st[i]);
    for (i = 0; i < whole->eng->nslot; i++)
      parts[c].slot[i] = whole->slot[i] ? whole->slot[i] + (ptrdiff_t)off * out_step : NULL;
    off += len;
  }
  for (c = 1; c < nt; c++) started[c] = pthread_create(&tid[c], NULL, run_chunk, &parts[c]) == 0;
  exec_chunk(&parts[0]);
  for (c = 1; c < nt; c++) {
    if (started[c])
      pthread_join(tid[c], NULL);
    else
      exec_chunk(&parts[c]); /* no thread to be had: do it here */
  }
}

/* Everything one evaluate() call holds: its inputs, their broadcast shape, its outputs. */
typedef struct call {
  const bbpy_engine *eng;
  const void *params;
  unsigned mask;                           /* requested outputs */
  PyArrayObject *arr[BBPY_MAXIN];          /* converted inputs (owned), NULL for scalars */
  double scal[BBPY_MAXIN];                 /* scalar inputs (and 0.0 for absent ones) */
  const double *data[BBPY_MAXIN];          /* each input's first element */
  npy_intp idims[BBPY_MAXIN][NPY_MAXDIMS]; /* input dims left-padded to nd */
  int nd;
  npy_intp bshape[NPY_MAXDIMS];
  npy_intp N; /* elements of the broadcast shape */
  out_state st[BBPY_MAXOUT];
  double *slot[BBPY_MAXSLOT];
} call;

static int requested(const call *c, int i) { return (c->mask & (1u << i)) != 0; }

/* Convert the inputs; Python floats stay scalars (no array object). */
static int convert_inputs(call *c, PyObject *const *inputs) {
  const bbpy_engine *eng = c->eng;
  int i;
  for (i = 0; i < eng->nin; i++) {
    c->scal[i] = 0.0;
    if (inputs[i] == NULL) continue;
    if (PyFloat_CheckExact(inputs[i])) {
      c->scal[i] = PyFloat_AS_DOUBLE(inputs[i]);
      if (!isfinite(c->scal[i])) {
        PyErr_Format(PyExc_ValueError, "%s: must be finite, got %R", eng->in_names[i], inputs[i]);
        return -1;
      }
      continue;
    }
    c->arr[i] = bbpy_as_double_array(inputs[i], eng->in_names[i]);
    if (c->arr[i] == NULL || bbpy_check_finite(c->arr[i], eng->in_names[i]) < 0) return -1;
    if (PyArray_NDIM(c->arr[i]) > c->nd) c->nd = PyArray_NDIM(c->arr[i]);
  }
  if (c->nd + 2 > NPY_MAXDIMS) {
    PyErr_Format(PyExc_ValueError, "inputs: at most %d dimensions are supported", NPY_MAXDIMS - 2);
    return -1;
  }
  return 0;
}

static void broadcast_error(const call *c) {
  PyObject *shapes = PyList_New(0);
  int j;
  for (j = 0; j < c->eng->nin && shapes; j++) {
    PyObject *s = c->arr[j] ? PyObject_GetAttrString((PyObject *)c->arr[j], "shape")
                            : PyTuple_New(0);
    PyList_Append(shapes, s);
    Py_XDECREF(s);
  }
  PyErr_Format(PyExc_ValueError, "inputs: shapes %R cannot be broadcast together (%s, ...)",
               shapes, c->eng->in_names[0]);
  Py_XDECREF(shapes);
}

/* The broadcast shape of the inputs, numpy's rules. */
static int broadcast(call *c) {
  const int nd = c->nd;
  int i, k;
  for (k = 0; k < nd; k++) c->bshape[k] = 1;
  for (i = 0; i < c->eng->nin; i++) {
    const int ndi = c->arr[i] ? PyArray_NDIM(c->arr[i]) : 0;
    for (k = 0; k < nd; k++) {
      const npy_intp d = k < nd - ndi ? 1 : PyArray_DIM(c->arr[i], k - (nd - ndi));
      c->idims[i][k] = d;
      if (d == c->bshape[k] || d == 1) continue;
      if (c->bshape[k] != 1) {
        broadcast_error(c);
        return -1;
      }
      c->bshape[k] = d;
    }
  }
  c->N = 1;
  for (k = 0; k < nd; k++) c->N *= c->bshape[k];
  return 0;
}

/* The caller's out= array of output i, or NULL. */
static PyObject *user_output(const call *c, PyObject *out, int i) {
  return out != NULL && out != Py_None ? PyDict_GetItemString(out, c->eng->outs[i].name) : NULL;
}

/* Outputs that share memory would overwrite each other: refuse them, naming both. An input
 * that shares memory with an output is copied first, so the kernels read it unchanged. */
static int check_overlaps(call *c, PyObject *out) {
  const bbpy_engine *eng = c->eng;
  int i, j, r;
  if (out == NULL || out == Py_None) return 0;
  /* Every caller's output is checked first: the overlap tests below read them as arrays. */
  for (i = 0; i < eng->nout; i++) {
    PyObject *ui = requested(c, i) ? user_output(c, out, i) : NULL;
    if (ui != NULL && check_user_output(&eng->outs[i], c->nd, c->bshape, ui) < 0) return -1;
  }
  for (i = 0; i < eng->nout; i++) {
    PyObject *ui = requested(c, i) ? user_output(c, out, i) : NULL;
    if (ui == NULL) continue;
    for (j = i + 1; j < eng->nout; j++) {
      PyObject *uj = requested(c, j) ? user_output(c, out, j) : NULL;
      if (uj == NULL) continue;
      if ((r = bbpy_arrays_overlap((PyArrayObject *)ui, (PyArrayObject *)uj)) < 0) return -1;
      if (r) {
        PyErr_Format(PyExc_ValueError, "out['%s'] and out['%s']: the arrays share memory, so "
                     "one output would overwrite the other; give each output its own array",
                     eng->outs[i].name, eng->outs[j].name);
        return -1;
      }
    }
    for (j = 0; j < eng->nin; j++) {
      PyArrayObject *copy;
      if (c->arr[j] == NULL) continue;
      if ((r = bbpy_arrays_overlap(c->arr[j], (PyArrayObject *)ui)) < 0) return -1;
      if (!r) continue;
      copy = (PyArrayObject *)PyArray_NewCopy(c->arr[j], NPY_CORDER);
      if (copy == NULL) return -1;
      Py_DECREF(c->arr[j]);
      c->arr[j] = copy;
    }
  }
  return 0;
}

/* The output buffers, and the kernel slot each component writes. A slot claimed by an earlier
 * output is left to that one (copied after the loops). */
static int prepare_outputs(call *c, PyObject *out) {
  const bbpy_engine *eng = c->eng;
  int i, k;
  for (i = 0; i < BBPY_MAXSLOT; i++) c->slot[i] = NULL;
  for (i = 0; i < eng->nout; i++) {
    const bbpy_outspec *sp = &eng->outs[i];
    if (!requested(c, i)) continue;
    if (prepare_output(sp, c->nd, c->bshape, user_output(c, out, i), &c->st[i]) < 0) return -1;
    for (k = 0; k < sp->ncomp; k++)
      if (sp->slot[k] >= 0 && c->slot[sp->slot[k]] == NULL)
        c->slot[sp->slot[k]] = (double *)PyArray_DATA(c->st[i].buf) + k * c->N;
  }
  for (i = 0; i < eng->nin; i++)
    c->data[i] = c->arr[i] ? (const double *)PyArray_DATA(c->arr[i]) : &c->scal[i];
  return 0;
}

/* An outer product of two 1-D axes on the grid kernel; 0 if the inputs are not one. */
static int run_grid(const call *c, chunk *whole, int threads) {
  if (c->eng->eval_grid == NULL || c->eng->nin != 2 || c->nd != 2 || c->bshape[0] <= 1 ||
      c->bshape[1] <= 1)
    return 0;
  whole->in[0] = c->data[0];
  whole->in[1] = c->data[1];
  whole->grid = 1;
  if (c->idims[0][1] == 1 && c->idims[1][0] == 1) { /* a down the rows, b along them */
    whole->n = (size_t)c->bshape[0];
    whole->nb = (size_t)c->bshape[1];
    whole->rs = c->bshape[1];
    whole->cs = 1;
  } else if (c->idims[0][0] == 1 && c->idims[1][1] == 1) { /* the transposed layout */
    whole->n = (size_t)c->bshape[1];
    whole->nb = (size_t)c->bshape[0];
    whole->rs = 1;
    whole->cs = c->bshape[1];
  } else {
    whole->grid = 0;
    return 0;
  }
  run_split(whole, thread_count(threads, c->N), whole->rs);
  return 1;
}

/* Every input full-size or a scalar: one flat call; 0 if some input is neither. */
static int run_flat(const call *c, chunk *whole, int threads) {
  int i, k;
  whole->n = (size_t)c->N;
  for (i = 0; i < c->eng->nin; i++) {
    npy_intp sz = 1;
    for (k = 0; k < c->nd; k++) sz *= c->idims[i][k];
    if (sz != c->N && sz != 1) return 0;
    whole->in[i] = c->data[i];
    whole->st[i] = sz == c->N ? 1 : 0;
  }
  run_split(whole, thread_count(threads, c->N), 1);
  return 1;
}

/* General broadcasting: one kernel call per row along the last axis. */
static void run_rows(const call *c) {
  const bbpy_engine *eng = c->eng;
  const int nd = c->nd;
  ptrdiff_t stride[BBPY_MAXIN][NPY_MAXDIMS];
  npy_intp idx[NPY_MAXDIMS];
  const npy_intp inner = c->bshape[nd - 1], rows = c->N / inner;
  npy_intp r;
  int i, k;
  for (i = 0; i < eng->nin; i++) {
    ptrdiff_t s = 1;
    for (k = nd - 1; k >= 0; k--) {
      stride[i][k] = c->idims[i][k] == 1 ? 0 : s;
      s *= (ptrdiff_t)c->idims[i][k];
    }
  }
  for (k = 0; k < nd; k++) idx[k] = 0;
  for (r = 0; r < rows; r++) {
    const double *in[BBPY_MAXIN];
    ptrdiff_t ist[BBPY_MAXIN];
    double *slot[BBPY_MAXSLOT];
    for (i = 0; i < eng->nin; i++) {
      ptrdiff_t off = 0;
      for (k = 0; k < nd - 1; k++) off += (ptrdiff_t)idx[k] * stride[i][k];
      in[i] = c->data[i] + off;
      ist[i] = stride[i][nd - 1];
    }
    for (i = 0; i < eng->nslot; i++) slot[i] = c->slot[i] ? c->slot[i] + r * inner : NULL;
    eng->eval_n(c->params, (size_t)inner, in, ist, slot);
    for (k = nd - 2; k >= 0; k--) {
      if (++idx[k] < c->bshape[k]) break;
      idx[k] = 0;
    }
  }
}

/* The kernels over the whole broadcast, without the GIL. */
static void run_kernels(const call *c, int threads) {
  chunk whole;
  int i;
  if (c->N == 0) return;
  memset(&whole, 0, sizeof whole);
  whole.eng = c->eng;
  whole.params = c->params;
  for (i = 0; i < BBPY_MAXSLOT; i++) whole.slot[i] = c->slot[i];
  Py_BEGIN_ALLOW_THREADS;
  if (!run_grid(c, &whole, threads) && !run_flat(c, &whole, threads)) run_rows(c);
  Py_END_ALLOW_THREADS;
}

/* Components copied after the loops (the symmetric half of a 2x2, a slot written under
 * another name), then the temporaries copied into the callers' arrays. */
static int finish_outputs(call *c) {
  const bbpy_engine *eng = c->eng;
  const size_t bytes = (size_t)c->N * sizeof(double);
  int i, k;
  for (i = 0; i < eng->nout; i++) {
    const bbpy_outspec *sp = &eng->outs[i];
    double *base;
    if (!requested(c, i)) continue;
    base = (double *)PyArray_DATA(c->st[i].buf);
    for (k = 0; k < sp->ncomp; k++) {
      const int s = sp->slot[k];
      if (s <= -2)
        memcpy(base + k * c->N, base + (-2 - s) * c->N, bytes);
      else if (s >= 0 && c->slot[s] != base + k * c->N && bytes > 0)
        memcpy(base + k * c->N, c->slot[s], bytes);
    }
    if (c->st[i].copy_back) {
      PyObject *view = components_last(c->st[i].buf, sp->ncomp);
      if (view == NULL ||
          PyArray_CopyInto((PyArrayObject *)c->st[i].user, (PyArrayObject *)view) < 0) {
        Py_XDECREF(view);
        return -1;
      }
      Py_DECREF(view);
    }
  }
  return 0;
}

/* The Evaluation: the callers' own arrays, or views of the buffers with components last. */
static PyObject *make_result(const call *c) {
  const bbpy_engine *eng = c->eng;
  PyObject *shape = PyArray_IntTupleFromIntp(c->nd, c->bshape), *result;
  int i;
  if (shape == NULL) return NULL;
  result = bbpy_evaluation_new(shape);
  if (result == NULL) return NULL;
  for (i = 0; i < eng->nout; i++) {
    PyObject *value;
    if (!requested(c, i)) continue;
    if (c->st[i].user) {
      value = c->st[i].user;
      Py_INCREF(value);
    } else {
      value = components_last(c->st[i].buf, eng->outs[i].ncomp);
    }
    if (bbpy_evaluation_set_key(result, eng->keys[i], value) < 0) {
      Py_DECREF(result);
      return NULL;
    }
  }
  return result;
}

PyObject *bbpy_engine_run(const bbpy_engine *eng, const void *params, PyObject *const *inputs,
                          PyObject *outputs, PyObject *out, int threads) {
  PyObject *result = NULL;
  call c;
  int i;
  memset(&c, 0, sizeof c);
  c.eng = eng;
  c.params = params;
  if (requested_mask(eng, outputs, out, &c.mask) == 0 && convert_inputs(&c, inputs) == 0 &&
      broadcast(&c) == 0 && check_overlaps(&c, out) == 0 && prepare_outputs(&c, out) == 0) {
    run_kernels(&c, threads);
    if (finish_outputs(&c) == 0) result = make_result(&c);
  }
  for (i = 0; i < eng->nout; i++) Py_XDECREF(c.st[i].buf);
  for (i = 0; i < eng->nin; i++) Py_XDECREF(c.arr[i]);
  return result;
}
