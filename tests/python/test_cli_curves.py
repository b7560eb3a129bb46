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


# ---- --model M --structure NAME: any structure of any model file ------------------------------

def test_curves_of_a_structure_of_a_model_file(tmp_path, capsys):
    import biobiped
    from biobiped import curves as curves_mod
    out = tmp_path / "s"
    import os
    path = os.path.join(os.path.dirname(__file__), "..", "..", "models", "biobiped1.json")
    assert main(["curves", "--model", path, "--structure", "gas", "--leg",
                 "right", "--points", "21", "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert [p.split("/")[-1] for p in s["files"]] == ["gas_right.png", "gas_right.csv"]
    assert s["kind"] == "biarticular" and s["joints"] == ["knee", "ankle"] and s["leg"] == "right"
    assert set(s["ranges"]) == {"tau_joint.1", "tau_joint.2", "force"}
    # The numbers are the model's own GAS, sampled over the knee's limits.
    m = biobiped.load_model("biobiped1")
    gas = m.legs[1].gas
    lo, hi = m.limit_lo[1][1], m.limit_hi[1][1]
    ref = curves_mod.sample(gas, "force", q1=np.linspace(lo, hi, 21),
                            q2=np.linspace(m.limit_lo[1][2], m.limit_hi[1][2], 5))
    assert s["ranges"]["force"] == [float(ref.values.min()), float(ref.values.max())]
    assert (out / "gas_right.csv").read_text().count("\n") == 1 + 21 * 5
    for name, kind in (("vas", "usea"), ("glil", "bsea"), ("pl", "passive")):
        assert main(["curves", "--structure", name, "--points", "11", "--out", str(out),
                     "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["kind"] == kind


@pytest.mark.parametrize("extra, match", [
    (["--structure", "achilles"], "--structure: 'achilles' is not a structure in BioBiped1; "
                                  "valid: bf, gas, glil, pl, rf, sol, ta, vas"),
    (["--structure", "gas", "--leg", "middle"], "--leg: 'middle' is not a leg of BioBiped1; "
                                                "its legs are left, right"),
    (["--leg", "left"], "--leg: needs --structure NAME"),
    (["--model", "no-such.json", "--structure", "gas"], "--model: no model file"),
])
def test_curves_structure_refusals(extra, match, tmp_path, capsys):
    assert main(["curves", "--out", str(tmp_path / "x"), *extra]) == 2
    assert match in capsys.readouterr().err
