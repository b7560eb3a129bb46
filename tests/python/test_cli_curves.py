"""`biobiped curves` and the figures of `biobiped demo`: files, the JSON summary and errors.
Mirrors python/biobiped/cli/curves.py (biobiped._cli_curves is its old name)."""
import json

import matplotlib.image
import numpy as np
import pytest

from biobiped import _cli_curves, _cli_hop, curves
from biobiped.cli import main


def test_curves_writes_figures_data_and_json(tmp_path, capsys):
    out = tmp_path / "new" / "folder"
    assert main(["curves", "--out", str(out), "--format", "png,PDF,svg", "--points", "21",
                 "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    names = sorted(p.split("/")[-1] for p in s["files"])
    assert names == ["fig5.csv", "fig5.pdf", "fig5.png", "fig5.svg", "fig6.csv", "fig6.pdf",
                     "fig6.png", "fig6.svg"]
    for path in s["files"]:
        assert (out / path.split("/")[-1]).stat().st_size > 1000, path
    assert matplotlib.image.imread(out / "fig5.png")[..., :3].std() > 0.1
    d5 = curves.fig5(21)
    assert s["fig5"]["grid"] == {"q": 21, "theta": 22}
    assert s["fig5"]["slack_fraction"] == d5["tau_joint"].slack_fraction
    assert s["fig5"]["tau_motor_Nm"] == [d5["tau_motor"].values.min(), 0.0]
    assert s["fig5"]["tau_joint_Nm"] == [0.0, d5["tau_joint"].values.max()]
    assert s["fig6"]["grid"] == {"ap": 5, "q": 21} and s["fig6"]["theta_deg"] == 66.0
    assert s["fig6"]["lever_mm"][1] == pytest.approx(1e3 * curves.fig6(21)["lever"].values.max())
    rows = np.genfromtxt(out / "fig5.csv", delimiter=",", skip_header=1)
    np.testing.assert_allclose(rows[:, 3], d5["tau_joint"].values.ravel(), rtol=1e-9)
    # Without --json, the same summary as text.
    _cli_curves._print_summary(s)
    text = capsys.readouterr().out
    assert "Fig. 5: grid q x theta = 21 x 22" in text and f"wrote {out}/fig5.pdf" in text
    assert f"slack on {100 * s['fig5']['slack_fraction']:.1f} % of the grid" in text


@pytest.mark.parametrize("argv, message", [
    (["--format", "png,gif"], "--format: gif is not one of png, pdf, svg (give a comma-separated "
                              "list)"),
    (["--format", ","], "--format: ',' is not one of png, pdf, svg (give a comma-separated list)"),
    (["--points", "1"], "--points: expected an integer from 2 to 2001, got '1'"),
    (["--points", "ten"], "--points: expected an integer from 2 to 2001, got 'ten'"),
])
def test_bad_options_exit_2_with_one_line(argv, message, tmp_path, capsys):
    assert main(["curves", "--out", str(tmp_path)] + argv) == 2
    assert capsys.readouterr().err == f"biobiped curves: {message}\n"
    assert list(tmp_path.iterdir()) == []


def test_bad_output_folder_exits_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["curves", "--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert err == f"biobiped curves: --out: '{f}' exists and is not a directory\n"
    assert main(["curves", "--out", str(f / "sub")]) == 2
    assert "--out: cannot create" in capsys.readouterr().err


def test_demo_writes_the_figures(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(_cli_hop, "PLOT_SECONDS", 0.4)   # a short window and GIF: fast
    assert main(["demo", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    for name in ("knee_table.csv", "fig5.png", "fig6.png", "fig5.csv", "fig6.csv", "table5.txt",
                 "table5.csv", "table5.json", "table5_energy.png", "exp3_angles.png",
                 "exp3_torques.png", "exp3_grf.png", "exp3_voltage.png", "exp3_energy.png",
                 "exp3_hop.gif"):
        assert (tmp_path / name).exists() and f"wrote {tmp_path}/{name}" in text
    assert (tmp_path / "table5.txt").read_text() in text     # Table V is printed as written
    rows = json.loads((tmp_path / "table5.json").read_text())["rows"]
    assert [r["experiment"] for r in rows] == [1, 2, 3, 4] and rows[0]["duration_s"] == 10.0
