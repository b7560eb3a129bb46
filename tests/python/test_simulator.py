"""The step-by-step simulator (biobiped.Simulator, simulate(controller=, trajectory=)):
stepping equals one call, the control modes reproduce the built-in control, constant
set-points stand, inputs and errors are checked and named, and a duration that cannot finish
is refused at once (issue 10, defect 6)."""
import math
import time

import numpy as np
import pytest

import biobiped as bb
from biobiped import sim


def rel(a, b):
    return abs(a - b) / abs(b)


def energies(res):
    e = res.energy
    return np.array([e["hip"], e["knee"], e["ankle"], e["leg"]])


@pytest.fixture(scope="module")
def run3():
    return bb.simulate(bb.experiment(3), 4.0, rate=200.0, progress=False)


def test_stepping_equals_simulate_bit_for_bit(run3):
    """Toward a known end, 1 ms steps take exactly the one-call run's integrator steps."""
    s = bb.Simulator(bb.experiment(3), rate=200.0, stop=4.0)
    while s.time < 4.0 - 1e-12:
        s.step()
    r = s.result()
    assert s.time == 4.0 and len(r.t) == len(run3.t)
    np.testing.assert_array_equal(r.x_end, run3.x_end)
    assert set(r.series) == set(run3.series)   # every channel (the budget's: with budget=True)
    for name in run3.series:
        np.testing.assert_array_equal(getattr(r, name), getattr(run3, name), err_msg=name)
    np.testing.assert_array_equal(energies(r), energies(run3))
    assert r.metrics["nsteps"] == run3.metrics["nsteps"]
    assert r.duty_factor == run3.duty_factor and r.hop_height == run3.hop_height


def test_stepping_without_a_known_end(run3):
    """Without it, only the last integrator step differs (interpolated to the end instead of
    cut there): the results agree within the integrator's tolerance."""
    s = bb.Simulator(bb.experiment(3), rate=200.0)
    s.step(4000)
    r = s.result()
    assert np.max(np.abs(energies(r) / energies(run3) - 1)) < 1e-3
    assert abs(r.duty_factor - run3.duty_factor) < 1e-3


def test_observe_is_the_current_row(run3):
    s = bb.Simulator(bb.experiment(3), rate=200.0, stop=4.0)
    s.step(2345)
    obs = s.observe()
    assert set(obs) == {k for k in sim.CHANNEL_GROUPS if not k.startswith("budget_")}
    with_budget = bb.Simulator(bb.experiment(3), rate=0, budget=True).observe()
    assert set(with_budget) == set(sim.CHANNEL_GROUPS)
    assert np.isfinite(with_budget["budget_elastic"]).all()
    assert obs["t"] == s.time == pytest.approx(2.345)
    assert obs["q"].shape == (2, 3) and obs["force"].shape == (2, len(bb.STRUCTURES))
    assert obs["grf_y"].shape == (2, 2) and isinstance(obs["grf"], float)
    np.testing.assert_array_equal(obs["q"].ravel(), s.state[1:7])
    assert obs["grf"] == pytest.approx(obs["grf_y"].sum(), rel=1e-12)
    # A state is a copy.
    x = s.state
    x[:] = 0.0
    assert s.state[0] > 0.5
    assert len(s.state_names) == len(x) and s.state_names[0].startswith("z")


def test_builtin_reference_fed_back_each_step():
    """Issue 11: the built-in trajectory fed back through set_control(theta_desired=...)
    each step gives the built-in run's energies within 0.5 % (interpolated points, written
    for the end of the step); held set-points pay for their jumps at the stiff hip. With
    eq. (2)'s gear: the default four-quadrant gear makes the hop sensitive to any change of
    the steps by 2-3 % (docs/simulator.md, "Numerics"; the C twin in test_sim_control.c)."""
    cfg = bb.experiment(3, gear_model="paper")
    base = bb.simulate(cfg, 5.0, rate=0, progress=False)
    out = {}
    for interpolate in (True, False):
        s = bb.Simulator(cfg, rate=0, stop=5.0)
        for k in range(5000):
            th, thd = s.builtin_reference(s.time + (s.period if interpolate else 0.0))
            s.set_control(theta_desired=th, thetadot_desired=thd, interpolate=interpolate)
            s.step()
        out[interpolate] = np.max(np.abs(energies(s.result()) / energies(base) - 1))
    assert out[True] < 0.005
    assert out[False] > out[True] and out[False] > 0.005


