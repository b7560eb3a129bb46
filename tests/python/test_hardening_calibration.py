"""Regression tests of issue 19's defects in the calibration (biobiped.calibration and
``biobiped calibrate``), the design functions' numeric arguments and ``experiment``'s
``ap_numbering=None``: each argument is checked before any run, and the error names it and the
rule it broke. Each test failed before its fix."""
import math

import numpy as np
import pytest

import biobiped as bb
from biobiped import calibration as cal
from biobiped import design
from biobiped.cli import main

H = cal.HYPOTHESES[0]
NAME = "physical/near-first/voltage/own"


@pytest.fixture
def no_runs(monkeypatch):
    """Fails the test if a simulation starts: the checks come before any run."""
    def refuse(*a, **k):
        raise AssertionError("a simulation ran before the arguments were checked")
    monkeypatch.setattr(cal, "simulate", refuse)


# ---- evaluate ---------------------------------------------------------------------------------

def test_evaluate_unknown_parameter_is_named_with_the_valid_ones(no_runs):
    with pytest.raises(ValueError, match=r"params: unknown parameter 'r_mm'; known: r_m, "
                                         r"knee_stretched"):
        cal.evaluate(H, {"r_mm": 0.03})


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_evaluate_non_finite_parameter(no_runs, value):
    with pytest.raises(ValueError, match=r"params\['r_m'\]: must be a finite number"):
        cal.evaluate(H, {"r_m": value})


@pytest.mark.parametrize("value", ["0.03", True, None, [0.03]])
def test_evaluate_parameter_of_the_wrong_type(no_runs, value):
    with pytest.raises(TypeError, match=r"params\['r_m'\]: expected a number"):
        cal.evaluate(H, {"r_m": value})


def test_evaluate_params_must_be_a_dict(no_runs):
    with pytest.raises(TypeError, match="params: expected None or a dict"):
        cal.evaluate(H, [("r_m", 0.03)])


def test_evaluate_params_the_model_refuses_are_an_error_not_a_failed_run(no_runs):
    with pytest.raises(ValueError, match=r"params: run 1 cannot be set up: "
                                         r"motor_efficiency\[0\]\[0\]: must be in \(0, 1\]"):
        cal.evaluate(H, {"efficiency": 2.0}, runs=(1,))
    with pytest.raises(ValueError, match="params: run 3 cannot be set up: knee -100 deg"):
        cal.evaluate(H, {"knee_bent": -100.0}, runs=(3,))


@pytest.mark.parametrize("runs, kind, fragment", [
    ((9,), ValueError, "runs: expected run numbers 0..4"),
    ((1, -1), ValueError, "runs: expected run numbers 0..4"),
    ((), ValueError, "runs: expected at least one run"),
    (3, TypeError, "runs: expected a sequence of run numbers"),
    ("123", TypeError, "runs: expected a sequence of run numbers"),
    ((1.0,), TypeError, "runs: expected run numbers"),
    ((True,), TypeError, "runs: expected run numbers"),
])
def test_evaluate_bad_runs(no_runs, runs, kind, fragment):
    with pytest.raises(kind, match=fragment):
        cal.evaluate(H, None, runs=runs)


@pytest.mark.parametrize("kw, kind, fragment", [
    ({"duration": -1}, ValueError, "duration: must be a finite number of seconds > 0"),
    ({"duration": math.nan}, ValueError, "duration: must be a finite number of seconds > 0"),
    ({"duration": "10"}, TypeError, "duration: expected a number"),
    ({"rate": -5.0}, ValueError, "rate: must be a finite number of Hz >= 0"),
    ({"max_steps": 0}, ValueError, "max_steps: expected an int 1..2147483647"),
    ({"max_steps": 2 ** 32 + 5}, ValueError, "max_steps: expected an int 1..2147483647"),
    ({"max_steps": 1.5e5}, TypeError, "max_steps: expected an int"),
    ({"wall": -1.0}, ValueError, "wall: must be a number of seconds >= 0"),
    ({"wall": math.nan}, ValueError, "wall: must be a number of seconds >= 0"),
    ({"executor": 2}, TypeError, "executor: expected a concurrent.futures.Executor"),
])
def test_evaluate_bad_options(no_runs, kw, kind, fragment):
    with pytest.raises(kind, match=fragment):
        cal.evaluate(H, None, **kw)


def test_evaluate_takes_numpy_numbers_and_the_name():
    ev = cal.evaluate(NAME, {"r_m": np.float64(0.03)}, runs=(np.int64(1),), duration=1.0,
                      max_steps=np.int64(50_000))
    assert set(ev.figures) == {1} and not ev.failures
    assert cal.evaluate(H, {"r_m": 0.03}, runs=(1,), duration=1.0).figures == ev.figures


# ---- hypotheses -------------------------------------------------------------------------------

def test_parse_none_is_a_type_error_naming_the_argument():
    with pytest.raises(TypeError, match="hypothesis: expected a str 'gear/ap/gain/rule'"):
        cal.Hypothesis.parse(None)
    with pytest.raises(TypeError, match="hypothesis: expected a str"):
        cal.Hypothesis.parse(3)


