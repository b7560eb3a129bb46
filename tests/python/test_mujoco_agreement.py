"""Dynamic agreement of our simulator and MuJoCo on the exported model (issue 21;
benchmarks/mujoco_agreement.py, docs/mujoco.md "Dynamic agreement").

Runs 1 and 2 in the air (trunk held) for 2 s under the same voltages (our built-in PD run's,
held over each 1 ms control period in both engines), the losses equal in both (efficiency 1,
no winding band, no Coulomb friction): ours at rtol 1e-8, MuJoCo's RK4 at 10 us through
mujoco.rollout. The issue's bounds: joint angles within 1e-3 rad RMS, consumed energy within
0.5 %. Measured 5.0e-8 rad and 8e-7 (run 1), 3.4e-9 rad and < 1e-6 (run 2): the test also
holds a bound 100x below the issue's (1e-5 rad, 5e-5), which any modelling difference (a wrong
sign, a missed armature, a back-EMF constant off by the k_t/k_v 0.08 %) would break. About 4 s
per run on this machine."""
import importlib.util
import pathlib

import numpy as np
import pytest

pytest.importorskip("mujoco")

_path = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "mujoco_agreement.py"
_spec = importlib.util.spec_from_file_location("mujoco_agreement", _path)
A = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(A)


@pytest.mark.parametrize("run", (1, 2))
def test_runs_in_the_air_agree(run):
    r = A.agreement(run)
    assert r["rms"] < 1e-3 and r["energy_rel"] < 5e-3  # the bounds
    assert r["rms"] < 1e-5 and r["energy_rel"] < 5e-5, r  # what is measured, with margin
    assert np.ptp(r["q_ours"], axis=0).min() > 0.1  # every joint moves (not a trivial rest)
