/*
 * biobiped._core.sim_dynamics: a read-only window on the simulator's multibody dynamics at one
 * state, for cross-checks against other engines (tests/python/test_mujoco.py, docs/mujoco.md).
 *
 *   sim_dynamics(fields, legs, x) -> dict
 *
 * It calls the simulator's own internal evaluation (csrc/sim/bb_sim_tree.c,
 * bb_sim_forward.c) and changes nothing in it: the mass matrix and the bias forces come from
 * bbs_tree_dynamics, the forces of the structures, joints and contacts from bbs_evaluate with
 * the built-in control at t = 0. Both legs are always evaluated (mirroring off), so every
 * entry of the mass matrix is written.
 */
#include "py_common.h"

/* numpy's headers bring <complex.h>, whose macro I is a member name of the tree below. */
#ifdef I
#undef I
#endif

#include "core/bb_internal.h"
#include "sim/bb_sim_internal.h"

static PyObject *new_array(int nd, npy_intp d0, npy_intp d1, const double *src) {
  const npy_intp dims[2] = {d0, d1};
  PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(nd, dims, NPY_DOUBLE);
  if (a == NULL) return NULL;
  memcpy(PyArray_DATA(a), src, (size_t)PyArray_SIZE(a) * sizeof(double));
  return (PyObject *)a;
}

/* Put a new array under key k; steals nothing, returns 0 or -1. */
static int put(PyObject *d, const char *k, int nd, npy_intp d0, npy_intp d1, const double *src) {
  PyObject *a = new_array(nd, d0, d1, src);
  int rc;
  if (a == NULL) return -1;
  rc = PyDict_SetItemString(d, k, a);
  Py_DECREF(a);
  return rc;
}

PyObject *bbpy_sim_dynamics(PyObject *self, PyObject *args);

/* sim_dynamics(fields, legs, x) -> dict of
 *   M (nq, nq)            the link mass matrix [kg, kg m, kg m^2], state order of the links
 *   bias (nq,)            gravity and velocity products, no external force (M qdd + bias =
 *                         the generalized applied force)
 *   gravity (nq,)         bias at zero link speeds
 *   contact (nq,)         the generalized force of the ground contacts on the links
 *   tau (nq,)             the generalized force of the structures, joint friction and limits
 *   tau_structures (nq,)  the structures' alone (0 on the trunk's coordinates)
 *   rotor_load (2, 3)     the structures' generalized force -dV/dtheta on each rotor [N m]
 *                         (before the gear)
 *   force (2, 8)          each structure's tendon force [N] (b-SEA 0)
 *   contact_pos, contact_vel, contact_force (4, 2)   heel and toe of leg 0, then leg 1, world
 *                         (x forward, y up) [m, m/s, N]
 *   qdd (nq,)             the link accelerations of the whole model (built-in control, t = 0)
 *   thdd (2, 3)           the rotor accelerations
 *   voltage (2, 3)        the built-in control's voltage there, after saturation [V] */
