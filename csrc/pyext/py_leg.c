/*
 * Leg evaluation and BioBiped1 presets for biobiped._core.
 */
#include <stddef.h>
#include <string.h>

#include "py_common.h"

#define ERRLEN 256

/* The public class of each structure kind, and its core type. */
static const char *kind_class(int kind) {
  switch (kind) {
  case BB_KIND_BSEA: return "BSEA";
  case BB_KIND_USEA: return "USEA";
  case BB_KIND_PASSIVE: return "Passive";
  default: return "Biarticular";
  }
}

static PyTypeObject *kind_type(int kind) {
  return kind == BB_KIND_BSEA ? &BBBsea_Type : kind == BB_KIND_BIART ? &BBBiart_Type : &BBMono_Type;
}

/* Copy structure object o into member s of leg (o of the right type, checked). */
static int put_structure(bb_leg *leg, int s, PyObject *o) {
  const char *name = bb_structure_name(s);
  const int kind = bb_structure_kind(s);
  char owner[32];
  if (!PyObject_TypeCheck(o, kind_type(kind))) {
    PyErr_Format(PyExc_TypeError, "%s: expected a %s or None, got %s", name, kind_class(kind),
                 Py_TYPE(o)->tp_name);
    return -1;
  }
  PyOS_snprintf(owner, sizeof owner, "Leg.%s", name);
  if (bbpy_struct_ready(o, owner) < 0) return -1;
  if (kind == BB_KIND_USEA && ((BBMonoObject *)o)->passive) {
    PyErr_Format(PyExc_TypeError, "%s: expected a USEA (motor-driven tendon), got a Passive",
                 name);
    return -1;
  }
  if (kind == BB_KIND_BSEA)
    *bb_leg_bsea(leg, s) = ((BBBseaObject *)o)->s;
  else if (kind == BB_KIND_BIART)
    *bb_leg_biart(leg, s) = ((BBBiartObject *)o)->b;
  else
    *bb_leg_mono(leg, s) = ((BBMonoObject *)o)->m;
  leg->enabled |= BB_MASK(s);
  return 0;
}

