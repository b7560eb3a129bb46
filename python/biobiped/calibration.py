"""Can any plausible parameter set reproduce the paper's Table V? (docs/calibration.md)

>>> from biobiped import calibration
>>> report = calibration.calibrate(budget=8)          # every hypothesis, 8 evaluations each
>>> report.verdict(), report.records()[0]["ratios"]

For each structural hypothesis (:data:`HYPOTHESES`: gear model x attachment-point numbering x
gain unit x set-point rule, the readings of docs/simulator.md), at most 8 continuous parameters
(:data:`PARAMETERS`, each with physical bounds and their source) are fitted to runs 1-3 only:
every joint's energy in runs 1-3 against Table V after one free common scale (the paper does
not give the runs' duration), which holds every joint's share and every run-to-run ratio, plus
the duty factor 0.30 and the ground clearance 13 cm of run 3. Constraints: run 3 hops (a
flight in at least 20 of its 23 measured cycles, mean clearance >= 5 cm) and no motor of runs
1-3 spends more than 1 % of the measured time at the 24 V limit. The search is global: a Latin
hypercube over the box, then NLopt's subplex (LN_SBPLX, through :func:`biobiped.design.minimize`)
from the best points, once for the fit and once for the verdict's question (the lowest E3/E2
with E2/E1 within 15 % of the paper's 1.44). Each simulation is capped in steps and wall time;
failures are counted by kind. The fits of different hypotheses run in parallel on
``executor`` (threads by default: the C runs release the GIL).

Held out and predicted from each fit: run 4 (E4/E3 = 1.13, duty 0.29, clearance 14 cm), the
single-humped ground forces, the knee's share largest in run 1 and the +62 % hip in run 2.
"""
from __future__ import annotations

import collections.abc
import concurrent.futures as cf
import itertools
import json
import math
import numbers
import time
from dataclasses import dataclass, field

import numpy as np

from . import design, presets
from .sim import (AP_NUMBERINGS, OPTIONS, PAPER_TABLE5, SimulationError, _choice,
                  contact_analysis, experiment, initial_state, simulate)

__all__ = ["Hypothesis", "HYPOTHESES", "Bound", "PARAMETERS", "TARGETS", "configure",
           "guide_ankle", "evaluate", "score", "fit", "calibrate", "Fit", "Report",
           "DEFAULT_BUDGET", "MAX_STEPS", "WALL_LIMIT"]

DEG = math.pi / 180.0
JOINTS = ("hip", "knee", "ankle")


#: The readings each field of a hypothesis takes, the defaults first (:data:`HYPOTHESES` is
#: their product).
READINGS = {"gear_model": ("physical", "paper"), "ap_numbering": ("near-first", "far-first"),
            "gain_unit": ("voltage", "torque"), "setpoint_rule": ("own", "balance")}


@dataclass(frozen=True)
class Hypothesis:
    """One structural reading of the paper (names as :func:`biobiped.experiment` takes them;
    a name it does not take is refused here, naming the field)."""
    gear_model: str
    ap_numbering: str
    gain_unit: str
    setpoint_rule: str

    def __post_init__(self):
        for name in READINGS:
            value = getattr(self, name)
            if not isinstance(value, str):
                raise TypeError(f"{name}: expected a str, got {type(value).__name__}")
            choices = AP_NUMBERINGS if name == "ap_numbering" else tuple(OPTIONS[name])
            choices = READINGS[name] + tuple(c for c in choices if c not in READINGS[name])
            _choice(name, value, choices)

    @property
    def name(self) -> str:
        return f"{self.gear_model}/{self.ap_numbering}/{self.gain_unit}/{self.setpoint_rule}"

    @classmethod
    def parse(cls, text: str) -> "Hypothesis":
        """The hypothesis named ``text`` ("gear/ap/gain/rule", one of :data:`HYPOTHESES`)."""
        if not isinstance(text, str):
            raise TypeError(f"hypothesis: expected a str 'gear/ap/gain/rule' (for example "
                            f"{HYPOTHESES[0].name!r}), got {type(text).__name__}")
        h = next((x for x in HYPOTHESES if x.name == text), None)
        if h is None:
            raise ValueError(f"hypothesis: expected gear/ap/gain/rule, one of "
                             f"{', '.join(x.name for x in HYPOTHESES)} (got {text!r})")
        return h


#: The 16 hypotheses, defaults first.
HYPOTHESES = tuple(Hypothesis(*c) for c in itertools.product(*READINGS.values()))


@dataclass(frozen=True)
class Bound:
    """A fitted parameter: its physical range, default, scale of the search, unit, source."""
    low: float
    high: float
    default: float
    log: bool
    unit: str
    source: str


#: The fitted parameters (at most 8; R, k_t, k_v and the rotor inertia stay at the datasheet
#: values, Table III, Table IV and Section V as given, the ground damping alpha at 0.2 s/m).
PARAMETERS = {
    "r_m": Bound(0.020, 0.045, 0.042, False, "m",
                 "u-SEA pulley radius: the assumed 20-45 mm (the paper gives none)"),
    "knee_stretched": Bound(-26.0, -4.0, -10.0, False, "deg",
                            "stretched knee, ankle from the toe-under-hip constraint: the "
                            "feasible family at hip 3 deg (docs/parameters.md)"),
    "knee_bent": Bound(-57.0, -38.0, -52.0, False, "deg",
                       "bent knee, ankle from the constraint: the feasible family at hip 20 "
                       "deg, above VAS's -60 deg rest angle"),
    "ground_stiffness": Bound(7.0e4, 2.2e6, 2.7e5, True, "N/m^1.5",
                              "Hunt-Crossley k: 5 mm to 0.5 mm static penetration per contact "
                              "point under a quarter of the weight"),
    "friction": Bound(0.5, 2.0, 1.0, True, "x 0.146 N m",
                      "u-SEA rotor Coulomb friction: 0.5-2x the datasheet no-load value "
                      "(85.5 mA)"),
    "efficiency": Bound(0.60, 0.85, 0.70, False, "1",
                        "gearhead efficiency: the assumed 0.6-0.85 (GP 32 C: about 0.7)"),
    "leg_share": Bound(0.20, 0.40, 0.3168, False, "1",
                       "the legs' share of the 10 kg: the assumed 20-40 %; segment masses and "
                       "inertias scale together, the trunk takes the rest"),
    "skew": Bound(0.35, 0.65, 0.5, False, "1",
                  "trajectory shape: the phase of the cycle at the bent posture "
                  "(trajectory_skew; 0.5 is the raised cosine)"),
}

