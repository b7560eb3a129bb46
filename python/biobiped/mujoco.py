"""Export a simulator model to MuJoCo's MJCF, and map states between the two engines.

The optional bridge to MuJoCo (docs/mujoco.md). :func:`export` writes the MJCF of a
:class:`biobiped.SimConfig` as a string and needs only the standard library; :func:`load`,
:func:`set_state` and the identities of ``tests/python/test_mujoco.py`` need the ``mujoco``
package (``pip install "biobiped[mujoco]"``). ``import biobiped`` never imports this module,
and this module imports ``mujoco`` only inside the functions that need it.

What the export writes (every element named; the plane of the model is MuJoCo's x-z plane, our
x forward and y up are MuJoCo's x and z, our +z out of the page is MuJoCo's -y, so every hinge
turns about (0, -1, 0) and a positive angle is counter-clockwise as in docs/conventions.md):

- bodies ``trunk``, ``{leg}_thigh``, ``{leg}_shank``, ``{leg}_foot`` (leg ``left`` = leg 0,
  ``right`` = leg 1) with their mass, centre of mass and inertia (the planar inertia about the
  hinge axis; the two others equal to it, which no planar motion reads);
- the trunk's coordinates as MuJoCo joints: none when fixed, a vertical slide ``root_z`` on the
  guide, slides ``root_z``, ``root_x`` and a hinge ``root_pitch`` when planar, the slides on
  the boom;
- hinges ``{leg}_{joint}`` with damping, friction loss and range;
- heel and toe as sites ``{leg}_heel``/``{leg}_toe`` and small spheres on a ground plane
  lowered by their radius, so that a sphere touches it when our point does;
- the structures: the b-SEA as a fixed tendon ``{leg}_glil`` = theta - q (stiffness and
  damping: both directions); every tendon as a spatial tendon ``{leg}_{name}`` through sites
  with ``springlength="0 L0"`` (MuJoCo's cable: it only pulls), biarticular ones from the
  proximal segment of joint 1 to the distal segment of joint 2;
- the motors: a rotor joint ``{leg}_{joint}_rotor`` in a massless body with the rotor inertia
  as armature, viscous damping and friction loss, and a ``general`` actuator
  ``{leg}_{joint}_motor`` whose control is the voltage [V]: force = k_t/R u - k_t k_v/R
  thetadot (eq. (1) without inductance; MuJoCo's ``dcmotor`` takes one constant
  K = sqrt(K_t K_e), which differs from ours when k_t != k_v).

The u-SEA (MuJoCo has no motor-wound rest length): its rotor is a slide joint whose coordinate
is the tendon length the pulley has wound, s = r_m theta, carrying the pulley-side site S
along the line through the fixed point P. The tendon runs S -> P -> A, so its length is
|s| + L(q) = r_m |theta| + L(q): eq. (4) exactly, for either sign of theta, with no
constraint and no per-step update. The rotor's armature is I_m / r_m^2, its damping d_m / r_m^2,
its friction loss c_m / r_m, and the actuator's gear 1 / r_m makes the actuator's length theta
and its force the torque. What is not exact is listed by :func:`export_notes`.

Motor modes (``motor_mode``): a ``none`` motor has no rotor joint and no actuator (its u-SEA's
pulley site is fixed at the anchor angle's wound length, its b-SEA a fixed tendon -q with rest
length -theta_a); a ``direct`` motor has no rotor body: its inertia is the joint's armature, its
damping and friction add to the joint's, and its actuator drives the joint (gear 1).
"""
from __future__ import annotations

import math
import warnings
import xml.sax.saxutils as _sax

import numpy as np

from .structures import STRUCTURES, KINDS, SPANS, MOTORS

__all__ = ["export", "save", "export_notes", "ExportWarning", "coordinates", "load", "set_state",
           "LEG_NAMES", "JOINT_NAMES", "SEGMENT_NAMES", "INSTALL_HINT"]

