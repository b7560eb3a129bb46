"""The energy budget (issue 24; docs/energy.md) and the metrics' independence of the output rate
(issue 19, point 3): SimResult.energy_budget, the budget_* series, the first law at every
sample, a failed run's budget, the CLI, the figure and the design study's metrics; the switch
(energy_budget, off by default: the budget is absent and says how to turn it on, and every other
metric and channel is the same bit for bit)."""
import json

import numpy as np
import pytest

import biobiped as bb
from biobiped import plot_hop
from biobiped.batch import SWEEP_METRICS
from biobiped.cli import main
from biobiped.sim import BUDGET


def test_metrics_do_not_depend_on_the_output_rate():
    # Issue 19: run 4 gave 342.9176460 J at rate=500 and 342.9176651 J at rate=0.
    runs = [bb.simulate(bb.experiment(4), duration=2.0, rate=rate, budget=True)
            for rate in (0, 500, 1234)]
    ref = runs[0]
    for r in runs[1:]:
        assert r.energy == ref.energy                                    # bit for bit
        assert np.array_equal(r.metrics["energy_motors"], ref.metrics["energy_motors"])
        assert np.array_equal(r.metrics["energy_steady"], ref.metrics["energy_steady"])
        assert np.array_equal(r.metrics["budget"], ref.metrics["budget"])
        assert np.array_equal(r.metrics["budget_start"], ref.metrics["budget_start"])
        assert r.metrics["nsteps"] == ref.metrics["nsteps"]
        # The time series still ends at the metric, and the consumed energy never decreases.
        assert np.array_equal(r.energy_t[-1], ref.metrics["energy_motors"])
        assert np.all(np.diff(r.energy_t, axis=0) >= 0.0)


def test_table_and_parts():
    assert list(BUDGET)[:4] == ["electrical", "electrical_positive", "electrical_negative", "copper"]
    r = bb.simulate(bb.experiment(3), duration=2.0, rate=0, budget=True)
    b = r.energy_budget
    assert set(b.names()) == set(BUDGET)
    assert b.roles["copper"] == "loss" and b.roles["elastic"] == "store"
    assert b.roles["electrical"] == "input" and b.roles["structure_work"] == "part"
    # The positive part is the consumed energy, the net is positive + negative.
    assert b.leg("electrical_positive") == pytest.approx(r.energy["leg"], rel=1e-14)
    assert b.total("electrical") == pytest.approx(
        b.total("electrical_positive") + b.total("electrical_negative"), rel=1e-12)
    assert b.total("electrical_negative") < -5.0                # run 3 regenerates
    assert abs(b.residual) <= 3 * r.config.rtol * (b.losses + abs(b.stored))
    assert b.joint("copper")["knee"] > 0 and b.values["elastic"].shape == (2, 8)
    text = str(b)
    assert "copper" in text and "residual (first law)" in text
    json.dumps(b.to_dict())


@pytest.mark.parametrize("n, gear, trunk", [(1, "physical", None), (3, "physical", None),
                                            (4, "paper", None), (3, "physical", "boom"),
                                            (3, "physical", "planar")])
def test_first_law_at_every_sample(n, gear, trunk):
    # the free roots too: the budget's kinetic and potential stores include the trunk's x and
    # pitch, and its contact flows the feet's points on a moving, turning trunk
    if True:
        cfg = bb.experiment(n)
        cfg.gear_model = gear
        if trunk is not None:
            cfg.trunk_mode = trunk
        cfg.energy_budget = 1                  # the field, as simulate(budget=True) sets it
        r = bb.simulate(cfg, duration=1.5 if trunk is None else 0.6, rate=200)
        b = r.energy_budget
        inp = loss = stored = scale = 0.0
        for k, role in b.roles.items():
            series = getattr(r, "budget_" + k).reshape(len(r.t), -1).sum(axis=1)
            if role == "input":
                inp = inp + series
            elif role == "loss":
                loss = loss + series
                scale = scale + np.abs(series)
            elif role == "store":
                change = series - np.sum(b.start[k])
                stored = stored + change
                scale = scale + np.abs(change)
        residual = inp - loss - stored
        assert np.all(np.abs(residual) <= 3 * cfg.rtol * np.maximum(scale + np.abs(inp), 1e-3)), n
        # The last sample is the metrics' budget.
        assert residual[-1] == pytest.approx(b.residual, abs=1e-9)


def test_failed_run_keeps_its_budget():
    cfg = bb.experiment(3)
    cfg.max_steps = 400
    with pytest.raises(bb.SimulationError) as info:
        bb.simulate(cfg, duration=2.0, rate=0, budget=True)
    b = info.value.result.energy_budget
    assert b.total("copper") > 0.0 and b.total("electrical_positive") > 0.0
    assert abs(b.residual) < 1e-2 * b.losses


