/*
 * Structure types of biobiped._core: _Mono (u-SEA and passive tendon), _Biart, _BSEA.
 *
 * Each holds the C structure, validates it with the library's set-up function whenever a
 * parameter changes, and evaluates it through the shared engine (py_engine.c). The public
 * classes USEA, Passive, Biarticular and BSEA subclass these in python/biobiped/structures.py.
 */
#include <string.h>

#include "py_common.h"

#define ERRLEN 256

/* A real parameter: TypeError "Type.name: expected a real number, got T". */
static int parse_real(PyObject *obj, const char *owner, const char *name, double *v) {
  char full[96];
  PyOS_snprintf(full, sizeof full, "%s.%s", owner, name);
  return bbpy_parse_real(obj, full, v);
}

static int parse_pair_named(PyObject *obj, const char *owner, const char *name, double out[2]) {
  char full[96];
  PyOS_snprintf(full, sizeof full, "%s.%s", owner, name);
  return bbpy_parse_pair(obj, full, out);
}

static PyObject *pair(const double v[2]) { return Py_BuildValue("(dd)", v[0], v[1]); }

/* Raise ValueError "Type.message" for a failed set-up. */
static void setup_failed(PyObject *self, int rc, const char *msg) {
  char prefix[96];
  PyOS_snprintf(prefix, sizeof prefix, "%s.", Py_TYPE(self)->tp_name);
  bbpy_raise(rc, prefix, msg);
}

/* ---- objects never set up ------------------------------------------------------------------ */

/* The public class a core type stands for, for messages. */
static const char *public_name(PyObject *self) {
  const char *n = Py_TYPE(self)->tp_name, *dot = strrchr(n, '.');
  return dot ? dot + 1 : n;
}

/* -1 with ValueError unless the object passed set-up (BB_ERR_INVALID: used before set-up). */
static int not_ready(PyObject *self, int ready) {
  char msg[200];
  if (ready) return 0;
  PyOS_snprintf(msg, sizeof msg, "this %s was never set up: its __init__ did not run (an "
                "object made by __new__ alone, a subclass that skips super().__init__, or a "
                "pickle that bypasses the constructor); build it with %s(...)",
                public_name(self), public_name(self));
  bbpy_raise(BB_ERR_INVALID, "", msg);
  return -1;
}

int bbpy_struct_ready(PyObject *obj, const char *name) {
  int ready = 1;
  char prefix[64];
  if (PyObject_TypeCheck(obj, &BBMono_Type)) ready = ((BBMonoObject *)obj)->ready;
  if (PyObject_TypeCheck(obj, &BBBiart_Type)) ready = ((BBBiartObject *)obj)->ready;
  if (PyObject_TypeCheck(obj, &BBBsea_Type)) ready = ((BBBseaObject *)obj)->ready;
  if (ready) return 0;
  PyOS_snprintf(prefix, sizeof prefix, "%s: ", name);
  not_ready(obj, 0);
  {
    PyObject *type, *value, *tb;
    PyErr_Fetch(&type, &value, &tb);
    PyErr_Format(PyExc_ValueError, "%s%S", prefix, value ? value : Py_None);
    Py_XDECREF(type);
    Py_XDECREF(value);
    Py_XDECREF(tb);
  }
  return -1;
}

/* ---- engine adapters ----------------------------------------------------------------------- */

/* Kernel slots: the members of bb_*_arrays (tendon.h), in struct order, so slot MS_x is the
 * member x. The adapters fill the structs by member name from the slots. */
#define SLOT_(name, comment) MS_##name,
enum { BB_MONO_ARRAYS(SLOT_) MONO_NSLOT };
#undef SLOT_
#define SLOT_(name, comment) BS_##name,
enum { BB_BIART_ARRAYS(SLOT_) BIART_NSLOT };
#undef SLOT_
#define SLOT_(name, comment) ES_##name,
enum { BB_BSEA_ARRAYS(SLOT_) BSEA_NSLOT };
#undef SLOT_
#define MONO_PTR_(name, comment) .name = o[MS_##name],
#define BIART_PTR_(name, comment) .name = o[BS_##name],
#define BSEA_PTR_(name, comment) .name = o[ES_##name],

