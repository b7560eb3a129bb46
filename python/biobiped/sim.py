"""The hopping simulator of the paper's Section V.

>>> import biobiped
>>> cfg = biobiped.experiment(3)            # Table III, run 3: hopping on the ground
>>> cfg.kp[:, 0]                            # every parameter is an attribute (SI units)
>>> cfg.legs[0].gas = biobiped.presets.gas()  # ... and so is every structure of each leg
>>> res = biobiped.simulate(cfg, duration=10.0)
>>> res.energy["leg"], res.duty_factor, res.ground_clearance

The model (docs/simulator.md): a trunk on a vertical guide (runs 3-4), held in the air (runs
1-2), free in the plane (``trunk_mode = "planar"``) or on a boom (``"boom"``: upright); two three-segmented legs, each joint driven by a geared DC motor with its own rotor,
electrical dynamics eq. (1) and PD control on the motor angle with the voltage saturated at
24 V; the structures of each leg as in the core kernel; compliant ground at heel and toe.
"""
from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import _core, _progress
from .structures import Leg, STRUCTURES

__all__ = ["SimConfig", "SimResult", "SimulationError", "experiment", "simulate", "FIELDS",
           "CHANNELS", "CHANNEL_GROUPS", "CHANNEL_ALIASES", "PAPER_TABLE5", "OPTIONS",
           "AP_NUMBERINGS", "contact_analysis", "MAX_OUTPUT_BYTES", "EnergyBudget", "BUDGET",
           "BUDGET_OFF"]

#: The most memory [bytes] the time series of one call may take (``simulate``, a
#: ``Simulator``'s buffer, all the runs of one ``simulate_many``): 8 GiB. A request for more is
#: refused before anything is allocated, with its size and this limit in the message; assign
#: a larger number to lift it (``biobiped.sim.MAX_OUTPUT_BYTES = 2**36``).
MAX_OUTPUT_BYTES = 8 * 2**30

#: The model's parameters: name -> (kind 'i' or 'd', shape, unit, meaning), from the C table.
FIELDS = {}
for _name, _kind, _rows, _cols, _unit, _doc in _core.sim_fields():
    _shape = () if _rows == 1 and _cols == 1 else ((_cols,) if _rows == 1 else (_rows, _cols))
    FIELDS[_name] = (_kind, _shape, _unit, _doc)

#: The named values of the option fields, from the C table (bb_sim_option): field -> {name:
#: value}. A SimConfig takes either, ``cfg.gear_model = "paper"`` or ``= 0``.
OPTIONS = {}
#: The same with each value's meaning: field -> {name: doc}.
OPTION_DOCS = {}
for _field, _oname, _value, _odoc in _core.sim_options():
    OPTIONS.setdefault(_field, {})[_oname] = _value
    OPTION_DOCS.setdefault(_field, {})[_oname] = _odoc

#: Readings of the attachment-point numbering (docs/parameters.md): "near-first", AP1
#: the nearest to the joint axis (36.4 mm) and AP5 the farthest (66.5 mm), as
#: ``presets.AP_RADIUS`` lists them; "far-first", the reverse (AP1 at 66.5 mm).
AP_NUMBERINGS = ("near-first", "far-first")


def _choice(argument, value, choices):
    """value if it is one of choices, else a ValueError naming the argument and the choices."""
    if value not in choices:
        raise ValueError(f"{argument}: must be one of {', '.join(repr(c) for c in choices)} "
                         f"(got {value!r})")
    return value


def option_name(field: str, value: int) -> str:
    """The name of value ``value`` of option field ``field`` (e.g. "physical")."""
    for name, v in OPTIONS[field].items():
        if v == value:
            return name
    raise ValueError(f"{field}: {value} is not one of its values {OPTIONS[field]}")


#: Output channels of the C simulator: (name, unit), in column order.
CHANNELS = tuple(_core.sim_channels())

#: The channels by quantity, from the C table (csrc/sim/bb_sim_output.c): SimResult attribute
#: -> (C name, unit, meaning, shape per sample, first column). Scalars have shape (); per leg
#: and joint (2, 3), per leg and structure (2, len(STRUCTURES)), per leg and contact point
#: (heel, toe) (2, 2). Two attributes differ from the C names: "energy_t" (the channel
#: "energy": ``SimResult.energy`` is the metric) and "grf" (the channel "grf_total").
#: CHANNEL_ALIASES: former names of renamed groups -> their SimResult attribute.
_PYNAME = {"energy": "energy_t", "grf_total": "grf"}