INSTALL_HINT = ('the MuJoCo bridge needs the mujoco package: pip install "biobiped[mujoco]"')
LEG_NAMES = ("left", "right")
JOINT_NAMES = ("hip", "knee", "ankle")
SEGMENT_NAMES = ("thigh", "shank", "foot")
#: The trunk's MuJoCo joints per trunk_mode (state order): (name, type, axis).
ROOT_JOINTS = {
    0: (),
    1: (("root_z", "slide", (0, 0, 1)),),
    2: (("root_z", "slide", (0, 0, 1)), ("root_x", "slide", (1, 0, 0)),
        ("root_pitch", "hinge", (0, -1, 0))),
    3: (("root_z", "slide", (0, 0, 1)), ("root_x", "slide", (1, 0, 0))),
}
HINGE_AXIS = (0, -1, 0)
#: Half the distance between the legs along MuJoCo's y [m]: only for the picture, since an
#: offset along the hinge axes changes nothing in the planar dynamics.
LEG_OFFSET = 0.06
#: Radius of the heel and toe spheres [m] (the ground plane is lowered by it).
CONTACT_RADIUS = 0.005
#: The ground's MuJoCo contact: solref (time constant, damping ratio), an assumed value
#: (docs/mujoco.md): MuJoCo's soft contact is not our Hunt-Crossley law and is not tuned to it.
CONTACT_SOLREF = (0.005, 1.0)


#: Mass [kg] and inertia [kg m^2] of the rotors' bodies: the reduced model's rotor has none
#: (its inertia is the joint's armature), but MuJoCo refuses a moving body lighter than
#: mjMINVAL (1e-15). 1e-14 kg at 0.6 m from a joint adds 4e-15 kg m^2 to the mass matrix,
#: 4e-12 of its smallest diagonal entry (docs/mujoco.md).
ROTOR_MASS = 1e-14


class ExportWarning(UserWarning):
    """A feature of the model that MuJoCo cannot express exactly: the message names it and
    says what the export wrote instead."""


def _need_mujoco():
    try:
        import mujoco
    except ImportError as e:
        raise ImportError(INSTALL_HINT) from e
    return mujoco


def _f(v) -> str:
    """A number as MJCF text that reads back bit for bit (repr of a float)."""
    return repr(float(v))


def _vec(*v) -> str:
    return " ".join(_f(x) for x in v)


def _p3(p) -> str:
    """A point (x, y) of the model's plane as an MJCF position (x, 0, y)."""
    return _vec(p[0], 0.0, p[1])


def _rotate(q, p):
    c, s = math.cos(q), math.sin(q)
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def _rest_length_mono(s):
    return float(np.hypot(*(np.asarray(s.fixed) - _rotate(s.q0, s.attach))))


def _rest_length_biart(s):
    a = _rotate(s.q0[0], s.offset) + _rotate(s.q0[0] + s.q0[1], s.attach)
    return float(np.hypot(*(np.asarray(s.fixed) - a)))


def _check_config(config):
    from .sim import SimConfig
    if not isinstance(config, SimConfig):
        raise TypeError(f"config: expected a biobiped.SimConfig, got {type(config).__name__}")
    if config.trunk_mode not in ROOT_JOINTS:
        raise ValueError(f"config.trunk_mode: {config.trunk_mode} is not a trunk mode "
                         f"(0 fixed, 1 vertical, 2 planar, 3 boom)")
    config._leg_tuples()  # the legs are biobiped.Leg (names the bad one)


def _usea_pulley(config, l, j):
    """The enabled u-SEA driven by motor j of leg l, or None."""
    for name in STRUCTURES:
        if KINDS[name] == "usea" and MOTORS[name] == JOINT_NAMES[j]:
            s = getattr(config.legs[l], name)
            if s is not None and s.r_m > 0:
                return name, s
    return None


#: motor_mode's values (docs/simulator.md, "Motors: sea, none, direct").
MOTOR_SEA, MOTOR_NONE, MOTOR_DIRECT = 0, 1, 2


def _motor_mode(config, l, j):
    """motor_mode of motor j of leg l: 0 sea (a rotor joint), 1 none (no rotor: its structure
    anchored at the rotor angle of the initial state), 2 direct (no rotor: an actuator on the
    joint, the rotor's inertia its armature)."""
    return int(np.asarray(config.motor_mode, dtype=float)[l][j])


def _winding(theta, band):
    """The u-SEA's wound length per unit r_m: |theta|, smoothed within the band (bbs_winding)."""
    a = abs(float(theta))
    if band <= 0 or a >= band:
        return a
    t = a / band
    return band * (0.375 + t * t * (0.75 - 0.125 * t * t))


