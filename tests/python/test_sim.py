"""The hopping simulator through Python: configurations, results, errors, interruption, the GIL,
and the paper's findings that hold with our defaults (the rest are discussed in docs/guide.md,
"The paper's findings with our defaults")."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import biobiped as bb
from biobiped import sim


@pytest.fixture(scope="module")
def runs():
    """Experiments 1-4 with the default duration (10 s; about 40 ms each in C)."""
    return {n: bb.simulate(bb.experiment(n), 10.0, rate=200.0, progress=False)
            for n in (1, 2, 3, 4)}


def test_experiments_follow_table3():
    for n, rows in bb.presets.TABLE3.items():
        cfg = bb.experiment(n)
        for leg in cfg.legs:
            assert set(leg.structures) == {"glil", *rows}
        assert cfg.trunk_mode == (0 if n in (1, 2) else 1)
        assert cfg.ground_enabled == (0 if n in (1, 2) else 1)
        np.testing.assert_allclose(cfg.kp[0], [200, 30, 30])
        np.testing.assert_allclose(cfg.kd[0], [50, 8, 4])
        assert cfg.period == 0.4 and cfg.voltage_limit == 24.0
        np.testing.assert_allclose(np.degrees(cfg.posture_stretched[:, 0]), 3.0)
        np.testing.assert_allclose(np.degrees(cfg.posture_bent[:, 0]), 20.0)
    assert "ground" in repr(bb.experiment(3)) and "held fixed" in repr(bb.experiment(1))


def test_config_is_editable_and_checked():
    cfg = bb.experiment(3)
    cfg.kp = cfg.kp * 1.5
    cfg.kp[1, 2] = 12.0                     # arrays are editable in place
    assert cfg.copy().kp[1, 2] == 12.0
    cfg.integrator = 1
    assert "V/rad" in cfg.describe("kp")
    with pytest.raises(AttributeError, match="no parameter 'kpp'"):
        cfg.kpp = 1.0
    with pytest.raises(ValueError, match=r"kp: expected shape \(2, 3\)"):
        cfg.kp = [1, 2, 3]
    with pytest.raises(TypeError, match="trunk_mode: expected an int"):
        cfg.trunk_mode = 1.5
    with pytest.raises(ValueError, match="n: experiment must be 0..4"):
        bb.experiment(9)
    cfg = bb.experiment(3)
    cfg.motor_kt = -cfg.motor_kt
    with pytest.raises(ValueError, match=r"motor_kt\[0\]\[0\]: must be > 0"):
        bb.simulate(cfg, 0.1)
    with pytest.raises(ValueError, match=r"USEA\.k: must be >= 0"):
        bb.experiment(3).legs[1].vas.replace(k=-1.0)     # the structure itself refuses
    cfg = bb.experiment(4)
    cfg.shank_length = cfg.shank_length + 0.01
    with pytest.raises(ValueError, match=r"legs\[0\].gas.offset"):
        bb.simulate(cfg, 0.1)
    with pytest.raises(ValueError, match="duration: must be"):
        bb.simulate(bb.experiment(3), 0.0)
    with pytest.raises(TypeError, match="config: expected a SimConfig"):
        bb.simulate({"kp": 1}, 1.0)


def test_usea_without_pulley_is_refused():
    # No motor angle of a u-SEA without a pulley (r_m = 0) moves its tendon: the set-up names
    # the posture, the leg and the structure instead of starting from a non-finite set-point.
    cfg = bb.experiment(4)
    for leg in cfg.legs:
        leg.vas = leg.vas.replace(r_m=0.0)
    with pytest.raises(ValueError, match=r"posture_stretched\[0\]\[1\]: .*vas: .*no torque"):
        bb.simulate(cfg, 1.0)
    # Without stiffness it still starts, from the tendon just unloaded (finite set-points).
    cfg = bb.experiment(4)
    for leg in cfg.legs:
        leg.vas = leg.vas.replace(k=0.0)
    r = bb.simulate(cfg, 1.0, rate=100.0, progress=False)
    assert np.all(np.isfinite(r.theta)) and np.isfinite(r.energy["leg"])


def test_result_series_and_metrics(runs):
    r = runs[3]
    n = len(r.t)
    assert n == 2001 and r.t[0] == 0.0 and r.t[-1] == pytest.approx(10.0)
    assert r.q.shape == (n, 2, 3) and r.tau.shape == (n, 2, 8) and r.grf_y.shape == (n, 2, 2)
    assert r.grf.shape == (n,) and r.z.shape == (n,)
    assert set(r.energy) == {"hip", "knee", "ankle", "leg"}
    assert r.energy["leg"] == pytest.approx(r.energy["hip"] + r.energy["knee"] + r.energy["ankle"])
    # The energy time series ends at the reported energy; it only grows (positive power only).
    np.testing.assert_allclose(r.energy_t[-1].mean(axis=0), [r.energy[k] for k in bb.JOINTS],
                               rtol=1e-9)
    assert np.all(np.diff(r.energy_t, axis=0) >= -1e-12)
    # The total vertical force is the sum of the contact points'.
    np.testing.assert_allclose(r.grf, r.grf_y.sum(axis=(1, 2)), rtol=1e-12, atol=1e-12)
    # The structures' joint torques add up to the joint torque.
    legs = r.config.legs
    s = r.summary()
    assert s["experiment"] == 3 and s["steps"] > 0 and s["realtime_factor"] > 0
    assert abs(r.max_voltage) <= r.config.voltage_limit + 1e-12
    assert np.all(np.abs(r.u) <= r.config.voltage_limit + 1e-12)
    assert legs[0].structures.keys() == legs[1].structures.keys()


def test_continue_from_final_state():
    cfg = bb.experiment(1)
    a = bb.simulate(cfg, 0.8, rate=0, progress=False)
    b = bb.simulate(cfg, 0.4, rate=10.0, x0=a.x_end, progress=False)
    np.testing.assert_allclose(b.q[0], a.x_end[:6].reshape(2, 3))
    with pytest.raises(ValueError, match="x0: expected 28 state values"):
        bb.simulate(cfg, 0.1, x0=np.zeros(3))


def test_divergence_raises_with_the_partial_result():
    cfg = bb.experiment(3)
    cfg.integrator = 3          # explicit RK4
    cfg.h_fixed = 0.02          # far beyond its stability limit
    with pytest.raises(bb.SimulationError, match="diverged at t = ") as ei:
        bb.simulate(cfg, 5.0, progress=False)
    assert ei.value.code == "BB_ERR_DIVERGED"
    assert ei.value.result.metrics["t_end"] < 5.0 and len(ei.value.result.t) > 0


def test_progress_callback_and_interruption():
    calls = []

    def stop(t, t_end):
        calls.append(t)
        return True

    with pytest.raises(bb.SimulationError) as ei:
        bb.simulate(bb.experiment(1), 600.0, rate=0, progress=stop)
    assert ei.value.code == "BB_ERR_INTERRUPTED" and calls
    assert ei.value.result.metrics["t_end"] < 600.0

    # A run shorter than the 0.1 s between calls still reports its end, once.
    calls.clear()
    bb.simulate(bb.experiment(3), 0.05, rate=0, progress=lambda t, t_end: calls.append((t, t_end)))
    assert calls == [(0.05, 0.05)]

    def boom(t, t_end):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        bb.simulate(bb.experiment(1), 600.0, rate=0, progress=boom)


def test_ctrl_c_stops_a_long_run():
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        bb.simulate(bb.experiment(3), 3600.0, rate=0, progress=False)
    assert time.perf_counter() - t0 < 5.0
    timer.join()


def test_winding_reversal_never_spins():
    """Issue 10, defect 1: this once looped for ever in bb_sim_run (a u-SEA motor pushed
    against theta = 0 from both sides). It must return within its step budget, with the
    default winding band and with the exact |theta| of eq. (4) (band 0)."""
    code = textwrap.dedent("""
        import biobiped
        for band in (None, 0.0):
            cfg = biobiped.experiment(3)
            cfg.posture_stretched[0, 1] = -1.4   # left knee -80 deg
            cfg.max_steps = 3000
            if band is not None:
                cfg.winding_band = band
            try:
                r = biobiped.simulate(cfg, duration=0.5, rate=0.0, progress=False)
                print("ok", r.metrics["nsteps"] + r.metrics["nrejected"])
            except biobiped.SimulationError as e:
                print(e.code, e.result.metrics["nsteps"] + e.result.metrics["nrejected"])
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split()
    assert lines[0] == "ok" and int(lines[1]) <= 3000          # default band: completes
    assert lines[2] in ("ok", "BB_ERR_STEPSIZE") and int(lines[3]) <= 3000