#: What is fitted and what is held out: Table V per joint, run 3's and run 4's hop.
TARGETS = {
    "energy": {n: tuple(PAPER_TABLE5[n][j] for j in JOINTS) for n in (1, 2, 3, 4)},
    "duty_factor": {3: 0.30, 4: 0.29}, "ground_clearance": {3: 0.13, 4: 0.14},
    "tolerance": {"ratio": 0.15, "duty_factor": 0.05, "ground_clearance": 0.03},
}
_LEG = {n: sum(TARGETS["energy"][n]) for n in (1, 2, 3, 4)}
PAPER_RATIOS = {
    "E2/E1": _LEG[2] / _LEG[1], "E3/E2": _LEG[3] / _LEG[2], "E4/E3": _LEG[4] / _LEG[3],
    **{f"{j}{b}/{j}{a}": TARGETS["energy"][b][k] / TARGETS["energy"][a][k]
       for a, b in ((1, 2), (2, 3)) for k, j in enumerate(JOINTS)}}
#: The ratios of runs 1-3 that "reproduced" requires within 15 %.
FITTED_RATIOS = ("E2/E1", "E3/E2", "hip2/hip1", "knee2/knee1", "ankle2/ankle1", "hip3/hip2",
                 "knee3/knee2", "ankle3/ankle2")

#: Evaluations (runs 1-3 each) per hypothesis of the full study.
DEFAULT_BUDGET = 400
#: Caps of one 10 s simulation inside the calibration (docs/calibration.md, "Robustness").
MAX_STEPS = 150_000
WALL_LIMIT = 4.0
#: The integrator's tolerance of every calibration run: 1e-3, the simulator's default when the
#: study was measured (the default is now 1e-4, for run 4 on the four-quadrant gear). Runs 1-3,
#: the fitted ones, move by at most 0.3 % between the two (docs/simulator.md, "Numerics"; two
#: fits re-run at 1e-4 in docs/calibration.md), and 1e-3 keeps the full study within the
#: 750 s measured for it.
RTOL = 1e-3
#: The objective of a failed evaluation, and the weight of a violated constraint.
FAIL_OBJECTIVE = 1.0e4
PENALTY = 2000.0
HIP = {"stretched": 3.0, "bent": 20.0}   # Section V [deg]


# ---- configurations --------------------------------------------------------------------------

def guide_ankle(cfg, hip: float, knee: float, leg: int = 0) -> float:
    """The ankle angle [rad] that puts the toe of ``cfg``'s leg straight under the hip at hip,
    knee [rad], the heel above the toe (the closed form of C's bb_sim_guide_ankle); ValueError
    when the toe cannot reach the vertical through the hip."""
    ax = (cfg.thigh_length[leg] * math.sin(hip) + cfg.shank_length[leg] * math.sin(hip + knee))
    tx, ty = cfg.toe[leg]
    r = math.hypot(tx, ty)
    if not r > 0 or abs(ax) > r:
        raise ValueError(f"knee {knee / DEG:g} deg at hip {hip / DEG:g} deg: the toe cannot "
                         f"reach the vertical through the hip")
    delta, c = math.atan2(ty, tx), math.acos(-ax / r)
    best, rise = None, -math.inf
    for a3 in (-delta - c, -delta + c):
        ankle = math.atan2(math.sin(a3 - hip - knee), math.cos(a3 - hip - knee))
        h = cfg.heel[leg]
        # heel height minus toe height in the foot's world frame at angle a3
        dr = (math.sin(a3) * h[0] + math.cos(a3) * h[1]) - (math.sin(a3) * tx + math.cos(a3) * ty)
        if dr > rise:
            best, rise = ankle, dr
    return best


# ---- argument checks (every public function checks its arguments before any run) ------------

#: The largest step cap of one run (the C field max_steps is an int).
MAX_STEPS_LIMIT = 2 ** 31 - 1


def _hypothesis(h, argument="hypothesis"):
    """``h`` as a Hypothesis: one already, or its name (:meth:`Hypothesis.parse`)."""
    if isinstance(h, Hypothesis):
        return h
    if isinstance(h, str):
        try:
            return Hypothesis.parse(h)
        except ValueError as e:
            raise ValueError(str(e).replace("hypothesis:", f"{argument}:", 1)) from None
    raise TypeError(f"{argument}: expected a Hypothesis or its name 'gear/ap/gain/rule' (for "
                    f"example {HYPOTHESES[0].name!r}), got {type(h).__name__}")


def _int(value, argument, low, high=None, what=""):
    """``value`` as an int (numpy integers too, never a bool) within [low, high]."""
    rule = f"an int {low}..{high}" if high is not None else f"an int >= {low}"
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{argument}: expected {rule}{what}, got {type(value).__name__}")
    if value < low or (high is not None and value > high):
        raise ValueError(f"{argument}: expected {rule}{what}, got {value}")
    return int(value)