def test_constant_setpoints_stand_still():
    """Constant set-points (the stretched posture's): the robot stands; the total vertical
    ground force equals m g within 0.5 % after settling."""
    cfg = bb.experiment(3)
    s = bb.Simulator(cfg, rate=0)
    th0, _ = s.builtin_reference(0.0)
    s.set_control(theta_desired=th0, interpolate=False)
    s.step(4000)
    obs = s.observe()
    weight = cfg.gravity * (cfg.trunk_mass + cfg.seg_mass.sum())
    assert rel(obs["grf"], weight) < 0.005 and abs(obs["zdot"]) < 1e-3


def test_voltage_and_modes_per_motor():
    cfg = bb.experiment(1)
    s = bb.Simulator(cfg, rate=1000.0)
    v = np.full((2, 3), np.nan)
    v[0, 1] = 30.0                           # beyond the 24 V supply: saturated, recorded
    s.set_control(voltage=v)
    s.step(300)
    obs = s.observe()
    assert obs["u"][0, 1] == 24.0 and obs["u_command"][0, 1] == 30.0
    assert np.isnan(obs["theta_des"][0, 1]) and np.isfinite(obs["theta_des"][1, 1])
    r = s.result()
    assert r.metrics["max_command_voltage"] == 30.0 and r.max_abs_voltage == 24.0
    assert r.max_voltage == r.max_abs_voltage
    # Back to the built-in control everywhere.
    s.set_control()
    s.step(10)
    assert np.isfinite(s.observe()["theta_des"]).all()


def test_set_control_names_the_argument():
    s = bb.Simulator(bb.experiment(1), rate=0)
    with pytest.raises(ValueError, match=r"voltage: expected an array of shape \(2, 3\)"):
        s.set_control(voltage=[1.0, 2.0, 3.0])
    both = np.zeros((2, 3))
    with pytest.raises(ValueError, match=r"voltage\[0\]\[0\], theta_desired\[0\]\[0\]"):
        s.set_control(voltage=both, theta_desired=both)
    with pytest.raises(ValueError, match=r"thetadot_desired\[0\]\[0\]: given for a motor "
                                         r"without theta_desired"):
        s.set_control(thetadot_desired=both)
    with pytest.raises(ValueError, match=r"theta_desired\[1\]\[2\]: must be finite or NaN"):
        t = np.zeros((2, 3))
        t[1, 2] = np.inf
        s.set_control(theta_desired=t)
    with pytest.raises(TypeError, match="theta_desired"):
        s.set_control(theta_desired="abc")
    with pytest.raises(ValueError, match="n: must be >= 1"):
        s.step(0)
    with pytest.raises(TypeError, match="n: expected an int"):
        s.step(1.5)
    with pytest.raises(TypeError, match="config: expected a SimConfig"):
        bb.Simulator({"kp": 1})
    with pytest.raises(ValueError, match="x0: expected 28 state values"):
        s.reset(np.zeros(3))


def test_controller_exception_keeps_the_partial_result():
    def boom(t, obs):
        if t >= 0.25:
            raise KeyError("from the controller")

    with pytest.raises(bb.SimulationError, match="controller raised KeyError at t = 0.25") as ei:
        bb.simulate(bb.experiment(1), 2.0, controller=boom, progress=False)
    assert ei.value.code == "BB_ERR_INTERRUPTED"
    assert isinstance(ei.value.__cause__, KeyError)
    r = ei.value.result
    assert r.duration == pytest.approx(0.25) and r.t[-1] == pytest.approx(0.25)

    with pytest.raises(bb.SimulationError, match="controller: must return a dict"):
        bb.simulate(bb.experiment(1), 0.1, controller=lambda t, obs: 3.0, progress=False)
    with pytest.raises(bb.SimulationError, match=r"controller: unknown keys \['volts'\]"):
        bb.simulate(bb.experiment(1), 0.1, controller=lambda t, obs: {"volts": 1},
                    progress=False)
    with pytest.raises(TypeError, match="controller: expected a callable"):
        bb.simulate(bb.experiment(1), 0.1, controller=3)


