"""The model file from Python: biobiped.load_model, biobiped.Model, experiment(n) from the
file, round trips bit for bit, refusals naming the JSON path, and the generated schema and
reference table up to date (docs/model-format.md)."""
import copy
import json
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest

import biobiped
from biobiped import model as bm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BASE = json.load(open(bm.MODELS["biobiped1"]))


def same(a, b):
    """Fields bit for bit and the attached structures' parameters equal."""
    fa, fb = a.fields(), b.fields()
    assert fa.keys() == fb.keys()
    for k in fa:
        x, y = np.asarray(fa[k]), np.asarray(fb[k])
        assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), k
    for la, lb in zip(a.legs, b.legs):
        assert la.structures.keys() == lb.structures.keys()
        for n in la.structures:
            assert la.structures[n].params() == lb.structures[n].params(), n


@pytest.mark.parametrize("n", range(5))
def test_experiment_comes_from_the_file(n):
    m = biobiped.load_model("biobiped1", variant=f"run{n}")
    assert isinstance(m, biobiped.SimConfig) and m.variant == f"run{n}"
    same(m, biobiped.experiment(n))
    # ... and equals the C defaults the file was made from.
    fields = biobiped.sim._core.sim_defaults(n, None)
    for k, v in fields.items():
        assert np.asarray(v).tobytes() == np.asarray(m.fields()[k]).tobytes(), k


@pytest.mark.parametrize("n", range(5))
def test_round_trip(tmp_path, n):
    m = biobiped.load_model(bm.MODELS["biobiped1"], variant=f"run{n}")
    path = tmp_path / "m.json"
    m.save(path)
    again = biobiped.load_model(path)
    same(m, again)
    assert again.names["legs"][1]["mirror"] == 0 and again.names["legs"][0]["gear_ratio"] == (66.0,) * 3
    assert m.to_dict() == again.to_dict()


def test_model_is_editable_like_a_simconfig():
    m = biobiped.load_model("biobiped1", variant="run4")
    m.kp[0, 1] = 31.5
    m.gear_model = "paper"
    m.legs[0].vas = m.legs[0].vas.replace(k=12345.0)
    again = biobiped.load_model(text=m.to_json())
    assert again.kp[0, 1] == 31.5 and again.option("gear_model") == "paper"
    assert again.legs[0].vas.k == 12345.0 and again.legs[1].vas.k == 15000.0
    # the legs differ now: the right leg is written out, not as a mirror
    assert again.names["legs"][1]["mirror"] == -1
    for c in (copy.deepcopy(m), pickle.loads(pickle.dumps(m)), m.copy()):
        assert isinstance(c, biobiped.Model) and c.names == m.names
        same(c, m)
    d = m.to_dict()
    assert d["format"] == "biobiped-model/1" and d["legs"][0]["motors"][1]["kp"] == 31.5


def test_saving_a_simconfig_and_simulating_a_model():
    cfg = biobiped.experiment(1)
    text = biobiped.sim._core.model_save(cfg._c_fields(), cfg._leg_tuples(), None)
    same(biobiped.load_model(text=text), cfg)
    r = biobiped.simulate(biobiped.load_model("biobiped1", variant="run1"), 0.05, rate=0,
                          progress=False)
    assert r.metrics["nsteps"] > 0


def mutated(fn):
    d = copy.deepcopy(BASE)
    fn(d)
    return json.dumps(d)


LEG = lambda d: d["legs"][0]  # noqa: E731