def test_a_bogus_hypothesis_is_refused_when_made():
    with pytest.raises(ValueError, match="gear_model: must be one of 'physical', 'paper' "
                                         r"\(got 'bogus'\)"):
        cal.Hypothesis("bogus", "near-first", "voltage", "own")
    with pytest.raises(ValueError, match="ap_numbering: must be one of"):
        cal.Hypothesis("physical", "near", "voltage", "own")
    with pytest.raises(TypeError, match="setpoint_rule: expected a str, got NoneType"):
        cal.Hypothesis("physical", "near-first", "voltage", None)


def test_fit_refuses_what_is_not_a_hypothesis(no_runs):
    with pytest.raises(TypeError, match="hypothesis: expected a Hypothesis or its name"):
        cal.fit(None, 2)
    with pytest.raises(ValueError, match="hypothesis: expected gear/ap/gain/rule"):
        cal.fit("physical/near/voltage/own", 2)


def test_the_string_form_is_taken_wherever_a_hypothesis_is():
    cfg = cal.configure(3, NAME)
    assert cfg.option("gear_model") == "physical" and cfg.ap_numbering == "near-first"
    assert cal.configure(3, "paper/far-first/torque/balance").option("gain_unit") == "torque"
    f = cal.fit(NAME, 2, duration=1.0, max_steps=2500, predict=False)
    assert f.hypothesis == H and f.evaluations == 2


# ---- fit and calibrate ------------------------------------------------------------------------

@pytest.mark.parametrize("kw, kind, fragment", [
    ({"duration": -1}, ValueError, "duration: must be a finite number of seconds > 0"),
    ({"max_steps": 0}, ValueError, "max_steps: expected an int 1..2147483647"),
    ({"wall": "4"}, TypeError, "wall: expected a number"),
    ({"seed": -1}, ValueError, "seed: expected None or an int >= 0"),
    ({"seed": 1.5}, TypeError, "seed: expected None or an int >= 0"),
])
def test_fit_bad_options(no_runs, kw, kind, fragment):
    with pytest.raises(kind, match=fragment):
        cal.fit(H, 2, **kw)


@pytest.mark.parametrize("budget, kind", [(1, ValueError), (True, TypeError),
                                          (2.0, TypeError), ("2", TypeError)])
def test_fit_bad_budget(no_runs, budget, kind):
    with pytest.raises(kind, match="budget: expected an int >= 2"):
        cal.fit(H, budget)


@pytest.mark.parametrize("kw, kind, fragment", [
    ({"max_steps": 0}, ValueError, "max_steps: expected an int 1..2147483647"),
    ({"threads": 0}, ValueError, "threads: expected an int >= 1"),
    ({"threads": 2.0}, TypeError, "threads: expected an int >= 1"),
    ({"seed": -1}, ValueError, "seed: expected None or an int >= 0"),
    ({"wall": -1}, ValueError, "wall: must be a number of seconds >= 0"),
    ({"progress": 3}, TypeError, "progress: expected None or a callable"),
    ({"executor": object()}, TypeError, "executor: expected a concurrent.futures.Executor"),
])
def test_calibrate_bad_options(no_runs, kw, kind, fragment):
    with pytest.raises(kind, match=fragment):
        cal.calibrate([H], 2, **kw)


def test_calibrate_bad_hypotheses(no_runs):
    with pytest.raises(ValueError, match="hypotheses: expected at least one"):
        cal.calibrate([], 2)
    with pytest.raises(TypeError, match=r"hypotheses\[1\]: expected a Hypothesis or its name"):
        cal.calibrate([H, 7], 2)
    with pytest.raises(TypeError, match="hypotheses: expected a Hypothesis, its name or a "
                                        "list of them"):
        cal.calibrate(7, 2)


def test_calibrate_takes_one_hypothesis_and_a_numpy_budget():
    rep = cal.calibrate(NAME, np.int64(2), max_steps=2500)
    assert [f.hypothesis for f in rep.fits] == [H]
    assert rep.budget == 2 and type(rep.budget) is int
    assert '"budget": 2' in rep.to_json()
    rep = cal.calibrate(H, 2, max_steps=2500, threads=np.int64(1))
    assert [f.hypothesis for f in rep.fits] == [H] and rep.threads == 1