def test_cli_budget(capsys):
    assert main(["hop", "--experiment", "1", "--duration", "0.5", "--budget"]) == 0
    out = capsys.readouterr().out
    assert "energy budget of experiment 1" in out and "copper" in out
    assert main(["hop", "--experiment", "1", "--duration", "0.5", "--budget", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    e = s["energy_budget"]
    assert e["entries"]["copper"]["role"] == "loss" and abs(e["residual_J"]) < 1e-2


def test_figure_and_sweep_metrics():
    runs = {n: bb.simulate(bb.experiment(n), duration=0.5, rate=0, budget=True) for n in (1, 3)}
    fig = plot_hop.energy_budget(runs)
    assert len(fig.axes) == 1
    assert "budget.copper" in SWEEP_METRICS and "budget.ground_damping" in SWEEP_METRICS
    unit, _, get = SWEEP_METRICS["budget.copper"]
    assert unit == "J" and get(runs[3].metrics) == pytest.approx(runs[3].energy_budget.leg("copper"))


def _same(a, b):
    """Every metric and series of a is b's, bit for bit (NaN where NaN)."""
    return (set(a.metrics) == set(b.metrics) and set(a.series) == set(b.series) and
            all(np.array_equal(np.asarray(a.metrics[k]), np.asarray(b.metrics[k]),
                               equal_nan=np.asarray(a.metrics[k]).dtype.kind == "f")
                for k in a.metrics) and
            all(np.array_equal(a.series[k], b.series[k], equal_nan=True) for k in a.series) and
            np.array_equal(a.t, b.t) and np.array_equal(a.x_end, b.x_end))


BUDGET_KEYS = {"budget", "budget_start", "budget_roles"}


def test_switch_off_by_default():
    cfg = bb.experiment(3)
    assert cfg.energy_budget == 0
    off = bb.simulate(cfg, duration=1.0, rate=200)
    on = bb.simulate(cfg, duration=1.0, rate=200, budget=True)
    assert cfg.energy_budget == 0 and on.config.energy_budget == 1   # the caller's config kept
    # Off: no budget metric, no budget channel, and a clear message instead of zeros.
    assert not BUDGET_KEYS & set(off.metrics)
    assert not any(k.startswith("budget_") for k in off.series)
    for get in (lambda: off.energy_budget, lambda: off.budget_copper,
                lambda: bb.sim.EnergyBudget.from_metrics(off.metrics)):
        with pytest.raises((AttributeError, ValueError), match="budget=True"):
            get()
    assert not hasattr(off, "energy_budget")
    with pytest.raises(AttributeError, match="budget=True"):
        plot_hop.energy_budget(off)
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        off.nonsense
    # The budget feeds nothing back: everything else is the same bit for bit.
    trimmed = bb.sim.SimResult(t=on.t, series={k: v for k, v in on.series.items()
                                               if not k.startswith("budget_")},
                               metrics={k: v for k, v in on.metrics.items()
                                        if k not in BUDGET_KEYS},
                               config=on.config, duration=on.duration, wall_time=0.0,
                               x_end=on.x_end)
    assert _same(off, trimmed)
    assert np.isfinite(on.budget_copper).all() and on.energy_budget.total("copper") > 0
    with pytest.raises(TypeError, match="budget"):
        bb.simulate(cfg, duration=0.1, budget="yes")


def test_switch_everywhere():
    cfg = bb.experiment(4)
    on = bb.simulate(cfg, duration=0.5, rate=100, budget=True)
    sim = bb.Simulator(cfg, rate=100, budget=True, stop=0.5)
    sim.advance_to(0.5)
    assert _same(sim.result(), on)
    assert not BUDGET_KEYS & set(bb.Simulator(cfg, rate=0).result().metrics)
    many = bb.simulate_many([cfg, cfg], duration=0.5, rate=100, budget=True, progress=False)
    assert all(_same(r, on) for r in many)
    plain = bb.simulate_many([cfg], duration=0.5, rate=0, progress=False)[0]
    assert not BUDGET_KEYS & set(plain.metrics)
    # A sweep turns the budget on for a budget metric only.
    s = bb.sweep_hop(cfg, {"gas.k": [cfg.legs[0].gas.k]}, metrics=("budget.copper", "energy.leg"),
                     duration=1.0, progress=False)
    ref = bb.simulate(cfg, duration=1.0, rate=0, budget=True)
    assert s["budget.copper"].values[0] == pytest.approx(ref.energy_budget.leg("copper"))
