"""Locomotion in the plane (issue 22): the controllers of biobiped.control on the planar root,
each against its target or, where BioBiped1 cannot meet it, against what is measured
(docs/locomotion.md has the figures and the verdicts)."""
import re
import subprocess

import numpy as np
import pytest

import biobiped
from biobiped.control import (BalanceController, as_model, balance_model, push_state,
                              total_mass)


def _stand(impulse, duration=10.0, rate=100):
    cfg = balance_model(3)
    c = BalanceController(cfg)
    res = biobiped.simulate(cfg, duration, controller=c, x0=push_state(cfg, impulse), rate=rate)
    return res, np.degrees(np.abs(res.pitch))


@pytest.fixture(scope="module")
def pushed():
    """The 2 N s forward push, sampled every control period (as the C example reads it)."""
    return _stand(2.0, rate=1000)


def test_as_model_and_push_state():
    cfg = as_model(3)
    assert cfg.experiment == 3 and as_model(cfg) is not cfg
    with pytest.raises(TypeError, match="model"):
        as_model("3")
    assert abs(total_mass(cfg) - 10.0) < 1e-9
    cfg = balance_model(3)
    x0, names = biobiped.sim.initial_state(cfg)
    x = push_state(cfg, 2.0)
    i = names.index("xdot (hip forward speed)")
    assert x[i] == pytest.approx(0.2) and np.array_equal(np.delete(x, i), np.delete(x0, i))
    with pytest.raises(ValueError, match="free trunk"):
        push_state(biobiped.experiment(3), 2.0)
    with pytest.raises(ValueError, match="impulse"):
        push_state(cfg, float("nan"))


def test_balance_stands_10_s():
    res, pitch = _stand(0.0)
    assert pitch.max() < 2.0          # measured 0.005 deg
    assert abs(res.x[-1]) < 0.01      # measured 4.5 mm
    assert abs(res.grf[-1] / (total_mass(res.config) * 9.81) - 1) < 0.01


def test_balance_recovers_from_a_2_Ns_forward_push(pushed):
    res, pitch = pushed
    assert pitch.max() < 2.0          # measured 0.081 deg
    assert res.x.max() < 0.05         # the hip goes 2.8 cm forward and comes back
    assert abs(res.x[-1]) < 0.01


def test_balance_backward_push_limit():
    """SOL is the only active ankle structure and only pulls (a u-SEA): the ankle cannot push
    the body forward beyond TA's passive pull and the weight's moment, so a backward push is
    recovered only when small. Measured: 0.5 N s recovered, 1 N s falls after 1.8 s."""
    res, pitch = _stand(-0.5, 5.0)
    assert pitch.max() < 2.0
    res, pitch = _stand(-1.0, 4.0)
    assert pitch.max() > 10.0


def test_c_balance_equals_python(examples, pushed):
    """examples/balance.c (examples/balance_control.h, through the control callback) gives
    the Python controller's run to the printed digits."""
    out = subprocess.run([examples / "balance", "2", "10"], check=True, capture_output=True,
                         text=True).stdout
    res, pitch = pushed
    m = re.search(r"largest \|pitch\| ([\d.]+) deg, within 2 deg throughout, hip x from "
                  r"(-?[\d.]+) to (-?[\d.]+) m, at the end (-?[\d.]+) m", out)
    assert m, out
    assert m.group(1) == f"{pitch[1:].max():.4f}"
    assert [float(g) for g in m.groups()[1:]] == pytest.approx(
        [res.x.min(), res.x.max(), res.x[-1]], abs=1.5e-4)


def _seconds_within(res, degrees):
    p = np.degrees(np.abs(res.pitch))
    return res.t[np.argmax(p > degrees)] if (p > degrees).any() else res.t[-1]


def test_hopping_on_the_planar_root_is_not_reached():
    """No hopping controller holds the pitch on the planar root yet (docs/locomotion.md,
    "Hopping"): what is measured, so that a controller that does better shows here. The
    built-in motion, synchronous and alternate (phase (0, 0.5)), and the guide-tuned
    apex-height controller lose 10 deg of pitch within 0.6 s (measured 0.52, 0.38, 0.59 s)."""
    from biobiped.control import ApexHeightController, controller_model
    for phase, measured in (((0.0, 0.0), 0.52), ((0.0, 0.5), 0.381)):
        cfg = biobiped.experiment(3)
        cfg.trunk_mode, cfg.phase = "planar", phase
        res = biobiped.simulate(cfg, 1.5, rate=1000)
        assert _seconds_within(res, 10.0) == pytest.approx(measured, abs=0.05)
    cfg = controller_model(3)
    cfg.trunk_mode = "planar"
    res = biobiped.simulate(cfg, 1.5, controller=ApexHeightController([(0.0, 0.10)]), rate=1000)
    assert _seconds_within(res, 10.0) == pytest.approx(0.587, abs=0.05)
