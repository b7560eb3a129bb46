"""Model files: a robot described in JSON (docs/model-format.md; schema models/schema.json).

>>> import biobiped
>>> m = biobiped.load_model("models/biobiped1.json", variant="run3")  # Table III's run 3
>>> m.kp[:, 0]                   # every parameter is an attribute, as in a SimConfig ...
>>> m.legs[0].vas = m.legs[0].vas.replace(k=12000.0)    # ... and so is every structure
>>> m.save("my_biped.json")      # a file that loads back to the same model, bit for bit
>>> res = biobiped.simulate(m, duration=5.0)

A :class:`Model` is a :class:`biobiped.SimConfig` (everything that takes one takes a Model)
that also carries the file's names (legs, segments, joints, structures, motors), the motors'
gear ratios and the bodies' reaches, so that :meth:`Model.save` writes them back. The C loader
(include/biobiped/model.h) validates the whole file once; a bad file raises ValueError with the
JSON path and the rule, e.g. ``legs[0].structures[3].attach: expected 2 numbers, got 3``.
"""
from __future__ import annotations

import copy
import json
import os

from . import _core
from .sim import SimConfig

__all__ = ["Model", "load_model", "MODELS", "models_dir"]


def models_dir() -> str:
    """The folder of the model files shipped with the package (biobiped1.json, schema.json)."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "models")


#: The shipped models by name -> file path.
MODELS = {name: os.path.join(models_dir(), name + ".json") for name in (
    "biobiped1", "biobiped1_no_ankle_motors", "biobiped1_rigid", "biobiped1_planar")}


def _legs(leg_dicts):
    """biobiped.Leg objects from the C legs' dicts (presets' format: attached ones only)."""
    from .presets import _build
    from .structures import Leg
    return [Leg(**{name: _build(name, d[name]) for name in d["enabled"]}) for d in leg_dicts]


class Model(SimConfig):
    """A simulation model read from a model file (:func:`load_model`), editable like a
    :class:`biobiped.SimConfig`: the fields as attributes, ``legs`` with their structures.

    ``name``, ``variant`` and ``path`` say where it came from; ``names`` gives the file's names,
    gear ratios and reaches. :meth:`to_dict` and :meth:`to_json` give the model file of the
    current values, :meth:`save` writes it. A structure the file declares but disables is not
    kept (a :class:`biobiped.Leg` holds the attached ones), so a saved model lists only the
    attached structures; it loads to the same model.
    """

    def __init__(self, fields: dict, legs, info: bytes = None, *, variant: str = None,
                 path: str = None, experiment: int = None):
        super().__init__(fields, legs, experiment)
        object.__setattr__(self, "_info", info)
        object.__setattr__(self, "variant", variant)
        object.__setattr__(self, "path", path)

    @property
    def names(self) -> dict:
        """The file's names: the model's ``name`` and ``description``, ``root_reach`` and per
        leg its ``name``, ``mirror`` (index or -1), ``segments``, ``joints``, ``structures`` (in
        :data:`biobiped.STRUCTURES` order, "" where not declared), ``motors`` (per joint),
        ``gear_ratio`` and ``reach``; None for a model made in code."""
        return None if self._info is None else _core.model_info(self._info)

    @property
    def name(self) -> str:
        n = self.names
        return n["name"] if n else "model"

    def to_json(self) -> str:
        """The model file of the current values (JSON text). Doubles are written with the
        fewest digits that read back to the same bits."""
        return _core.model_save(self._c_fields(), self._leg_tuples(), self._info)

    def to_dict(self) -> dict:
        """The model file as a dict (``json.loads(self.to_json())``)."""
        return json.loads(self.to_json())

    def save(self, path) -> None:
        """Write the model file to ``path``; :func:`load_model` reads it back bit for bit."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.to_json())
            f.write("\n")

    def copy(self) -> "Model":
        return copy.deepcopy(self)

    def __reduce__(self):
        return (_rebuild_model, (self.fields(), list(self.legs), self._info, self.variant,
                                 self.path, self.experiment))

    def __deepcopy__(self, memo):
        return _rebuild_model(copy.deepcopy(self._fields, memo), copy.deepcopy(self.legs, memo),
                              self._info, self.variant, self.path, self.experiment)

    def __repr__(self):
        v = f", variant {self.variant}" if self.variant else ""
        mode = "vertical guide" if self.trunk_mode == 1 else "held fixed"
        ground = "ground" if self.ground_enabled else "no ground"
        s = ", ".join(self.legs[0].structures)
        return f"Model({self.name}{v}: trunk {mode}, {ground}, structures {s})"


def _rebuild_model(fields, legs, info, variant, path, experiment):
    return Model(fields, legs, info, variant=variant, path=path, experiment=experiment)


def load_model(path=None, variant: str = None, *, text=None) -> Model:
    """The model of a model file: ``path`` (a file, or a shipped model's name from
    :data:`MODELS`, e.g. "biobiped1"), or ``text`` (the JSON itself, str or bytes).
    ``variant`` applies one of the file's named variants (BioBiped1's "run0" to "run4", Table
    III's runs). Raises ValueError naming the JSON path and the rule for any bad file (nothing
    is simulated first), FileNotFoundError for a missing file."""
    if (path is None) == (text is None):
        raise TypeError("load_model: give a path or text=, not both")
    if variant is not None and not isinstance(variant, str):
        raise TypeError(f"variant: expected a variant name, got {type(variant).__name__}")
    if path is not None:
        path = MODELS.get(path, path) if isinstance(path, str) else path
        path = os.fspath(path)
        with open(path, "rb") as f:
            text = f.read()
    try:
        fields, legs, info = _core.model_load(text, variant)
    except ValueError as e:
        if path is None:
            raise
        raise ValueError(f"{path}: {e}") from None
    return Model(fields, _legs(legs), info, variant=variant, path=path)