def _real(value, argument, what="a number"):
    """``value`` as a float: a real number (numpy's too), never a bool or a str."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{argument}: expected {what}, got {type(value).__name__}")
    return float(value)


def _duration(duration):
    d = _real(duration, "duration", "a number of seconds")
    if not (d > 0 and math.isfinite(d)):
        raise ValueError(f"duration: must be a finite number of seconds > 0 (got {duration})")
    return d


def _rate(rate):
    r = _real(rate, "rate", "a number of Hz")
    if not (r >= 0 and math.isfinite(r)):
        raise ValueError(f"rate: must be a finite number of Hz >= 0 (got {rate})")
    return r


def _wall(wall):
    w = _real(wall, "wall", "a number of seconds")
    if not w >= 0:
        raise ValueError(f"wall: must be a number of seconds >= 0 (inf: no limit; got {wall})")
    return w


def _max_steps(max_steps):
    return _int(max_steps, "max_steps", 1, MAX_STEPS_LIMIT, " (the step cap of one run)")


def _seed(seed):
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed: expected None or an int >= 0, got {type(seed).__name__}")
    if seed < 0:
        raise ValueError(f"seed: expected None or an int >= 0, got {seed}")
    return int(seed)


def _budget(budget):
    return _int(budget, "budget", 2, what=" evaluations")


def _check_executor(executor):
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise TypeError(f"executor: expected a concurrent.futures.Executor (with submit), got "
                        f"{type(executor).__name__}")


def _check_runs(runs):
    """``runs`` as a tuple of distinct experiment numbers (0..4, :func:`biobiped.experiment`)."""
    if isinstance(runs, (str, bytes)) or not isinstance(runs, collections.abc.Iterable):
        raise TypeError(f"runs: expected a sequence of run numbers like (1, 2, 3), got "
                        f"{type(runs).__name__}")
    out = []
    for n in runs:
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise TypeError(f"runs: expected run numbers 0..4 (ints), got {type(n).__name__}")
        if not 0 <= n <= 4:
            raise ValueError(f"runs: expected run numbers 0..4 (the paper's experiments), got "
                             f"{n}")
        if int(n) not in out:
            out.append(int(n))
    if not out:
        raise ValueError("runs: expected at least one run, for example (1, 2, 3)")
    return tuple(out)


def _values(params):
    """Every parameter's value: ``params`` (None or a dict of some of them, each a finite
    number) over the defaults."""
    if params is not None and not isinstance(params, collections.abc.Mapping):
        raise TypeError(f"params: expected None or a dict name -> value, got "
                        f"{type(params).__name__}")
    p = {k: b.default for k, b in PARAMETERS.items()}
    for k, v in (params or {}).items():
        if k not in PARAMETERS:
            raise ValueError(f"params: unknown parameter {k!r}; known: {', '.join(PARAMETERS)}")
        x = _real(v, f"params[{k!r}]", f"a number [{PARAMETERS[k].unit}]")
        if not math.isfinite(x):
            raise ValueError(f"params[{k!r}]: must be a finite number (got {v!r}; bounds "
                             f"{PARAMETERS[k].low:g} to {PARAMETERS[k].high:g} "
                             f"{PARAMETERS[k].unit})")
        p[k] = x
    return p


def configure(n: int, hypothesis: Hypothesis, params=None):
    """The configuration of run ``n`` under ``hypothesis`` (a :class:`Hypothesis` or its name)
    with the fitted ``params`` (a dict; missing ones at their defaults). The one place where a
    parameter maps onto model fields."""
    hypothesis = _hypothesis(hypothesis)
    p = _values(params)
    pre = presets.defaults()
    pre["r_m"] = p["r_m"]
    cfg = experiment(n, preset=pre, gear_model=hypothesis.gear_model,
                     ap_numbering=hypothesis.ap_numbering, gain_unit=hypothesis.gain_unit,
                     setpoint_rule=hypothesis.setpoint_rule)
    for name, knee in (("stretched", p["knee_stretched"]), ("bent", p["knee_bent"])):
        hip = HIP[name] * DEG
        q = [[hip, knee * DEG, guide_ankle(cfg, hip, knee * DEG, leg)] for leg in (0, 1)]
        setattr(cfg, "posture_" + name, q)
    cfg.trajectory_skew = p["skew"]
    cfg.ground_stiffness = p["ground_stiffness"]
    cfg.rtol = RTOL
    coulomb = cfg.motor_coulomb.copy()
    coulomb[:, 1:] *= p["friction"]          # the u-SEAs' rotors (the hip has none)
    cfg.motor_coulomb = coulomb
    cfg.motor_efficiency = np.full((2, 3), p["efficiency"])
    legs = float(np.sum(cfg.seg_mass))
    total = legs + cfg.trunk_mass
    f = p["leg_share"] * total / legs
    trunk = total - legs * f
    cfg.seg_mass = cfg.seg_mass * f
    cfg.seg_inertia = cfg.seg_inertia * f
    cfg.trunk_inertia = cfg.trunk_inertia * trunk / cfg.trunk_mass
    cfg.trunk_mass = trunk
    return cfg


# ---- capped runs and their figures -----------------------------------------------------------

class _WallClock:
    """A progress callback that stops a run after ``limit`` seconds of wall time."""

    def __init__(self, limit):
        self.limit, self.t0, self.hit = limit, time.perf_counter(), False

    def __call__(self, t, t_end):
        self.hit = time.perf_counter() - self.t0 > self.limit
        return self.hit


def _run(cfg, duration, rate, max_steps, wall):
    """(SimResult or None, failure kind or None): "steps", "wall", "diverged" or "setup"."""
    cfg.max_steps = int(max_steps)
    clock = _WallClock(wall)
    try:
        return simulate(cfg, duration, rate=rate, progress=clock), None
    except SimulationError as e:
        kind = "wall" if clock.hit else ("steps" if "STEP" in str(e.code).upper() else "diverged")
        return None, kind
    except ValueError:
        return None, "setup"


def _figures(res):
    m = res.metrics
    measured = max(res.duration - res.config.metrics_skip, 1e-9)
    e = res.energy
    return {"hip": e["hip"], "knee": e["knee"], "ankle": e["ankle"], "leg": e["leg"],
            "duty_factor": res.duty_factor, "ground_clearance": res.ground_clearance,
            "flights": int(m["nflights"]), "hop_height": float(m["hop_height"]),
            "limit_fraction": float(np.max(m["time_at_limit"])) / measured,
            "steps": int(m["nsteps"])}


@dataclass
class Evaluation:
    """The figures of runs (per run: energies [J per leg], duty factor, clearance [m],
    flights, hop height [m], fraction of the time at the voltage limit, steps), the failures
    (run -> kind) and the results themselves when kept."""
    figures: dict
    failures: dict
    results: dict = field(default_factory=dict)


def evaluate(hypothesis, params=None, runs=(1, 2, 3), *, duration=10.0, rate=0.0,
             max_steps=MAX_STEPS, wall=WALL_LIMIT, executor=None, keep=False) -> Evaluation:
    """Runs ``runs`` of ``hypothesis`` (a :class:`Hypothesis` or its name) at ``params``, each
    capped at ``max_steps`` steps and ``wall`` seconds, in ``executor``'s workers if given
    (else one after another). The arguments are checked before any run: a bad one, or
    ``params`` that a run's model refuses, raises TypeError or ValueError naming it; only
    what happens in a run is a failure of the :class:`Evaluation`."""
    hypothesis = _hypothesis(hypothesis)
    params = _values(params)
    runs = _check_runs(runs)
    duration, rate = _duration(duration), _rate(rate)
    max_steps, wall = _max_steps(max_steps), _wall(wall)
    _check_executor(executor)
    cfgs = {}
    for n in runs:
        try:
            cfgs[n] = configure(n, hypothesis, params)
            initial_state(cfgs[n])            # the model's own checks, before any run
        except ValueError as e:
            raise ValueError(f"params: run {n} cannot be set up: {e}") from None
        _check_reach(cfgs[n], duration, max_steps)
    return _run_all(cfgs, {}, duration, rate, max_steps, wall, executor, keep)


def _check_reach(cfg, duration, max_steps):
    """ValueError unless ``max_steps`` steps of at most ``cfg.h_max`` can reach ``duration``."""
    if max_steps * cfg.h_max < duration:
        raise ValueError(f"max_steps: {max_steps} steps of at most h_max = {cfg.h_max:g} s "
                         f"cannot reach duration = {duration:g} s (raise max_steps to at "
                         f"least {math.ceil(duration / cfg.h_max)})")


def _evaluate(hypothesis, params, runs, *, duration=10.0, rate=0.0, max_steps=MAX_STEPS,
              wall=WALL_LIMIT, executor=None, keep=False) -> Evaluation:
    """:func:`evaluate` inside the search, its arguments checked: a configuration that cannot
    be set up is a run's "setup" failure."""
    cfgs, failures = {}, {}
    for n in runs:
        try:
            cfgs[n] = configure(n, hypothesis, params)
        except ValueError:
            failures[n] = "setup"
    return _run_all(cfgs, failures, duration, rate, max_steps, wall, executor, keep)