def test_cli_bad_seed_and_threads_are_one_line_and_exit_2(capsys):
    assert main(["calibrate", "--budget", "2", "--seed", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--seed: expected an int >= 0" in err
    assert "Traceback" not in err
    for bad in ("0", "65", "x", "2.5"):
        assert main(["calibrate", "--budget", "2", "--threads", bad]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--threads: expected an int 1..64" in err, err
    assert main(["calibrate", "--budget", "2", "--seed", "x"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--seed: expected an int >= 0, got 'x'" in err, err


# ---- the design functions --------------------------------------------------------------------

B3 = design.HOP_PROBLEMS[3]


@pytest.mark.parametrize("name", ["duty_max", "clearance_min", "voltage_max"])
@pytest.mark.parametrize("value", ["a", True, [0.3]])
def test_optimize_hop_energy_limits_of_the_wrong_type(name, value):
    with pytest.raises(TypeError, match=f"{name}: expected None or a number"):
        design.optimize_hop_energy(3, list(B3), B3, duration=1.0, maxeval=2, **{name: value})


@pytest.mark.parametrize("name", ["xtol_rel", "ftol_rel", "ftol_abs", "stopval", "maxtime",
                                  "ctol", "duration"])
def test_optimize_hop_energy_bool_is_not_a_number(name):
    with pytest.raises(TypeError, match=f"{name}: expected a"):
        design.optimize_hop_energy(3, list(B3), B3, maxeval=2, **{name: True})


def test_minimize_takes_a_numpy_constraint_count_and_refuses_bad_options():
    r = design.minimize(lambda x: (float(x[0] ** 2), [x[0] - 1.0]), [0.5], [(-1.0, 1.0)],
                        constraints=np.int64(1), maxeval=20)
    assert r.objective < 0.25
    with pytest.raises(TypeError, match="xtol_rel: expected a real number, got bool"):
        design.minimize(lambda x: float(x[0] ** 2), [0.5], [(-1.0, 1.0)], xtol_rel=True)


@pytest.mark.parametrize("bounds, kind, fragment", [
    ({"k": (True, 5e4)}, TypeError, r"bounds\['k'\]: expected a pair \(low, high\) of numbers"),
    ({"k": ("1e3", 5e4)}, TypeError, r"bounds\['k'\]: expected a pair \(low, high\) of numbers"),
    ({"k": (math.nan, 5e4)}, ValueError, r"bounds\['k'\]: must not be NaN"),
])
def test_fit_torque_curve_bounds(bounds, kind, fragment):
    q = np.linspace(-1.0, 0.0, 5)
    with pytest.raises(kind, match=fragment):
        design.fit_torque_curve(bb.presets.vas(), q, np.zeros(5), ["k"], bounds, theta=0.6)


@pytest.mark.parametrize("x0, kind, fragment", [
    ({"k": "a"}, TypeError, r"x0\['k'\]: expected a number"),
    ({"k": True}, TypeError, r"x0\['k'\]: expected a number"),
    ({"k": math.nan}, ValueError, r"x0\['k'\]: must be a finite number"),
])
def test_fit_torque_curve_x0(x0, kind, fragment):
    q = np.linspace(-1.0, 0.0, 5)
    with pytest.raises(kind, match=fragment):
        design.fit_torque_curve(bb.presets.vas(), q, np.zeros(5), ["k"], {"k": (1e3, 5e4)},
                                theta=0.6, x0=x0)


@pytest.mark.parametrize("kw, kind, fragment", [
    ({"mass": "10"}, TypeError, "mass: expected a number"),
    ({"mass": True}, TypeError, "mass: expected a number"),
    ({"mass": math.nan}, ValueError, "mass: must be a finite number > 0"),
    ({"cycle": -0.4}, ValueError, "cycle: must be a finite number > 0"),
    ({"duty": 1.5}, ValueError, r"duty: must be in \(0, 1\]"),
    ({"legs": 0}, ValueError, "legs: expected an int >= 1"),
    ({"legs": 2.0}, TypeError, "legs: expected an int >= 1"),
])
def test_spring_leg_stiffness_arguments(kw, kind, fragment):
    with pytest.raises(kind, match=fragment):
        design.spring_leg_stiffness(**kw)
    assert design.spring_leg_stiffness(legs=np.int64(2)) == design.spring_leg_stiffness()


@pytest.mark.parametrize("kw, kind, fragment", [
    ({"leg_stiffness": "a"}, TypeError, "leg_stiffness: expected None or a number"),
    ({"thigh": True}, TypeError, "thigh: expected None or a number"),
    ({"shank": math.nan}, ValueError, "shank: must be a finite number > 0"),
])
def test_spring_leg_knee_torque_arguments(kw, kind, fragment):
    with pytest.raises(kind, match=fragment):
        design.spring_leg_knee_torque([-0.5], **kw)


@pytest.mark.parametrize("kw, kind, fragment", [
    ({"npoint": 1}, ValueError, "npoint: expected an int >= 2"),
    ({"npoint": 3.0}, TypeError, "npoint: expected an int >= 2"),
    ({"leg_stiffness": math.nan}, ValueError, "leg_stiffness: must be a finite number > 0"),
])
def test_fit_knee_arguments(kw, kind, fragment):
    with pytest.raises(kind, match=fragment):
        design.fit_knee(maxeval=2, **kw)


# ---- experiment -------------------------------------------------------------------------------

def test_experiment_ap_numbering_none_keeps_the_default():
    cfg = bb.experiment(3, ap_numbering=None)
    ref = bb.experiment(3)
    assert cfg.ap_numbering == "near-first"
    assert repr(cfg) == repr(ref)
    assert cfg.legs[0].vas.params() == ref.legs[0].vas.params()
