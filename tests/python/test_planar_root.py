"""The planar and boom trunk roots from Python (issue 20, part 4): the option names, the state
and the channels x, xdot, pitch, pitchdot, and the physics they carry (tests/c/sim/
test_sim_planar.c has the identities in full)."""
import numpy as np
import pytest

import biobiped
from biobiped import sim


def test_options_and_states():
    assert sim.OPTIONS["trunk_mode"] == {"fixed": 0, "guide": 1, "planar": 2, "boom": 3}
    for mode, names in (("planar", ["z", "x", "pitch"]), ("boom", ["z", "x"])):
        cfg = biobiped.experiment(3)
        cfg.trunk_mode = mode
        assert cfg.option("trunk_mode") == mode and mode in repr(cfg).replace("on a ", "")
        s = biobiped.Simulator(cfg)
        n = len(names)
        assert [k.split()[0] for k in s.state_names[:n]] == names
        assert s.state_names[n].startswith("q[0][0]")
        assert len(s.state) == 2 * (6 + n) + 16
        obs = s.observe()
        assert obs["x"] == 0.0 and obs["pitch"] == 0.0 and obs["xdot"] == 0.0
    with pytest.raises(ValueError, match="trunk_mode"):
        biobiped.experiment(3).trunk_mode = "floating"


def test_new_channels_are_zero_on_the_guide():
    res = biobiped.simulate(biobiped.experiment(3), 0.5, rate=500, progress=False)
    for name in ("x", "xdot", "pitch", "pitchdot"):
        assert sim.CHANNEL_GROUPS[name][3] == ()
        assert np.all(getattr(res, name) == 0.0)


def test_boom_pitch_is_exactly_zero_and_x_moves():
    cfg = biobiped.experiment(3)
    cfg.trunk_mode = "boom"
    cfg.phase = [0.0, 0.5]   # the alternate gait pushes the hip forward and back
    res = biobiped.simulate(cfg, 2.0, rate=1000, progress=False)
    assert np.all(res.pitch == 0.0) and np.all(res.pitchdot == 0.0)
    assert np.ptp(res.x) > 0.01
    # xdot is the derivative of x (central differences of the 1 kHz samples)
    dx = np.gradient(res.x, res.t)
    assert np.abs(dx - res.xdot)[5:-5].max() < 0.05 * np.abs(res.xdot).max()
    assert np.isfinite(res.hop_height) and 0.0 < res.duty_factor < 1.0
    # Hopping synchronously on the boom, the metrics read as on the guide: it hops.
    cfg.phase = [0.0, 0.0]
    res = biobiped.simulate(cfg, 3.0, progress=False)
    assert res.hop_height > 0.0 and res.metrics["nflights"] > 0 and res.ground_clearance > 0.0


def test_planar_mirrored_equals_full():
    out = []
    for mirror in (1, 0):
        cfg = biobiped.experiment(3)
        cfg.trunk_mode = "planar"
        cfg.mirror_legs = mirror
        out.append(biobiped.simulate(cfg, 1.0, rate=500, progress=False))
    a, b = out
    assert np.abs(a.pitch).max() > 0.01   # the trunk pitched: the chain's mirrored solve ran
    for name in ("z", "x", "pitch", "q", "u", "grf_x"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(a.x_end, b.x_end)


def test_planar_standing_tips_forward():
    """BioBiped1 standing on a planar root with the stretched set-points held tips over its
    toes (docs/simulator.md, "The trunk"): past 1 degree within 0.1 s, forward (pitch < 0)."""
    cfg = biobiped.experiment(3)
    cfg.trunk_mode = "planar"
    s = biobiped.Simulator(cfg, rate=1000)
    th = s.result().setpoints["theta_stretched"]
    s.set_control(theta_desired=th, thetadot_desired=np.zeros((2, 3)), interpolate=False)
    s.advance_to(1.5)
    r = s.result()
    p = np.degrees(r.pitch)
    t1 = r.t[np.argmax(np.abs(p) > 1.0)]
    assert 0.0 < t1 < 0.1
    assert p.min() < -45.0          # forward: the trunk's top towards +x
    assert r.x[np.argmax(np.abs(p) > 45)] > 0.0


def test_energy_includes_trunk_x_and_pitch():
    """The mechanical energy counts the trunk's forward speed and pitch rate: on the planar
    root a state moving along x alone has the kinetic energy M xdot^2 / 2 (M the whole mass);
    one turning alone, more than the trunk's own rotation about the hip axis would have."""
    cfg = biobiped.experiment(3)
    cfg.trunk_mode = "planar"
    x0 = biobiped.Simulator(cfg).state
    nq = 9
    e0 = sim.mechanical_energy(cfg, x0)
    mass = cfg.trunk_mass + cfg.seg_mass.sum()
    x1 = x0.copy()
    x1[nq + 1] = 0.3                           # xdot
    assert sim.mechanical_energy(cfg, x1) - e0 == pytest.approx(0.5 * mass * 0.09, rel=1e-12)
    x2 = x0.copy()
    x2[nq + 2] = 0.5                           # pitchdot
    own = cfg.trunk_inertia + cfg.trunk_mass * float(np.sum(cfg.trunk_com ** 2))
    assert sim.mechanical_energy(cfg, x2) - e0 > 0.5 * own * 0.25
