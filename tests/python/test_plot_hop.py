"""biobiped.hopping and biobiped.plot_hop: the stick figure's kinematics against the simulator's
own foot positions, Table V rows, and figures drawn from the arrays the result holds (checked
on the artists' data). Mirrors python/biobiped/hopping.py and python/biobiped/plot_hop.py."""
import io
import subprocess
import sys

import matplotlib.colors
import numpy as np
import pytest
from PIL import Image

import biobiped
from biobiped import STRUCTURES, curves, hopping, plot_hop
from biobiped.sim import PAPER_TABLE5

WINDOW = (0.8, 1.6)


@pytest.fixture(scope="module")
def run3():
    return biobiped.simulate(biobiped.experiment(3), duration=1.6, rate=250, progress=False)


@pytest.fixture(scope="module")
def run4():
    return biobiped.simulate(biobiped.experiment(4), duration=1.6, rate=250, progress=False)


@pytest.fixture(scope="module")
def run1():
    return biobiped.simulate(biobiped.experiment(1), duration=0.5, rate=250, progress=False)


def alternate_run():
    """Alternate hopping with feet of different shapes: the two legs differ in every angle."""
    cfg = biobiped.experiment(3)
    cfg.phase = [0.0, 0.5]
    cfg.heel = [[-0.05, -0.04], [-0.03, -0.05]]
    cfg.toe = [[0.12, -0.03], [0.14, -0.05]]
    return biobiped.simulate(cfg, duration=1.2, rate=500, progress=False)


def window_slice(res, window=WINDOW):
    return (res.t >= window[0]) & (res.t <= window[1])


# ---- kinematics and tables (no matplotlib needed) --------------------------------------------

def assert_feet_are_the_simulators(res):
    pts = hopping.stick_figure(res)
    for c, contact in enumerate(("heel", "toe")):
        np.testing.assert_allclose(pts[contact][..., 0], res.foot_x[:, :, c], atol=1e-12)
        np.testing.assert_allclose(pts[contact][..., 1], res.foot_y[:, :, c], atol=1e-12)
    cfg, n = res.config, len(res.t)
    np.testing.assert_allclose(np.linalg.norm(pts["knee"] - pts["hip"][:, None], axis=-1),
                               np.broadcast_to(cfg.thigh_length, (n, 2)), rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(pts["ankle"] - pts["knee"], axis=-1),
                               np.broadcast_to(cfg.shank_length, (n, 2)), rtol=1e-12)
    np.testing.assert_array_equal(pts["hip"][:, 1], res.z)
    np.testing.assert_allclose(pts["trunk_top"] - pts["hip"],
                               np.broadcast_to(2 * cfg.trunk_com, pts["hip"].shape))


def test_stick_figure_feet_are_the_simulators_alternate_hopping():
    res = alternate_run()
    assert np.abs(res.foot_y[:, 0] - res.foot_y[:, 1]).max() > 0.05   # the legs differ
    assert np.ptp(res.q, axis=0).min() > 0.05                         # every joint moves
    assert_feet_are_the_simulators(res)


def test_stick_figure_feet_are_the_simulators_held_in_the_air(run1):
    assert run1.z[0] == run1.config.trunk_height > 0
    assert_feet_are_the_simulators(run1)


def test_body_weight_is_the_simulators():
    cfg = biobiped.experiment(3)       # sampled where the metrics are: the same peak
    res = biobiped.simulate(cfg, duration=1.6, rate=cfg.metrics_rate, progress=False)
    assert res.grf.max() / hopping.body_weight(cfg) == pytest.approx(res.peak_grf, rel=1e-12)


def test_table5_rows_put_ours_beside_the_papers(run1, run3):
    rows = hopping.table5({1: run1, 3: run3})
    assert [r["experiment"] for r in rows] == [1, 3]
    assert rows[1]["ours"] == {**{k: pytest.approx(v) for k, v in run3.energy.items()},
                               "duty_factor": run3.duty_factor,
                               "ground_clearance": run3.ground_clearance}
    assert rows[1]["paper"] == PAPER_TABLE5[3]
    assert rows[0]["ours"]["duty_factor"] is None and rows[0]["paper"]["duty_factor"] is None
    assert rows[0]["duration_s"] == 0.5
    text = hopping.format_table5(rows).splitlines()
    assert text[0].split() == ["run", "hip", "[J]", "knee", "[J]", "ankle", "[J]", "leg", "[J]",
                               "duty", "factor", "clearance", "[cm]"]
    assert text[2].split()[:4] == ["3", f"{run3.energy['hip']:.1f}", "/", "42.9"]
    assert text[2].split()[-3:] == [f"{100 * run3.ground_clearance:.1f}", "/", "13.0"]
    assert "only indicative" in " ".join(text[3:])