def _run_all(cfgs, failures, duration, rate, max_steps, wall, executor, keep):
    if executor is None:
        out = {n: _run(c, duration, rate, max_steps, wall) for n, c in cfgs.items()}
    else:
        futs = {n: executor.submit(_run, c, duration, rate, max_steps, wall)
                for n, c in cfgs.items()}
        out = {n: f.result() for n, f in futs.items()}
    figs, results = {}, {}
    for n, (res, kind) in out.items():
        if kind:
            failures[n] = kind
        else:
            figs[n] = _figures(res)
            if keep:
                results[n] = res
    return Evaluation(figs, failures, results)


def ratios(figs) -> dict:
    """The run-to-run ratios the paper's findings are about, of the runs present."""
    out = {}
    for a, b in ((1, 2), (2, 3), (3, 4)):
        if a in figs and b in figs:
            out[f"E{b}/E{a}"] = figs[b]["leg"] / max(figs[a]["leg"], 1e-12)
            if b <= 3:
                for j in JOINTS:
                    out[f"{j}{b}/{j}{a}"] = figs[b][j] / max(figs[a][j], 1e-12)
    return out


TOL = math.log(1.0 + TARGETS["tolerance"]["ratio"])


def score(figs) -> dict:
    """The objective of runs 1-3: 9 energy residuals (log E of each joint minus log Table V
    after the free common scale, fitted in closed form, in units of log 1.15), run 3's duty
    factor (units of 0.05) and clearance (units of 3 cm); ``objective`` is their sum of squares,
    ``constraints`` (<= 0 when met) run 3 hopping and the time at 24 V, and ``penalized`` the
    objective plus 2000 times the violations. ``scale`` is the factor that turns the paper's
    energies into ours."""
    le = np.log([[max(figs[n][j], 1e-9) for j in JOINTS] for n in (1, 2, 3)])
    lp = np.log([TARGETS["energy"][n] for n in (1, 2, 3)])
    d = le - lp
    c = float(np.mean(d))
    r = (d - c) / TOL
    rd = (figs[3]["duty_factor"] - TARGETS["duty_factor"][3]) / TARGETS["tolerance"]["duty_factor"]
    rc = ((figs[3]["ground_clearance"] - TARGETS["ground_clearance"][3]) /
          TARGETS["tolerance"]["ground_clearance"])
    objective = float(np.sum(r ** 2) + rd ** 2 + rc ** 2)
    cons = [max((20 - figs[3]["flights"]) / 20.0, (0.05 - figs[3]["ground_clearance"]) / 0.05),
            max(figs[n]["limit_fraction"] for n in (1, 2, 3)) / 0.01 - 1.0]
    pen = objective + PENALTY * sum(max(ci, 0.0) for ci in cons)
    return {"objective": objective, "penalized": pen, "constraints": cons,
            "scale": math.exp(c), "residuals": {f"{j}{n}": float(r[n - 1][k])
                                                for n in (1, 2, 3) for k, j in enumerate(JOINTS)},
            "duty_residual": float(rd), "clearance_residual": float(rc)}


def _verdict_goal(figs, sc):
    """The verdict's question at one evaluation: log(E3/E2), with run 3 hopping, the voltage
    limit and E2/E1 within 15 % of the paper's as constraints (penalized like the fit)."""
    e21 = figs[2]["leg"] / figs[1]["leg"]
    band = abs(math.log(e21 / PAPER_RATIOS["E2/E1"])) / TOL - 1.0
    cons = list(sc["constraints"]) + [band]
    return math.log(figs[3]["leg"] / figs[2]["leg"]) + PENALTY * sum(max(ci, 0.0) for ci in cons)


# ---- the search ------------------------------------------------------------------------------

def _to_params(u):
    """Unit-box coordinates -> parameter values (log scale where the bound says so)."""
    out = {}
    for x, (k, b) in zip(u, PARAMETERS.items()):
        x = min(max(float(x), 0.0), 1.0)
        out[k] = (math.exp(math.log(b.low) + x * (math.log(b.high) - math.log(b.low)))
                  if b.log else b.low + x * (b.high - b.low))
    return out