def _anchor(config, l, j):
    """The rotor angle at which a motor without a motor (motor_mode none) anchors its
    structure: the initial state's (bb_sim_initial_state: the stretched posture's set-point)."""
    from .sim import initial_state
    x0, _ = initial_state(config)
    nq = len(ROOT_JOINTS[config.trunk_mode]) + 6
    return float(x0[2 * nq + 3 * l + j])


def coordinates(config):
    """How our state maps to the exported model's joints: a list of
    ``(state_index, joint_name, scale, kind)`` for every position coordinate (the trunk's,
    the joints', the rotors'), with ``qpos_mujoco = scale * x[state_index]`` and the same for
    the speeds (``state_index + nq`` for links, the rotor speed's index for rotors).
    ``kind`` is "link" or "rotor". A u-SEA's rotor coordinate is s = r_m theta (scale r_m)."""
    _check_config(config)
    mode = config.trunk_mode
    nt = len(ROOT_JOINTS[mode])
    nq = nt + 6
    out = [(i, ROOT_JOINTS[mode][i][0], 1.0, "link") for i in range(nt)]
    for l in range(2):
        for j in range(3):
            out.append((nt + 3 * l + j, f"{LEG_NAMES[l]}_{JOINT_NAMES[j]}", 1.0, "link"))
    for l in range(2):
        for j in range(3):
            if _motor_mode(config, l, j) != MOTOR_SEA:
                continue  # no rotor joint: none anchors its structure, direct is the joint's
            u = _usea_pulley(config, l, j)
            out.append((2 * nq + 3 * l + j, f"{LEG_NAMES[l]}_{JOINT_NAMES[j]}_rotor",
                        float(u[1].r_m) if u else 1.0, "rotor"))
    return out


def _band_error(config):
    """The largest difference between eq. (4)'s |theta| r_m and our smoothed winding over the
    band: 3/8 band r_m at theta = 0 (csrc/sim/bb_sim_internal.h, bbs_winding) [m]."""
    r = [s.r_m for l, leg in enumerate(config.legs) for n in STRUCTURES
         if KINDS[n] == "usea" and (s := getattr(leg, n)) is not None
         and _motor_mode(config, l, JOINT_NAMES.index(MOTORS[n])) == MOTOR_SEA]
    return 3.0 / 8.0 * float(config.winding_band) * max(r, default=0.0)


def export_notes(config):
    """What the export cannot express exactly for this model: a list of (feature, what the
    export does) pairs, empty when the exported dynamics is exactly ours (for the parts
    docs/mujoco.md lists)."""
    _check_config(config)
    notes = []
    eff = np.asarray(config.motor_efficiency)
    if np.any(eff != 1.0):
        notes.append(("motor_efficiency (the gearhead's efficiency, "
                      f"{'four-quadrant' if config.gear_model == 1 else 'as printed'} gear "
                      f"model, mu = {sorted(set(eff.ravel().tolist()))})",
                      "exported with efficiency 1: MuJoCo has no gear loss that depends on the "
                      "direction of the power; the rotor feels the tendon's whole force (a direct "
                      "motor's joint the motor's whole torque)"))
    if np.any(np.asarray(config.joint_coulomb) > 0) or np.any(np.asarray(config.motor_coulomb) > 0):
        notes.append(("joint_coulomb, motor_coulomb (Coulomb friction c tanh(v / "
                      f"{config.friction_speed:g} rad/s))",
                      "exported as frictionloss: MuJoCo's dry friction is a constraint "
                      "(exact stiction), not the smooth tanh"))
    if config.limits_enabled:
        notes.append(("limits_enabled (joint limits as spring-dampers)",
                      "exported as limited joints with solreflimit = (-stiffness, -damping): "
                      "MuJoCo's soft limit constraint, not the same force"))
    if config.winding_band > 0 and _band_error(config) > 0:
        notes.append((f"winding_band {config.winding_band:g} rad (the u-SEA's smooth winding "
                      "reversal about theta = 0)",
                      "exported as |theta| exactly: within the band the exported u-SEA tendon "
                      f"is shorter than ours, by up to 3/8 band r_m = {_band_error(config):.3g} m "
                      "at theta = 0, and exact for |theta| >= band"))
    if config.ground_enabled:
        notes.append(("ground (Hunt-Crossley normal force, tangential spring-damper in the "
                      "Coulomb cone)",
                      f"exported as MuJoCo's soft contact (solref {CONTACT_SOLREF}, friction "
                      f"{config.ground_friction:g}, elliptic cone): a different contact law, "
                      "not tuned to ours"))
    notes.append(("the control (PD law on the motor angle, the built-in motion, saturation "
                  "of the demand)",
                  "not exported: each actuator's control is its voltage, limited to "
                  f"+-{config.voltage_limit:g} V by ctrlrange; a controller writes data.ctrl"))
    return notes


