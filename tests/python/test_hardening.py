"""Issue 19's reproducers for the extension and the step API: each one a clear error or a
correct result (the calibration's, the batches' and the CLI's are in test_hardening_*.py)."""
import numpy as np
import pytest

import biobiped
from biobiped import presets


@pytest.mark.parametrize("value", [[0.0] * 4, (0.0,) * 4, 1.0, "abc", None])
def test_out_holding_a_non_array_is_a_type_error(value):
    # segfaulted: check_overlaps read the object as an array before it was checked
    with pytest.raises(TypeError, match=r"out\['tau_joint'\]: expected a numpy array"):
        presets.vas().evaluate(np.linspace(-1, 0, 4), 1.0, out={"tau_joint": value})


def test_out_non_array_beside_an_array():
    good = np.empty(4)
    with pytest.raises(TypeError, match=r"out\['tau_joint'\]"):
        presets.vas().evaluate(np.linspace(-1, 0, 4), 1.0,
                               out={"force": good, "tau_joint": [0.0] * 4})
