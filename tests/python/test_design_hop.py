"""The hop-energy problem (biobiped.design.optimize_hop_energy, ``optimize hop-energy``).

Each evaluation is a simulation, so the runs here are short (3 s simulated, a few dozen
evaluations); the C test tests/c/opt/test_hop.c checks the evaluation against a hand-edited model.
"""
import json
import math

import numpy as np
import pytest

import biobiped
from biobiped import design, sim
from biobiped.cli import main

GAS = design.HOP_PROBLEMS[4]
SHORT = 3.0


def start_model():
    """Run 4 on eq. (2)'s gear. With the default four-quadrant gear (issue 8) the start sits
    on its own "start" limits: COBYLA finds no feasible improvement in 30 or 60 evaluations of
    3 s (218.43 J stays 218.43 J; measured 2026-12-16), so the optimiser's behaviour is
    tested where there is something to improve (92.5 -> 86.5 J)."""
    return biobiped.experiment(4, gear_model="paper")


def gas_run(**kw):
    kw.setdefault("duration", SHORT)
    kw.setdefault("maxeval", 30)
    return design.optimize_hop_energy(start_model(), list(GAS), GAS, **kw)


@pytest.fixture(scope="module")
def result():
    return gas_run()


def test_constrained_run_improves_on_its_start(result):
    assert result.algorithm == "LN_COBYLA"
    start = sim.simulate(start_model(), SHORT, rate=0, progress=False)
    assert result.start_objective == start.energy["leg"]
    assert result.objective < result.start_objective
    assert result.constraints_satisfied
    assert result.energy_saved > 0 and 0 < result.saved_fraction < 1
    # "start" limits: the start design's own duty factor and clearance.
    assert result.limits["duty_max"] == max(start.metrics["duty_factor"])
    assert result.limits["clearance_min"] == min(start.metrics["ground_clearance"])
    assert result.limits["voltage_max"] == biobiped.experiment(4).voltage_limit
    for name, (lo, hi) in GAS.items():
        assert lo <= result.x[name] <= hi


def test_fresh_simulation_of_the_answer_satisfies_the_constraints(result):
    """Simulate the returned configuration independently of the optimizer's record."""
    cfg = result.config
    for leg in cfg.legs:
        assert leg.gas.k == result.x["gas.k"]
        assert leg.gas.attach == (result.x["gas.attach_x"], result.x["gas.attach_y"])
    res = sim.simulate(cfg, SHORT, rate=0, progress=False)
    assert res.energy["leg"] == result.objective == result.metrics["energy_leg"]
    assert max(res.metrics["duty_factor"]) <= result.limits["duty_max"] * (1 + 1e-8)
    assert min(res.metrics["ground_clearance"]) >= result.limits["clearance_min"] * (1 - 1e-8)
    assert res.metrics["max_command_voltage"] <= result.limits["voltage_max"]
    assert all(c <= 1e-8 for c in result.answer_constraints)
    # The start configuration is untouched.
    assert result.start_config.legs[0].gas.k == 8000.0


def test_history_and_figures(result):
    h = result.history
    assert h.x.shape == (result.evaluations, 3) and h.c.shape == (result.evaluations, 3)
    assert h.f[0] == result.start_objective
    assert np.nanmin(h.best()) == result.objective
    f = result.figures()
    assert f["energy_J"] == result.objective
    assert f["duty_factor"] <= result.limits["duty_max"] * (1 + 1e-8)
    assert result.figures("start")["energy_J"] == result.start_objective
    assert result.failed_evaluations == 0


def test_limits_paper_none_and_overrides():
    r = gas_run(limits="paper", maxeval=3)
    assert r.limits["duty_max"] == sim.PAPER_TABLE5[4]["duty_factor"]
    assert r.limits["clearance_min"] == sim.PAPER_TABLE5[4]["ground_clearance"]
    r = gas_run(limits="none", voltage_max=math.inf, maxeval=3)
    assert r.limits == {"duty_max": 1.0, "clearance_min": 0.0, "voltage_max": math.inf}
    assert r.answer_constraints[1] == -1.0 and r.answer_constraints[2] == -1.0
    r = gas_run(duty_max=0.5, clearance_min=0.05, voltage_max=20.0, maxeval=3)
    assert r.limits == {"duty_max": 0.5, "clearance_min": 0.05, "voltage_max": 20.0}