static void mono_eval_n(const void *p, size_t n, const double *const *in, const ptrdiff_t *st,
                        double *const *o) {
  const bb_mono_arrays a = {BB_MONO_ARRAYS(MONO_PTR_)};
  bb_mono_eval_n((const bb_mono *)p, n, in[0], st[0], in[1], st[1], &a);
}

static void mono_eval_grid(const void *p, size_t na, const double *a, ptrdiff_t as, size_t nb,
                           const double *b, ptrdiff_t bs, ptrdiff_t rs, ptrdiff_t cs,
                           double *const *o) {
  const bb_mono_arrays arr = {BB_MONO_ARRAYS(MONO_PTR_)};
  bb_mono_eval_grid((const bb_mono *)p, na, a, as, nb, b, bs, rs, cs, &arr);
}

static void biart_eval_n(const void *p, size_t n, const double *const *in, const ptrdiff_t *st,
                         double *const *o) {
  const bb_biart_arrays a = {BB_BIART_ARRAYS(BIART_PTR_)};
  bb_biart_eval_n((const bb_biart *)p, n, in[0], st[0], in[1], st[1], &a);
}

static void biart_eval_grid(const void *p, size_t na, const double *a, ptrdiff_t as, size_t nb,
                            const double *b, ptrdiff_t bs, ptrdiff_t rs, ptrdiff_t cs,
                            double *const *o) {
  const bb_biart_arrays arr = {BB_BIART_ARRAYS(BIART_PTR_)};
  bb_biart_eval_grid((const bb_biart *)p, na, a, as, nb, b, bs, rs, cs, &arr);
}

static void bsea_eval_n(const void *p, size_t n, const double *const *in, const ptrdiff_t *st,
                        double *const *o) {
  const bb_bsea_arrays a = {BB_BSEA_ARRAYS(BSEA_PTR_)};
  bb_bsea_eval_n((const bb_bsea *)p, n, in[0], st[0], in[1], st[1], in[2], st[2], in[3], st[3],
                 &a);
}
#undef MONO_PTR_
#undef BIART_PTR_
#undef BSEA_PTR_

static const char *const mono_inputs[] = {"q", "theta"};
static const char *const biart_inputs[] = {"q1", "q2"};
static const char *const bsea_inputs[] = {"q", "theta", "qdot", "thetadot"};

/* The outputs of evaluate(), declared once per kind:
 *   X(name, ncomp, {slots of the components}, default, motor)
 * default: computed when the call names no outputs; motor: only a u-SEA has it (a passive
 * tendon has no motor torque and no theta derivatives). A slot already written by an earlier
 * output of the same call is copied (lever_length, the clear name of the length Python has
 * always called lever; C's lever is the vector, lever_vector here). */
#define MONO_OUTPUTS(X)                                                                        \
  X(length, 1, {MS_length}, 1, 0)                                                              \
  X(elongation, 1, {MS_elongation}, 1, 0)                                                      \
  X(force, 1, {MS_force}, 1, 0)                                                                \
  X(lever, 1, {MS_lever_length}, 1, 0)                                                         \
  X(lever_vector, 2, {MS_lever_x MS_SEP_ MS_lever_y}, 0, 0)                                    \
  X(moment_arm, 1, {MS_moment_arm}, 1, 0)                                                      \
  X(tau_joint, 1, {MS_tau_joint}, 1, 0)                                                        \
  X(tau_motor, 1, {MS_tau_motor}, 1, 1)                                                        \
  X(dtau_joint_dq, 1, {MS_dtau_joint_dq}, 1, 0)                                                \
  X(dtau_joint_dtheta, 1, {MS_dtau_joint_dtheta}, 1, 1)                                        \
  X(dtau_motor_dq, 1, {MS_dtau_motor_dq}, 1, 1)                                                \
  X(dtau_motor_dtheta, 1, {MS_dtau_motor_dtheta}, 1, 1)                                        \
  X(lever_length, 1, {MS_lever_length}, 0, 0)