def _channel_groups(groups):
    """(CHANNEL_GROUPS, CHANNEL_ALIASES) from the C group table's (name, alias, unit, doc,
    rows, cols, first) tuples: nothing here names a channel, so a channel added in C appears
    in Python as it is."""
    table, aliases = {}, {}
    for name, alias, unit, doc, rows, cols, first in groups:
        shape = () if rows == 1 and cols == 1 else (rows, cols)
        attr = _PYNAME.get(name, name)
        table[attr] = (name, unit, doc, shape, first)
        if alias:
            aliases[alias] = attr
    return table, aliases


CHANNEL_GROUPS, CHANNEL_ALIASES = _channel_groups(_core.sim_channel_groups())

#: The energy budget's entries, from the C table (BB_SIM_BUDGET in include/biobiped/sim.h;
#: docs/energy.md): name -> (meaning, shape per sample). Each is also a channel group
#: ``budget_NAME`` of :data:`CHANNEL_GROUPS` (a flow's integral up to the sample, a store's
#: value at it) and a row of :attr:`SimResult.energy_budget`.
BUDGET = {name[len("budget_"):]: (doc, shape)
          for name, (_, _, doc, shape, _) in CHANNEL_GROUPS.items() if name.startswith("budget_")}

_JOINTS = ("hip", "knee", "ankle")

#: What a run without the budget says when asked for it: the budget is off by default
#: (``energy_budget = 0``: a run then costs what it did before the budget, docs/energy.md).
BUDGET_OFF = ("this run did not integrate the energy budget (energy_budget = 0, the default, "
              "which keeps runs fast): run with budget=True (biobiped.simulate(config, ..., "
              "budget=True), Simulator(config, budget=True), simulate_many(..., budget=True)) "
              "or set config.energy_budget = 1; docs/energy.md")


def _budget_config(config, budget):
    """``config`` itself (budget None: as the config says), or a copy with the energy budget
    on (True) or off (False)."""
    if budget is None:
        return config
    if not isinstance(budget, (bool, np.bool_)):
        raise TypeError(f"budget: expected True, False or None, got {type(budget).__name__}")
    config = config.copy()
    config.energy_budget = 1 if budget else 0
    return config


@dataclass
class EnergyBudget:
    """Where a run's energy goes (docs/energy.md): every entry of the C budget table with its
    role ("input": drawn from the supply, "loss": dissipated, "store": stored, its change
    counted, "part": a share or a transfer, not in the first law's sum), its values over the
    run (``values[name]``: per leg and joint (2, 3), structure (2, 8), contact point (2, 2),
    leg (2,), or a float; a store's change) and a store's value at the start
    (``start[name]``). The first law: ``input == losses + stored`` up to ``residual``, within
    the integrator's tolerance. ``leg(name)`` is the mean over the legs of one leg's total (as
    Table V counts the energy), ``total(name)`` the whole robot's [J]."""

    roles: dict
    values: dict
    start: dict

    @classmethod
    def from_metrics(cls, metrics: dict) -> "EnergyBudget":
        """From a run's metrics: "budget" and "budget_start" hold every entry's elements in
        the table's order (:data:`BUDGET`), "budget_roles" each entry's role."""
        if "budget" not in metrics:
            raise ValueError(BUDGET_OFF)
        flat, start = np.asarray(metrics["budget"]), np.asarray(metrics["budget_start"])
        roles, values, starts, k = {}, {}, {}, 0
        for (name, (_, shape)), role in zip(BUDGET.items(), metrics["budget_roles"]):
            n = int(np.prod(shape)) if shape else 1
            shp = () if n == 1 else ((shape[0],) if shape[1] == 1 else shape)
            v, s0 = flat[k:k + n], start[k:k + n]
            roles[name] = role
            values[name] = float(v[0]) if n == 1 else v.reshape(shp).copy()
            starts[name] = None if role != "store" else (float(s0[0]) if n == 1 else
                                                         s0.reshape(shp).copy())
            k += n
        return cls(roles, values, starts)

    def names(self, role: str = None) -> list:
        return [k for k, r in self.roles.items() if role is None or r == role]

    def total(self, name: str) -> float:
        """The whole robot's value of an entry (both legs, the trunk) [J]."""
        return float(np.sum(self.values[name]))

    def leg(self, name: str) -> float:
        """One leg's value, the mean of both legs (0 for the trunk's entries) [J]."""
        v = np.asarray(self.values[name])
        return float(np.sum(v) / 2.0) if v.ndim else 0.0

    def joint(self, name: str) -> dict:
        """Per joint, the mean over the legs, for the entries per leg and joint (else {})."""
        v = np.asarray(self.values[name])
        if v.shape != (2, 3):
            return {}
        return {j: float(v[:, k].mean()) for k, j in enumerate(_JOINTS)}

    def _sum(self, role):
        return sum(self.total(k) for k in self.names(role))

    @property
    def input(self) -> float:
        """The net electrical energy drawn from the supply [J]."""
        return self._sum("input")

    @property
    def losses(self) -> float:
        return self._sum("loss")

    @property
    def stored(self) -> float:
        """The change of every stored energy [J]."""
        return self._sum("store")

    @property
    def residual(self) -> float:
        """input - losses - stored: the first law's error, the integrator's [J]."""
        return self.input - self.losses - self.stored

    def to_dict(self) -> dict:
        """Plain numbers (JSON-ready): per entry its role, robot total, per-leg mean and per
        joint; the sums and the residual."""
        out = {k: {"role": r, "total_J": self.total(k), "leg_J": self.leg(k),
                   **({"joint_J": self.joint(k)} if self.joint(k) else {})}
               for k, r in self.roles.items()}
        return {"entries": out, "input_J": self.input, "losses_J": self.losses,
                "stored_J": self.stored, "residual_J": self.residual}

    def to_table(self) -> str:
        """The budget as a text table: one row per entry (hip, knee, ankle: the mean over the
        legs; leg: one leg; robot: both legs and the trunk), then the first law's sums."""
        head = f"{'entry':22s} {'role':6s} {'hip':>9s} {'knee':>9s} {'ankle':>9s} " \
               f"{'leg':>9s} {'robot':>9s}   [J]"
        lines = [head, "-" * len(head)]
        for k, r in self.roles.items():
            j = self.joint(k)
            cells = " ".join(f"{j[n]:9.3f}" if j else f"{'':9s}" for n in _JOINTS)
            lines.append(f"{k:22s} {r:6s} {cells} {self.leg(k):9.3f} {self.total(k):9.3f}")
        lines.append("-" * len(head))
        for label, v in (("input (net electrical)", self.input), ("losses", self.losses),
                         ("change of the stores", self.stored),
                         ("residual (first law)", self.residual)):
            lines.append(f"{label:22s} {'':6s} {'':29s} {'':9s} {v:9.4f}")
        return "\n".join(lines)

    def __str__(self):
        return self.to_table()

