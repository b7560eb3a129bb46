"""`biobiped hop` and `biobiped table5`: files, the JSON summaries, the tables and errors.
Mirrors python/biobiped/cli/hop.py (biobiped._cli_hop is its old name)."""
import json

import matplotlib.image
import pytest
from PIL import Image

import biobiped
from biobiped import _cli_hop
from biobiped.cli import main
from biobiped.sim import PAPER_TABLE5

SUMMARY_FIELDS = ("energy_J", "duty_factor", "ground_clearance_m", "hop_height_m",
                  "peak_grf_bw", "max_voltage_V", "time_at_voltage_limit_s", "steps",
                  "realtime_factor", "paper", "max_voltage_per_motor_V",
                  "time_at_voltage_limit_per_motor_s")


def test_hop_writes_plots_and_gif_and_json(tmp_path, capsys):
    out = tmp_path / "new" / "folder"
    assert main(["hop", "--experiment", "3", "--duration", "1.4", "--out", str(out),
                 "--window", "0.6,1.2", "--rate", "250", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    names = [p.split("/")[-1] for p in s["files"]]
    assert names == ["exp3_angles.png", "exp3_torques.png", "exp3_grf.png", "exp3_voltage.png",
                     "exp3_energy.png", "exp3_hop.gif"]
    for name in names[:-1]:
        img = matplotlib.image.imread(out / name)
        assert img.shape[0] > 300 and img[..., :3].std() > 0.05, name
    with Image.open(out / "exp3_hop.gif") as gif:
        assert gif.n_frames == 16       # 0.6 s at 25 frames per second, both ends
    for key in SUMMARY_FIELDS:
        assert key in s, key
    # The library's own run: the same steps; the energy's quadrature follows the output
    # samples, so the plots' sampling moves it by about 1e-5.
    ref = biobiped.simulate(biobiped.experiment(3), duration=1.4, rate=0, progress=False)
    assert s["energy_J"] == pytest.approx(ref.summary()["energy_J"], rel=1e-4)
    assert s["duty_factor"] == ref.duty_factor and s["steps"] == ref.metrics["nsteps"]
    assert s["paper"] == PAPER_TABLE5[3] and s["ground"] is True
    assert s["structures"] == ["glil", "vas", "sol", "pl", "ta"]
    assert len(s["time_at_voltage_limit_per_motor_s"]) == 2


def test_hop_text_summary_and_no_gif(tmp_path, capsys):
    assert main(["hop", "--experiment", "1", "--duration", "0.5", "--out", str(tmp_path),
                 "--no-gif"]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0].startswith("Experiment 1 (glil, vas, sol; held in the air): 0.5 s simulated")
    assert text[1].startswith("energy, one leg [J]  hip")
    assert text[2] == ("paper's Table V [J]  hip  39.0  knee  43.9  ankle   6.4  leg  89.3  "
                       "(its duration is not given)")
    assert text[3].startswith("largest |u| ") and text[3].endswith("s at the limit")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "exp1_angles.png", "exp1_energy.png", "exp1_torques.png", "exp1_voltage.png"]
    assert text[4:] == [f"wrote {tmp_path}/exp1_{n}.png" for n in
                        ("angles", "torques", "voltage", "energy")]


def test_hop_on_the_ground_without_files(capsys):
    assert main(["hop", "--duration", "1.2"]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0].startswith("Experiment 3 (glil, vas, sol, pl, ta; on the ground)")
    assert "duty factor" in text[3] and "(paper 0.30)" in text[3] and "(paper 13 cm)" in text[3]
    assert text[4].startswith("peak ground force ") and len(text) == 6


def test_table5_json_has_ours_beside_the_papers(capsys):
    assert main(["table5", "--duration", "0.6", "--json"]) == 0
    captured = capsys.readouterr()
    t = json.loads(captured.out)
    assert [r["experiment"] for r in t["rows"]] == [1, 2, 3, 4]
    for r in t["rows"]:
        n = r["experiment"]
        ref = biobiped.simulate(biobiped.experiment(n), duration=0.6, rate=0, progress=False)
        assert r["ours"]["leg"] == ref.energy["leg"] and r["duration_s"] == 0.6
        assert {k: v for k, v in r["paper"].items() if v is not None} == PAPER_TABLE5[n]
    assert t["rows"][2]["ours"]["duty_factor"] is not None
    assert t["rows"][0]["ours"]["duty_factor"] is None
    assert "only indicative" in t["note"]
    progress = captured.err.splitlines()
    assert len(progress) == 4 and progress[2].startswith("table5: [3/4] experiment 3: 0.6 s "
                                                         "simulated in ")


def test_table5_text(capsys):
    assert main(["table5", "--duration", "0.4"]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0].split()[:3] == ["run", "hip", "[J]"]
    assert [line.split()[0] for line in text[1:5]] == ["1", "2", "3", "4"]
    assert text[4].endswith("/ 14.0") and "ours over 0.4 s simulated" in text[5]


@pytest.mark.parametrize("argv, message", [
    (["hop", "--experiment", "5"], "--experiment: expected 1..4 (Table III) or 0 (every "
                                   "structure), got '5'"),
    (["hop", "--experiment", "three"], "--experiment: expected 1..4 (Table III) or 0 (every "
                                       "structure), got 'three'"),
    (["hop", "--duration", "0"], "--duration: expected simulated seconds > 0 and <= 3600, got '0'"),
    (["hop", "--duration", "nan"], "--duration: expected simulated seconds > 0 and <= 3600, got "
                                   "'nan'"),
    (["table5", "--duration", "-1"], "--duration: expected simulated seconds > 0 and <= 3600, "
                                     "got '-1'"),
    (["hop", "--rate", "10"], "--rate: expected a sampling rate from 25 to 20000 Hz, got '10'"),
    (["hop", "--rate", "fast"], "--rate: expected a sampling rate from 25 to 20000 Hz, got "
                                "'fast'"),
    (["hop", "--window", "2,1"], "--window: expected T0,T1 [s] with 0 <= T0, T1 >= T0 + 0.1 "
                                 "and T1 <= the duration (10 s), got '2,1'"),
    (["hop", "--window", "0,0.05", "--out", "{tmp}"], "--window: expected T0,T1 [s] with 0 <= T0, "
                                                      "T1 >= T0 + 0.1 and T1 <= the duration "
                                                      "(10 s), got '0,0.05'"),
    (["hop", "--window", "1"], "--window: expected T0,T1 [s] with 0 <= T0, T1 >= T0 + 0.1 "
                               "and T1 <= the duration (10 s), got '1'"),
    (["hop", "--gif"], "--gif: needs --out DIR to write into"),
    (["hop", "--duration", "400", "--out", "{tmp}"], "--rate: 500 Hz over 400 s makes 200000 "
                                                     "samples for the plots, more than 150000; "
                                                     "lower --rate or --duration"),
])
def test_bad_options_exit_2_with_one_line(argv, message, tmp_path, capsys):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    assert capsys.readouterr().err == f"biobiped {argv[0]}: {message}\n"
    assert list(tmp_path.iterdir()) == []


def test_bad_output_folder_exits_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["hop", "--out", str(f)]) == 2
    assert capsys.readouterr().err == f"biobiped hop: --out: '{f}' exists and is not a directory\n"


def test_a_failed_simulation_is_one_line(monkeypatch, capsys):
    def diverge(cfg, duration, rate, **options):
        raise biobiped.SimulationError("BB_ERR_DIVERGED: at t = 0.1 s, q[0][1]", "BB_ERR_DIVERGED",
                                       None)
    monkeypatch.setattr(_cli_hop, "simulate", diverge)
    assert main(["hop"]) == 2
    assert capsys.readouterr().err == ("biobiped hop: experiment 3: the simulation failed: "
                                       "BB_ERR_DIVERGED: at t = 0.1 s, q[0][1]\n")