#define BIART_OUTPUTS(X)                                                                       \
  X(length, 1, {BS_length}, 1, 0)                                                              \
  X(elongation, 1, {BS_elongation}, 1, 0)                                                      \
  X(force, 1, {BS_force}, 1, 0)                                                                \
  X(lever, 2, {BS_lever_length1 MS_SEP_ BS_lever_length2}, 1, 0)                               \
  X(moment_arm, 2, {BS_moment_arm1 MS_SEP_ BS_moment_arm2}, 1, 0)                              \
  X(tau_joint, 2, {BS_tau_joint1 MS_SEP_ BS_tau_joint2}, 1, 0)                                 \
  X(stiffness, 4,                                                                              \
    {BS_stiffness11 MS_SEP_ BS_stiffness12 MS_SEP_ BBPY_COPY(1) MS_SEP_ BS_stiffness22}, 1, 0) \
  X(lever_length, 2, {BS_lever_length1 MS_SEP_ BS_lever_length2}, 0, 0)

#define BSEA_OUTPUTS(X)                                                                        \
  X(tau_joint, 1, {ES_tau_joint}, 1, 0)                                                        \
  X(tau_motor, 1, {ES_tau_motor}, 1, 0)                                                        \
  X(dtau_joint_dq, 1, {ES_dtau_joint_dq}, 1, 0)                                                \
  X(dtau_joint_dtheta, 1, {ES_dtau_joint_dtheta}, 1, 0)

#define MS_SEP_ ,
#define SPEC_(name, ncomp, slots, dflt, motor) {#name, ncomp, slots, dflt, motor},
#define COUNT_(name, ncomp, slots, dflt, motor) +1
static const bbpy_outspec mono_outs[] = {MONO_OUTPUTS(SPEC_)};
static const bbpy_outspec biart_outs[] = {BIART_OUTPUTS(SPEC_)};
static const bbpy_outspec bsea_outs[] = {BSEA_OUTPUTS(SPEC_)};
enum { MONO_NOUT = 0 MONO_OUTPUTS(COUNT_), BIART_NOUT = 0 BIART_OUTPUTS(COUNT_),
       BSEA_NOUT = 0 BSEA_OUTPUTS(COUNT_) };
#undef SPEC_
#undef COUNT_

static PyObject *mono_keys[MONO_NOUT], *passive_keys[MONO_NOUT], *biart_keys[BIART_NOUT],
    *bsea_keys[BSEA_NOUT];
static bbpy_engine mono_engine = {"USEA", 2, mono_inputs, MONO_NSLOT, mono_outs, MONO_NOUT,
                                  mono_eval_n, mono_eval_grid, mono_keys, 0, 0};
static bbpy_engine passive_engine = {"Passive", 2, mono_inputs, MONO_NSLOT, mono_outs, MONO_NOUT,
                                     mono_eval_n, mono_eval_grid, passive_keys, 0, 0};
static bbpy_engine biart_engine = {"Biarticular", 2, biart_inputs, BIART_NSLOT, biart_outs,
                                   BIART_NOUT, biart_eval_n, biart_eval_grid, biart_keys, 0, 0};
static bbpy_engine bsea_engine = {"BSEA", 4, bsea_inputs, BSEA_NSLOT, bsea_outs, BSEA_NOUT,
                                  bsea_eval_n, NULL, bsea_keys, 0, 0};