#: The paper's Table V (energy in J per joint and leg) and the reported hopping figures.
PAPER_TABLE5 = {
    1: {"hip": 39.0458, "knee": 43.9008, "ankle": 6.3861, "leg": 89.3327},
    2: {"hip": 63.5794, "knee": 58.5832, "ankle": 6.4685, "leg": 128.6311},
    3: {"hip": 42.8959, "knee": 46.5979, "ankle": 10.1847, "leg": 99.6787,
        "duty_factor": 0.30, "ground_clearance": 0.13},
    4: {"hip": 54.2539, "knee": 49.5667, "ankle": 8.4033, "leg": 112.2286,
        "duty_factor": 0.29, "ground_clearance": 0.14},
}


class SimulationError(RuntimeError):
    """A run that diverged, ran out of steps or was stopped; ``result`` holds what was
    computed up to then (a :class:`SimResult`)."""

    def __init__(self, message, code, result):
        super().__init__(message)
        self.code = code
        self.result = result

    def __reduce__(self):
        # Pickled with its code and partial result (batches on other processes return it).
        return (type(self), (str(self), self.code, self.result))


class SimConfig:
    """Every parameter of a simulation: the C model's fields as attributes, and the legs.

    Attributes named in :data:`FIELDS` hold numbers (ints for modes and flags) or numpy
    arrays (per leg and joint: shape (2, 3)); assigning checks the shape. ``legs`` is a
    list of two :class:`biobiped.Leg` (left, right) whose structures can be replaced or
    edited. ``describe(name)`` gives a field's unit and meaning. Validation of the values
    happens when a simulation starts, with errors that name the field.
    """

    def __init__(self, fields: dict, legs, experiment: int = None):
        object.__setattr__(self, "_fields", {})
        for name, value in fields.items():
            setattr(self, name, value)
        object.__setattr__(self, "legs", [legs[0], legs[1]])
        object.__setattr__(self, "experiment", experiment)
        object.__setattr__(self, "ap_numbering", "near-first")

    def __getattr__(self, name):
        fields = object.__getattribute__(self, "_fields")
        if name in fields:
            return fields[name]
        raise AttributeError(f"SimConfig has no parameter {name!r}; see biobiped.sim.FIELDS")

    def __setattr__(self, name, value):
        if name in ("legs", "experiment"):
            object.__setattr__(self, name, value)
            return
        if name == "ap_numbering":
            raise AttributeError("ap_numbering: set it with biobiped.experiment(n, "
                                 "ap_numbering=...); it decides how the structures are built")
        if name not in FIELDS:
            raise AttributeError(f"SimConfig has no parameter {name!r}; see biobiped.sim.FIELDS")
        kind, shape, _, _ = FIELDS[name]
        if isinstance(value, str) and name in OPTIONS:
            value = OPTIONS[name][_choice(name, value, tuple(OPTIONS[name]))]
            if kind == "d" and shape != ():  # a per-motor option: one name for every motor
                value = np.full(shape, float(value))
        elif kind == "d" and name in OPTIONS and not isinstance(value, np.ndarray):
            # Names per motor, e.g. motor_mode = [["sea", "sea", "none"]] * 2.
            value = np.vectorize(
                lambda v: float(OPTIONS[name][_choice(name, v, tuple(OPTIONS[name]))])
                if isinstance(v, str) else v, otypes=[object])(np.array(value, dtype=object))
        if kind == "i":
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f"{name}: expected an int, got {type(value).__name__}")
            value = int(value)
            if not -2**31 <= value < 2**31:
                raise ValueError(f"{name}: {value} is out of range (a C int, {-2**31} to "
                                 f"{2**31 - 1})")
        else:
            try:
                arr = np.array(value, dtype=float)
            except (TypeError, ValueError):
                raise TypeError(f"{name}: expected numbers, got {type(value).__name__}") from None
            if arr.shape != shape:
                raise ValueError(f"{name}: expected shape {shape}, got {arr.shape}")
            value = float(arr) if shape == () else arr
        self._fields[name] = value

    def describe(self, name: str) -> str:
        """Unit and meaning of a parameter."""
        if name not in FIELDS:
            raise KeyError(name)
        kind, shape, unit, doc = FIELDS[name]
        return f"{name} [{unit or '-'}] {shape or 'scalar'}: {doc}"

    def fields(self) -> dict:
        """A copy of every field (name -> value)."""
        return copy.deepcopy(self._fields)

    def _c_fields(self) -> dict:
        """The fields dict itself, not a copy: for the C calls, which only read it."""
        return self._fields

    def copy(self) -> "SimConfig":
        return copy.deepcopy(self)

    def __reduce__(self):
        # Pickled as its fields, legs and experiment: the receiver rebuilds (and re-checks) it
        # through the constructor, so nothing but plain numbers and arrays travels.
        return (_rebuild_config, (self.fields(), list(self.legs), self.experiment,
                                  self.ap_numbering))

    def __deepcopy__(self, memo):
        return _rebuild_config(copy.deepcopy(self._fields, memo),
                               copy.deepcopy(self.legs, memo), self.experiment,
                               self.ap_numbering)

    def _leg_tuples(self):
        out = []
        for i, leg in enumerate(self.legs):
            if not isinstance(leg, Leg):
                raise TypeError(f"legs[{i}]: expected a biobiped.Leg, got {type(leg).__name__}")
            out.append(tuple(getattr(leg, n) for n in STRUCTURES))
        return tuple(out)

    def option(self, name: str):
        """The name of an option field's current value: ``cfg.option("gear_model")`` is
        "physical" or "paper" (see :data:`OPTIONS`); of a per-motor option, a (leg, joint)
        array of names: ``cfg.option("motor_mode")[0]`` is ``["sea", "sea", "none"]`` for a
        left leg without an ankle motor."""
        if name not in OPTIONS:
            raise KeyError(f"{name}: not an option field; option fields: {', '.join(OPTIONS)}")
        value = self._fields[name]
        if isinstance(value, np.ndarray):
            return np.vectorize(lambda v: option_name(name, int(v)), otypes=[object])(value)
        return option_name(name, value)

    def __repr__(self):
        exp = f"experiment {self.experiment}, " if self.experiment is not None else ""
        mode = {0: "held fixed", 1: "vertical guide", 2: "planar", 3: "on a boom"}.get(
            self.trunk_mode, f"mode {self.trunk_mode}")
        ground = "ground" if self.ground_enabled else "no ground"
        s = ", ".join(self.legs[0].structures)
        return f"SimConfig({exp}trunk {mode}, {ground}, structures {s})"