PyObject *bbpy_sim_dynamics(PyObject *self, PyObject *args) {
  PyObject *fields, *legs, *ox, *out = NULL;
  PyArrayObject *a = NULL;
  bb_sim_model m;
  bbs_tree tr;
  bbs_eval e;
  double x[BBS_MAXS], x0v[BBS_MAXS], dxdt[BBS_MAXS];
  double fext[BBS_NBODY][3], bias[BBS_MAXQ], grav[BBS_MAXQ], withc[BBS_MAXQ], contact[BBS_MAXQ];
  double mass[BBS_MAXQ][BBS_MAXQ], M[BBS_MAXQ * BBS_MAXQ], tau_s[BBS_MAXQ], tau[BBS_MAXQ];
  double load[BB_NLEG][BB_NJOINT], force[BB_NLEG][BB_NSTRUCT], cvel[BBS_NCONTACT][2];
  int nq, i, k, l, j, rc;
  (void)self;
  if (!PyArg_ParseTuple(args, "OOO", &fields, &legs, &ox)) return NULL;
  if (bbpy_model_from_python(fields, legs, &m) < 0) return NULL;
  m.mirror_legs = 0; /* every entry of M, both legs computed */
  if ((a = bbpy_as_double_array(ox, "x")) == NULL) return NULL;
  if (PyArray_SIZE(a) != m.nstate) {
    PyErr_Format(PyExc_ValueError, "x: expected %d state values, got %zd", m.nstate,
                 (Py_ssize_t)PyArray_SIZE(a));
    Py_DECREF(a);
    return NULL;
  }
  memcpy(x, PyArray_DATA(a), (size_t)m.nstate * sizeof(double));
  Py_DECREF(a);
  for (i = 0; i < m.nstate; i++)
    if (!isfinite(x[i])) {
      PyErr_Format(PyExc_ValueError, "x[%d]: must be finite", i);
      return NULL;
    }
  nq = m.nq;
  memset(mass, 0, sizeof mass);
  memset(fext, 0, sizeof fext);
  bbs_tree_kinematics(&m, x, BB_NLEG, &tr);
  bbs_tree_dynamics(&m, x, &tr, fext, bias, mass);
  /* Gravity alone: the same state at rest. */
  memcpy(x0v, x, sizeof x);
  for (i = 0; i < nq; i++) x0v[nq + i] = 0.0;
  {
    bbs_tree t0;
    double mass0[BBS_MAXQ][BBS_MAXQ];
    bbs_tree_kinematics(&m, x0v, BB_NLEG, &t0);
    bbs_tree_dynamics(&m, x0v, &t0, fext, grav, mass0);
  }
  /* The whole model: contacts into fext, the structures, joints and motors. */
  memset(&e, 0, sizeof e);
  rc = bbs_evaluate(&m, NULL, 0.0, x, &e, dxdt);
  if (rc != BB_OK) {
    bbpy_raise(rc, "", "sim_dynamics: the mass matrix is singular at x");
    return NULL;
  }
  memset(fext, 0, sizeof fext);
  bbs_contacts(&m, &tr, x, BB_NLEG, &e, fext);
  bbs_tree_dynamics(&m, x, &tr, fext, withc, mass); /* (mass unchanged: it ignores fext) */
  for (i = 0; i < nq; i++) {
    contact[i] = bias[i] - withc[i];
    tau_s[i] = tau[i] = 0.0;
  }
  for (l = 0; l < BB_NLEG; l++) {
    double ql[BB_NJOINT], qdl[BB_NJOINT];
    for (j = 0; j < BB_NJOINT; j++) {
      const int s = bbu_motor_structure(j);
      double w1 = 1.0, w2;
      ql[j] = x[bbs_q(&m, l, j)];
      qdl[j] = x[bbs_qd(&m, l, j)];
      tau_s[bbs_q(&m, l, j)] = e.leg[l].tau_joint[j];
      if (j != BB_HIP) (void)bbs_winding(x[bbs_th(&m, l, j)], m.winding_band, &w1, &w2);
      /* As bb_sim_actuator.c's motor_load: -tau_M at the hip, w' tau_M for a u-SEA. */
      load[l][j] = !(m.legs[l].enabled & BB_MASK(s)) ? 0.0
                   : j == BB_HIP                     ? -e.leg[l].tau_struct_motor[s]
                                                     : e.leg[l].tau_struct_motor[s] * w1;
    }
    bbs_joints(&m, l, ql, qdl, 0, &e, tau);
    for (k = 0; k < BB_NSTRUCT; k++) force[l][k] = e.leg[l].force_struct[k];
    for (k = 0; k < 2; k++) {
      double pos[2];
      bbs_point_state(&tr, 3 + 3 * l, k == 0 ? m.heel[l] : m.toe[l], pos, cvel[2 * l + k]);
    }
  }
  for (i = 0; i < nq; i++)
    for (k = 0; k < nq; k++) M[i * nq + k] = mass[i][k];
  if ((out = PyDict_New()) == NULL) return NULL;
  if (put(out, "M", 2, nq, nq, M) < 0 || put(out, "bias", 1, nq, 0, bias) < 0 ||
      put(out, "gravity", 1, nq, 0, grav) < 0 || put(out, "contact", 1, nq, 0, contact) < 0 ||
      put(out, "tau", 1, nq, 0, tau) < 0 || put(out, "tau_structures", 1, nq, 0, tau_s) < 0 ||
      put(out, "rotor_load", 2, BB_NLEG, BB_NJOINT, &load[0][0]) < 0 ||
      put(out, "force", 2, BB_NLEG, BB_NSTRUCT, &force[0][0]) < 0 ||
      put(out, "contact_pos", 2, BBS_NCONTACT, 2, &e.contact_pos[0][0]) < 0 ||
      put(out, "contact_vel", 2, BBS_NCONTACT, 2, &cvel[0][0]) < 0 ||
      put(out, "contact_force", 2, BBS_NCONTACT, 2, &e.contact_force[0][0]) < 0 ||
      put(out, "qdd", 1, nq, 0, e.qdd) < 0 ||
      put(out, "thdd", 2, BB_NLEG, BB_NJOINT, &e.thdd[0][0]) < 0 ||
      put(out, "voltage", 2, BB_NLEG, BB_NJOINT, &e.u[0][0]) < 0) {
    Py_DECREF(out);
    return NULL;
  }
  return out;
}
