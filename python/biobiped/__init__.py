"""biobiped: analytic models and simulation of BioBiped's tendon-driven, series-elastic legs.

The actuator models of Radkhah, Lens and von Stryk (IROS 2012) in a C kernel with numpy
bindings:

- :class:`BSEA`, :class:`USEA`, :class:`Passive`, :class:`Biarticular`: the four structures;
  ``evaluate`` computes lengths, forces, lever arms, torques and their derivatives over
  numpy-broadcast configurations.
- :class:`Leg`: the joint output torques (24)-(26) of any set of structures.
- :mod:`biobiped.presets`: BioBiped1's documented defaults and Table III.
- :mod:`biobiped.curves`: characteristic curves and design-space sweeps as labelled arrays
  (the paper's Fig. 5 and 6); :mod:`biobiped.plot` draws them (matplotlib, imported on demand).
- :func:`experiment` and :func:`simulate` (:mod:`biobiped.sim`): the hopping experiments of the
  paper's Section V in the C simulator; :class:`Simulator` steps one yourself, with your
  own controller.
- :func:`simulate_many` and :func:`sweep_hop` (:mod:`biobiped.batch`): many runs at once, in
  C threads or on any executor (a Dask cluster too), and design-space sweeps with checkpoints.
- :mod:`biobiped.design`: design optimization on NLopt (curve fits, set-points, any problem).
- :func:`ablate` (:mod:`biobiped.ablation`): which structures are essential? Every subset of
  a set of structures through :func:`sweep_hop`, ranked (docs/ablation.md).
- :func:`load_model` and :class:`Model` (:mod:`biobiped.model`): a robot in a JSON model file
  (docs/model-format.md); BioBiped1 is ``models/biobiped1.json``.

Units are SI; conventions are in docs/conventions.md.
"""
from ._core import Evaluation, version as __version__
from .structures import BSEA, USEA, Passive, Biarticular, Leg, STRUCTURES, JOINTS, SPANS
from . import presets, curves, sim, design
from .sim import experiment, simulate, SimConfig, SimResult, SimulationError
from .simulator import Simulator
from .batch import simulate_many, sweep_hop
from .model import Model, load_model
from . import ablation
from .ablation import ablate

__all__ = ["BSEA", "USEA", "Passive", "Biarticular", "Leg", "Evaluation", "STRUCTURES",
           "JOINTS", "SPANS", "presets", "curves", "sim", "design", "experiment", "simulate",
           "SimConfig", "SimResult", "SimulationError", "Simulator", "simulate_many",
           "sweep_hop", "Model", "load_model", "ablation", "ablate"]
