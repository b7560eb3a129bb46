"""Design optimization on NLopt: torque-curve fits with exact gradients, energy-optimal hopping
designs (each evaluation a simulation), motor set-points, and any design problem given as a
Python function.

The optimizer layer lives in C (``include/biobiped/opt.h``, docs/design.md); this package
checks arguments, converts them and builds result objects. It has three parts, and every name
is importable from ``biobiped.design`` itself:

- :mod:`biobiped.design.optimizer`: the generic front end (:func:`minimize`, the result and
  progress types);
- :mod:`biobiped.design.fit`: curve fits, the motor set-point and the spring-leg physics of
  the fit-knee problem;
- :mod:`biobiped.design.hop_problem`: the hop-energy problem (each evaluation a simulation).

>>> import numpy as np
>>> from biobiped import presets, design
>>> vas = presets.vas()                                     # Table III's knee u-SEA
>>> q = np.radians(np.linspace(-90, 0, 46))
>>> want = presets.vas(k=11000.0, q0=-0.9).evaluate(q, 0.6).tau_joint
>>> r = design.fit_torque_curve(vas, q, want, ["k", "q0"],
...                             {"k": (1e3, 5e4), "q0": (-1.6, 0.5)}, theta=0.6)
>>> round(r.x["k"]), round(r.x["q0"], 6), r.status
(11000, -0.9, 'XTOL_REACHED')

Units are SI (m, rad, N, N m, N/m); parameter names and conventions follow docs/conventions.md.
"""
from .optimizer import (ALGORITHMS, STATUS, History, OptimizationError, OptimizeResult,
                        Progress, minimize)
from .optimizer import (_check_bounds, _check_unique, _options, _pair, _raise_if_failed,
                        _result_fields, _start)
from .fit import (FIT_KNEE_BOUNDS, FIT_KNEE_RANGE, FIT_KNEE_START, FIT_KNEE_VARY, HOP_CYCLE,
                  HOP_DUTY, HOP_MASS, PARAMETERS, QUANTITIES, FitResult, fit_knee,
                  fit_torque_curve, set_point, spring_leg_knee_torque, spring_leg_stiffness)
from .fit import (_QUANTITY_CODE, _check_vary, _fit_inputs, _flat_params, _kind, _unflatten,
                  _with_params)
from .hop_problem import HOP_PROBLEMS, HOP_VARIABLES, HopResult, hop_energy, optimize_hop_energy
from .hop_problem import (_PARAM_UNITS, _hop_apply, _hop_config, _hop_get, _hop_limits,
                         _param_unit)

__all__ = ["fit_torque_curve", "minimize", "set_point", "spring_leg_knee_torque",
           "spring_leg_stiffness", "fit_knee", "optimize_hop_energy", "hop_energy",
           "FitResult", "HopResult", "OptimizeResult", "History", "Progress",
           "OptimizationError", "STATUS", "ALGORITHMS", "PARAMETERS", "QUANTITIES",
           "HOP_VARIABLES", "HOP_PROBLEMS"]
