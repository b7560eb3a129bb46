"""The tables declared once: the structures (BB_STRUCTURES in include/biobiped/leg.h) and the
evaluate() outputs (py_struct.c). Python builds its lists from the extension; these tests fail
when the header, the extension and the Python layer disagree, and show that a new structure
needs only the table row and its preset defaults."""
import inspect
import pathlib
import re
import shutil
import subprocess

import numpy as np
import pytest

import biobiped as bb
from biobiped import _core, curves, presets
from biobiped.structures import _TYPES, KINDS, MOTORS

ROOT = pathlib.Path(__file__).resolve().parents[2]
ROW = re.compile(r'X\((\w+), (\w+), BB_KIND_(\w+), (\w+), (BB_\w+|-1), (BB_\w+|-1), (BB_\w+|-1),\s*'
                 r'\\?\s*"([^"]*)"\)')
JOINT = {"BB_HIP": 0, "BB_KNEE": 1, "BB_ANKLE": 2, "-1": None}
KIND = {"BSEA": "bsea", "USEA": "usea", "PASSIVE": "passive", "BIART": "biarticular"}
CLASS = {"bsea": bb.BSEA, "usea": bb.USEA, "passive": bb.Passive, "biarticular": bb.Biarticular}


def header_rows():
    text = (ROOT / "include/biobiped/leg.h").read_text()
    block = text[text.index("#define BB_STRUCTURES(X)"):text.index("typedef enum bbtStructure")]
    return [m.groups() for m in ROW.finditer(block)]


def test_header_table_is_the_extension_table():
    rows = header_rows()
    assert len(rows) == _core.NSTRUCT == len(_core.structure_table())
    for (enum, name, kind, ctype, j1, j2, motor, desc), got in zip(rows, _core.structure_table()):
        assert enum == name.upper()
        joints = (JOINT[j1],) if JOINT[j2] is None else (JOINT[j1], JOINT[j2])
        assert got == (name, KIND[kind], joints, JOINT[motor], desc)
        assert ctype == {"bsea": "bb_bsea", "biarticular": "bb_biart"}.get(KIND[kind], "bb_mono")


def test_python_lists_follow_the_table():
    table = _core.structure_table()
    assert bb.STRUCTURES == tuple(r[0] for r in table)
    for name, kind, joints, motor, _ in table:
        assert bb.SPANS[name] == tuple(bb.JOINTS[j] for j in joints)
        assert KINDS[name] == kind and _TYPES[name] is CLASS[kind]
        assert MOTORS[name] == (None if motor is None else bb.JOINTS[motor])
        # every structure has a preset builder that returns its class, and is a Leg slot
        assert name in presets.__all__
        assert type(getattr(presets, name)()) is CLASS[kind]
        assert type(presets.structure(name)) is CLASS[kind]
    assert list(inspect.signature(bb.Leg).parameters) == list(bb.STRUCTURES)
    leg = presets.leg(0)
    assert set(leg.structures) == set(bb.STRUCTURES)
    e = leg.evaluate(np.zeros(3), np.full(3, 0.5))
    assert e.tau_structure.shape == (len(bb.STRUCTURES), 2) and e.force.shape == (_core.NSTRUCT,)


def test_leg_positional_and_keyword_arguments():
    s = presets.leg(4).structures
    by_position = bb.Leg(*(s.get(n) for n in bb.STRUCTURES))
    assert by_position.structures == s
    with pytest.raises(TypeError, match="unexpected keyword argument 'foo'"):
        bb.Leg(foo=None)
    with pytest.raises(TypeError, match="multiple values for argument 'glil'"):
        bb.Leg(None, glil=None)
    with pytest.raises(TypeError, match="at most 8 positional"):
        bb.Leg(*([None] * 9))


@pytest.mark.parametrize("kind", ["usea", "passive", "biarticular", "bsea"])
def test_output_tables_agree(kind):
    cls = CLASS[kind]
    table = _core.output_table(kind)
    names = [n for n, _, _ in table]
    assert len(set(names)) == len(names)
    # curves labels every output of the kind (lever_length is the lever under its clear name)
    assert set(curves._KINDS[cls].outputs) == set(names) - {"lever_length"}
    for name, ncomp, _ in table:
        if name in curves._KINDS[cls].outputs:
            axes = curves._KINDS[cls].outputs[name]
            assert ncomp == int(np.prod([len(a.values) for a in axes]))
    target = presets.leg(0).structures[{"usea": "vas", "passive": "pl", "biarticular": "gas",
                                        "bsea": "glil"}[kind]]
    args = {"usea": (0.1, 0.2), "passive": (0.1,), "biarticular": (0.1, 0.2),
            "bsea": (0.1, 0.2)}[kind]
    assert set(target.evaluate(*args).keys()) == {n for n, _, d in table if d}
    everything = target.evaluate(*args, outputs=names)
    for name, ncomp, _ in table:
        assert everything[name].size == ncomp