def _to_unit(params):
    return np.array([(math.log(params[k] / b.low) / math.log(b.high / b.low)) if b.log else
                     (params[k] - b.low) / (b.high - b.low) for k, b in PARAMETERS.items()])


def _lhs(n, dim, rng):
    """A Latin hypercube of n points in the unit box."""
    u = (rng.permuted(np.tile(np.arange(n), (dim, 1)), axis=1).T + rng.random((n, dim))) / n
    return u


@dataclass
class Fit:
    """The calibration of one hypothesis (docs/calibration.md explains every field)."""
    hypothesis: Hypothesis
    params: dict
    score: dict
    figures: dict
    ratios: dict
    predictions: dict
    frontier: dict
    failures: dict
    evaluations: int
    seconds: float
    verdict_point: dict = None
    mechanism: dict = None
    history: list = field(default_factory=list)

    @property
    def reproduced(self) -> bool:
        """Every ratio of runs 1-3 within 15 %, duty 0.30 +- 0.05, clearance 13 +- 3 cm."""
        tol = TARGETS["tolerance"]
        if not self.ratios:
            return False
        ok = all(abs(self.ratios[k] / PAPER_RATIOS[k] - 1.0) <= tol["ratio"]
                 for k in FITTED_RATIOS)
        f3 = self.figures.get(3, {})
        return bool(ok and abs(f3["duty_factor"] - 0.30) <= tol["duty_factor"] and
                    abs(f3["ground_clearance"] - 0.13) <= tol["ground_clearance"])

    def record(self) -> dict:
        """The JSON record: hypothesis, params, ratios, duty_factor, ground_clearance,
        residual, reproduced, predictions, and frontier, failures, evaluations, seconds."""
        f3 = self.figures.get(3, {})
        return {"hypothesis": self.hypothesis.name,
                "options": {"gear_model": self.hypothesis.gear_model,
                            "ap_numbering": self.hypothesis.ap_numbering,
                            "gain_unit": self.hypothesis.gain_unit,
                            "setpoint_rule": self.hypothesis.setpoint_rule},
                "params": self.params,
                "at_bound": [k for k, v in self.params.items()
                             if min(v - PARAMETERS[k].low, PARAMETERS[k].high - v) <=
                             1e-3 * (PARAMETERS[k].high - PARAMETERS[k].low)],
                "ratios": self.ratios, "paper_ratios": {k: PAPER_RATIOS[k] for k in self.ratios},
                "duty_factor": f3.get("duty_factor"),
                "ground_clearance": f3.get("ground_clearance"),
                "energies": {str(n): {j: f[j] for j in (*JOINTS, "leg")}
                             for n, f in self.figures.items()},
                "residual": self.score.get("objective"),
                "residuals": self.score.get("residuals"),
                "constraints_met": all(c <= 0 for c in self.score.get("constraints", [1.0])),
                "scale": self.score.get("scale"),
                "reproduced": self.reproduced, "predictions": self.predictions,
                "frontier": self.frontier, "verdict_point": self.verdict_point,
                "mechanism": self.mechanism, "failures": self.failures,
                "evaluations": self.evaluations, "seconds": self.seconds}


def _predict(hypothesis, params, *, max_steps, wall, executor=None):
    """The held-out predictions of a fit: runs 1-4 at 1 kHz."""
    ev = _evaluate(hypothesis, params, (1, 2, 3, 4), rate=1000.0, max_steps=max_steps,
                   wall=4 * wall, executor=executor, keep=True)
    figs = ev.figures
    pred = {"failures": dict(ev.failures)}
    if 3 in figs and 4 in figs:
        pred["E4/E3"] = {"value": figs[4]["leg"] / figs[3]["leg"], "paper": PAPER_RATIOS["E4/E3"]}
        pred["duty_factor_4"] = {"value": figs[4]["duty_factor"], "paper": 0.29}
        pred["ground_clearance_4"] = {"value": figs[4]["ground_clearance"], "paper": 0.14}
    for n in (3, 4):
        if n in ev.results:
            a = contact_analysis(ev.results[n])
            pred[f"grf_{n}"] = {k: a[k] for k in ("contacts", "humps_per_contact",
                                                  "single_humped", "heel_strikes", "roughness")}
    if 3 in ev.results and 4 in ev.results:
        pred["grf_smoother_in_run_4"] = bool(pred["grf_4"]["roughness"] <
                                             pred["grf_3"]["roughness"])
    if 1 in figs:
        pred["knee_largest_in_run_1"] = bool(figs[1]["knee"] > max(figs[1]["hip"],
                                                                   figs[1]["ankle"]))
    if 1 in figs and 2 in figs:
        pred["hip2/hip1"] = {"value": figs[2]["hip"] / figs[1]["hip"],
                             "paper": PAPER_RATIOS["hip2/hip1"]}
    mech = _mechanism(ev) if all(n in ev.results for n in (2, 3)) else None
    return pred, mech


def _mechanism(ev):
    """Per hop of run 3 (steady state, J per leg): what the motors spend in stance and in
    flight, the work of lifting the robot by its hop height (m g h per leg), against what a
    cycle of run 2 (the same structures' swing in the air) costs."""
    r2, r3 = ev.results[2], ev.results[3]
    cfg = r3.config
    skip = cfg.metrics_skip
    cycles = (r3.duration - skip) / cfg.period
    mass = cfg.trunk_mass + float(np.sum(cfg.seg_mass))
    t = r3.t
    dt = np.gradient(t)
    after = t >= skip
    power = np.clip(r3.power, 0.0, None).sum(axis=2)            # (n, 2): per leg
    touch = (r3.grf_y.sum(axis=2) > 0)                          # (n, 2)
    stance = float(np.sum(power * touch * (dt * after)[:, None])) / 2 / cycles
    flight = float(np.sum(power * ~touch * (dt * after)[:, None])) / 2 / cycles
    e2 = float(np.mean(np.sum(r2.metrics["energy_steady"], axis=1))) / (
        (r2.duration - skip) / cfg.period)
    lift = mass * cfg.gravity * max(float(r3.metrics["hop_height"]), 0.0) / 2
    return {"run3_per_hop": stance + flight, "run3_stance": stance, "run3_flight": flight,
            "lift_mgh_per_leg": lift, "run2_per_cycle": e2,
            "hop_height": float(r3.metrics["hop_height"])}