def test_run3_problem_and_progress_stop():
    seen = []

    def progress(p):
        seen.append(p)
        return p.evaluation >= 4

    r = design.optimize_hop_energy(3, ["vas.k"], {"vas.k": (5000.0, 40000.0)},
                                   duration=SHORT, progress=progress)
    assert r.status == "FORCED_STOP" and r.evaluations == 5
    assert [p.evaluation for p in seen] == list(range(5))
    assert r.metrics["energy_leg"] == r.objective


BAD = [
    (dict(vary=[]), ValueError, "vary: no design variable"),
    (dict(bounds={"gas.k": (3e4, 1e3)}, vary=["gas.k"]), ValueError,
     "bounds of gas.k: low (30000) must not exceed high (1000)"),
    (dict(algorithm="LN_NOSUCH"), ValueError, "LN_NOSUCH"),
    (dict(algorithm="LN_BOBYQA"), ValueError, "takes no nonlinear constraints"),
    (dict(algorithm="LD_SLSQP"), ValueError, "gradient"),
    (dict(vary=["gas.stiffness"], bounds={"gas.stiffness": (1, 2)}), ValueError,
     "'gas.stiffness' is not a design variable of the hopper; gas has k, fixed_x"),
    (dict(vary=["gas.offset_y"], bounds={"gas.offset_y": (-0.3, -0.2)}), ValueError,
     "'gas.offset_y' is not a design variable"),
    (dict(vary=["knee.k"], bounds={"knee.k": (1, 2)}), ValueError,
     "a name is structure.parameter"),
    (dict(vary=["gas.k", "gas.k"]), ValueError, "gas.k named more than once"),
    (dict(vary=["gas.k"], bounds={}), ValueError, "bounds: no (low, high) for 'gas.k'"),
    (dict(vary=["gas.k"], bounds={"gas.k": (1e4, 2e4)}), ValueError,
     "x0: gas.k = 8000 is outside its bounds"),
    (dict(vary=["gas.k"], bounds={"gas.k": (-5.0, 2e4)}), ValueError, "must be >= 0"),
    (dict(vary=["gas.attach_x"], bounds={"gas.attach_x": (-0.4, -0.02)}), ValueError,
     "gas: bounds: the tendon can reach zero length"),
    (dict(config=3, vary=["gas.k"]), ValueError, "does not attach gas"),
    (dict(config=1, vary=["vas.k"], bounds={"vas.k": (1e3, 3e4)}), ValueError,
     "needs a hopper"),
    (dict(config="four"), TypeError, "config: expected a SimConfig"),
    (dict(config=0, limits="paper", vary=["gas.k"]), ValueError, "'paper' needs experiment"),
    (dict(limits="strict"), ValueError, "limits: expected 'start', 'paper' or 'none'"),
    (dict(duration=0.5), ValueError, "duration: must be finite and longer than"),
    (dict(duty_max=1.5), ValueError, "duty_max: must be in (0, 1]"),
    (dict(x0={"sol.k": 1.0}), ValueError, "x0: 'sol.k' not in vary"),
]


@pytest.mark.parametrize("kw,exc,text", BAD, ids=[b[2][:40] for b in BAD])
def test_bad_problems_raise_clear_errors(kw, exc, text):
    args = dict(config=4, vary=list(GAS), bounds=GAS, duration=SHORT, maxeval=2)
    args.update(kw)
    if "bounds" not in kw and args["vary"] and set(args["vary"]) <= set(GAS):
        args["bounds"] = {n: GAS[n] for n in args["vary"] if n in GAS}
    config, vary, bounds = args.pop("config"), args.pop("vary"), args.pop("bounds")
    with pytest.raises(exc) as e:
        design.optimize_hop_energy(config, vary, bounds, **args)
    assert text in str(e.value)


def test_a_start_the_simulator_cannot_run_is_refused():
    cfg = biobiped.experiment(4)
    cfg.max_steps = 50
    with pytest.raises(ValueError, match="x0: the simulator cannot run the start design"):
        design.optimize_hop_energy(cfg, ["gas.k"], {"gas.k": GAS["gas.k"]}, duration=SHORT)