int bbpy_leg_from_tuple(PyObject *structs, bb_leg *leg) {
  char msg[ERRLEN];
  int s, rc;
  if (!PyTuple_Check(structs) || PyTuple_GET_SIZE(structs) != BB_NSTRUCT) {
    PyErr_Format(PyExc_TypeError, "structures: expected a tuple of %d structures or None",
                 BB_NSTRUCT);
    return -1;
  }
  memset(leg, 0, sizeof(*leg));
  for (s = 0; s < BB_NSTRUCT; s++) {
    PyObject *o = PyTuple_GET_ITEM(structs, s);
    if (o != Py_None && put_structure(leg, s, o) < 0) return -1;
  }
  if ((rc = bb_leg_setup(leg, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "Leg.", msg);
    return -1;
  }
  return 0;
}

/* structure_table() -> ((name, kind, joints, motor, description), ...) in bbtStructure order:
 * the C table the Python classes are built from (kind "bsea", "usea", "passive" or
 * "biarticular"; joints a tuple of joint indices, proximal first; motor a joint index or
 * None). */
PyObject *bbpy_structure_table(PyObject *self, PyObject *noargs) {
  static const char *const kinds[] = {"bsea", "usea", "passive", "biarticular"};
  PyObject *t = PyTuple_New(BB_NSTRUCT);
  int s;
  (void)self;
  (void)noargs;
  if (t == NULL) return NULL;
  for (s = 0; s < BB_NSTRUCT; s++) {
    int j1, j2;
    const int motor = bb_structure_motor(s);
    PyObject *row, *joints, *m;
    bb_structure_joints(s, &j1, &j2);
    joints = j2 >= 0 ? Py_BuildValue("(ii)", j1, j2) : Py_BuildValue("(i)", j1);
    m = motor >= 0 ? PyLong_FromLong(motor) : (Py_INCREF(Py_None), Py_None);
    row = joints && m ? Py_BuildValue("(ssOOs)", bb_structure_name(s), kinds[bb_structure_kind(s)],
                                      joints, m, bb_structure_description(s))
                      : NULL;
    Py_XDECREF(joints);
    Py_XDECREF(m);
    if (row == NULL) {
      Py_DECREF(t);
      return NULL;
    }
    PyTuple_SET_ITEM(t, s, row);
  }
  return t;
}

/* output_table(kind) -> ((name, ncomp, default), ...): the outputs evaluate() offers for a
 * structure kind, in the extension's order. */
PyObject *bbpy_output_table(PyObject *self, PyObject *arg) {
  const char *kind = PyUnicode_Check(arg) ? PyUnicode_AsUTF8(arg) : NULL;
  const bbpy_engine *eng = kind ? bbpy_struct_engine(kind) : NULL;
  PyObject *l;
  int i;
  (void)self;
  if (eng == NULL) {
    PyErr_Format(PyExc_ValueError, "kind: expected 'bsea', 'usea', 'passive' or 'biarticular', "
                 "got %R", arg);
    return NULL;
  }
  l = PyList_New(0);
  for (i = 0; l && i < eng->nout; i++) {
    if (!(eng->allowed & (1u << i))) continue;
    if (bbpy_append(l, Py_BuildValue("(siO)", eng->outs[i].name, eng->outs[i].ncomp,
                                     (eng->defaults & (1u << i)) ? Py_True : Py_False)) < 0) {
      Py_DECREF(l);
      return NULL;
    }
  }
  return l;
}

/* The outputs of Leg.evaluate, declared once: X(name, bb_leg_out member, trailing shape),
 * each the member's array per configuration. */
#define LEG_OUTPUTS(X)                                                                         \
  X(tau_joint, tau_joint, BB_NJOINT, 0)                                                        \
  X(tau_motor, tau_motor, BB_NJOINT, 0)                                                        \
  X(jacobian, dtau_joint, BB_NJOINT, 2 * BB_NJOINT)                                            \
  X(motor_jacobian, dtau_motor, BB_NJOINT, 2 * BB_NJOINT)                                      \
  X(stiffness_sum, stiffness_sum, BB_NJOINT, 0)                                                \
  X(tau_structure, tau_struct, BB_NSTRUCT, 2)                                                  \
  X(tau_structure_motor, tau_struct_motor, BB_NSTRUCT, 0)                                      \
  X(force, force_struct, BB_NSTRUCT, 0)

typedef struct leg_output {
  const char *name;
  size_t offset, size; /* of the member in bb_leg_out [bytes] */
  npy_intp dim1, dim2; /* trailing shape: (dim1,) or (dim1, dim2) when dim2 > 0 */
} leg_output;

#define ROW_(name, member, d1, d2)                                                             \
  {#name, offsetof(bb_leg_out, member), sizeof(((bb_leg_out *)0)->member), d1, d2},
static const leg_output leg_outputs[] = {LEG_OUTPUTS(ROW_)};
#undef ROW_
#define COUNT_(name, member, d1, d2) +1
enum { LEG_NOUT = 0 LEG_OUTPUTS(COUNT_) };
#undef COUNT_

static const char *const leg_inputs[4] = {"q", "theta", "qdot", "thetadot"};

/* The inputs as float64 arrays of one shape (..., 3); qdot and thetadot may be absent. */
static int leg_arrays(PyObject *const *objs, PyArrayObject **in) {
  int i, k, nd;
  for (i = 0; i < 4; i++) {
    if (objs[i] == Py_None) continue;
    in[i] = bbpy_as_double_array(objs[i], leg_inputs[i]);
    if (in[i] == NULL || bbpy_check_finite(in[i], leg_inputs[i]) < 0) return -1;
  }
  nd = PyArray_NDIM(in[0]);
  if (nd < 1 || PyArray_DIM(in[0], nd - 1) != BB_NJOINT) {
    PyErr_SetString(PyExc_ValueError, "q: the last axis must have length 3 (hip, knee, ankle)");
    return -1;
  }
  for (i = 1; i < 4; i++) {
    int same = in[i] == NULL || PyArray_NDIM(in[i]) == nd;
    for (k = 0; same && in[i] && k < nd; k++) same = PyArray_DIM(in[i], k) == PyArray_DIM(in[0], k);
    if (!same) {
      PyErr_SetString(PyExc_ValueError, "q, theta, qdot, thetadot: must have the same shape");
      return -1;
    }
  }
  return 0;
}

/* Evaluate the leg at the n configurations of in[] into the output arrays, without the GIL. */
static void leg_loop(const bb_leg *leg, npy_intp n, PyArrayObject *const *in,
                     PyArrayObject *const *out) {
  const double *q = PyArray_DATA(in[0]), *th = PyArray_DATA(in[1]);
  const double *qd = in[2] ? PyArray_DATA(in[2]) : NULL, *td = in[3] ? PyArray_DATA(in[3]) : NULL;
  char *dst[LEG_NOUT];
  npy_intp p;
  int i;
  for (i = 0; i < LEG_NOUT; i++) dst[i] = PyArray_BYTES(out[i]);
  Py_BEGIN_ALLOW_THREADS;
  for (p = 0; p < n; p++) {
    bb_leg_out o;
    const npy_intp at = BB_NJOINT * p;
    bb_leg_eval(leg, q + at, th + at, qd ? qd + at : NULL, td ? td + at : NULL, &o);
    for (i = 0; i < LEG_NOUT; i++)
      memcpy(dst[i] + (size_t)p * leg_outputs[i].size, (const char *)&o + leg_outputs[i].offset,
             leg_outputs[i].size);
  }
  Py_END_ALLOW_THREADS;
}

/* leg_eval(structures, q, theta, qdot, thetadot): inputs already broadcast to one shape
 * (..., 3) by the Python layer; qdot and thetadot may be None. */
PyObject *bbpy_leg_eval(PyObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"structures", "q", "theta", "qdot", "thetadot", NULL};
  PyObject *structs, *objs[4] = {NULL, NULL, Py_None, Py_None}, *ev = NULL, *shape;
  PyArrayObject *in[4] = {NULL, NULL, NULL, NULL}, *out[LEG_NOUT];
  npy_intp dims[NPY_MAXDIMS];
  bb_leg leg;
  int nd = 0, i;
  (void)self;
  for (i = 0; i < LEG_NOUT; i++) out[i] = NULL;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOO|OO", kw, &structs, &objs[0], &objs[1],
                                   &objs[2], &objs[3]) ||
      bbpy_leg_from_tuple(structs, &leg) < 0 || leg_arrays(objs, in) < 0)
    goto done;
  nd = PyArray_NDIM(in[0]);
  for (i = 0; i < nd - 1; i++) dims[i] = PyArray_DIM(in[0], i);
  for (i = 0; i < LEG_NOUT; i++) {
    const leg_output *lo = &leg_outputs[i];
    dims[nd - 1] = lo->dim1;
    dims[nd] = lo->dim2;
    out[i] = (PyArrayObject *)PyArray_EMPTY(nd + (lo->dim2 > 0), dims, NPY_DOUBLE, 0);
    if (out[i] == NULL) goto done;
  }
  leg_loop(&leg, PyArray_SIZE(in[0]) / BB_NJOINT, in, out);
  if ((shape = PyArray_IntTupleFromIntp(nd - 1, dims)) == NULL ||
      (ev = bbpy_evaluation_new(shape)) == NULL)
    goto done;
  for (i = 0; i < LEG_NOUT; i++) {
    PyObject *a = (PyObject *)out[i];
    out[i] = NULL; /* bbpy_evaluation_set steals it, also when it fails */
    if (bbpy_evaluation_set(ev, leg_outputs[i].name, a) < 0) {
      Py_CLEAR(ev);
      break;
    }
  }