def fit(hypothesis: Hypothesis, budget: int = DEFAULT_BUDGET, *, seed: int = 1,
        max_steps: int = MAX_STEPS, wall: float = WALL_LIMIT, duration: float = 10.0,
        predict: bool = True, history: bool = False) -> Fit:
    """Calibrates one hypothesis with ``budget`` evaluations of runs 1-3: 40 % on a Latin
    hypercube (the defaults are one of its points; all of them below 6), then LN_SBPLX from its best point for the
    fit (35 %) and from the best point of the verdict's question (25 %). The frontier (the
    lowest E3/E2 of the hopping evaluations within the constraints, overall and with E2/E1
    within 15 % and 30 % of the paper's) is taken over every evaluation.

    ``hypothesis`` is a :class:`Hypothesis` or its name; every argument is checked before
    any run (TypeError or ValueError naming it)."""
    hypothesis = _hypothesis(hypothesis)
    budget, seed = _budget(budget), _seed(seed)
    max_steps, wall, duration = _max_steps(max_steps), _wall(wall), _duration(duration)
    _check_reach(configure(1, hypothesis), duration, max_steps)
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    dim = len(PARAMETERS)
    failures, hist, count = {}, [], [0]
    best = {"fit": (math.inf, None), "verdict": (math.inf, None)}

    def one(u):
        count[0] += 1
        params = _to_params(u)
        ev = _evaluate(hypothesis, params, (1, 2, 3), duration=duration, max_steps=max_steps,
                       wall=wall)
        for kind in ev.failures.values():
            failures[kind] = failures.get(kind, 0) + 1
        if ev.failures or len(ev.figures) < 3:
            f = g = FAIL_OBJECTIVE + PENALTY * 2
            sc = None
        else:
            sc = score(ev.figures)
            f = sc["penalized"]
            g = _verdict_goal(ev.figures, sc)
            rr = ratios(ev.figures)
            hist.append({"params": params, "objective": sc["objective"],
                         "feasible": all(c <= 0 for c in sc["constraints"]),
                         "E2/E1": rr["E2/E1"], "E3/E2": rr["E3/E2"],
                         "hip2/hip1": rr["hip2/hip1"],
                         "duty_factor": ev.figures[3]["duty_factor"],
                         "ground_clearance": ev.figures[3]["ground_clearance"]})
        if f < best["fit"][0]:
            best["fit"] = (f, params, ev.figures, sc)
        if g < best["verdict"][0]:
            best["verdict"] = (g, params, ev.figures, sc)
        return f, g

    n_lhs = budget if budget < 6 else int(round(0.4 * budget))   # tiny budgets: sampling only
    pts = _lhs(n_lhs, dim, rng)
    pts[0] = _to_unit({k: b.default for k, b in PARAMETERS.items()})
    for u in pts:
        one(u)
    used = n_lhs
    for key, share in (("fit", 0.35), ("verdict", 0.25)):
        n_local = int(round(share * budget)) if key == "fit" else budget - used
        if n_local < 2 or best[key][1] is None:
            continue
        which = 0 if key == "fit" else 1
        design.minimize(lambda u: one(u)[which], _to_unit(best[key][1]), [(0.0, 1.0)] * dim,
                        algorithm="LN_SBPLX", maxeval=n_local, xtol_rel=1e-4,
                        names=list(PARAMETERS))
        used += n_local
    f, params, figs, sc = best["fit"] if best["fit"][1] is not None else (None, None, {}, None)
    if sc is None:     # every evaluation failed: report the defaults as the (failed) fit
        params = params or {k: b.default for k, b in PARAMETERS.items()}
        figs, sc = {}, {"objective": None, "constraints": [1.0]}
    frontier = _frontier(hist)
    vpoint = None
    if best["verdict"][3] is not None:
        _, vp, vf, _ = best["verdict"]
        rr = ratios(vf)
        vpoint = {"params": vp, "E2/E1": rr["E2/E1"], "E3/E2": rr["E3/E2"],
                  "hip2/hip1": rr["hip2/hip1"], "duty_factor": vf[3]["duty_factor"],
                  "ground_clearance": vf[3]["ground_clearance"]}
    predictions, mech = ({}, None)
    if predict and figs:
        predictions, mech = _predict(hypothesis, params, max_steps=max_steps, wall=wall)
    evaluations = count[0]
    return Fit(hypothesis, params, sc, figs, ratios(figs) if figs else {}, predictions,
               frontier, failures, evaluations, time.perf_counter() - t0, vpoint, mech,
               hist if history else [])


def _frontier(hist):
    """The lowest E3/E2 over the feasible evaluations (run 3 hops, <= 1 % at 24 V), overall
    and with E2/E1 within 15 % and 30 % of the paper's, with the E2/E1 where it occurs."""
    ok = [h for h in hist if h["feasible"]]
    out = {"feasible_evaluations": len(ok)}
    for label, band in (("any", math.inf), ("e21_within_15", 0.15), ("e21_within_30", 0.30)):
        sel = [h for h in ok if abs(h["E2/E1"] / PAPER_RATIOS["E2/E1"] - 1) <= band]
        m = min(sel, key=lambda h: h["E3/E2"]) if sel else None
        out[label] = ({"min_E3/E2": m["E3/E2"], "E2/E1": m["E2/E1"], "points": len(sel)}
                      if m else {"min_E3/E2": None, "points": 0})
    below = [h["E2/E1"] for h in ok if h["E3/E2"] < 1.0]
    out["e3_below_e2"] = {"points": len(below), "min_E2/E1": min(below) if below else None}
    return out


# ---- the study -------------------------------------------------------------------------------