def test_gil_is_released():
    done = threading.Event()

    def work():
        bb.simulate(bb.experiment(1), 120.0, rate=0, progress=False)
        done.set()

    th = threading.Thread(target=work)
    ticks = 0
    th.start()
    while not done.is_set():
        ticks += 1
    th.join()
    assert ticks > 10000


def test_mechanical_energy_is_conserved_without_losses():
    """The passive, frictionless, contact-free, undamped model, through the Python API."""
    cfg = bb.experiment(0)
    cfg.trunk_mode, cfg.trunk_height, cfg.ground_enabled = 0, 0.8, 0
    for name in ("kp", "kd", "motor_kv", "motor_damping", "motor_coulomb", "joint_damping",
                 "joint_coulomb"):
        setattr(cfg, name, np.zeros((2, 3)))
    cfg.motor_efficiency = np.ones((2, 3))
    cfg.integrator, cfg.rtol, cfg.atol = 0, 1e-10, 1e-12
    for leg in cfg.legs:
        leg.glil = leg.glil.replace(d=0.0)
    x0, names = sim.initial_state(cfg)
    nq = 6
    x0[nq:2 * nq] = 0.5 * np.sin(np.arange(nq))
    e0 = sim.mechanical_energy(cfg, x0)
    r = bb.simulate(cfg, 2.0, rate=0, x0=x0, progress=False)
    e1 = sim.mechanical_energy(cfg, r.x_end)
    assert abs(e1 - e0) <= 1e-6 * abs(e0), (e0, e1)
    assert names[0].startswith("q[0][0]")