done:
  for (i = 0; i < LEG_NOUT; i++) Py_XDECREF(out[i]);
  for (i = 0; i < 4; i++) Py_XDECREF(in[i]);
  return ev;
}

/* ---- presets ------------------------------------------------------------------------------- */

static int struct_index(PyObject *name) {
  int s;
  if (!PyUnicode_Check(name)) return -1;
  for (s = 0; s < BB_NSTRUCT; s++)
    if (PyUnicode_CompareWithASCIIString(name, bb_structure_name(s)) == 0) return s;
  return -1;
}

static PyObject *pair(double a, double b) { return Py_BuildValue("(dd)", a, b); }

/* A new empty dict stored as d[key]: borrowed (d holds it), or NULL with the error set. */
static PyObject *sub_dict(PyObject *d, const char *key) {
  PyObject *sub = PyDict_New();
  return bbpy_set_item(d, key, sub) < 0 ? NULL : sub;
}

static PyObject *preset_to_dict(const bb_preset *p) {
  PyObject *d = PyDict_New(), *fixed, *fa, *aa, *k, *ap, *q0;
  int s;
  if (d == NULL) return NULL;
  if (bbpy_set_item(d, "ap_radius",
               Py_BuildValue("(ddddd)", p->ap_radius[0], p->ap_radius[1], p->ap_radius[2],
                             p->ap_radius[3], p->ap_radius[4])) < 0 ||
      bbpy_set_item(d, "r_m", PyFloat_FromDouble(p->r_m)) < 0 ||
      bbpy_set_item(d, "thigh_length", PyFloat_FromDouble(p->thigh_length)) < 0 ||
      bbpy_set_item(d, "shank_length", PyFloat_FromDouble(p->shank_length)) < 0 ||
      bbpy_set_item(d, "glil_d", PyFloat_FromDouble(p->glil_d)) < 0 ||
      (fixed = sub_dict(d, "fixed")) == NULL || (fa = sub_dict(d, "fixed_angle")) == NULL ||
      (aa = sub_dict(d, "attach_angle")) == NULL || (k = sub_dict(d, "k")) == NULL ||
      (ap = sub_dict(d, "ap")) == NULL || (q0 = sub_dict(d, "q0")) == NULL)
    goto fail;
  for (s = 0; s < BB_NSTRUCT; s++) {
    const char *n = bb_structure_name(s);
    if (bbpy_set_item(k, n, PyFloat_FromDouble(p->k[s])) < 0) goto fail;
    if (bb_structure_kind(s) == BB_KIND_BSEA) continue;
    if (bbpy_set_item(aa, n, PyFloat_FromDouble(p->attach_angle[s])) < 0) goto fail;
    if (bb_structure_kind(s) != BB_KIND_BIART) {
      if (bbpy_set_item(fixed, n, pair(p->fixed[s][0], p->fixed[s][1])) < 0 ||
          bbpy_set_item(ap, n, PyLong_FromLong(p->ap[s][0])) < 0 ||
          bbpy_set_item(q0, n, PyFloat_FromDouble(p->q0[s][0])) < 0)
        goto fail;
    } else {
      if (bbpy_set_item(fa, n, PyFloat_FromDouble(p->fixed_angle[s])) < 0 ||
          bbpy_set_item(ap, n, Py_BuildValue("(ii)", p->ap[s][0], p->ap[s][1])) < 0 ||
          bbpy_set_item(q0, n, pair(p->q0[s][0], p->q0[s][1])) < 0)
        goto fail;
    }
  }
  return d;
fail:
  Py_DECREF(d);
  return NULL;
}

