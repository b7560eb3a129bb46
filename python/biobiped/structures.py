"""The four actuator models and a leg that combines them.

Every class wraps a C structure of libbiobiped: parameters are validated when set (a bad value
raises ``ValueError`` naming the parameter and leaves the object unchanged), and ``evaluate``
runs the C kernel over numpy-broadcast inputs with the GIL released.

Units are SI throughout (m, rad, N, N m, N/m); frames and signs follow docs/conventions.md:
angles counter-clockwise positive about +z, a joint angle is the rotation of the distal segment
relative to the proximal one, and a joint torque is the generalized force ``-dV/dq``.
"""
from __future__ import annotations

import inspect

import numpy as np

from . import _core

#: The C library's table of structures (BB_STRUCTURES in include/biobiped/leg.h), one row per
#: structure: (name, kind, joint indices spanned, motor joint or None, description). Everything
#: below that lists structures is built from it.
_TABLE = _core.structure_table()

#: The joints, in the C library's order.
JOINTS = ("hip", "knee", "ankle")

#: Structure names in the C library's order (hip b-SEA, knee and ankle u-SEAs, passive knee
#: and ankle flexors, biarticular GAS, RF, BF).
STRUCTURES = tuple(row[0] for row in _TABLE)

#: The joints each structure spans (proximal first).
SPANS = {row[0]: tuple(JOINTS[j] for j in row[2]) for row in _TABLE}

#: Each structure's kind: "bsea", "usea", "passive" or "biarticular".
KINDS = {row[0]: row[1] for row in _TABLE}

#: The joint whose motor drives each structure, None for a passive one.
MOTORS = {row[0]: None if row[3] is None else JOINTS[row[3]] for row in _TABLE}

#: One phrase describing each structure.
DESCRIPTIONS = {row[0]: row[4] for row in _TABLE}