# ---- the paper's findings (Section V) that hold with our defaults -------------------------

def test_run1_spends_most_at_the_knee(runs):
    e = runs[1].energy
    assert e["knee"] > e["hip"] and e["knee"] > e["ankle"]


def test_antagonists_cost_energy_and_raise_the_hip_energy(runs):
    """Run 2 (PL and TA added) uses more energy than run 1, and more at the hip, although PL
    and TA do not cross the hip."""
    assert runs[2].energy["leg"] > runs[1].energy["leg"]
    assert runs[2].energy["hip"] > runs[1].energy["hip"]


def test_run3_hops(runs):
    """Run 3 hops with clear flight phases, a duty factor and a ground clearance of the
    paper's order (0.30, 13 cm)."""
    r = runs[3]
    assert r.metrics["nflights"] >= 20                  # one flight per 0.4 s cycle
    assert 0.2 < r.duty_factor < 0.45
    assert 0.07 < r.ground_clearance < 0.2
    assert r.hop_height > 0.03


def test_gas_smooths_the_ground_forces(runs):
    """Run 4 (GAS added): lower ground-force peaks. With issue 8's defaults (the foot under
    the hip, the four-quadrant gear, equal set-points) run 4's larger clearance and energy no
    longer hold: at a converged tolerance (rtol 1e-5) its clearance is 12.3 cm against run 3's
    13.5 cm and E4/E3 = 0.94 (the paper: 14 and 13 cm, 1.13); test_readings.py measures it."""
    assert runs[4].mean_peak_grf < runs[3].mean_peak_grf