def _rebuild_config(fields, legs, experiment, ap_numbering="near-first"):
    """A SimConfig from its pickled fields (:meth:`SimConfig.__reduce__`); the legs already
    carry the attachment points that ``ap_numbering`` chose, the label travels with them."""
    cfg = SimConfig(fields, legs, experiment)
    object.__setattr__(cfg, "ap_numbering", ap_numbering)
    return cfg


def experiment(n: int = 3, preset=None, *, gear_model=None, ap_numbering="near-first",
               gain_unit=None, setpoint_rule=None, energy_window=None) -> SimConfig:
    """The configuration of the paper's experiment ``n`` (Table III): 1 and 2 held in the air
    without ground, 3 and 4 hopping on a vertical guide; 0 attaches all eight structures on
    the ground. ``preset`` replaces BioBiped1's structure defaults (see
    :func:`biobiped.presets.defaults`).

    The readings of the paper that it leaves open (docs/simulator.md), by name; None
    keeps the default (the first name):

    - ``gear_model``: "physical" (load / mu when the motor drives, mu times the load when it
      is back-driven: the gear never creates energy) or "paper" (eq. (2) as printed).
    - ``ap_numbering``: "near-first" (AP1 nearest the joint axis) or "far-first" (the
      attachment radii reversed, :data:`AP_NUMBERINGS`): it builds the structures from a
      preset whose ``ap_radius`` is reversed.
    - ``gain_unit``: "voltage" (Table IV's kp, kd in V/rad) or "torque" (N m/rad of a torque
      loop).
    - ``setpoint_rule``: "own" (each motor's own tendon at rest at the desired posture: the
      same set-points in runs 1-4) or "balance" (all the structures at the joint in balance).
    - ``energy_window``: "whole" (the whole run) or "steady" (after ``metrics_skip``).

    Bad names raise ValueError naming the argument and listing the choices."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise TypeError(f"n: expected an experiment number 0..4, got {type(n).__name__}")
    if not 0 <= n <= 4:
        raise ValueError(f"n: experiment must be 0..4 (got {n})")
    options = {"gear_model": gear_model, "gain_unit": gain_unit,
               "setpoint_rule": setpoint_rule, "energy_window": energy_window}
    for name, value in options.items():
        if value is not None:
            _choice(name, value, tuple(OPTIONS[name]))
    if ap_numbering is None:
        ap_numbering = AP_NUMBERINGS[0]
    _choice("ap_numbering", ap_numbering, AP_NUMBERINGS)
    from . import presets
    if ap_numbering == "far-first":
        preset = dict(presets.defaults() if preset is None else preset)
        preset["ap_radius"] = tuple(preset["ap_radius"])[::-1]
    if preset is None and ap_numbering == AP_NUMBERINGS[0]:
        # BioBiped1 is a file: models/biobiped1.json, Table III's run n as its variant
        # "run<n>" (tests/c/model/test_model.c: bit for bit bb_sim_default(n)).
        fields, legs = _experiment_from_file(int(n))
    else:
        fields = _core.sim_defaults(int(n), preset)
        legs = [presets.leg(int(n), preset=preset), presets.leg(int(n), preset=preset)]
    cfg = SimConfig(fields, legs, int(n))
    for name, value in options.items():
        if value is not None:
            setattr(cfg, name, value)
    object.__setattr__(cfg, "ap_numbering", ap_numbering)
    return cfg


_FILE_RUNS = {}


def _experiment_from_file(n):
    """(fields, legs) of variant "run<n>" of the shipped models/biobiped1.json, read once."""
    if n not in _FILE_RUNS:
        from .model import MODELS
        with open(MODELS["biobiped1"], "rb") as f:
            text = f.read()
        _FILE_RUNS[n] = _core.model_load(text, f"run{n}")[:2]
    fields, legs = _FILE_RUNS[n]
    from .model import _legs
    return copy.deepcopy(fields), _legs(legs)


@dataclass
class SimResult:
    """A simulation's time series and the paper's figures.

    Time series are numpy arrays over ``t`` (shape (n,)), one per channel group of
    :data:`CHANNEL_GROUPS` (units and meanings there): per leg and joint ``q``, ``qdot``,
    ``theta``, ``thetadot``, ``theta_des``, ``thetadot_des`` (the PD law's reference),
    ``tau_joint`` (sum of the structures), ``tau_em`` (the motor's torque k_t i), ``u``
    (voltage), ``u_command`` (the control's demand before saturation), ``current``,
    ``power``, ``energy_t`` (consumed so far) with shape (n, 2, 3); per leg and structure
    (order :data:`biobiped.STRUCTURES`) ``tau_proximal`` (torque on its proximal joint),
    ``tau_distal`` (distal joint), ``tau_structure_motor`` (on its motor) and ``force`` with
    shape (n, 2, len(STRUCTURES)); per leg and contact point (heel, toe) ``grf_x``, ``grf_y``, ``foot_x``,
    ``foot_y`` with shape (n, 2, 2); ``grf`` the total vertical ground force (n,) [N]; ``z``
    the hip height [m]; ``x``, ``xdot``, ``pitch``, ``pitchdot`` the trunk's forward position,
    speed, pitch (> 0 leaning back) and its rate (0 unless the trunk mode frees them). The former names ``tau_m``, ``tau``, ``tau2`` and ``taum`` still
    work (:data:`CHANNEL_ALIASES`).

    Metrics: ``energy`` (J, one leg as in Table V: keys "hip", "knee", "ankle", "leg"; the mean
    of both legs), ``duty_factor``, ``ground_clearance`` [m], ``hop_height`` [m],
    ``peak_grf`` and ``mean_peak_grf`` [body weights], ``max_abs_voltage`` [V] (the largest
    |u| after saturation, C's name; ``max_voltage`` is the same;
    ``metrics["max_command_voltage"]`` is the controls' largest demand before it), plus
    per-motor arrays and the integrator's statistics in ``metrics``. ``x_end`` is the final state
    (``simulate(cfg, x0=res.x_end)`` continues the run; the desired motion restarts at phase 0).
    """

    t: np.ndarray
    series: dict
    metrics: dict
    config: SimConfig
    duration: float
    wall_time: float
    setpoints: dict = field(default_factory=dict)
    x_end: np.ndarray = None

    def __getattr__(self, name):
        series = self.__dict__.get("series", {})
        if name in series:
            return series[name]
        if name in CHANNEL_ALIASES and CHANNEL_ALIASES[name] in series:
            return series[CHANNEL_ALIASES[name]]
        if name == "energy_budget" or (name.startswith("budget_") and name in CHANNEL_GROUPS):
            raise AttributeError(f"{name}: {BUDGET_OFF}")
        raise AttributeError(f"SimResult has no attribute {name!r}")

    @property
    def energy_budget(self) -> "EnergyBudget":
        """Where the run's energy went: :class:`EnergyBudget` (docs/energy.md). Only for a run
        with the budget on (``simulate(..., budget=True)``, ``config.energy_budget = 1``):
        without it, an AttributeError that says so (the metrics then have no ``budget`` and
        the time series no ``budget_*`` channels)."""
        if "budget" not in self.metrics:
            raise AttributeError(f"energy_budget: {BUDGET_OFF}")
        return EnergyBudget.from_metrics(self.metrics)

    @property
    def energy(self) -> dict:
        e = self.metrics["energy_joint"]
        return {"hip": e[0], "knee": e[1], "ankle": e[2], "leg": self.metrics["energy_leg"]}

    @property
    def duty_factor(self) -> float:
        return float(np.mean(self.metrics["duty_factor"]))

    @property
    def ground_clearance(self) -> float:
        return float(np.mean(self.metrics["ground_clearance"]))

    @property
    def hop_height(self) -> float:
        return self.metrics["hop_height"]

    @property
    def peak_grf(self) -> float:
        return self.metrics["peak_grf"]

    @property
    def mean_peak_grf(self) -> float:
        return self.metrics["mean_peak_grf"]

    @property
    def max_abs_voltage(self) -> float:
        """The largest |u| of any motor after saturation [V] (C: max_abs_voltage)."""
        return self.metrics["max_abs_voltage"]

    @property
    def max_voltage(self) -> float:
        """The same as :attr:`max_abs_voltage` (the name it had first)."""
        return self.metrics["max_abs_voltage"]

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.duration / self.wall_time if self.wall_time > 0 else math.inf

    def summary(self) -> dict:
        """The Table V row and the hopping figures as plain numbers (JSON-ready)."""
        m = self.metrics
        return {
            "experiment": self.config.experiment,
            "duration_s": self.duration,
            "energy_J": {k: float(v) for k, v in self.energy.items()},
            "duty_factor": self.duty_factor,
            "ground_clearance_m": self.ground_clearance,
            "hop_height_m": float(self.hop_height),
            "flights": int(m["nflights"]),
            "peak_grf_bw": float(self.peak_grf),
            "mean_peak_grf_bw": float(self.mean_peak_grf),
            "max_voltage_V": float(self.max_voltage),
            "max_command_voltage_V": float(m["max_command_voltage"]),
            "time_at_voltage_limit_s": float(np.max(m["time_at_limit"])),
            "steps": int(m["nsteps"]),
            "rejected_steps": int(m["nrejected"]),
            "realtime_factor": float(self.realtime_factor),
        }


def _split(data, groups=None, budget=True):
    """The time and the series of a block of output rows (n x len(CHANNELS)); budget=False
    leaves out the budget's channels (NaN in a run without the budget)."""
    series = {}
    for attr, (_, _, _, shape, first) in (groups or CHANNEL_GROUPS).items():
        if not budget and attr.startswith("budget_"):
            continue
        k = int(np.prod(shape)) if shape else 1
        block = data[:, first:first + k]
        series[attr] = block.reshape(len(data), *shape) if shape else block[:, 0]
    return series.pop("t"), series


class _Progress(_progress.Bar):
    """The simulation's progress bar (:mod:`biobiped._progress`) over the simulated seconds,
    drawn once a run has lasted a second; called as ``progress(t, t_end)`` by the run, it
    never stops it."""

    def __init__(self, enabled=None):
        super().__init__(0.0, "simulating", enabled, show_count=False, delay=1.0)

    def __call__(self, t, t_end):
        self.total = t_end
        self.update(t, extra=f"t = {t:.2f} s")
        return False


def simulate(config: SimConfig, duration: float = 10.0, *, rate: float = 500.0, x0=None,
             progress=None, controller=None, trajectory=None, budget=None) -> SimResult:
    """Run a simulation of ``duration`` seconds and return a :class:`SimResult`.

    ``rate`` [Hz] samples the time series (0: metrics only). ``x0`` replaces the initial
    state (the stretched posture at rest, see ``biobiped.sim.initial_state``). ``progress``:
    None shows a progress bar on stderr for runs longer than a second when stderr is a
    terminal; True or False forces it; a callable ``progress(t, t_end)`` is called about ten
    times a second, stops the run by returning True, and is called once more when the run
    ends (at the time reached; however short the run). The C run releases the GIL;
    Ctrl-C stops it and raises KeyboardInterrupt.

    Control (every motor on the built-in PD control of the paper's raised cosine unless):

    - ``controller=f``: ``f(t, obs)`` is called every ``config.control_period`` (1 ms) with
      the time and :meth:`biobiped.Simulator.observe`'s channels, and returns None (keep the
      inputs) or a dict of :meth:`biobiped.Simulator.set_control`'s arguments:
      ``{"voltage": (2, 3)}``, ``{"theta_desired": (2, 3), "thetadot_desired": (2, 3)}``
      (NaN entries: that motor keeps the built-in control). A controller's exception ends
      the run and is raised as SimulationError, with the run so far as ``result`` and the
      exception as its cause.
    - ``trajectory=(t, theta_desired)`` or ``(t, theta_desired, period)``: the PD laws track
      this table, interpolated by a cubic spline (:meth:`biobiped.Simulator.set_trajectory`).

    ``budget=True`` integrates the energy budget (:attr:`SimResult.energy_budget`, the
    ``budget_*`` channels; docs/energy.md), ``False`` leaves it out, None (default) does what
    ``config.energy_budget`` says (0 by default: off, which keeps runs as fast as without the
    budget; every other metric and channel is the same either way, bit for bit).

    Raises ValueError for a bad configuration or argument (naming it; a duration the step
    budget ``max_steps`` cannot reach, or one whose output would not fit, too) and
    SimulationError when the run diverges or the integrator gives up (with the partial
    result attached).
    """
    if not isinstance(config, SimConfig):
        raise TypeError(f"config: expected a SimConfig (biobiped.experiment(n)), got "
                        f"{type(config).__name__}")
    duration, rate = _duration_rate(duration, rate)
    config = _budget_config(config, budget)
    if controller is not None or trajectory is not None:
        from .simulator import run_controlled
        return run_controlled(config, duration, rate, x0, progress, controller, trajectory)
    bar, cb = _progress_callback(progress)
    t0 = time.perf_counter()
    try:
        out = _core.sim_run(config._c_fields(), config._leg_tuples(), duration, rate, x0, cb,
                            float(MAX_OUTPUT_BYTES))
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    res = _result(config, duration, wall, out)
    if isinstance(res, SimulationError):
        raise res
    return res


def _progress_callback(progress):
    """(bar, callback) for a run's ``progress`` argument: None or a bool gives a progress bar
    (None: only on a terminal), which is also the callback and must be closed; a callable is
    the callback itself (bar None); anything else is a TypeError."""
    if progress is None or isinstance(progress, bool):
        bar = _Progress(progress)
        return bar, bar
    if not callable(progress):
        raise TypeError("progress: expected None, a bool or a callable(t, t_end)")
    return None, progress


def _duration_rate(duration, rate):
    """``duration`` [s] and ``rate`` [Hz] as floats, or the TypeError / ValueError that names
    the one that is not a finite duration > 0 or a finite rate >= 0."""
    try:
        duration = float(duration)
    except (TypeError, ValueError):
        raise TypeError(f"duration: expected a number of seconds, got {duration!r}") from None
    try:
        rate = float(rate)
    except (TypeError, ValueError):
        raise TypeError(f"rate: expected a number of Hz, got {rate!r}") from None
    if not (duration > 0 and math.isfinite(duration)):
        raise ValueError(f"duration: must be a finite number of seconds > 0 (got {duration})")
    if not (rate >= 0 and math.isfinite(rate)):
        raise ValueError(f"rate: must be >= 0 Hz (got {rate})")
    return duration, rate


def _result(config, duration, wall, out, copy_config=True):
    """The SimResult of one C run's dict (``_core.sim_run``'s), or the SimulationError that
    carries it when the run failed. copy_config=False: the result keeps config itself (the
    caller's private copy)."""
    t, series = _split(out["data"], budget="budget" in out["metrics"])
    res = SimResult(t=t, series=series, metrics=out["metrics"],
                    config=config.copy() if copy_config else config,
                    duration=duration, wall_time=wall,
                    setpoints={k: out[k] for k in ("theta_stretched", "theta_bent",
                                                   "clamped_stretched", "clamped_bent")},
                    x_end=out["x_end"])
    if out["rc"] != 0:
        return SimulationError(f"{out['code']}: {out['message']}", out["code"], res)
    return res


def initial_state(config: SimConfig):
    """The initial state vector and the names of its entries."""
    return _core.sim_state(config._c_fields(), config._leg_tuples())


def mechanical_energy(config: SimConfig, x) -> float:
    """Kinetic + gravitational + elastic + contact-spring energy of a state [J]."""
    return _core.sim_energy(config._c_fields(), config._leg_tuples(), x)


#: The smallest prominence of a hump of the ground force, as a fraction of its contact's peak.
HUMP_FRACTION = 0.1


def _humps(y, prominence):
    """The local maxima of y whose prominence (their height above the higher of the lowest
    points between them and a higher sample on either side, or the ends) is >= prominence."""
    count, n = 0, len(y)
    for i in range(n):
        left = y[i - 1] if i > 0 else -math.inf
        right = y[i + 1] if i < n - 1 else -math.inf
        if not (y[i] > left and y[i] >= right):
            continue
        j, lo_l = i, y[i]
        while j > 0 and y[j - 1] <= y[i]:
            j -= 1
            lo_l = min(lo_l, y[j])
        k, lo_r = i, y[i]
        while k < n - 1 and y[k + 1] <= y[i]:
            k += 1
            lo_r = min(lo_r, y[k])
        if y[i] - max(lo_l, lo_r) >= prominence:
            count += 1
    return count


def contact_analysis(result: "SimResult", skip: float = None) -> dict:
    """The shape of the ground reaction force per contact, from a run's channels (sample it
    at 500 Hz or more: ``simulate(cfg, rate=1000)``).

    A contact is a leg's phase with a normal force at its heel or toe that starts after
    ``skip`` (default ``metrics_skip``) and ends before the run does. Per contact: the number
    of humps of the leg's vertical force (local maxima with a prominence of at least
    :data:`HUMP_FRACTION` of the contact's peak; the first and last samples count as the
    lowest points) and whether the heel touched the ground (a heel strike, with the toe the
    first to land). Returns ``contacts``, ``humps`` (per contact, a list), ``humps_per_contact``
    (the mean; NaN without contacts), ``single_humped`` (the fraction with exactly one),
    ``heel_strikes`` (contacts in which the heel touched), ``roughness`` (the mean over
    contacts of the force's total variation over twice its peak: 1 for one smooth hump) and
    ``peak_grf`` (the mean peak per contact, in body weights)."""
    if not isinstance(result, SimResult):
        raise TypeError(f"result: expected a SimResult, got {type(result).__name__}")
    if "grf_y" not in result.series or len(result.t) < 3:
        raise ValueError("result: needs the ground-force channels sampled (rate > 0)")
    cfg = result.config
    skip = float(cfg.metrics_skip if skip is None else skip)
    weight = (cfg.trunk_mass + float(np.sum(cfg.seg_mass))) * cfg.gravity
    t, fy = result.t, result.grf_y
    humps, heel, tv, peak = [], 0, [], []
    for leg in range(fy.shape[1]):
        touch = (fy[:, leg, 0] > 0) | (fy[:, leg, 1] > 0)
        edges = np.concatenate([[0], np.flatnonzero(np.diff(touch.astype(np.int8))) + 1,
                                [len(t)]])
        for a, b in zip(edges[:-1], edges[1:]):
            if not touch[a] or a == 0 or t[a] < skip or b >= len(t):
                continue
            f = fy[a:b, leg, :].sum(axis=1)
            top = float(f.max())
            humps.append(_humps(f, HUMP_FRACTION * top))
            heel += bool(np.any(fy[a:b, leg, 0] > 0))
            tv.append(float(np.sum(np.abs(np.diff(np.concatenate([[0.0], f, [0.0]]))))) /
                      (2.0 * top))
            peak.append(top / weight if weight > 0 else math.nan)
    n = len(humps)
    return {"contacts": n, "humps": humps,
            "humps_per_contact": float(np.mean(humps)) if n else math.nan,
            "single_humped": float(np.mean(np.array(humps) == 1)) if n else math.nan,
            "heel_strikes": heel, "roughness": float(np.mean(tv)) if n else math.nan,
            "peak_grf": float(np.mean(peak)) if n else math.nan}
