"""The apex-height controller (biobiped.control) and its C twin (examples/hop_height.c,
examples/alternate.c through the control callback): each reaches its targets within 1 cm over
the last 5 hops, and the two implementations give the same hops."""
import re
import subprocess

import numpy as np
import pytest

import biobiped as bb
from biobiped.control import ApexHeightController, controller_model

HOP = re.compile(r"hop +(\d+) +t = +([\d.]+) s +(?:pushed by leg (\d) +)?apex +(-?[\d.]+) cm "
                 r"+target +([\d.]+) cm")


@pytest.fixture(scope="module")
def height():
    c = ApexHeightController([(0.0, 0.10), (8.0, 0.15)])
    res = bb.simulate(controller_model(), 16.0, controller=c, rate=0, progress=False)
    return c, res


@pytest.fixture(scope="module")
def alternate():
    c = ApexHeightController([(0.0, 0.07)], alternate=True, ankle_windup=0.5,
                             ankle_range=(0.1, 0.8))
    res = bb.simulate(controller_model(), 10.0, controller=c, rate=500.0, progress=False)
    return c, res


def c_hops(out):
    return [(float(t), float(a) / 100, float(h) / 100, int(leg) if leg else 0)
            for _, t, leg, a, h in HOP.findall(out)]


def test_python_controller_holds_10_then_15_cm(height):
    c, res = height
    low, high = c.apexes(0.0, 8.0), c.apexes(8.0)
    assert len(low) >= 10 and len(high) >= 10
    assert np.max(np.abs(low[-5:] - 0.10)) < 0.01
    assert np.max(np.abs(high[-5:] - 0.15)) < 0.01
    # The apex's reference is the hop_height metric's: the hip standing in the stretched
    # posture, where the run starts.
    x0, _ = bb.sim.initial_state(controller_model())
    assert res.metrics["standing_height"] == x0[0]
    assert abs(res.hop_height - np.mean(c.apexes(0.8))) < 0.01


def test_c_example_holds_10_then_15_cm_and_equals_python(examples, height):
    out = subprocess.run([examples / "hop_height"], check=True, capture_output=True,
                         text=True).stdout
    hops = c_hops(out)
    low = np.array([a for t, a, h, _ in hops if h == 0.10])
    high = np.array([a for t, a, h, _ in hops if h == 0.15])
    assert np.max(np.abs(low[-5:] - 0.10)) < 0.01
    assert np.max(np.abs(high[-5:] - 0.15)) < 0.01
    # The same controller in C and Python: the same flights (to the printed digits).
    c, _ = height
    assert len(hops) == len(c.hops)
    for (tc, ac, hc, _), (tp, ap, hp, *_rest) in zip(hops, c.hops):
        assert tc == pytest.approx(tp, abs=6e-4) and ac == pytest.approx(ap, abs=6e-5)
        assert hc == hp
    assert "largest error" in out


def test_python_alternate_hopping(alternate):
    c, res = alternate
    legs = [h[4] for h in c.hops]
    assert len(legs) >= 15 and all(a != b for a, b in zip(legs, legs[1:]))   # in turn
    assert np.max(np.abs(c.apexes()[-5:] - 0.07)) < 0.01
    contact = res.grf_y.sum(axis=2) > 1.0
    late = res.t > res.config.metrics_skip
    airborne = (~contact[late].any(axis=1)).mean()
    assert airborne > 0.5                    # in the air most of the time, as hopping is
    assert abs(res.duty_factor - 0.32) < 0.05


def test_c_alternate_equals_python(examples, alternate):
    out = subprocess.run([examples / "alternate"], check=True, capture_output=True,
                         text=True).stdout
    hops = c_hops(out)
    c, res = alternate
    assert len(hops) == len(c.hops)
    for (tc, ac, _, lc), (tp, ap, _, _, lp) in zip(hops, c.hops):
        assert lc == lp and ac == pytest.approx(ap, abs=6e-5)
    air = float(re.search(r"in the air (\d+) %", out).group(1)) / 100
    assert air > 0.5


def test_controller_arguments():
    with pytest.raises(ValueError, match="targets: expected"):
        ApexHeightController([(5.0, 0.1), (1.0, 0.2)])
    c = ApexHeightController([(0.0, 0.1), (2.0, 0.2)])
    assert c.target(1.0) == 0.1 and c.target(2.0) == 0.2


def test_plot_apex(height, alternate, tmp_path):
    from biobiped.control import plot_apex
    c, _ = height
    fig = plot_apex(c)
    ax = fig.axes[0]
    dots = [line for line in ax.lines if line.get_marker() == "o"]
    assert len(dots) == 1 and len(dots[0].get_xdata()) == len(c.hops)
    np.testing.assert_allclose(dots[0].get_ydata(), 100 * c.apexes())
    steps = [line for line in ax.lines if line.get_marker() != "o"]
    assert [line.get_ydata()[0] for line in steps] == [10.0, 15.0]
    fig.savefig(tmp_path / "apex.png")
    a, _ = alternate
    assert len([line for line in plot_apex(a).axes[0].lines if line.get_marker() == "o"]) == 2
    with pytest.raises(ValueError, match="has no hops yet"):
        plot_apex(ApexHeightController([(0.0, 0.1)]))