@dataclass
class Report:
    """The fits of every hypothesis, the budget and the measured cost of the study."""
    fits: list
    budget: int
    seconds: float
    threads: int
    history: dict = field(default_factory=dict)

    def records(self) -> list:
        return [f.record() for f in self.fits]

    def to_json(self, **kw) -> str:
        return json.dumps({"budget": self.budget, "seconds": self.seconds,
                           "threads": self.threads, "verdict": self.verdict(),
                           "records": self.records()}, indent=kw.pop("indent", 1), **kw)

    def verdict(self) -> dict:
        """Whether any hypothesis reproduces Table V; else the closest fit and the frontier."""
        ok = [f.hypothesis.name for f in self.fits if f.reproduced]
        scored = [f for f in self.fits if f.score.get("objective") is not None]
        best = min(scored, key=lambda f: f.score["penalized"]) if scored else None
        fr = [f.frontier["e21_within_15"]["min_E3/E2"] for f in self.fits
              if f.frontier["e21_within_15"]["min_E3/E2"] is not None]
        below = [f.frontier["e3_below_e2"]["min_E2/E1"] for f in self.fits
                 if f.frontier["e3_below_e2"]["min_E2/E1"] is not None]
        return {"reproduced_by": ok, "closest": best.hypothesis.name if best else None,
                "closest_residual": best.score["objective"] if best else None,
                "min_E3/E2_with_E2/E1_within_15": min(fr) if fr else None,
                "min_E2/E1_where_E3_below_E2": min(below) if below else None,
                "paper_E3/E2": PAPER_RATIOS["E3/E2"], "paper_E2/E1": PAPER_RATIOS["E2/E1"],
                "evaluations": sum(f.evaluations for f in self.fits),
                "failures": _sum_failures(self.fits)}


def _sum_failures(fits):
    out = {}
    for f in fits:
        for k, v in f.failures.items():
            out[k] = out.get(k, 0) + v
    return out


def calibrate(hypotheses=HYPOTHESES, budget: int = DEFAULT_BUDGET, *, seed: int = 1,
              executor=None, threads: int = 2, max_steps: int = MAX_STEPS,
              wall: float = WALL_LIMIT, progress=None, history: bool = False) -> Report:
    """Fits every hypothesis (:func:`fit`), in parallel on ``executor`` (any
    ``concurrent.futures.Executor``; by default a pool of ``threads`` threads). ``hypotheses``
    is a list of :class:`Hypothesis` or their names, or a single one. ``progress``, if given,
    is called as ``progress(done, total, fit)`` after each hypothesis. Every argument is
    checked before any run (TypeError or ValueError naming it)."""
    hyps = _hypotheses(hypotheses)
    budget, seed = _budget(budget), _seed(seed)
    max_steps, wall = _max_steps(max_steps), _wall(wall)
    threads = _int(threads, "threads", 1, what=" (worker threads)")
    _check_executor(executor)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: expected None or a callable(done, total, fit), got "
                        f"{type(progress).__name__}")
    for h in dict.fromkeys(hyps):
        _check_reach(configure(1, h), 10.0, max_steps)
    t0 = time.perf_counter()
    own = executor is None
    pool = cf.ThreadPoolExecutor(max_workers=threads) if own else executor
    try:
        futs = [pool.submit(fit, h, budget, seed=seed, max_steps=max_steps, wall=wall,
                            history=history) for h in hyps]
        fits = []
        for i, fu in enumerate(futs):
            fits.append(fu.result())
            if progress is not None:
                progress(i + 1, len(futs), fits[-1])
    finally:
        if own:
            pool.shutdown()
    hist = {f.hypothesis.name: f.history for f in fits} if history else {}
    return Report(fits, budget, time.perf_counter() - t0, threads if own else 0, hist)


def _hypotheses(hypotheses):
    """``calibrate``'s hypotheses as a list: one Hypothesis or name, or an iterable of them."""
    if isinstance(hypotheses, (Hypothesis, str)):
        return [_hypothesis(hypotheses, "hypotheses")]
    if not isinstance(hypotheses, collections.abc.Iterable):
        raise TypeError(f"hypotheses: expected a Hypothesis, its name or a list of them, got "
                        f"{type(hypotheses).__name__}")
    hyps = [_hypothesis(h, f"hypotheses[{i}]") for i, h in enumerate(hypotheses)]
    if not hyps:
        raise ValueError("hypotheses: expected at least one (biobiped.calibration.HYPOTHESES "
                         "lists them)")
    return hyps


# ---- the report ------------------------------------------------------------------------------

def _pct(v, paper):
    return f"{v:.2f} ({100 * (v / paper - 1):+.0f} %)"


