/*
 * Model file bindings of biobiped._core (include/biobiped/model.h; the Python API is
 * biobiped.model).
 *
 *   model_load(text, variant=None) -> (fields dict, (leg dict, leg dict), info bytes): the
 *       model of a model file's text (str or bytes), its legs as preset_leg's dicts and its
 *       names etc. (bb_model_info) as an opaque bytes object for model_save.
 *   model_save(fields, legs, info=None) -> str: the model file of a configuration (the fields
 *       dict and the pair of structure tuples of a SimConfig), with the names of info.
 *   model_info(info) -> dict: the names, gear ratios and reaches of an info bytes object.
 */
#include <string.h>

#include "py_common.h"

static PyObject *model_load(PyObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"text", "variant", NULL};
  PyObject *otext, *out = NULL, *fields = NULL, *legs = NULL, *info_b = NULL;
  const char *variant = NULL, *text;
  Py_ssize_t len;
  bb_sim_model *m;
  bb_model_info *info;
  char msg[BBPY_ERRLEN];
  int rc;
  (void)self;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "O|z", kw, &otext, &variant)) return NULL;
  if (PyUnicode_Check(otext)) {
    text = PyUnicode_AsUTF8AndSize(otext, &len);
  } else if (PyBytes_Check(otext)) {
    text = PyBytes_AS_STRING(otext);
    len = PyBytes_GET_SIZE(otext);
  } else {
    PyErr_Format(PyExc_TypeError, "text: expected str or bytes, got %s", Py_TYPE(otext)->tp_name);
    return NULL;
  }
  if (text == NULL) return NULL;
  m = (bb_sim_model *)PyMem_Malloc(sizeof *m);
  info = (bb_model_info *)PyMem_Malloc(sizeof *info);
  if (m == NULL || info == NULL) {
    PyMem_Free(m);
    PyMem_Free(info);
    return PyErr_NoMemory();
  }
  /* The loader only reads the text; it may run without the GIL (the object is held). */
  Py_BEGIN_ALLOW_THREADS
  rc = bb_model_load(text, (size_t)len, variant, m, info, msg, sizeof msg);
  Py_END_ALLOW_THREADS
  if (rc != BB_OK) {
    bbpy_raise(rc, "", msg);
  } else if ((fields = bbpy_model_fields_dict(m)) != NULL &&
             (legs = Py_BuildValue("(NN)", bbpy_leg_to_dict(&m->legs[0]),
                                   bbpy_leg_to_dict(&m->legs[1]))) != NULL &&
             (info_b = PyBytes_FromStringAndSize((const char *)info, sizeof *info)) != NULL) {
    out = Py_BuildValue("(OOO)", fields, legs, info_b);
  }
  Py_XDECREF(fields);
  Py_XDECREF(legs);
  Py_XDECREF(info_b);
  PyMem_Free(m);
  PyMem_Free(info);
  return out;
}

static int info_from(PyObject *o, bb_model_info *info, const bb_model_info **p) {
  if (o == Py_None) {
    *p = NULL;
    return 0;
  }
  if (!PyBytes_Check(o) || PyBytes_GET_SIZE(o) != (Py_ssize_t)sizeof *info) {
    PyErr_SetString(PyExc_TypeError, "info: expected the info bytes of model_load, or None");
    return -1;
  }
  memcpy(info, PyBytes_AS_STRING(o), sizeof *info);
  *p = info;
  return 0;
}

static PyObject *model_save(PyObject *self, PyObject *args, PyObject *kwds) {
  static char *kw[] = {"fields", "legs", "info", NULL};
  PyObject *fields, *legs, *oinfo = Py_None, *out;
  bb_sim_model *m;
  bb_model_info info;
  const bb_model_info *ip = NULL;
  char msg[BBPY_ERRLEN], *text = NULL;
  size_t len = 0;
  int rc;
  (void)self;
  if (!PyArg_ParseTupleAndKeywords(args, kwds, "OO|O", kw, &fields, &legs, &oinfo)) return NULL;
  if (info_from(oinfo, &info, &ip) < 0) return NULL;
  if ((m = (bb_sim_model *)PyMem_Malloc(sizeof *m)) == NULL) return PyErr_NoMemory();
  if (bbpy_model_from_python(fields, legs, m) < 0) {
    PyMem_Free(m);
    return NULL;
  }
  rc = bb_model_save(m, ip, &text, &len, msg, sizeof msg);
  PyMem_Free(m);
  if (rc != BB_OK) {
    bbpy_raise(rc, "", msg);
    return NULL;
  }
  out = PyUnicode_FromStringAndSize(text, (Py_ssize_t)len);
  bb_model_free(text);
  return out;
}

static PyObject *names(const char *rows, int n) {
  PyObject *t = PyTuple_New(n);
  int i;
  if (t == NULL) return NULL;
  for (i = 0; i < n; i++) {
    PyObject *s = PyUnicode_FromString(rows + (size_t)i * BB_MODEL_NAMELEN);
    if (s == NULL) {
      Py_DECREF(t);
      return NULL;
    }
    PyTuple_SET_ITEM(t, i, s);
  }
  return t;
}

static PyObject *model_info(PyObject *self, PyObject *arg) {
  bb_model_info info;
  const bb_model_info *ip;
  PyObject *legs;
  int l;
  (void)self;
  if (info_from(arg, &info, &ip) < 0) return NULL;
  if (ip == NULL) Py_RETURN_NONE;
  legs = PyList_New(0);
  if (legs == NULL) return NULL;
  for (l = 0; l < BB_NLEG; l++) {
    PyObject *d = Py_BuildValue(
        "{s:s,s:i,s:N,s:N,s:N,s:N,s:(ddd),s:(ddd)}", "name", info.leg[l], "mirror",
        info.mirror[l], "segments", names(info.segment[l][0], BB_NSEG), "joints",
        names(info.joint[l][0], BB_NJOINT), "structures", names(info.structure[l][0], BB_NSTRUCT),
        "motors", names(info.motor[l][0], BB_NJOINT), "gear_ratio", info.gear_ratio[l][0],
        info.gear_ratio[l][1], info.gear_ratio[l][2], "reach", info.reach[l][0],
        info.reach[l][1], info.reach[l][2]);
    if (bbpy_append(legs, d) < 0) {
      Py_DECREF(legs);
      return NULL;
    }
  }
  return Py_BuildValue("{s:s,s:s,s:d,s:N}", "name", info.name, "description", info.description,
                       "root_reach", info.root_reach, "legs", legs);
}

static PyMethodDef model_methods[] = {
    {"model_load", (PyCFunction)(void (*)(void))model_load, METH_VARARGS | METH_KEYWORDS,
     "model_load(text, variant=None) -> (fields, legs, info)"},
    {"model_save", (PyCFunction)(void (*)(void))model_save, METH_VARARGS | METH_KEYWORDS,
     "model_save(fields, legs, info=None) -> JSON text"},
    {"model_info", (PyCFunction)model_info, METH_O,
     "model_info(info) -> dict of the names, gear ratios and reaches"},
    {NULL, NULL, 0, NULL}};

int bbpy_model_init(PyObject *module) { return PyModule_AddFunctions(module, model_methods); }
