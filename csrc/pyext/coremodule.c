/*
 * biobiped._core: the CPython extension over libbiobiped.
 *
 * The module defines the structure types and the Evaluation result (py_struct.c, py_eval.c),
 * the vectorised engine (py_engine.c) and leg and preset functions (py_leg.c). Every loop runs
 * in the C library with the GIL released; this layer only converts, checks and allocates.
 */
#define BB_PY_MAIN_MODULE
#include "py_common.h"

static PyObject *result_string(PyObject *self, PyObject *arg) {
  long code = PyLong_AsLong(arg);
  (void)self;
  if (code == -1 && PyErr_Occurred()) return NULL;
  return Py_BuildValue("(ss)", bb_result_name((int)code), bb_result_string((int)code));
}

PyObject *bbpy_sim_dynamics(PyObject *self, PyObject *args); /* py_dynamics.c */

static PyMethodDef core_methods[] = {
    {"leg_eval", (PyCFunction)(void (*)(void))bbpy_leg_eval, METH_VARARGS | METH_KEYWORDS,
     "leg_eval(structures, q, theta, qdot=None, thetadot=None) -> Evaluation"},
    {"leg_setpoint", (PyCFunction)bbpy_leg_setpoint, METH_VARARGS,
     "leg_setpoint(structures, joint, q, tau_target) -> motor angle [rad]"},
    {"preset_default", (PyCFunction)bbpy_preset_default, METH_NOARGS,
     "BioBiped1's default preset parameters as a dict (SI units)."},
    {"preset_leg", (PyCFunction)(void (*)(void))bbpy_preset_leg, METH_VARARGS | METH_KEYWORDS,
     "preset_leg(experiment, preset=None) -> dict of structure parameters"},
    {"preset_structure", (PyCFunction)(void (*)(void))bbpy_preset_structure,
     METH_VARARGS | METH_KEYWORDS,
     "preset_structure(name, ap=None, k=None, q0=None, preset=None) -> parameters dict"},
    {"structure_table", (PyCFunction)bbpy_structure_table, METH_NOARGS,
     "structure_table() -> ((name, kind, joints, motor, description), ...): the C table "
     "BB_STRUCTURES, in bbtStructure order"},
    {"output_table", (PyCFunction)bbpy_output_table, METH_O,
     "output_table(kind) -> [(name, ncomp, default), ...]: the evaluate() outputs of a kind"},
    {"sim_dynamics", (PyCFunction)bbpy_sim_dynamics, METH_VARARGS,
     "sim_dynamics(fields, legs, x) -> dict: the simulator's mass matrix, bias forces, "
     "structure, joint and contact forces at state x (a read-only window for cross-checks)"},
    {"result_string", (PyCFunction)result_string, METH_O,
     "result_string(code) -> (name, description) of a C result code"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT, "_core",
    "C core of biobiped: the actuator models, legs, presets (see biobiped's public API).", -1,
    core_methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__core(void); /* the module's one exported symbol */

PyMODINIT_FUNC PyInit__core(void) {
  PyObject *m;
  import_array();
  if (PyType_Ready(&BBEvaluation_Type) < 0 || PyType_Ready(&BBMono_Type) < 0 ||
      PyType_Ready(&BBBiart_Type) < 0 || PyType_Ready(&BBBsea_Type) < 0)
    return NULL;
  if (bbpy_structs_init() < 0) return NULL;
  m = PyModule_Create(&core_module);
  if (m == NULL) return NULL;
  Py_INCREF(&BBEvaluation_Type);
  Py_INCREF(&BBMono_Type);
  Py_INCREF(&BBBiart_Type);
  Py_INCREF(&BBBsea_Type);
  if (PyModule_AddObject(m, "Evaluation", (PyObject *)&BBEvaluation_Type) < 0 ||
      PyModule_AddObject(m, "_Mono", (PyObject *)&BBMono_Type) < 0 ||
      PyModule_AddObject(m, "_Biart", (PyObject *)&BBBiart_Type) < 0 ||
      PyModule_AddObject(m, "_BSEA", (PyObject *)&BBBsea_Type) < 0 ||
      PyModule_AddStringConstant(m, "version", BIOBIPED_VERSION_STRING) < 0 ||
      PyModule_AddIntConstant(m, "NSTRUCT", BB_NSTRUCT) < 0 || bbpy_sim_init(m) < 0 ||
      bbpy_design_init(m) < 0 || bbpy_hop_init(m) < 0 || bbpy_model_init(m) < 0) {
    Py_DECREF(m);
    return NULL;
  }
  return m;
}