def to_markdown(report: Report) -> str:
    """The tables of docs/calibration.md: per hypothesis the fit, its held-out predictions,
    its parameters, the frontier and the failures."""
    v = report.verdict()
    out = [f"Budget {report.budget} evaluations (runs 1-3) per hypothesis, "
           f"{v['evaluations']} in all, {report.seconds:.0f} s of wall time on "
           f"{report.threads} threads; failures: {v['failures'] or 'none'}.", ""]
    out += ["| hypothesis (gear/AP/gains/set-points) | residual | E2/E1 (1.44) | "
            "hip2/hip1 (1.63) | E3/E2 (0.775) | duty 3 (0.30) | clearance 3 (13 cm) | "
            "reproduced |", "|---|---:|---:|---:|---:|---:|---:|---|"]
    for f in report.fits:
        r = f.record()
        if not f.ratios:
            out.append(f"| {r['hypothesis']} | failed | | | | | | no |")
            continue
        out.append(f"| {r['hypothesis']} | {r['residual']:.0f} | {f.ratios['E2/E1']:.2f} | "
                   f"{f.ratios['hip2/hip1']:.2f} | {f.ratios['E3/E2']:.2f} | "
                   f"{r['duty_factor']:.2f} | {100 * r['ground_clearance']:.1f} | "
                   f"{'yes' if r['reproduced'] else 'no'} |")
    out += ["", "Held-out predictions at each fit (runs 1-4 at 1 kHz):", "",
            "| hypothesis | E4/E3 (1.13) | duty 4 (0.29) | clearance 4 (14 cm) | humps 3 / 4 "
            "(1) | single-humped 3 | heel strikes 3 | smoother in 4 | knee largest in 1 | "
            "hip2/hip1 (1.63) |", "|---|---:|---:|---:|---|---:|---:|---|---|---:|"]
    for f in report.fits:
        p = f.predictions
        if "E4/E3" not in p:
            out.append(f"| {f.hypothesis.name} | - | - | - | - | - | - | - | - | - |")
            continue
        g3, g4 = p.get("grf_3", {}), p.get("grf_4", {})
        out.append(
            f"| {f.hypothesis.name} | {p['E4/E3']['value']:.2f} | "
            f"{p['duty_factor_4']['value']:.2f} | {100 * p['ground_clearance_4']['value']:.1f} | "
            f"{g3.get('humps_per_contact', math.nan):.2f} / "
            f"{g4.get('humps_per_contact', math.nan):.2f} | "
            f"{100 * g3.get('single_humped', math.nan):.0f} % | "
            f"{g3.get('heel_strikes', '-')} of {g3.get('contacts', '-')} | "
            f"{'yes' if p.get('grf_smoother_in_run_4') else 'no'} | "
            f"{'yes' if p.get('knee_largest_in_run_1') else 'no'} | "
            f"{p['hip2/hip1']['value']:.2f} |")
    out += ["", "Best parameters (a trailing * marks a value at its bound):", "",
            "| hypothesis | " + " | ".join(f"{k} [{b.unit}]" for k, b in PARAMETERS.items()) +
            " |", "|---|" + "---:|" * len(PARAMETERS)]
    for f in report.fits:
        r = f.record()
        cells = []
        for k in PARAMETERS:
            x = f.params[k]
            s = f"{1000 * x:.1f} mm" if k == "r_m" else (f"{x:.3g}")
            cells.append(s + ("*" if k in r["at_bound"] else ""))
        out.append(f"| {f.hypothesis.name} | " + " | ".join(cells) + " |")
    out += ["", "Frontier over every feasible evaluation (run 3 hops, <= 1 % at 24 V): the "
            "lowest E3/E2, overall and with E2/E1 within 15 % of 1.44; the verdict search's "
            "best point; and the mechanism per hop at the fit (run 3, steady state, J per leg):",
            "", "| hypothesis | feasible | min E3/E2 (E2/E1 there) | min E3/E2, E2/E1 within "
            "15 % (points) | E3 < E2: points, min E2/E1 | run 3 per hop: stance + flight | "
            "m g h per leg (hop) | run 2 per cycle |", "|---|---:|---|---|---|---|---|---:|"]
    for f in report.fits:
        fr, m = f.frontier, f.mechanism
        a, b, c = fr["any"], fr["e21_within_15"], fr["e3_below_e2"]
        sa = f"{a['min_E3/E2']:.2f} ({a['E2/E1']:.2f})" if a["min_E3/E2"] else "-"
        sb = f"{b['min_E3/E2']:.2f} ({b['points']})" if b["min_E3/E2"] else f"- ({b['points']})"
        sc = f"{c['points']}, {c['min_E2/E1']:.2f}" if c["min_E2/E1"] else "0"
        sm = (f"{m['run3_stance']:.2f} + {m['run3_flight']:.2f} | {m['lift_mgh_per_leg']:.2f} "
              f"({100 * m['hop_height']:.1f} cm) | {m['run2_per_cycle']:.2f}") if m else "- | - | -"
        out.append(f"| {f.hypothesis.name} | {fr['feasible_evaluations']} | {sa} | {sb} | "
                   f"{sc} | {sm} |")
    return "\n".join(out) + "\n"


def figures(report: Report, out_dir: str) -> list:
    """Writes the report's figures to out_dir (matplotlib): the ratios of every fit against
    the paper, and every feasible evaluation's E3/E2 over its E2/E1 (when the report kept its
    history). Returns the file names."""
    import os
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    names = []
    fits = [f for f in report.fits if f.ratios]
    if fits:
        fig, ax = plt.subplots(figsize=(10, 4.5))
        keys = ("E2/E1", "hip2/hip1", "E3/E2")
        x = np.arange(len(fits))
        for i, k in enumerate(keys):
            ax.bar(x + (i - 1) * 0.27, [f.ratios[k] for f in fits], 0.27, label=k)
            ax.axhline(PAPER_RATIOS[k], color=f"C{i}", ls="--", lw=1)
        ax.set_yscale("log")
        ax.set_xticks(x, [f.hypothesis.name.replace("/", "\n") for f in fits], fontsize=6)
        ax.set_ylabel("ratio (dashed: the paper)")
        ax.set_title("Best fit of each hypothesis: run-to-run ratios against Table V")
        ax.legend(fontsize=8)
        fig.tight_layout()
        names.append(os.path.join(out_dir, "calibration_ratios.png"))
        fig.savefig(names[-1], dpi=110)
        plt.close(fig)
    if report.history:
        fig, ax = plt.subplots(figsize=(7, 5))
        for i, (name, hist) in enumerate(report.history.items()):
            pts = [(h["E2/E1"], h["E3/E2"]) for h in hist if h["feasible"]]
            if pts:
                a = np.array(pts)
                ax.scatter(a[:, 0], a[:, 1], s=4, alpha=0.5, color=f"C{i % 10}",
                           marker="o" if "near" in name else "x",
                           label=name if i < 16 else None)
        p21, p32 = PAPER_RATIOS["E2/E1"], PAPER_RATIOS["E3/E2"]
        ax.add_patch(plt.Rectangle((p21 / 1.15, p32 / 1.15), p21 * 1.15 - p21 / 1.15,
                                   p32 * 1.15 - p32 / 1.15, fill=False, color="k", lw=1.5))
        ax.plot([p21], [p32], "k*", ms=12, label="paper (box: 15 %)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            axis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.set_xlabel("E2/E1 (run 2 in the air / run 1)")
        ax.set_ylabel("E3/E2 (run 3 on the ground / run 2)")
        ax.set_title("Every feasible evaluation: run 3 hops, <= 1 % at 24 V")
        ax.legend(fontsize=5, ncol=2)
        fig.tight_layout()
        names.append(os.path.join(out_dir, "calibration_frontier.png"))
        fig.savefig(names[-1], dpi=110)
        plt.close(fig)
    return names