def test_lever_length_is_the_lever():
    vas, gas = presets.vas(), presets.gas()
    q = np.linspace(-1.5, 0.3, 7)
    e = vas.evaluate(q, 0.5, outputs=("lever", "lever_length", "lever_vector"))
    np.testing.assert_array_equal(e.lever_length, e.lever)
    np.testing.assert_array_equal(e.lever, np.hypot(e.lever_vector[:, 0], e.lever_vector[:, 1]))
    only = vas.evaluate(q, 0.5, outputs="lever_length")
    assert list(only.keys()) == ["lever_length"]
    np.testing.assert_array_equal(only.lever_length, e.lever)
    g = gas.evaluate(q, 0.1, outputs=("lever", "lever_length"))
    np.testing.assert_array_equal(g.lever_length, g.lever)


EXTRA_ROW = ('  X(XK, xk, BB_KIND_PASSIVE, bb_mono, BB_KNEE, -1, -1, '
             '"test-only second passive knee extensor")')
EXTRA_DEFAULTS = """  p->fixed[BB_XK][0] = 0.03;
  p->fixed[BB_XK][1] = 0.12;
  p->attach_angle[BB_XK] = 60.0 * DEG;
  p->k[BB_XK] = 4.0 * N_PER_MM;
  p->ap[BB_XK][0] = 2;
  p->q0[BB_XK][0] = -30.0 * DEG;
"""
EXTRA_MAIN = r"""
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "biobiped/biobiped.h"
int main(void) {
  bb_preset p;
  bb_leg leg;
  bb_leg_out o;
  bb_mono_out r;
  char msg[256];
  const double q[3] = {0.2, -0.9, 0.1}, th[3] = {0.1, 0.8, 0.4};
  double sum = 0.0;
  int s, j1, j2;
  bb_preset_default(&p);
  if (bb_preset_leg(&p, 0, &leg, msg, sizeof msg) != BB_OK) { puts(msg); return 1; }
  bb_leg_eval(&leg, q, th, NULL, NULL, &o);
  for (s = 0; s < BB_NSTRUCT; s++) {
    bb_structure_joints(s, &j1, &j2);
    if (j1 == BB_KNEE) sum += o.tau_struct[s][0];
    if (j2 == BB_KNEE) sum += o.tau_struct[s][1];
  }
  bb_mono_eval(&leg.xk, q[1], 0.0, &r);
  leg.xk.k = -1.0;
  printf("%d %s %d %.17g %.17g %.17g %d %s\n", BB_NSTRUCT, bb_structure_name(BB_XK),
         bb_structure_kind(BB_XK), o.tau_joint[1], sum, r.tau_joint,
         bb_leg_setup(&leg, msg, sizeof msg), msg);
  return 0;
}
"""


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_a_new_structure_needs_only_its_row_and_defaults(tmp_path):
    """A ninth structure in a copy of the kernel: a row in leg.h and its defaults in
    bb_preset.c (the third file is docs/parameters.md). The leg sums it, presets build it, and
    set-up names it."""
    for d in ("include", "csrc/core"):
        shutil.copytree(ROOT / d, tmp_path / d)
    leg_h = tmp_path / "include/biobiped/leg.h"
    text = leg_h.read_text()
    last = text.index('"biarticular BF, hip (joint 1) to knee (joint 2)")')
    end = last + len('"biarticular BF, hip (joint 1) to knee (joint 2)")')
    leg_h.write_text(text[:end] + " \\\n" + EXTRA_ROW + text[end:])
    preset_c = tmp_path / "csrc/core/bb_preset.c"
    text = preset_c.read_text()
    anchor = "  p->q0[BB_BF][1] = -40.0 * DEG;\n"
    preset_c.write_text(text.replace(anchor, anchor + EXTRA_DEFAULTS))
    (tmp_path / "main.c").write_text(EXTRA_MAIN)
    exe = tmp_path / "extra"
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-O1", "-Iinclude", "-Icsrc",
                    "-ffp-contract=off", "main.c", *sorted(str(p.relative_to(tmp_path)) for p in
                                                           (tmp_path / "csrc/core").glob("*.c")),
                    "-o", str(exe), "-lm"], cwd=tmp_path, check=True, capture_output=True)
    out = subprocess.run([exe], check=True, capture_output=True, text=True).stdout.split(" ", 7)
    n, name, kind, tau_knee, knee_sum, tau_xk, rc, msg = out
    assert (int(n), name, int(kind)) == (9, "xk", 2)
    assert float(tau_knee) == pytest.approx(float(knee_sum), rel=1e-12, abs=1e-12)
    assert float(tau_xk) != 0.0                           # the new tendon is taut and counted
    assert int(rc) < 0 and msg.startswith("xk.k:")        # set-up names it