def test_table5_csv(run1, run3, tmp_path):
    rows = hopping.table5([run1, run3])
    hopping.write_table5_csv(tmp_path / "t.csv", rows)
    lines = (tmp_path / "t.csv").read_text().splitlines()
    head = lines[0].split(",")
    assert head[:4] == ["experiment", "duration_s", "hip_J", "paper_hip_J"]
    assert head[-2:] == ["ground_clearance_m", "paper_ground_clearance_m"]
    one, three = (dict(zip(head, line.split(","))) for line in lines[1:])
    assert float(three["leg_J"]) == pytest.approx(run3.energy["leg"], rel=1e-5)
    assert float(three["paper_ground_clearance_m"]) == 0.13 and one["duty_factor"] == ""


def test_hopping_does_not_import_matplotlib():
    code = "import sys, biobiped.hopping; assert 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


# ---- figures ---------------------------------------------------------------------------------

def test_angles_are_the_result_arrays(run3):
    fig = plot_hop.angles(run3, leg=1, window=WINDOW)
    w = window_slice(run3)
    for j in range(3):
        top, bottom = fig.axes[j], fig.axes[3 + j]
        np.testing.assert_array_equal(top.lines[0].get_xdata(), run3.t[w])
        np.testing.assert_array_equal(top.lines[0].get_ydata(), np.degrees(run3.q[w, 1, j]))
        np.testing.assert_array_equal(bottom.lines[0].get_ydata(),
                                      np.degrees(run3.theta[w, 1, j]))
        np.testing.assert_array_equal(bottom.lines[1].get_ydata(),
                                      np.degrees(run3.theta_des[w, 1, j]))
        postures = [line.get_ydata()[0] for line in top.lines[1:]]
        np.testing.assert_allclose(postures, np.degrees([run3.config.posture_stretched[1, j],
                                                         run3.config.posture_bent[1, j]]))
    assert fig.get_suptitle() == "Experiment 3, right leg: joint and motor angles"


def test_torques_show_every_structure_on_every_joint_it_spans(run4):
    fig = plot_hop.torques(run4, window=WINDOW)
    w, gas = window_slice(run4), STRUCTURES.index("gas")
    lines = {(ax.get_title() or str(i), line.get_label()): line.get_ydata()
             for i, ax in enumerate(fig.axes) for line in ax.lines}
    assert sorted(k[1] for k in lines if k[0] == "knee") == ["GAS", "PL", "VAS", "sum"]
    assert sorted(k[1] for k in lines if k[0] == "ankle") == ["GAS", "SOL", "TA", "sum"]
    np.testing.assert_array_equal(lines["knee", "GAS"], run4.tau[w, 0, gas])
    np.testing.assert_array_equal(lines["ankle", "GAS"], run4.tau2[w, 0, gas])
    np.testing.assert_array_equal(lines["ankle", "sum"], run4.tau_joint[w, 0, 2])
    vas, knee_motor = fig.axes[4].lines
    np.testing.assert_array_equal(vas.get_ydata(), run4.taum[w, 0, STRUCTURES.index("vas")])
    np.testing.assert_array_equal(knee_motor.get_ydata(), run4.tau_m[w, 0, 1])
    assert vas.get_label() == "VAS τ_M (10)"
    assert fig.axes[3].lines[0].get_label() == "GLIL τ_M (3)"


def test_grf_in_newtons_and_body_weights(run3):
    fig = plot_hop.grf(run3, window=WINDOW)
    top, bottom = fig.axes[:2]
    w = window_slice(run3)
    labels = [line.get_label() for line in top.lines]
    assert labels == ["left heel", "left toe", "right heel", "right toe", "total"]
    np.testing.assert_array_equal(top.lines[3].get_ydata(), run3.grf_y[w, 1, 1])
    np.testing.assert_array_equal(top.lines[4].get_ydata(), run3.grf[w])
    np.testing.assert_array_equal(bottom.lines[0].get_ydata(), run3.grf_x[w, 0, 0])
    np.testing.assert_allclose(bottom.lines[4].get_ydata(), run3.grf_x[w].sum(axis=(1, 2)))
    assert top.lines[4].get_ydata().max() > 0      # the window holds a stance phase
    fig.draw_without_rendering()
    (weights,) = top.child_axes
    np.testing.assert_allclose(weights.get_ylim(),
                               np.array(top.get_ylim()) / hopping.body_weight(run3.config))
    assert weights.get_ylabel() == "vertical force [body weights]"