/* A real preset value: TypeError "preset[what]: expected a real number, got T". */
static int get_real(PyObject *v, const char *what, double *out) {
  char full[80];
  PyOS_snprintf(full, sizeof full, "preset[%s]", what);
  return bbpy_parse_real(v, full, out);
}

/* Apply the per-structure sub-dict sub (name -> value) with fn. */
typedef int (*apply_fn)(bb_preset *p, int s, PyObject *v, const char *what);

static int apply_sub(bb_preset *p, PyObject *sub, const char *key, apply_fn fn) {
  PyObject *name, *v;
  Py_ssize_t pos = 0;
  if (!PyDict_Check(sub)) {
    PyErr_Format(PyExc_TypeError, "preset['%s']: expected a dict keyed by structure name", key);
    return -1;
  }
  while (PyDict_Next(sub, &pos, &name, &v)) {
    char what[64];
    const int s = struct_index(name);
    if (s < 0) {
      PyErr_Format(PyExc_ValueError, "preset['%s']: unknown structure %R", key, name);
      return -1;
    }
    PyOS_snprintf(what, sizeof what, "'%s']['%s'", key, bb_structure_name(s));
    if (fn(p, s, v, what) < 0) return -1;
  }
  return 0;
}

static int ap_k(bb_preset *p, int s, PyObject *v, const char *w) { return get_real(v, w, &p->k[s]); }
static int ap_fixed(bb_preset *p, int s, PyObject *v, const char *w) {
  char full[80];
  PyOS_snprintf(full, sizeof full, "preset[%s]", w);
  if (bb_structure_kind(s) == BB_KIND_BIART || bb_structure_kind(s) == BB_KIND_BSEA) {
    PyErr_Format(PyExc_ValueError, "%s: fixed points are set for vas, sol, pl and ta; use "
                 "fixed_angle for biarticular tendons", full);
    return -1;
  }
  return bbpy_parse_pair(v, full, p->fixed[s]);
}
static int ap_fixed_angle(bb_preset *p, int s, PyObject *v, const char *w) {
  return get_real(v, w, &p->fixed_angle[s]);
}
static int ap_attach_angle(bb_preset *p, int s, PyObject *v, const char *w) {
  return get_real(v, w, &p->attach_angle[s]);
}
static int ap_ap(bb_preset *p, int s, PyObject *v, const char *w) {
  if (bb_structure_kind(s) == BB_KIND_BIART) {
    if (!PyArg_ParseTuple(v, "ii", &p->ap[s][0], &p->ap[s][1])) {
      PyErr_Clear();
      PyErr_Format(PyExc_TypeError, "preset[%s]: expected a pair of attachment numbers", w);
      return -1;
    }
    return 0;
  }
  p->ap[s][0] = (int)PyLong_AsLong(v);
  if (PyErr_Occurred()) {
    PyErr_Clear();
    PyErr_Format(PyExc_TypeError, "preset[%s]: expected an attachment number 1..5", w);
    return -1;
  }
  return 0;
}
static int ap_q0(bb_preset *p, int s, PyObject *v, const char *w) {
  char full[80];
  if (bb_structure_kind(s) == BB_KIND_BIART) {
    PyOS_snprintf(full, sizeof full, "preset[%s]", w);
    return bbpy_parse_pair(v, full, p->q0[s]);
  }
  return get_real(v, w, &p->q0[s][0]);
}