int bbpy_structs_init(void) {
  if (bbpy_engine_init(&mono_engine, 0) < 0 || bbpy_engine_init(&passive_engine, 1) < 0 ||
      bbpy_engine_init(&biart_engine, 0) < 0 || bbpy_engine_init(&bsea_engine, 0) < 0)
    return -1;
  return 0;
}

/* The engines, for the table the Python layer checks itself against (bbpy_output_table). */
const bbpy_engine *bbpy_struct_engine(const char *kind) {
  if (strcmp(kind, "usea") == 0) return &mono_engine;
  if (strcmp(kind, "passive") == 0) return &passive_engine;
  if (strcmp(kind, "biarticular") == 0) return &biart_engine;
  if (strcmp(kind, "bsea") == 0) return &bsea_engine;
  return NULL;
}

/* ---- _Mono --------------------------------------------------------------------------------- */

/* Validate m (a passive tendon has r_m = 0) and keep it, with passive. Setters validate a
 * modified copy, so a rejected value leaves the structure unchanged. */
static int mono_commit(BBMonoObject *self, bb_mono *m, int passive) {
  char msg[ERRLEN];
  int rc;
  if (passive && m->r_m != 0.0) {
    PyErr_Format(PyExc_ValueError, "%s.r_m: a passive tendon has no motor pulley, r_m must be 0",
                 Py_TYPE(self)->tp_name);
    return -1;
  }
  if ((rc = bb_mono_setup(m, msg, sizeof msg)) != BB_OK) {
    setup_failed((PyObject *)self, rc, msg);
    return -1;
  }
  self->m = *m;
  self->passive = passive;
  self->ready = 1;
  return 0;
}

static int mono_init(BBMonoObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"k", "r_m", "fixed", "attach", "q0", "passive", NULL};
  PyObject *ok, *orm, *ofixed, *oattach, *oq0;
  int passive = 0;
  const char *owner = Py_TYPE(self)->tp_name;
  bb_mono m;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOOOO|$p", kw, &ok, &orm, &ofixed, &oattach, &oq0,
                                   &passive))
    return -1;
  if (parse_real(ok, owner, "k", &m.k) < 0 || parse_real(orm, owner, "r_m", &m.r_m) < 0 ||
      parse_pair_named(ofixed, owner, "fixed", m.fixed) < 0 ||
      parse_pair_named(oattach, owner, "attach", m.attach) < 0 ||
      parse_real(oq0, owner, "q0", &m.q0) < 0)
    return -1;
  m.length0 = 0.0;
  return mono_commit(self, &m, passive);
}

/* Arguments of the evaluate methods, parsed by hand (this is the hot path of small calls):
 * up to nin inputs by position or name, of which the first nreq are required, and the
 * keyword-only outputs= and out=. Returns 0 or -1 with TypeError set. */
static int parse_eval_args(PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames,
                           const char *const *names, int nin, int nreq, PyObject **in,
                           PyObject **outputs, PyObject **out, int *threads) {
  Py_ssize_t i, nkw = kwnames ? PyTuple_GET_SIZE(kwnames) : 0;
  int j;
  for (j = 0; j < nin; j++) in[j] = NULL;
  if (nargs > nin) {
    PyErr_Format(PyExc_TypeError, "evaluate() takes at most %d positional arguments (%zd given)",
                 nin, nargs);
    return -1;
  }
  for (i = 0; i < nargs; i++) in[i] = args[i];
  for (i = 0; i < nkw; i++) {
    PyObject *k = PyTuple_GET_ITEM(kwnames, i), *v = args[nargs + i];
    if (PyUnicode_CompareWithASCIIString(k, "outputs") == 0) {
      *outputs = v;
      continue;
    }
    if (PyUnicode_CompareWithASCIIString(k, "out") == 0) {
      *out = v;
      continue;
    }
    if (PyUnicode_CompareWithASCIIString(k, "threads") == 0) {
      long t = v == Py_None ? 0 : PyLong_AsLong(v);
      if ((t == -1 && PyErr_Occurred()) || t < 0 || PyBool_Check(v)) {
        PyErr_Clear();
        PyErr_SetString(PyExc_ValueError, "threads: expected None or an int >= 1");
        return -1;
      }
      *threads = (int)(t > 64 ? 64 : t);
      continue;
    }
    for (j = 0; j < nin; j++)
      if (PyUnicode_CompareWithASCIIString(k, names[j]) == 0) break;
    if (j == nin) {
      PyErr_Format(PyExc_TypeError, "evaluate() got an unexpected keyword argument %R", k);
      return -1;
    }
    if (in[j] != NULL) {
      PyErr_Format(PyExc_TypeError, "evaluate() got multiple values for argument '%s'", names[j]);
      return -1;
    }
    in[j] = v;
  }
  for (j = 0; j < nreq; j++)
    if (in[j] == NULL) {
      PyErr_Format(PyExc_TypeError, "evaluate() missing required argument '%s'", names[j]);
      return -1;
    }
  return 0;
}