def test_controller_returning_none_keeps_the_builtin(run3):
    calls = []

    def watch(t, obs):
        calls.append(t)

    r = bb.simulate(bb.experiment(3), 4.0, rate=200.0, controller=watch, progress=False)
    assert len(calls) == 4000 and calls[1] == pytest.approx(1e-3)
    np.testing.assert_array_equal(energies(r), energies(run3))


def test_trajectory_table_reproduces_the_builtin():
    # Run 3: run 4's hop on the four-quadrant gear keeps about 1 % of step sensitivity at the
    # default rtol (docs/simulator.md, "Numerics"), more than the spline's own 0.5 % here.
    cfg = bb.experiment(3)
    base = bb.simulate(cfg, 5.0, rate=0, progress=False)
    s = bb.Simulator(cfg)
    t = np.linspace(0.0, cfg.period, 100, endpoint=False)
    theta = np.array([s.builtin_reference(ti)[0] for ti in t])
    r = bb.simulate(cfg, 5.0, rate=0, trajectory=(t, theta, cfg.period), progress=False)
    assert np.max(np.abs(energies(r) / energies(base) - 1)) < 0.005
    # NaN columns leave those motors on the built-in control: the hips here.
    theta[:, :, 0] = np.nan
    r = bb.simulate(cfg, 1.0, rate=100, trajectory=(t, theta, cfg.period), progress=False)
    assert np.isfinite(r.theta_des).all()
    with pytest.raises(ValueError, match=r"trajectory: period: must be > t\[n-1\] - t\[0\]"):
        bb.simulate(cfg, 1.0, trajectory=(t, np.nan_to_num(theta), 0.2))
    with pytest.raises(ValueError, match=r"trajectory theta_desired: expected shape \(100, 2, 3\)"):
        bb.simulate(cfg, 1.0, trajectory=(t, theta[:, 0]))
    with pytest.raises(ValueError, match=r"trajectory: t\[1\]: must be > t\[0\]"):
        bb.simulate(cfg, 1.0, trajectory=(t[::-1], theta))
    with pytest.raises(TypeError, match="trajectory: expected"):
        bb.simulate(cfg, 1.0, trajectory=t)


def test_duration_without_a_limit_is_refused():
    """Issue 10, defect 6: simulate(experiment(3), duration=1e9, rate=0) ran for ever."""
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"duration: 1e\+09 s cannot finish within max_steps = "
                                         r"20000000 steps of at most h_max = 0.005 s \(at most "
                                         r"100000 s"):
        bb.simulate(bb.experiment(3), duration=1e9, rate=0)
    with pytest.raises(ValueError, match=r"duration: 1e\+09 s cannot finish"):
        bb.simulate(bb.experiment(3), duration=1e9, rate=0, controller=lambda t, o: None)
    with pytest.raises(ValueError, match=r"duration: 1e\+06 s at rate = 500 Hz gives 5e\+08 rows"):
        bb.simulate(bb.experiment(3), duration=1e6)
    cfg = bb.experiment(3)
    cfg.integrator, cfg.max_steps = 1, 1000
    with pytest.raises(ValueError, match=r"at most h_fixed = 0.001 s \(at most 1 s"):
        bb.simulate(cfg, duration=1.5, rate=0)
    assert time.perf_counter() - t0 < 5.0


def test_a_long_step_is_interruptible():
    s = bb.Simulator(bb.experiment(3), rate=0)
    calls = []

    def stop(t, t_end):
        calls.append(t)
        return t > 0.5

    with pytest.raises(bb.SimulationError, match="interrupted at t = ") as ei:
        s.advance_to(1000.0, stop)
    # The callback runs about every 0.1 s of wall time; the step stops at its first True.
    assert calls[-1] > 0.5 and abs(s.time - calls[-1]) < 0.05 and s.time < 1000.0
    assert ei.value.result.duration == s.time


def test_renamed_channels_keep_their_old_names(run3):
    r = run3
    for old, new in sim.CHANNEL_ALIASES.items():
        np.testing.assert_array_equal(getattr(r, old), getattr(r, new))
    assert set(sim.CHANNEL_ALIASES) == {"tau_m", "tau", "tau2", "taum"}
    assert r.tau_proximal.shape[-1] == len(bb.STRUCTURES)