int bbpy_preset_from_dict(PyObject *dict, bb_preset *p) {
  PyObject *key, *v;
  Py_ssize_t pos = 0;
  bb_preset_default(p);
  if (dict == NULL || dict == Py_None) return 0;
  if (!PyDict_Check(dict)) {
    PyErr_Format(PyExc_TypeError, "preset: expected a dict, got %s", Py_TYPE(dict)->tp_name);
    return -1;
  }
  while (PyDict_Next(dict, &pos, &key, &v)) {
    const char *k = PyUnicode_Check(key) ? PyUnicode_AsUTF8(key) : NULL;
    if (k == NULL) {
      PyErr_SetString(PyExc_TypeError, "preset: keys must be strings");
      return -1;
    }
    if (strcmp(k, "ap_radius") == 0) {
      PyArrayObject *a = bbpy_as_double_array(v, "preset['ap_radius']");
      if (a == NULL) return -1;
      if (PyArray_SIZE(a) != BB_NAP) {
        Py_DECREF(a);
        PyErr_SetString(PyExc_ValueError, "preset['ap_radius']: expected 5 radii (AP1..AP5)");
        return -1;
      }
      memcpy(p->ap_radius, PyArray_DATA(a), sizeof p->ap_radius);
      Py_DECREF(a);
    } else if (strcmp(k, "r_m") == 0) {
      if (get_real(v, "'r_m'", &p->r_m) < 0) return -1;
    } else if (strcmp(k, "thigh_length") == 0) {
      if (get_real(v, "'thigh_length'", &p->thigh_length) < 0) return -1;
    } else if (strcmp(k, "shank_length") == 0) {
      if (get_real(v, "'shank_length'", &p->shank_length) < 0) return -1;
    } else if (strcmp(k, "glil_d") == 0) {
      if (get_real(v, "'glil_d'", &p->glil_d) < 0) return -1;
    } else if (strcmp(k, "k") == 0) {
      if (apply_sub(p, v, k, ap_k) < 0) return -1;
    } else if (strcmp(k, "fixed") == 0) {
      if (apply_sub(p, v, k, ap_fixed) < 0) return -1;
    } else if (strcmp(k, "fixed_angle") == 0) {
      if (apply_sub(p, v, k, ap_fixed_angle) < 0) return -1;
    } else if (strcmp(k, "attach_angle") == 0) {
      if (apply_sub(p, v, k, ap_attach_angle) < 0) return -1;
    } else if (strcmp(k, "ap") == 0) {
      if (apply_sub(p, v, k, ap_ap) < 0) return -1;
    } else if (strcmp(k, "q0") == 0) {
      if (apply_sub(p, v, k, ap_q0) < 0) return -1;
    } else {
      PyErr_Format(PyExc_ValueError, "preset: unknown key '%s'", k);
      return -1;
    }
  }
  return 0;
}