static PyObject *mono_evaluate(BBMonoObject *self, PyObject *const *args, Py_ssize_t nargs,
                               PyObject *kwnames) {
  PyObject *outputs = Py_None, *out = Py_None, *in[2];
  int threads = 0;
  if (not_ready((PyObject *)self, self->ready) < 0 ||
      parse_eval_args(args, nargs, kwnames, mono_inputs, 2, self->passive ? 1 : 2, in, &outputs,
                      &out, &threads) < 0)
    return NULL;
  if (self->passive) {
    if (in[1] != NULL) {
      PyErr_SetString(PyExc_TypeError, "evaluate(): a passive tendon has no motor angle; call "
                      "evaluate(q)");
      return NULL;
    }
    return bbpy_engine_run(&passive_engine, &self->m, in, outputs, out, threads);
  }
  return bbpy_engine_run(&mono_engine, &self->m, in, outputs, out, threads);
}

#define NO_DELETE(v, name)                                                                     \
  if ((v) == NULL) {                                                                           \
    PyErr_SetString(PyExc_AttributeError, "cannot delete " name);                              \
    return -1;                                                                                 \
  }

static PyObject *mono_get_k(BBMonoObject *s, void *c) { (void)c; return PyFloat_FromDouble(s->m.k); }
static PyObject *mono_get_r_m(BBMonoObject *s, void *c) { (void)c; return PyFloat_FromDouble(s->m.r_m); }
static PyObject *mono_get_q0(BBMonoObject *s, void *c) { (void)c; return PyFloat_FromDouble(s->m.q0); }
static PyObject *mono_get_fixed(BBMonoObject *s, void *c) { (void)c; return pair(s->m.fixed); }
static PyObject *mono_get_attach(BBMonoObject *s, void *c) { (void)c; return pair(s->m.attach); }
static PyObject *mono_get_len0(BBMonoObject *s, void *c) { (void)c; return PyFloat_FromDouble(s->m.length0); }
static PyObject *mono_get_passive(BBMonoObject *s, void *c) { (void)c; return PyBool_FromLong(s->passive); }