def export(config, *, warn: bool = True) -> str:
    """The MJCF (a string) of a :class:`biobiped.SimConfig`: every trunk mode, any set of
    structures per leg. Features MuJoCo cannot express exactly (:func:`export_notes`) are
    written as comments at the top of the file and, with ``warn``, raised as
    :class:`ExportWarning`."""
    _check_config(config)
    c = config
    mode = c.trunk_mode
    notes = export_notes(c)
    if warn:
        for feature, what in notes:
            warnings.warn(f"{feature}: {what}", ExportWarning, stacklevel=2)
    L = []
    a = L.append
    exp = f"experiment {c.experiment}" if c.experiment is not None else "a custom model"
    a(f'<mujoco model="biobiped">')
    a(f"  <!-- Exported by biobiped.mujoco.export from {_sax.escape(exp)}, trunk_mode "
      f"{mode}. SI units, radians. docs/mujoco.md. -->")
    for feature, what in notes:
        a(f"  <!-- Not exact: {_sax.escape(feature)}: {_sax.escape(what)}. -->".replace("--", "- "))
    a('  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>')
    a(f'  <option gravity="0 0 {_f(-c.gravity)}" timestep="0.0005" integrator="implicitfast" '
      f'cone="elliptic"/>')
    a("  <default>")
    a('    <geom contype="0" conaffinity="0" rgba="0.7 0.7 0.75 1"/>')
    a('    <site size="0.004" rgba="0.9 0.3 0.1 1"/>')
    a('    <tendon width="0.002" rgba="0.1 0.4 0.9 1"/>')
    a("  </default>")
    a("  <visual><global offwidth=\"960\" offheight=\"720\"/></visual>")
    a("  <asset>")
    a('    <texture name="grid" type="2d" builtin="checker" rgb1="0.85 0.85 0.85" '
      'rgb2="0.7 0.7 0.7" width="64" height="64"/>')
    a('    <material name="grid" texture="grid" texrepeat="20 20"/>')
    a("  </asset>")
    a("  <worldbody>")
    a('    <light name="sun" pos="0 -2 3" dir="0 1 -1.2" directional="true"/>')
    if c.ground_enabled:
        sr = _vec(*CONTACT_SOLREF)
        a(f'    <geom name="ground" type="plane" size="5 5 0.1" pos="0 0 {_f(-CONTACT_RADIUS)}" '
          f'material="grid" contype="0" conaffinity="1" condim="3" '
          f'friction="{_f(c.ground_friction)} 0.005 0.0001" solref="{sr}"/>')
    else:
        a('    <geom name="floor" type="plane" size="5 5 0.1" pos="0 0 -1" material="grid"/>')
    trunk_pos = (0.0, 0.0, float(c.trunk_height)) if mode == 0 else (0.0, 0.0, 0.0)
    a(f'    <body name="trunk" pos="{_vec(*trunk_pos)}">')
    for name, jtype, axis in ROOT_JOINTS[mode]:
        a(f'      <joint name="{name}" type="{jtype}" axis="{_vec(*axis)}"/>')
    ti = float(c.trunk_inertia)
    a(f'      <inertial pos="{_p3(c.trunk_com)}" mass="{_f(c.trunk_mass)}" '
      f'diaginertia="{_vec(ti, ti, ti)}"/>')
    hz = max(abs(float(c.trunk_com[1])), 0.05)  # a box from the hip axis through the com
    a(f'      <geom name="trunk" type="box" size="0.05 {_f(LEG_OFFSET + 0.03)} {_f(hz)}" '
      f'pos="{_p3(c.trunk_com)}" rgba="0.5 0.55 0.6 0.6"/>')
    for l in range(2):
        _leg(a, c, l)
    a("    </body>")
    a("  </worldbody>")
    _tendons(a, c)
    _actuators(a, c)
    a("</mujoco>")
    return "\n".join(L) + "\n"