PyObject *bbpy_preset_default(PyObject *self, PyObject *noargs) {
  bb_preset p;
  (void)self;
  (void)noargs;
  bb_preset_default(&p);
  return preset_to_dict(&p);
}

static PyObject *mono_params(const bb_mono *m) {
  return Py_BuildValue("{s:d,s:d,s:(dd),s:(dd),s:d}", "k", m->k, "r_m", m->r_m, "fixed",
                       m->fixed[0], m->fixed[1], "attach", m->attach[0], m->attach[1], "q0", m->q0);
}

static PyObject *biart_params(const bb_biart *b) {
  return Py_BuildValue("{s:d,s:(dd),s:(dd),s:(dd),s:(dd)}", "k", b->k, "fixed", b->fixed[0],
                       b->fixed[1], "offset", b->offset[0], b->offset[1], "attach", b->attach[0],
                       b->attach[1], "q0", b->q0[0], b->q0[1]);
}

/* {"enabled": [...], "glil": {...}, "vas": {...}, ...}: every structure's parameters and the
 * names of the attached ones. */
PyObject *bbpy_leg_to_dict(const bb_leg *leg_in) {
  bb_leg leg = *leg_in;
  PyObject *d = PyDict_New(), *en = PyList_New(0);
  int s;
  if (d == NULL || en == NULL) goto fail;
  for (s = 0; s < BB_NSTRUCT; s++) {
    const char *n = bb_structure_name(s);
    PyObject *v;
    if ((leg.enabled & BB_MASK(s)) && bbpy_append(en, PyUnicode_FromString(n)) < 0) goto fail;
    if (bb_leg_bsea(&leg, s))
      v = Py_BuildValue("{s:d,s:d}", "k", bb_leg_bsea(&leg, s)->k, "d", bb_leg_bsea(&leg, s)->d);
    else if (bb_leg_mono(&leg, s))
      v = mono_params(bb_leg_mono(&leg, s));
    else
      v = biart_params(bb_leg_biart(&leg, s));
    if (bbpy_set_item(d, n, v) < 0) goto fail;
  }
  if (bbpy_set_item(d, "enabled", en) < 0) {
    en = NULL;
    goto fail;
  }
  return d;
fail:
  Py_XDECREF(d);
  Py_XDECREF(en);
  return NULL;
}

/* preset_leg(experiment, preset=None) -> {"enabled": [...], "glil": {...}, "vas": {...}, ...} */
PyObject *bbpy_preset_leg(PyObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"experiment", "preset", NULL};
  int experiment, rc;
  PyObject *pd = Py_None;
  bb_preset p;
  bb_leg leg;
  char msg[ERRLEN];
  (void)self;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "i|O", kw, &experiment, &pd)) return NULL;
  if (bbpy_preset_from_dict(pd, &p) < 0) return NULL;
  if ((rc = bb_preset_leg(&p, experiment, &leg, msg, sizeof msg)) != BB_OK) {
    bbpy_raise(rc, "", msg);
    return NULL;
  }
  return bbpy_leg_to_dict(&leg);
}

/* preset_structure(name, ap=None, k=None, q0=None, preset=None) -> params dict. Unset values
 * come from the preset's defaults for that structure. */
