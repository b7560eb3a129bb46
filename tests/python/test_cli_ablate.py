"""`biobiped ablate`: the JSON summary, the files, the refusals. Mirrors
python/biobiped/cli/ablate.py. Short runs (1 s) of two structures."""
import json

import matplotlib.image
import pytest

import biobiped
from biobiped.cli import main

ARGS = ["ablate", "--experiment", "4", "--structures", "ta,gas", "--motors", "none",
        "--duration", "1", "--threads", "2"]


def test_ablate_json_is_the_library_study(capsys):
    assert main(ARGS + ["--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["runs"] == 4 and s["structures"] == ["ta", "gas"] and s["motors"] == []
    assert s["model"] == "biobiped1" and s["experiment"] == 4 and s["min_flights"] == 1
    ref = biobiped.ablate(biobiped.experiment(4), ("ta", "gas"), (), duration=1.0, threads=1,
                          progress=False)
    assert s["rows"] == ref.rows          # the file's run4 is experiment(4), bit for bit
    assert [r["rank"] for r in s["rows"]] == [1, 2, 3, 4]
    assert {"energy.leg", "duty_factor", "ground_clearance", "hop_height", "peak_grf",
            "hops", "failed", "message"} <= set(s["rows"][0])


def test_ablate_varies_knee_and_ankle_motors_by_default(capsys):
    assert main(["ablate", "--experiment", "3", "--structures", "ta", "--duration", "1",
                 "--threads", "2", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["runs"] == 8 and s["motors"] == ["knee", "ankle"]
    ref = biobiped.ablate(biobiped.experiment(3), ("ta",), ("knee", "ankle"), duration=1.0,
                          threads=1, progress=False)
    assert s["rows"] == ref.rows
    assert sorted(map(tuple, (r["motors_off"] for r in s["rows"]))) == sorted(
        [(), (), ("knee",), ("knee",), ("ankle",), ("ankle",), ("knee", "ankle"),
         ("knee", "ankle")])


def test_ablate_writes_table_json_and_figure(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(ARGS + ["--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "4 subsets of ta, gas" in text and "| rank | present |" in text
    assert json.loads((out / "ablation.json").read_text())["runs"] == 4
    assert (out / "ablation.md").read_text().count("\n") == 6
    img = matplotlib.image.imread(out / "ablation.png")
    assert img.shape[0] > 200 and img[..., :3].std() > 0.05


@pytest.mark.parametrize("extra, match", [
    (["--structures", "ta,achilles"], "--structures: 'achilles' is not a structure; known: glil"),
    (["--structures", "ta,gas,ta"], "--structures: ta given twice"),
    (["--structures", "ta,,gas"], "--structures: expected comma-separated names"),
    (["--structures", "ta,gas,rf", "--max-runs", "16"],
     "--structures: 3 structures and 2 motors make 32 subsets, more than --max-runs 16"),
    (["--motors", "knee,toe"], "--motors: 'toe' is not a joint's motor; known: hip, knee, ankle"),
    (["--motors", "knee,knee"], "--motors: knee given twice"),
    (["--experiment", "7"], "--experiment: biobiped1 has no variant 'run7'"),
    (["--model", "no-such-model.json"], "--model: no model file or shipped model"),
    (["--duration", "0"], "--duration: expected simulated seconds > 0"),
    (["--threads", "0"], "--threads: expected an int >= 1"),
])
def test_ablate_refuses_bad_arguments_by_name(extra, match, capsys):
    args = ["ablate", "--structures", "ta,gas", "--duration", "0.2"]
    assert main(args + extra) == 2
    assert match in capsys.readouterr().err