def _proximal_body(l, joint):
    """The body a joint's proximal frame is fixed to, and that frame's origin in it."""
    return "trunk" if joint == 0 else f"{LEG_NAMES[l]}_{SEGMENT_NAMES[joint - 1]}"


def _leg(a, c, l):
    leg = LEG_NAMES[l]
    y = LEG_OFFSET if l == 0 else -LEG_OFFSET
    lengths = (0.0, -float(c.thigh_length[l]), -float(c.shank_length[l]))
    ind = "      "
    # The trunk's parts of this leg: the hip's rotor and the fixed points of the structures
    # spanning the hip (RF, BF), on the leg's side.
    _motor_body(a, c, l, 0, ind, 0.0, y)
    _sites_on(a, c, l, -1, ind, y)
    for j in range(3):
        seg = SEGMENT_NAMES[j]
        pos = (0.0, y, 0.0) if j == 0 else (0.0, 0.0, lengths[j])
        a(f'{ind}<body name="{leg}_{seg}" pos="{_vec(*pos)}">')
        ind += "  "
        limited = "true" if c.limits_enabled else "false"
        extra = ""
        if c.limits_enabled:
            extra = f' solreflimit="{_vec(-c.limit_stiffness, -c.limit_damping)}"'
        damping, friction = float(c.joint_damping[l][j]), float(c.joint_coulomb[l][j])
        if _motor_mode(c, l, j) == MOTOR_DIRECT:
            # The rotor geared rigidly to the joint: its reflected inertia is the joint's
            # armature, its viscous and dry friction add to the joint's.
            damping += float(c.motor_damping[l][j])
            friction += float(c.motor_coulomb[l][j])
            extra += f' armature="{_f(c.motor_inertia[l][j])}"'
        a(f'{ind}<joint name="{leg}_{JOINT_NAMES[j]}" type="hinge" axis="{_vec(*HINGE_AXIS)}" '
          f'damping="{_f(damping)}" frictionloss="{_f(friction)}" '
          f'limited="{limited}" range="{_vec(c.limit_lo[l][j], c.limit_hi[l][j])}"{extra}/>')
        com = (c.seg_com_x[l][j], c.seg_com_y[l][j])
        ii = float(c.seg_inertia[l][j])
        a(f'{ind}<inertial pos="{_p3(com)}" mass="{_f(c.seg_mass[l][j])}" '
          f'diaginertia="{_vec(ii, ii, ii)}"/>')
        if j < 2:
            end = -float(c.thigh_length[l] if j == 0 else c.shank_length[l])
            a(f'{ind}<geom name="{leg}_{seg}" type="capsule" size="0.012" '
              f'fromto="0 0 0 0 0 {_f(end)}"/>')
        else:
            a(f'{ind}<geom name="{leg}_{seg}" type="capsule" size="0.008" '
              f'fromto="{_p3(c.heel[l])} {_p3(c.toe[l])}"/>')
            for cname, p in (("heel", c.heel[l]), ("toe", c.toe[l])):
                a(f'{ind}<site name="{leg}_{cname}" pos="{_p3(p)}" size="0.003"/>')
                if c.ground_enabled:
                    a(f'{ind}<geom name="{leg}_{cname}" type="sphere" '
                      f'size="{_f(CONTACT_RADIUS)}" pos="{_p3(p)}" contype="1" conaffinity="0" '
                      f'condim="3" rgba="0.2 0.2 0.2 1"/>')
        _sites_on(a, c, l, j, ind)
        _rotor_on(a, c, l, j, ind)
    for _ in range(3):
        ind = ind[:-2]
        a(f"{ind}</body>")


def _sites_on(a, c, l, body_seg, ind, y=0.0):
    """The structures' sites on segment body_seg (0 thigh, 1 shank, 2 foot; -1 the trunk, at
    the leg's offset y) of leg l."""
    leg = LEG_NAMES[l]
    for name in STRUCTURES:
        s = getattr(c.legs[l], name)
        kind = KINDS[name]
        if s is None or kind == "bsea":
            continue
        j1 = JOINT_NAMES.index(SPANS[name][0])
        j2 = JOINT_NAMES.index(SPANS[name][-1])
        # The fixed point P lies on the proximal segment of joint j1 (body j1 - 1, -1 the
        # trunk), in the frame of joint j1: the body's frame shifted to the joint.
        if body_seg == j1 - 1:
            off = 0.0 if j1 == 0 else -float(c.thigh_length[l] if j1 == 1 else c.shank_length[l])
            a(f'{ind}<site name="{leg}_{name}_fixed" '
              f'pos="{_vec(s.fixed[0], y, s.fixed[1] + off)}"/>')
        if body_seg == j2:
            a(f'{ind}<site name="{leg}_{name}_attach" pos="{_p3(s.attach)}"/>')