PyObject *bbpy_preset_structure(PyObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"name", "ap", "k", "q0", "preset", NULL};
  PyObject *oname, *oap = Py_None, *ok = Py_None, *oq0 = Py_None, *pd = Py_None;
  bb_preset p;
  char msg[ERRLEN];
  int s, rc;
  (void)self;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "O|OOOO", kw, &oname, &oap, &ok, &oq0, &pd))
    return NULL;
  s = struct_index(oname);
  if (s < 0) {
    char list[128] = "";
    size_t used = 0;
    for (s = 0; s < BB_NSTRUCT; s++)
      used += (size_t)PyOS_snprintf(list + used, sizeof list - used, "%s%s", s ? ", " : "",
                                    bb_structure_name(s));
    PyErr_Format(PyExc_ValueError, "name: unknown structure %R; choose from %s", oname, list);
    return NULL;
  }
  if (bbpy_preset_from_dict(pd, &p) < 0) return NULL;
  /* The overrides go into p itself: bb_preset_mono and bb_preset_biart take k, ap and q0 as
   * arguments and do not read those fields of p. */
  if (ok != Py_None && get_real(ok, "k", &p.k[s]) < 0) return NULL;
  if (bb_structure_kind(s) == BB_KIND_BSEA) {
    bb_bsea b = {p.k[s], p.glil_d};
    char prefix[24];
    PyOS_snprintf(prefix, sizeof prefix, "%s.", bb_structure_name(s));
    if ((rc = bb_bsea_setup(&b, msg, sizeof msg)) != BB_OK) {
      bbpy_raise(rc, prefix, msg);
      return NULL;
    }
    return Py_BuildValue("{s:d,s:d}", "k", b.k, "d", b.d);
  }
  if (oap != Py_None && ap_ap(&p, s, oap, "'ap'") < 0) return NULL;
  if (oq0 != Py_None && ap_q0(&p, s, oq0, "'q0'") < 0) return NULL;
  if (bb_structure_kind(s) != BB_KIND_BIART) {
    bb_mono m;
    rc = bb_preset_mono(&p, s, p.ap[s][0], p.k[s], p.q0[s][0], &m, msg, sizeof msg);
    if (rc != BB_OK) {
      bbpy_raise(rc, "", msg);
      return NULL;
    }
    return mono_params(&m);
  } else {
    bb_biart b;
    rc = bb_preset_biart(&p, s, p.ap[s][0], p.ap[s][1], p.k[s], p.q0[s][0], p.q0[s][1], &b, msg,
                         sizeof msg);
    if (rc != BB_OK) {
      bbpy_raise(rc, "", msg);
      return NULL;
    }
    return biart_params(&b);
  }
}

/* leg_setpoint(structures, joint, q, tau_target) -> theta [rad] */
PyObject *bbpy_leg_setpoint(PyObject *self, PyObject *args) {
  PyObject *structs, *oq;
  int joint, rc;
  double tau, q[BB_NJOINT], theta;
  bb_leg leg;
  char msg[ERRLEN];
  (void)self;
  if (!PyArg_ParseTuple(args, "OiOd", &structs, &joint, &oq, &tau)) return NULL;
  if (bbpy_leg_from_tuple(structs, &leg) < 0) return NULL;
  {
    PyArrayObject *a = bbpy_as_double_array(oq, "q");
    if (a == NULL) return NULL;
    if (PyArray_SIZE(a) != BB_NJOINT) {
      Py_DECREF(a);
      PyErr_SetString(PyExc_ValueError, "q: expected 3 joint angles (hip, knee, ankle)");
      return NULL;
    }
    if (bbpy_check_finite(a, "q") < 0) {
      Py_DECREF(a);
      return NULL;
    }
    memcpy(q, PyArray_DATA(a), sizeof q);
    Py_DECREF(a);
  }
  rc = bb_leg_setpoint(&leg, joint, q, tau, &theta, msg, sizeof msg);
  if (rc != BB_OK) {
    bbpy_raise(rc == BB_ERR_NOSOLUTION ? BB_ERR_INVALID : rc, "", msg);
    return NULL;
  }
  return PyFloat_FromDouble(theta);
}