def test_voltage_and_its_limit(run3):
    ax = plot_hop.voltage(run3).axes[0]
    for j in range(3):
        np.testing.assert_array_equal(ax.lines[j].get_ydata(), run3.u[:, 0, j])
    assert [line.get_ydata()[0] for line in ax.lines[3:]] == [24.0, -24.0]
    assert ax.get_legend().get_texts()[-1].get_text() == "±24 V limit"


def test_energy_bars_beside_the_papers(run1, run3):
    fig = plot_hop.energy_bars({1: run1, 3: run3})
    for ax, res in zip(fig.axes, (run1, run3)):
        ours, paper = ax.containers
        keys = ("hip", "knee", "ankle", "leg")
        np.testing.assert_allclose([b.get_height() for b in ours], [res.energy[k] for k in keys])
        assert [b.get_height() for b in paper] == [PAPER_TABLE5[res.config.experiment][k]
                                                   for k in keys]
    assert any("only indicative" in t.get_text() for t in fig.texts)
    # Experiment 0 has no paper values: only our bars.
    zero = biobiped.simulate(biobiped.experiment(0), duration=0.3, rate=0, progress=False)
    assert len(plot_hop.energy_bars(zero).axes[0].containers) == 1


def test_figures_of_a_run(run1, run3):
    # Written and not blank: tests/python/test_cli_hop.py, through `biobiped hop --out`.
    figs = plot_hop.figures(run3, window=WINDOW)
    assert list(figs) == ["angles", "torques", "grf", "voltage", "energy"]
    assert figs["grf"].axes[0].get_xlim()[1] < 1.7
    assert "grf" not in plot_hop.figures(run1)       # held in the air: no ground forces


@pytest.mark.parametrize("t", [0.2, 1.1, 1.3], ids=["toes", "stance", "flight"])
def test_pose_draws_the_stick_figure(run3, t):
    ax = plot_hop.pose(run3, t).axes[0]
    i = int(np.argmin(np.abs(run3.t - t)))
    pts = hopping.stick_figure(run3)
    (left,) = [line for line in ax.lines if line.get_label() == "left leg"]
    chain = ("hip", "knee", "ankle", "heel", "toe", "ankle")
    np.testing.assert_array_equal(left.get_xydata(),
                                  [pts[k][i] if k == "hip" else pts[k][i, 0] for k in chain])
    contacts = ax.collections[0]
    feet = np.stack([run3.foot_x[i], run3.foot_y[i]], axis=-1).reshape(4, 2)   # L heel, L toe..
    np.testing.assert_allclose(contacts.get_offsets(), feet, atol=1e-12)
    loaded = run3.grf_y[i].ravel() > 0
    red = np.all(np.isclose(contacts.get_facecolors(),
                            matplotlib.colors.to_rgba(plot_hop.CONTACT_COLOUR)), axis=1)
    np.testing.assert_array_equal(red, loaded)
    # Only the toes carry the robot: with the foot under the hip the heels stay up in stance.
    assert loaded.sum() == {0.2: 2, 1.1: 2, 1.3: 0}[t]
    assert not np.any(run3.grf_y[i, :, 0] > 0)
    assert ax.texts[0].get_text().startswith(f"t = {run3.t[i]:.2f} s")


def test_animation_writes_frames_with_progress(run3, tmp_path, monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self):
            return True
    err = Terminal()
    monkeypatch.setattr(sys, "stderr", err)
    monkeypatch.setattr(curves._Progress, "DELAY", 0.0)
    path = tmp_path / "hop.gif"
    n = plot_hop.animation(run3, path, start=0.8, length=0.4, fps=20)
    assert n == 9
    with Image.open(path) as gif:
        assert gif.n_frames == 9 and gif.info["duration"] == 50
        frames = []
        for k in (0, 4):
            gif.seek(k)
            frames.append(np.asarray(gif.convert("L"), dtype=float))
    assert frames[0].std() > 10 and np.abs(frames[0] - frames[1]).max() > 0   # it moves
    assert "gif [" in err.getvalue() and "9/9" in err.getvalue()


def test_errors(run3):
    with pytest.raises(ValueError, match="leg: expected 0 .left. or 1 .right., got 2"):
        plot_hop.angles(run3, leg=2)
    with pytest.raises(ValueError, match="window: expected .t0, t1. with t0 < t1"):
        plot_hop.grf(run3, window=(1.0, 0.5))
    with pytest.raises(ValueError, match="window: .5, 6. holds fewer than two samples"):
        plot_hop.voltage(run3, window=(5, 6))
    bare = biobiped.simulate(biobiped.experiment(3), duration=0.2, rate=0, progress=False)
    with pytest.raises(ValueError, match="result: has no time series"):
        plot_hop.torques(bare)
    with pytest.raises(ValueError, match="fewer than two frames"):
        plot_hop.animation(run3, "x.gif", start=5.0)