def _rotor_on(a, c, l, j, ind):
    """Segment j's rotor: the motor of the joint below it (a u-SEA's slide carries the pulley
    site on this segment, at the joint's fixed point P)."""
    jm = j + 1  # the joint below segment j
    if jm < 3:
        _motor_body(a, c, l, jm, ind, float(c.thigh_length[l] if jm == 1 else c.shank_length[l]))


def _motor_body(a, c, l, jm, ind, seg_len, y=0.0):
    """The rotor of motor jm of leg l in a body of ROTOR_MASS (its inertia is the joint's
    armature), on the proximal segment of joint jm, whose length is seg_len."""
    leg = LEG_NAMES[l]
    name = f"{leg}_{JOINT_NAMES[jm]}_rotor"
    im, dm, cm = (float(c.motor_inertia[l][jm]), float(c.motor_damping[l][jm]),
                  float(c.motor_coulomb[l][jm]))
    u = _usea_pulley(c, l, jm)
    mode = _motor_mode(c, l, jm)
    if mode == MOTOR_DIRECT:
        return  # the joint's armature and actuator (_leg, _actuators)
    if mode == MOTOR_NONE:
        # No rotor: a u-SEA's pulley-side site is fixed where the anchor angle's wound length
        # puts it (a b-SEA's anchor is the fixed tendon's spring length, _tendons).
        if u is not None and jm > 0:
            sname, s = u
            w = _winding(_anchor(c, l, jm), float(c.winding_band)) * float(s.r_m)
            P = np.array([s.fixed[0], s.fixed[1] - seg_len])
            d = np.asarray(s.fixed) - _rotate(s.q0, s.attach)
            d = d / np.hypot(*d)
            a(f'{ind}<site name="{leg}_{sname}_pulley" pos="{_p3(P + w * d)}" size="0.006" '
              f'rgba="0.5 0.5 0.5 1"/>')
        return
    if u is None or jm == 0:
        pos = (0.0, y, -seg_len)
        a(f'{ind}<body name="{name}" pos="{_vec(*pos)}">')
        a(f'{ind}  <inertial pos="0 0 0" mass="{_f(ROTOR_MASS)}" diaginertia="{_vec(*[ROTOR_MASS] * 3)}"/>')
        a(f'{ind}  <joint name="{name}" type="hinge" axis="{_vec(*HINGE_AXIS)}" '
          f'armature="{_f(im)}" damping="{_f(dm)}" frictionloss="{_f(cm)}" limited="false"/>')
        a(f"{ind}</body>")
        return
    sname, s = u
    r = float(s.r_m)
    # The slide runs along the tendon's line through P, away from A at the rest angle.
    P = np.array([s.fixed[0], s.fixed[1] - seg_len])
    d = np.asarray(s.fixed) - _rotate(s.q0, s.attach)
    d = d / np.hypot(*d)
    a(f'{ind}<body name="{name}" pos="{_p3(P)}">')
    a(f'{ind}  <inertial pos="0 0 0" mass="{_f(ROTOR_MASS)}" diaginertia="{_vec(*[ROTOR_MASS] * 3)}"/>')
    a(f'{ind}  <joint name="{name}" type="slide" axis="{_vec(d[0], 0.0, d[1])}" '
      f'armature="{_f(im / r ** 2)}" damping="{_f(dm / r ** 2)}" frictionloss="{_f(cm / r)}" '
      f'limited="false"/>')
    a(f'{ind}  <site name="{leg}_{sname}_pulley" pos="0 0 0" size="0.006" rgba="0.1 0.7 0.2 1"/>')
    a(f"{ind}</body>")