static int mono_set_k(BBMonoObject *s, PyObject *v, void *c) {
  bb_mono m = s->m;
  (void)c;
  NO_DELETE(v, "k");
  if (parse_real(v, Py_TYPE(s)->tp_name, "k", &m.k) < 0) return -1;
  return mono_commit(s, &m, s->passive);
}
static int mono_set_r_m(BBMonoObject *s, PyObject *v, void *c) {
  bb_mono m = s->m;
  (void)c;
  NO_DELETE(v, "r_m");
  if (parse_real(v, Py_TYPE(s)->tp_name, "r_m", &m.r_m) < 0) return -1;
  return mono_commit(s, &m, s->passive);
}
static int mono_set_q0(BBMonoObject *s, PyObject *v, void *c) {
  bb_mono m = s->m;
  (void)c;
  NO_DELETE(v, "q0");
  if (parse_real(v, Py_TYPE(s)->tp_name, "q0", &m.q0) < 0) return -1;
  return mono_commit(s, &m, s->passive);
}
static int mono_set_fixed(BBMonoObject *s, PyObject *v, void *c) {
  bb_mono m = s->m;
  (void)c;
  NO_DELETE(v, "fixed");
  if (parse_pair_named(v, Py_TYPE(s)->tp_name, "fixed", m.fixed) < 0) return -1;
  return mono_commit(s, &m, s->passive);
}
static int mono_set_attach(BBMonoObject *s, PyObject *v, void *c) {
  bb_mono m = s->m;
  (void)c;
  NO_DELETE(v, "attach");
  if (parse_pair_named(v, Py_TYPE(s)->tp_name, "attach", m.attach) < 0) return -1;
  return mono_commit(s, &m, s->passive);
}

static PyGetSetDef mono_getset[] = {
    {"k", (getter)mono_get_k, (setter)mono_set_k, "Spring stiffness [N/m], >= 0.", NULL},
    {"r_m", (getter)mono_get_r_m, (setter)mono_set_r_m,
     "Motor pulley radius [m], >= 0 (0 for a passive tendon).", NULL},
    {"fixed", (getter)mono_get_fixed, (setter)mono_set_fixed,
     "Fixed point P on the proximal segment, (x, y) in the proximal joint frame [m].", NULL},
    {"attach", (getter)mono_get_attach, (setter)mono_set_attach,
     "Attachment point a on the distal segment, (x, y) in the distal joint frame [m].", NULL},
    {"q0", (getter)mono_get_q0, (setter)mono_set_q0,
     "Rest angle [rad]: the spring is at rest at q = q0, theta = 0.", NULL},
    {"rest_length", (getter)mono_get_len0, NULL, "Tendon length L(q0) [m] (derived).", NULL},
    {"passive", (getter)mono_get_passive, NULL, "True for a passive tendon (no motor).", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef mono_methods[] = {
    {"evaluate", (PyCFunction)(void (*)(void))mono_evaluate, METH_FASTCALL | METH_KEYWORDS,
     "evaluate(q, theta, *, outputs=None, out=None, threads=None) -> Evaluation\n\n"
     "u-SEA: joint angle q and motor angle theta [rad]; a passive tendon takes q only.\n"
     "Inputs broadcast like numpy; outputs= selects output names, out= maps names to\n"
     "float64 arrays to write into; threads= limits the threads of large calls (None:\n"
     "all cores from 65536 configurations per thread)."},
    {NULL, NULL, 0, NULL}};

PyTypeObject BBMono_Type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "biobiped._core._Mono",
    .tp_basicsize = sizeof(BBMonoObject),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "Monoarticular tendon (C core); use biobiped.USEA or biobiped.Passive.",
    .tp_methods = mono_methods,
    .tp_getset = mono_getset,
    .tp_init = (initproc)mono_init,
    .tp_new = PyType_GenericNew,
};

/* ---- _Biart -------------------------------------------------------------------------------- */

static int biart_commit(BBBiartObject *self, bb_biart *b) {
  char msg[ERRLEN];
  int rc = bb_biart_setup(b, msg, sizeof msg);
  if (rc != BB_OK) {
    setup_failed((PyObject *)self, rc, msg);
    return -1;
  }
  self->b = *b;
  self->ready = 1;
  return 0;
}

static int biart_init(BBBiartObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"k", "fixed", "offset", "attach", "q0", NULL};
  PyObject *ok, *ofixed, *ooffset, *oattach, *oq0;
  const char *owner = Py_TYPE(self)->tp_name;
  bb_biart b;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOOOO", kw, &ok, &ofixed, &ooffset, &oattach, &oq0))
    return -1;
  if (parse_real(ok, owner, "k", &b.k) < 0 || parse_pair_named(ofixed, owner, "fixed", b.fixed) < 0 ||
      parse_pair_named(ooffset, owner, "offset", b.offset) < 0 ||
      parse_pair_named(oattach, owner, "attach", b.attach) < 0 ||
      parse_pair_named(oq0, owner, "q0", b.q0) < 0)
    return -1;
  b.length0 = 0.0;
  return biart_commit(self, &b);
}

