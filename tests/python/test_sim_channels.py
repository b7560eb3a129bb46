"""The output channels are declared once, in C (BBS_CHANNELS in csrc/sim/bb_sim_output.c):
adding one is one line there. A copy of the library with one more line gets the channel's
name, its values and its place in the row; Python's arrays and shapes come from the C group
table, so they follow without an edit (issue 9: a channel touches 1 file, 2 when it needs a
quantity the evaluation does not keep yet, a field of bbs_eval in bb_sim_internal.h)."""
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import biobiped as bb
from biobiped import _core, sim

ROOT = pathlib.Path(__file__).parents[2]
LINE = ('  X(q_deg, "", "deg", JOINT, "joint angle in degrees", '
        'x[bbs_q(m, l, i)] * (180.0 / 3.14159265358979323846))')
PROGRAM = r"""
#include <stdio.h>
#include <biobiped/biobiped.h>
int main(void) {
  bb_sim_model m; bb_sim_data *d; double row[1024]; char name[64], msg[256];
  int i, n = bb_sim_nchannel(), iq = bb_sim_channel_find("q[1][knee]");
  int iqd = bb_sim_channel_find("q_deg[1][knee]");
  bb_sim_default(&m, 3, NULL, msg, sizeof msg);
  bb_sim_setup(&m, msg, sizeof msg);
  d = bb_sim_data_create(&m, msg, sizeof msg);
  bb_sim_step(&m, d, 0.1234);
  bb_sim_read(&m, d, row);
  for (i = n - 6; i < n; i++) {
    bb_sim_channel(i, name, sizeof name, NULL);
    printf("%s\n", name);
  }
  printf("%d %d %d %.17g %.17g\n", n, iqd, bb_sim_nchannel_group(), row[iq], row[iqd]);
  bb_sim_data_free(d);
  return 0;
}
"""


def test_one_line_adds_a_channel(tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("a C compiler is needed")
    for part in ("include", "csrc/core", "csrc/sim"):
        shutil.copytree(ROOT / part, tmp_path / part)
    table = tmp_path / "csrc/sim/bb_sim_output.c"
    text = table.read_text()
    last = "BB_SIM_BUDGET(BBS_BUDGET_CHANNEL, X)"  # the table's last line: the budget's channels
    assert text.count(last) == 1
    table.write_text(text.replace(last, last + " \\\n" + LINE))
    (tmp_path / "prog.c").write_text(PROGRAM)
    sources = sorted(str(p) for d in ("csrc/core", "csrc/sim") for p in (tmp_path / d).glob("*.c"))
    subprocess.run([cc, "-std=c99", "-O1", "-ffp-contract=off", "-DBB_NO_CLONES",
                    "-I", str(tmp_path / "include"), "-I", str(tmp_path / "csrc"),
                    *sources, str(tmp_path / "prog.c"), "-lm", "-o", str(tmp_path / "prog")],
                   check=True, capture_output=True)
    out = subprocess.run([str(tmp_path / "prog")], check=True, capture_output=True,
                         text=True).stdout.split("\n")
    n0 = len(sim.CHANNELS)
    assert out[:6] == [f"q_deg[{l}][{j}]" for l in (0, 1) for j in ("hip", "knee", "ankle")]
    n, iqd, ngroup, q, qdeg = out[6].split()
    assert int(n) == n0 + 6 and int(iqd) == n0 + 4 and int(ngroup) == len(sim.CHANNEL_GROUPS) + 1
    assert float(qdeg) == pytest.approx(np.degrees(float(q)), rel=1e-15)


def test_python_follows_the_c_table():
    groups = _core.sim_channel_groups()
    assert [g[0] for g in groups] == [sim.CHANNEL_GROUPS[a][0] for a in sim.CHANNEL_GROUPS]
    # The same table with one more group (as the library built above has it).
    n = len(sim.CHANNELS)
    table, aliases = sim._channel_groups(groups + [("q_deg", "", "deg", "joint angle in "
                                                    "degrees", 2, 3, n)])
    data = np.arange(3.0 * (n + 6)).reshape(3, n + 6)
    t, series = sim._split(data, table)
    assert series["q_deg"].shape == (3, 2, 3) and series["q_deg"][2, 1, 2] == data[2, n + 5]
    assert series["tau_proximal"].shape == (3, 2, len(bb.STRUCTURES)) and t.shape == (3,)
    assert aliases == sim.CHANNEL_ALIASES