@pytest.mark.parametrize("starts", [1, 2])
def test_a_start_that_never_lands_is_refused_naming_duty_max(starts):
    # 0.9 s of run 4 end before the first landing: the start's duty factor is 0.
    cfg = biobiped.experiment(4)
    assert max(biobiped.simulate(cfg, 0.9, progress=False).metrics["duty_factor"]) == 0.0
    kw = {} if starts == 1 else {"starts": starts}
    with pytest.raises(ValueError, match="duty_max: the start design never touches the ground"):
        design.optimize_hop_energy(cfg, ["gas.k"], {"gas.k": GAS["gas.k"]}, duration=0.9,
                                   maxeval=2, **kw)
    # With a limit of one's own it runs.
    r = design.optimize_hop_energy(cfg, ["gas.k"], {"gas.k": GAS["gas.k"]}, duration=0.9,
                                   maxeval=2, duty_max=1.0, **kw)
    assert math.isfinite(r.objective) and r.limits["duty_max"] == 1.0


def test_cli_hop_energy_json_and_plots(tmp_path, capsys):
    out = tmp_path / "plots"
    assert main(["optimize", "hop-energy", "--json", "--budget", "12", "--duration", "2",
                 "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("algorithm", "start_objective", "best_objective", "evaluations", "seconds",
                "constraints_satisfied", "limits", "start", "answer", "energy_saved_J",
                "energy_per_joint_J", "parameters", "start_parameters"):
        assert key in doc
    assert doc["algorithm"] == "LN_COBYLA" and doc["evaluations"] <= 12
    assert doc["best_objective"] <= doc["start_objective"]
    assert doc["answer"]["energy_J"] == doc["best_objective"]
    assert sorted(p.name for p in out.iterdir()) == [
        "hop_energy_convergence.png", "hop_energy_designs.png", "hop_energy_joints.png"]
    assert main(["optimize", "hop-energy", "--experiment", "3", "--budget", "3",
                 "--duration", "2"]) == 0
    text = capsys.readouterr().out
    assert "vas.k" in text and "sol.k" in text and "energy per leg" in text


def test_cli_hop_energy_errors(capsys):
    assert main(["optimize", "hop-energy", "--duration", "-1"]) == 2
    assert "--duration: must be a positive number" in capsys.readouterr().err
    assert main(["optimize", "hop-energy", "--algorithm", "LN_BOBYQA", "--duration", "2"]) == 2
    assert "takes no nonlinear constraints" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["optimize", "hop-energy", "--experiment", "2"])


def test_multistart_in_parallel_equals_serial():
    """optimize_hop_energy(starts=, executor=): the local searches run in parallel give the
    serial answers exactly; the first search is the single run's, and all share its limits."""
    from concurrent.futures import ProcessPoolExecutor
    b = design.HOP_PROBLEMS[4]
    kw = dict(duration=2.0, maxeval=6, starts=3, seed=3)
    serial = design.optimize_hop_energy(4, list(b), b, **kw)
    with ProcessPoolExecutor(2) as pool:
        parallel = design.optimize_hop_energy(4, list(b), b, executor=pool, **kw)
    single = design.optimize_hop_energy(4, list(b), b, duration=2.0, maxeval=6)
    assert len(serial.starts) == len(parallel.starts) == 3
    for a, p in zip(serial.starts, parallel.starts):
        assert a.x == p.x and a.x0 == p.x0 and a.objective == p.objective
        assert a.evaluations == p.evaluations and a.limits == single.limits
    assert serial.starts[0].x == single.x and serial.starts[0].objective == single.objective
    assert len({tuple(s.x0.values()) for s in serial.starts}) == 3      # distinct starts
    feasible = [s.objective for s in serial.starts if s.constraints_satisfied]
    assert serial.objective == (min(feasible) if feasible else serial.objective)
    assert parallel.x == serial.x and parallel.objective == serial.objective
    with pytest.raises(ValueError, match="starts"):
        design.optimize_hop_energy(4, list(b), b, duration=2.0, starts=0)
    with pytest.raises(ValueError, match="progress"):
        design.optimize_hop_energy(4, list(b), b, duration=2.0, starts=2,
                                   progress=lambda p: False)