static PyObject *biart_evaluate(BBBiartObject *self, PyObject *const *args, Py_ssize_t nargs,
                                PyObject *kwnames) {
  PyObject *outputs = Py_None, *out = Py_None, *in[2];
  int threads = 0;
  if (not_ready((PyObject *)self, self->ready) < 0 ||
      parse_eval_args(args, nargs, kwnames, biart_inputs, 2, 2, in, &outputs, &out, &threads) < 0)
    return NULL;
  return bbpy_engine_run(&biart_engine, &self->b, in, outputs, out, threads);
}

static PyObject *biart_get_k(BBBiartObject *s, void *c) { (void)c; return PyFloat_FromDouble(s->b.k); }
static PyObject *biart_get_fixed(BBBiartObject *s, void *c) { (void)c; return pair(s->b.fixed); }
static PyObject *biart_get_offset(BBBiartObject *s, void *c) { (void)c; return pair(s->b.offset); }
static PyObject *biart_get_attach(BBBiartObject *s, void *c) { (void)c; return pair(s->b.attach); }
static PyObject *biart_get_q0(BBBiartObject *s, void *c) { (void)c; return pair(s->b.q0); }
static PyObject *biart_get_len0(BBBiartObject *s, void *c) { (void)c; return PyFloat_FromDouble(s->b.length0); }

static int biart_set_k(BBBiartObject *s, PyObject *v, void *c) {
  bb_biart b = s->b;
  (void)c;
  NO_DELETE(v, "k");
  if (parse_real(v, Py_TYPE(s)->tp_name, "k", &b.k) < 0) return -1;
  return biart_commit(s, &b);
}

#define BIART_PAIR_SETTER(field)                                                               \
  static int biart_set_##field(BBBiartObject *s, PyObject *v, void *c) {                        \
    bb_biart b = s->b;                                                                         \
    (void)c;                                                                                   \
    NO_DELETE(v, #field);                                                                      \
    if (parse_pair_named(v, Py_TYPE(s)->tp_name, #field, b.field) < 0) return -1;              \
    return biart_commit(s, &b);                                                                \
  }
BIART_PAIR_SETTER(fixed)
BIART_PAIR_SETTER(offset)
BIART_PAIR_SETTER(attach)
BIART_PAIR_SETTER(q0)

static PyGetSetDef biart_getset[] = {
    {"k", (getter)biart_get_k, (setter)biart_set_k, "Spring stiffness [N/m], >= 0.", NULL},
    {"fixed", (getter)biart_get_fixed, (setter)biart_set_fixed,
     "Fixed point P on the proximal segment of joint 1, joint-1 frame [m].", NULL},
    {"offset", (getter)biart_get_offset, (setter)biart_set_offset,
     "Position r12 of joint 2 in the middle segment's frame [m].", NULL},
    {"attach", (getter)biart_get_attach, (setter)biart_set_attach,
     "Attachment point a on the distal segment, joint-2 frame [m].", NULL},
    {"q0", (getter)biart_get_q0, (setter)biart_set_q0, "Rest angles (q10, q20) [rad].", NULL},
    {"rest_length", (getter)biart_get_len0, NULL, "Tendon length at the rest angles [m].", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef biart_methods[] = {
    {"evaluate", (PyCFunction)(void (*)(void))biart_evaluate, METH_FASTCALL | METH_KEYWORDS,
     "evaluate(q1, q2, *, outputs=None, out=None, threads=None) -> Evaluation"},
    {NULL, NULL, 0, NULL}};

PyTypeObject BBBiart_Type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "biobiped._core._Biart",
    .tp_basicsize = sizeof(BBBiartObject),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "Biarticular passive tendon (C core); use biobiped.Biarticular.",
    .tp_methods = biart_methods,
    .tp_getset = biart_getset,
    .tp_init = (initproc)biart_init,
    .tp_new = PyType_GenericNew,
};

/* ---- _BSEA --------------------------------------------------------------------------------- */

static int bsea_commit(BBBseaObject *self, bb_bsea *s) {
  char msg[ERRLEN];
  int rc = bb_bsea_setup(s, msg, sizeof msg);
  if (rc != BB_OK) {
    setup_failed((PyObject *)self, rc, msg);
    return -1;
  }
  self->s = *s;
  self->ready = 1;
  return 0;
}

static int bsea_init(BBBseaObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"k", "d", NULL};
  PyObject *ok, *od = NULL;
  const char *owner = Py_TYPE(self)->tp_name;
  bb_bsea s;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "O|O", kw, &ok, &od)) return -1;
  s.d = 0.0;
  if (parse_real(ok, owner, "k", &s.k) < 0 || (od && parse_real(od, owner, "d", &s.d) < 0))
    return -1;
  return bsea_commit(self, &s);
}