def _as_real(name, value):
    """``value`` as a float64 array, with a TypeError naming ``name`` for anything that is not
    real numbers (strings, complex numbers, None), as the structures' evaluate() does."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name}: expected real numbers (a float, an int or an array of them), "
                        f"got {type(value).__name__} ({e})") from None
    if a.dtype.kind in "biuf":
        return a.astype(float, copy=False)
    if a.dtype.kind == "O":
        try:
            return a.astype(float)
        except (TypeError, ValueError) as e:
            raise TypeError(f"{name}: expected real numbers (a float, an int or an array of "
                            f"them), got {type(value).__name__} ({e})") from None
    raise TypeError(f"{name}: expected real numbers (a float, an int or an array of them), got "
                    f"{type(value).__name__} of dtype {a.dtype}")


class _Params:
    """Shared behaviour: params(), replace(), equality, repr and pickling."""

    _fields: tuple = ()

    def params(self) -> dict:
        """The constructor arguments as a dict (SI units)."""
        return {name: getattr(self, name) for name in self._fields}

    def replace(self, **changes):
        """A copy with some parameters changed, validated like the constructor."""
        unknown = set(changes) - set(self._fields)
        if unknown:
            raise TypeError(f"{type(self).__name__}.replace: unknown parameter(s) "
                            f"{sorted(unknown)}; parameters are {list(self._fields)}")
        p = self.params()
        p.update(changes)
        return type(self)(**p)

    def __reduce__(self):
        return (_rebuild, (type(self), self.params()))

    def __eq__(self, other):
        if type(other) is not type(self):
            return NotImplemented
        return self.params() == other.params()

    __hash__ = None

    def __repr__(self):
        def fmt(v):
            if isinstance(v, tuple):
                return "(" + ", ".join(f"{x:.6g}" for x in v) + ")"
            return f"{v:.6g}"
        args = ", ".join(f"{k}={fmt(v)}" for k, v in self.params().items())
        return f"{type(self).__name__}({args})"


def _rebuild(cls, params):
    return cls(**params)


class BSEA(_Params, _core._BSEA):
    """Bidirectional series-elastic actuator (hip IL-GL), eq. (3).

    ``tau_joint = k (theta - q) + d (thetadot - qdot)`` and the same torque acts on the motor.

    Parameters
    ----------
    k : float
        Torsional stiffness [N m/rad], 0 to 1e9.
    d : float
        Torsional damping [N m s/rad], 0 to 1e6.

    ``evaluate(q, theta, qdot=0, thetadot=0, *, outputs=None, out=None)`` broadcasts like
    numpy and returns ``tau_joint, tau_motor, dtau_joint_dq, dtau_joint_dtheta``.
    """

    _fields = ("k", "d")


class USEA(_Params, _core._Mono):
    """Unidirectional series-elastic actuator (knee VAS, ankle SOL), eq. (4)-(10).

    A motor winds a tendon with a built-in spring onto a pulley of radius ``r_m``; the tendon
    runs from the fixed point ``fixed`` on the proximal segment to the attachment ``attach`` on
    the distal one. Elongation ``dl = L(q) - L(q0) + |theta| r_m``; the tendon only pulls.

    Parameters
    ----------
    k : float
        Spring stiffness [N/m], 0 to 1e9.
    r_m : float
        Pulley radius [m], 0 to 1.
    fixed : (float, float)
        Fixed point P, proximal joint frame [m], at most 10 m from the joint axis.
    attach : (float, float)
        Attachment point a, distal joint frame [m], at most 10 m from the joint axis; the
        tendon must stay at least 1e-7 m long, ``||fixed| - |attach|| >= 1e-7``.
    q0 : float
        Rest angle [rad], -2 pi to 2 pi: the spring is at rest at ``q = q0, theta = 0``.

    ``evaluate(q, theta)`` broadcasts like numpy and returns an :class:`Evaluation` with
    ``length, elongation, force, lever, moment_arm, tau_joint, tau_motor, dtau_joint_dq,
    dtau_joint_dtheta, dtau_motor_dq, dtau_motor_dtheta`` (and ``lever_vector`` on request).
    ``lever`` is the lever length ``|p_lever|`` [m], also available under its clear name
    ``lever_length`` (the C library's ``lever`` is the vector, ``lever_vector`` here).
    ``outputs=`` selects outputs by name; ``out=`` maps names to arrays to write into.
    """

    _fields = ("k", "r_m", "fixed", "attach", "q0")


class Passive(_Params, _core._Mono):
    """Monoarticular passive tendon (knee PL, ankle TA), eq. (11).

    Like :class:`USEA` without the motor: ``dl = L(q) - L(q0)``.

    Parameters
    ----------
    k : float
        Spring stiffness [N/m], 0 to 1e9.
    fixed, attach : (float, float)
        Fixed point on the proximal and attachment on the distal segment [m], each at most
        10 m from the joint axis, ``||fixed| - |attach|| >= 1e-7``.
    q0 : float
        Rest angle [rad], -2 pi to 2 pi.

    ``evaluate(q)`` returns ``length, elongation, force, lever, moment_arm, tau_joint,
    dtau_joint_dq`` (and ``lever_vector`` or ``lever_length``, the same as ``lever``, on
    request).
    """

    _fields = ("k", "fixed", "attach", "q0")

    def __init__(self, k, fixed, attach, q0):
        _core._Mono.__init__(self, k, 0.0, fixed, attach, q0, passive=True)


class Biarticular(_Params, _core._Biart):
    """Biarticular passive tendon (GAS, RF, BF) across joint 1 (proximal) and joint 2.

    ``A(q1, q2) = R(q1) offset + R(q1 + q2) attach``, ``l = fixed - A``,
    ``dl = |l(q1, q2)| - |l(q10, q20)|``, eq. (12)-(19).

    Parameters
    ----------
    k : float
        Spring stiffness [N/m], 0 to 1e9.
    fixed : (float, float)
        Fixed point on the proximal segment of joint 1, joint-1 frame [m].
    offset : (float, float)
        Position of joint 2 in the middle segment's frame [m].
    attach : (float, float)
        Attachment on the distal segment, joint-2 frame [m].
    q0 : (float, float)
        Rest angles (q10, q20) [rad], each -2 pi to 2 pi.

    ``fixed``, ``offset`` and ``attach`` are each at most 10 m long, and the tendon's shortest
    length over all joint angles must be at least 1e-7 m (docs/parameters.md, "Valid ranges").

    ``evaluate(q1, q2)`` returns ``length, elongation, force`` (broadcast shape) and
    ``lever`` (lever lengths; ``lever_length`` on request is the same), ``moment_arm``,
    ``tau_joint`` (shape + (2,), joint 1 then joint 2) and ``stiffness``
    (shape + (2, 2), ``stiffness[..., i, j] = d tau_i / d q_j``).
    """

    _fields = ("k", "fixed", "offset", "attach", "q0")


#: The class of each kind, and of each structure.
_KIND_CLASS = {"bsea": BSEA, "usea": USEA, "passive": Passive, "biarticular": Biarticular}
_TYPES = {name: _KIND_CLASS[kind] for name, kind in KINDS.items()}


def _leg_doc():
    """Leg's docstring, with the parameters listed from the structure table."""
    lines = []
    for name in STRUCTURES:
        motor = MOTORS[name]
        lines.append(f"    {name} : {_TYPES[name].__name__}, optional\n        "
                     f"{DESCRIPTIONS[name][0].upper()}{DESCRIPTIONS[name][1:]}"
                     + (f"; driven by the {motor} motor." if motor else "."))
    return "\n".join(lines)


class Leg:
    """A three-segmented leg: any subset of the eight structures, eq. (24)-(26).

    Parameters
    ----------
{params}

    Structures left out (None) contribute nothing. The attributes of the same names hold the
    structure objects; assigning to them is allowed. The parameters, in this order, are
    :data:`STRUCTURES`.
    """

    def __init__(self, *args, **structures):
        if len(args) > len(STRUCTURES):
            raise TypeError(f"Leg() takes at most {len(STRUCTURES)} positional arguments "
                            f"({len(args)} given)")
        values = dict(zip(STRUCTURES, args))
        for name, value in structures.items():
            if name not in _TYPES:
                raise TypeError(f"Leg() got an unexpected keyword argument {name!r}")
            if name in values:
                raise TypeError(f"Leg() got multiple values for argument {name!r}")
            values[name] = value
        for name in STRUCTURES:
            setattr(self, name, values.get(name))

    def __setattr__(self, name, value):
        if name in _TYPES and value is not None and not isinstance(value, _TYPES[name]):
            raise TypeError(f"Leg.{name}: expected a {_TYPES[name].__name__} or None, "
                            f"got {type(value).__name__}")
        object.__setattr__(self, name, value)

    @property
    def structures(self) -> dict:
        """The attached structures, name -> object."""
        return {n: getattr(self, n) for n in STRUCTURES if getattr(self, n) is not None}

    def _tuple(self):
        return tuple(getattr(self, n) for n in STRUCTURES)

    def evaluate(self, q, theta, qdot=None, thetadot=None):
        """Joint output torques at joint angles ``q`` and motor angles ``theta``.

        ``q`` and ``theta`` have shape ``(..., 3)`` (hip, knee, ankle) and broadcast against
        each other; ``qdot`` and ``thetadot`` (same shape, optional) only enter the b-SEA
        damping. Returns an :class:`Evaluation` with

        - ``tau_joint``, ``tau_motor``: shape ``(..., 3)`` [N m];
        - ``jacobian``, ``motor_jacobian``: ``(..., 3, 6)``, the derivatives of the joint and
          motor torques with respect to ``(q_hip, q_knee, q_ankle, theta_hip, theta_knee,
          theta_ankle)`` [N m/rad];
        - ``stiffness_sum``: ``(..., 3)``, the paper's output stiffness (22)-(23), the row sums
          of ``jacobian``;
        - ``tau_structure``: ``(..., n, 2)``, each structure's torque on its proximal and
          distal joint (n = 8 structures, order :data:`STRUCTURES`); ``tau_structure_motor``
          ``(..., n)``; ``force`` ``(..., n)``, each tendon's force [N].
        """
        arrays = [_as_real("q", q), _as_real("theta", theta)]
        for name, v in (("qdot", qdot), ("thetadot", thetadot)):
            arrays.append(None if v is None else _as_real(name, v))
        present = [a for a in arrays if a is not None]
        for name, a in zip(("q", "theta", "qdot", "thetadot"), arrays):
            if a is not None and (a.ndim == 0 or a.shape[-1] != 3):
                raise ValueError(f"{name}: the last axis must have length 3 (hip, knee, ankle), "
                                 f"got shape {a.shape}")
        try:
            shape = np.broadcast_shapes(*(a.shape for a in present))
        except ValueError:
            raise ValueError("q, theta, qdot, thetadot: shapes "
                             f"{[a.shape for a in present]} cannot be broadcast") from None
        full = [None if a is None else np.ascontiguousarray(np.broadcast_to(a, shape))
                for a in arrays]
        return _core.leg_eval(self._tuple(), *full)

    def setpoint(self, joint, q, tau=0.0) -> float:
        """The motor angle [rad] at which the structures spanning ``joint`` produce the output
        torque ``tau`` [N m] at joint angles ``q`` = (hip, knee, ankle) [rad].

        ``joint`` is ``"hip"``, ``"knee"``, ``"ankle"`` or 0..2. With ``tau = 0`` and nothing
        else acting on a knee or ankle, it is the angle at which the u-SEA's tendon just
        becomes taut: the paper's "equilibrium length of the tendon". Raises ``ValueError``
        when the motor cannot produce the torque (a tendon only pulls).
        """
        if isinstance(joint, str):
            if joint not in JOINTS:
                raise ValueError(f"joint: expected one of {JOINTS}, got {joint!r}")
            joint = JOINTS.index(joint)
        return _core.leg_setpoint(self._tuple(), int(joint), q, float(tau))

    def __repr__(self):
        inner = ", ".join(f"{n}={s!r}" for n, s in self.structures.items())
        return f"Leg({inner})"


Leg.__doc__ = Leg.__doc__.replace("{params}", _leg_doc())
Leg.__init__.__signature__ = inspect.Signature(
    [inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD)]
    + [inspect.Parameter(n, inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None)
       for n in STRUCTURES])