def _pulley_wound(c, l, name):
    """A u-SEA without a motor has its pulley site only where the anchor has wound some
    length (at zero the site would coincide with P, a zero-length segment)."""
    s = getattr(c.legs[l], name)
    j = JOINT_NAMES.index(MOTORS[name])
    return s.r_m > 0 and _winding(_anchor(c, l, j), float(c.winding_band)) * float(s.r_m) > 0


def _tendons(a, c):
    a("  <tendon>")
    for l in range(2):
        leg = LEG_NAMES[l]
        for name in STRUCTURES:
            s = getattr(c.legs[l], name)
            if s is None:
                continue
            kind = KINDS[name]
            if kind == "bsea":
                j = JOINT_NAMES.index(SPANS[name][0])
                none = _motor_mode(c, l, j) == MOTOR_NONE
                # With no motor the rotor side is the anchor angle: length -q, rest -theta_a.
                rest = -_anchor(c, l, j) if none else 0.0
                a(f'    <fixed name="{leg}_{name}" stiffness="{_f(s.k)}" damping="{_f(s.d)}" '
                  f'springlength="{_f(rest)}">')
                if not none:
                    a(f'      <joint joint="{leg}_{JOINT_NAMES[j]}_rotor" coef="1"/>')
                a(f'      <joint joint="{leg}_{JOINT_NAMES[j]}" coef="-1"/>')
                a("    </fixed>")
                continue
            L0 = _rest_length_biart(s) if kind == "biarticular" else _rest_length_mono(s)
            a(f'    <spatial name="{leg}_{name}" stiffness="{_f(s.k)}" '
              f'springlength="0 {_f(L0)}">')
            if kind == "usea" and (_motor_mode(c, l, JOINT_NAMES.index(MOTORS[name])) == MOTOR_SEA
                                   or _pulley_wound(c, l, name)):
                a(f'      <site site="{leg}_{name}_pulley"/>')
            a(f'      <site site="{leg}_{name}_fixed"/>')
            a(f'      <site site="{leg}_{name}_attach"/>')
            a("    </spatial>")
    a("  </tendon>")


def _actuators(a, c):
    a("  <actuator>")
    for l in range(2):
        for j in range(3):
            R, kt, kv = (float(c.motor_resistance[l][j]), float(c.motor_kt[l][j]),
                         float(c.motor_kv[l][j]))
            mode = _motor_mode(c, l, j)
            if mode == MOTOR_NONE:
                continue
            u = _usea_pulley(c, l, j)
            gear = 1.0 / float(u[1].r_m) if (u is not None and j > 0) else 1.0
            name = f"{LEG_NAMES[l]}_{JOINT_NAMES[j]}"
            target = name if mode == MOTOR_DIRECT else f"{name}_rotor"
            a(f'    <general name="{name}_motor" joint="{target}" gear="{_f(gear)}" '
              f'ctrllimited="true" ctrlrange="{_vec(-c.voltage_limit, c.voltage_limit)}" '
              f'gainprm="{_f(kt / R)}" biastype="affine" biasprm="0 0 {_f(-kt * kv / R)}"/>')
    a("  </actuator>")


def save(config, path, *, warn: bool = True):
    """Write the MJCF of ``config`` to ``path``. Raises OSError naming ``path`` if it cannot be
    written (a missing folder, no permission)."""
    import os
    xml = export(config, warn=warn)
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"path: the folder {folder!r} does not exist")
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(xml)
    except OSError as e:
        raise type(e)(f"path: cannot write {os.fspath(path)!r}: {e.strerror}") from None
    return path


def load(config):
    """The exported model compiled by MuJoCo (an ``mujoco.MjModel``)."""
    mujoco = _need_mujoco()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExportWarning)
        xml = export(config)
    return mujoco.MjModel.from_xml_string(xml)


def set_state(config, model, data, x):
    """Write our state x (``biobiped.sim.initial_state``'s layout) into ``data.qpos`` and
    ``data.qvel`` of the exported model (the contact deflections have no MuJoCo state)."""
    x = np.asarray(x, dtype=float)
    nt = len(ROOT_JOINTS[config.trunk_mode])
    nq = nt + 6
    for i, name, scale, kind in coordinates(config):
        jnt = model.joint(name)
        vi = i + nq if kind == "link" else i + 6
        data.qpos[jnt.qposadr[0]] = scale * x[i]
        data.qvel[jnt.dofadr[0]] = scale * x[vi]