static PyObject *bsea_evaluate(BBBseaObject *self, PyObject *const *args, Py_ssize_t nargs,
                               PyObject *kwnames) {
  PyObject *outputs = Py_None, *out = Py_None, *in[4];
  int threads = 0;
  if (not_ready((PyObject *)self, self->ready) < 0 ||
      parse_eval_args(args, nargs, kwnames, bsea_inputs, 4, 2, in, &outputs, &out, &threads) < 0)
    return NULL;
  return bbpy_engine_run(&bsea_engine, &self->s, in, outputs, out, threads);
}

static PyObject *bsea_get_k(BBBseaObject *s, void *c) { (void)c; return PyFloat_FromDouble(s->s.k); }
static PyObject *bsea_get_d(BBBseaObject *s, void *c) { (void)c; return PyFloat_FromDouble(s->s.d); }
static int bsea_set_k(BBBseaObject *s, PyObject *v, void *c) {
  bb_bsea b = s->s;
  (void)c;
  NO_DELETE(v, "k");
  if (parse_real(v, Py_TYPE(s)->tp_name, "k", &b.k) < 0) return -1;
  return bsea_commit(s, &b);
}
static int bsea_set_d(BBBseaObject *s, PyObject *v, void *c) {
  bb_bsea b = s->s;
  (void)c;
  NO_DELETE(v, "d");
  if (parse_real(v, Py_TYPE(s)->tp_name, "d", &b.d) < 0) return -1;
  return bsea_commit(s, &b);
}

static PyGetSetDef bsea_getset[] = {
    {"k", (getter)bsea_get_k, (setter)bsea_set_k, "Torsional stiffness [N m/rad], >= 0.", NULL},
    {"d", (getter)bsea_get_d, (setter)bsea_set_d, "Torsional damping [N m s/rad], >= 0.", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef bsea_methods[] = {
    {"evaluate", (PyCFunction)(void (*)(void))bsea_evaluate, METH_FASTCALL | METH_KEYWORDS,
     "evaluate(q, theta, qdot=0, thetadot=0, *, outputs=None, out=None, threads=None) -> "
     "Evaluation"},
    {NULL, NULL, 0, NULL}};

PyTypeObject BBBsea_Type = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "biobiped._core._BSEA",
    .tp_basicsize = sizeof(BBBseaObject),
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "Bidirectional SEA (C core); use biobiped.BSEA.",
    .tp_methods = bsea_methods,
    .tp_getset = bsea_getset,
    .tp_init = (initproc)bsea_init,
    .tp_new = PyType_GenericNew,
};