REFUSALS = [
    (lambda d: d.update(gravty=1), r"^gravty: unknown key"),
    (lambda d: LEG(d)["segments"][1].update(masss=1), r"^legs\[0\]\.segments\[1\]\.masss: unknown key"),
    (lambda d: d.update(gravity="9.81"), r"^gravity: expected a number, got a string"),
    (lambda d: LEG(d)["structures"][3]["attach"].append(0.0),
     r"^legs\[0\]\.structures\[3\]\.attach: expected 2 numbers, got 3"),
    (lambda d: LEG(d)["structures"][5].update(joints=["hip", "ankle"]),
     r"^legs\[0\]\.structures\[5\]\.joints: a biarticular tendon spans two adjacent joints"),
    (lambda d: LEG(d)["motors"][1].update(drives={"structure": "pl"}),
     r"^legs\[0\]\.motors\[1\]\.drives\.structure: 'pl' .* is a passive tendon"),
    (lambda d: LEG(d)["motors"][2].update(drives={"structure": "vas"}),
     r"^legs\[0\]\.motors\[2\]: a second motor on joint 'knee'"),
    (lambda d: LEG(d)["structures"][1].update(fixed=[0.5, 0.15]),
     r"^legs\[0\]\.structures\[1\]\.fixed: \(0\.5, 0\.15\) lies beyond the reach of segment 'thigh'"),
    (lambda d: LEG(d)["segments"][0].update(mass=0), r"^legs\[0\]\.segments\[0\]\.mass \(seg_mass\[0\]\[0\]\): must be > 0"),
    (lambda d: d["root"].update(mass=-2.0), r"^root\.mass \(trunk_mass\): must be > 0"),
    (lambda d: d["legs"][1].update(mirror="lft"), r"^legs\[1\]\.mirror: no leg named 'lft'"),
    (lambda d: d["legs"].append({"name": "third", "mirror": "left"}),
     r"^legs: 3 legs; this version's simulator supports only BioBiped1's topology"),
    (lambda d: LEG(d)["segments"].append(copy.deepcopy(LEG(d)["segments"][1])),
     r"^legs\[0\]\.segments: 4 segments; this version's simulator supports only BioBiped1's"),
    (lambda d: LEG(d)["structures"][0].update(joints=["knee"]),
     r"^legs\[0\]\.structures\[0\]: a bsea at knee maps to no free row of BB_STRUCTURES; this version"),
    # A direct motor beside its joint's attached b-SEA (a joint without a motor, and a direct
    # motor with its b-SEA detached, load: tests/python/test_motor_modes.py).
    (lambda d: LEG(d)["motors"][0].update(drives={"joint": "hip"}),
     r"^legs\[0\]\.motors\[0\]\.drives \(motor_mode\[0\]\[0\]\): a direct motor drives the "
     r"hip itself"),
    (lambda d: d["ground"].pop("alpha"), r"^ground\.alpha: missing \(required\)"),
    (lambda d: LEG(d)["structures"][3].update(r_m=0.04), r"^legs\[0\]\.structures\[3\]\.r_m: unknown key"),
    (lambda d: d["integrator"].update(h_min=0.01), r"^integrator\.h_min \(h_min\): must be < h_max"),
]


@pytest.mark.parametrize("mutate, message", REFUSALS)
def test_refusals_name_the_json_path(mutate, message):
    with pytest.raises(ValueError, match=message):
        biobiped.load_model(text=mutated(mutate))


def test_refusals_of_the_text(tmp_path):
    text = open(bm.MODELS["biobiped1"]).read()
    with pytest.raises(ValueError, match=r"^model: not valid JSON at line \d+, column \d+"):
        biobiped.load_model(text=text[: len(text) // 2])
    with pytest.raises(ValueError, match=r"no variant 'run7' \(the file has: run0, run1, run2, run3, run4\)"):
        biobiped.load_model("biobiped1", variant="run7")
    p = tmp_path / "bad.json"
    p.write_text(text.replace('"gravity": 9.81', '"gravity": 1e999'))
    with pytest.raises(ValueError, match=r"bad\.json: gravity: expected a finite number"):
        biobiped.load_model(p)
    with pytest.raises(FileNotFoundError):
        biobiped.load_model(tmp_path / "none.json")
    with pytest.raises(TypeError):
        biobiped.load_model()


def test_every_shipped_model_loads():
    files = [f for f in os.listdir(bm.models_dir()) if f.endswith(".json") and f != "schema.json"]
    assert "biobiped1.json" in files
    for f in files:
        path = os.path.join(bm.models_dir(), f)
        doc = json.load(open(path))
        for v in [None, *doc.get("variants", {})]:
            biobiped.load_model(path, variant=v)


def test_generated_files_are_up_to_date():
    """models/schema.json and the reference table of docs/model-format.md are generated from
    BB_SIM_FIELDS by docs/gen_model_docs.py: regenerating changes nothing."""
    out = subprocess.run([sys.executable, os.path.join(ROOT, "docs", "gen_model_docs.py"),
                          "--check"], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": os.path.join(ROOT, "python")})
    assert out.returncode == 0, out.stdout + out.stderr


def test_schema_accepts_the_shipped_file_and_bounds_come_from_the_table():
    schema = json.load(open(os.path.join(bm.models_dir(), "schema.json")))
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    seg = schema["$defs"]["segment"]["properties"]
    assert seg["mass"]["exclusiveMinimum"] == 0 and seg["mass"]["minimum"] == 1e-4
    assert seg["mass"]["maximum"] == 1e3
    jsonschema = pytest.importorskip("jsonschema")
    jsonschema.validate(BASE, schema)
    bad = copy.deepcopy(BASE)
    bad["gravty"] = 1
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)


@pytest.mark.parametrize("root, mode", [("planar", 2), ("boom", 3)])
def test_free_roots_load(tmp_path, root, mode):
    d = copy.deepcopy(BASE)
    d["root"]["type"] = root
    p = tmp_path / "free.json"
    p.write_text(json.dumps(d))
    m = biobiped.load_model(p, variant="run3")
    assert m.trunk_mode == mode
    assert biobiped.simulate(m, 0.05, rate=0.0).metrics["t_end"] > 0.0
