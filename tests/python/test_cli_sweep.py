"""`biobiped sweep` and plot_hop.sweep_map: files, the JSON summary, the map, errors.
Mirrors python/biobiped/cli/sweep.py. Short runs (1 s) on small grids."""
import json

import matplotlib.image
import numpy as np
import pytest

import biobiped
from biobiped import batch, plot_hop
from biobiped.cli import main

VARY = ["--vary", "gas.k=2e3:3.2e4:3", "--vary", "gas.attach_x=-0.06:-0.02:3"]


def test_sweep_writes_npz_csv_map_and_json(tmp_path, capsys):
    out = tmp_path / "out"
    ck = tmp_path / "ck.npz"
    assert main(["sweep", "--experiment", "4", *VARY, "--duration", "1", "--threads", "2",
                 "--chunk", "4", "--checkpoint", str(ck), "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert [f.split("/")[-1] for f in s["files"]] == ["sweep.npz", "sweep.csv", "sweep_map.png"]
    assert s["runs"] == 9 and s["axes"]["gas.k"]["values"] == [2000.0, 17000.0, 32000.0]
    assert s["axes"]["gas.attach_x"]["unit"] == "m" and s["info"]["chunks"] == 3
    img = matplotlib.image.imread(out / "sweep_map.png")
    assert img.shape[0] > 300 and img[..., :3].std() > 0.05
    # The files hold the library's sweep, bit for bit.
    got = batch.load_sweep(out / "sweep.npz")
    np.testing.assert_array_equal(got.axes[1].values, np.linspace(-0.06, -0.02, 3))
    ref = biobiped.sweep_hop(4, {"gas.k": np.linspace(2e3, 3.2e4, 3),
                                 "gas.attach_x": np.linspace(-0.06, -0.02, 3)},
                             duration=1.0, threads=1, progress=False)
    for m in batch.DEFAULT_METRICS:
        np.testing.assert_array_equal(got[m].values, ref[m].values)
    assert len((out / "sweep.csv").read_text().splitlines()) == 10
    # The checkpoint is complete: run again, nothing is computed.
    assert main(["sweep", *VARY, "--duration", "1", "--chunk", "4", "--checkpoint", str(ck),
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "(0 chunks computed, 3 resumed)" in text and "wrote" in text


def test_sweep_one_axis_writes_no_map(tmp_path, capsys):
    assert main(["sweep", "--vary", "vas.k=1e4,2e4", "--metrics", "energy.leg,flights",
                 "--duration", "1", "--out", str(tmp_path)]) == 0
    assert not (tmp_path / "sweep_map.png").exists()
    assert "2 runs of 1 s over vas.k" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["--vary", "gas.k=1:2"], "--vary: expected NAME=LO:HI:N"),
    (["--vary", "gas.k=1:2:0"], "--vary: expected NAME=LO:HI:N"),
    (["--vary", "gas.k=a,b"], "--vary: expected"),
    (["--vary", "gas.k=1,2", "--vary", "gas.k=3"], "gas.k given twice"),
    (["--vary", "gas.q=1,2"], "not a design variable"),
    (["--vary", "gas.k=1e3", "--metrics", "energy"], "metrics: 'energy'"),
    (["--vary", "gas.k=1e3", "--duration", "0"], "--duration"),
    (["--vary", "gas.k=1e3", "--threads", "0"], "--threads"),
    ([], "--vary: name at least one"),
])
def test_sweep_errors(args, message, tmp_path, capsys):
    assert main(["sweep", *args, "--out", str(tmp_path)]) == 2
    assert message in capsys.readouterr().err


def test_sweep_map_draws_failures_and_marks():
    s = biobiped.sweep_hop(4, {"gas.k": [2e3, 8e3, 3.2e4], "gas.attach_x": [-0.05, -0.03, 0.3]},
                           metrics=("energy.leg", "duty_factor", "ground_clearance"),
                           duration=1.0, progress=False)
    fig = plot_hop.sweep_map(s, marks={"Table III": {"gas.k": 8000.0, "gas.attach_x": -0.0342}})
    ax = fig.axes[0]
    # One hatched cell per failed or non-hopping run, and the mark at Table III's design.
    hatched = [p for p in ax.patches if p.get_hatch()]
    assert len(hatched) == int((~s.hopping).sum()) >= 3
    (mark,) = [ln for ln in ax.lines if ln.get_label() == "Table III"]
    assert mark.get_xdata()[0] == pytest.approx(8.0) and mark.get_ydata()[0] == pytest.approx(-34.2)
    assert ax.get_xlabel() == "gas.k [N/mm]" and ax.get_ylabel() == "gas.attach_x [mm]"
    with pytest.raises(ValueError, match="2-D sweep"):
        plot_hop.sweep_map(biobiped.sweep_hop(4, {"gas.k": [2e3, 8e3]}, duration=1.0,
                                              progress=False))


def test_sweep_on_a_local_dask_cluster_equals_threads(tmp_path, capsys):
    pytest.importorskip("distributed")
    args = ["sweep", "--vary", "gas.k=2e3,8e3,3.2e4", "--duration", "1", "--json"]
    assert main([*args, "--scheduler", "local", "--threads", "2", "--out",
                 str(tmp_path / "dask")]) == 0
    assert main([*args, "--threads", "2", "--out", str(tmp_path / "threads")]) == 0
    capsys.readouterr()
    a = batch.load_sweep(tmp_path / "dask" / "sweep.npz")
    b = batch.load_sweep(tmp_path / "threads" / "sweep.npz")
    for m in batch.DEFAULT_METRICS:
        np.testing.assert_array_equal(a[m].values, b[m].values)
