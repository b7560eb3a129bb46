"""Plots of hopping simulations, and a stick-figure animation (needs matplotlib).

Every function takes the :class:`~biobiped.SimResult` of :func:`biobiped.simulate` and draws its
arrays as they are (only converted to the paper's units: deg, N·m, N, V, J), so a figure shows
exactly the numbers the API gives. Each returns a matplotlib ``Figure`` (no pyplot, no display).

- :func:`angles`: joint angles with the two postures, motor angles with their set-points;
- :func:`torques`: each structure's torque on each joint, their sum, and the motor torques;
- :func:`grf`: ground reaction forces per contact point and in total, in N and body weights;
- :func:`voltage`: the motor voltages and the supply limit;
- :func:`energy_bars`: consumed energy per joint beside the paper's Table V;
- :func:`figures`: all of these for one run;
- :func:`pose` and :func:`animation`: the stick figure at one instant, or as a GIF;
- :func:`sweep_map`: a 2-D sweep of :func:`biobiped.sweep_hop` as a heat map.

``leg`` selects the left (0) or right (1) leg; ``window=(t0, t1)`` [s] draws part of a run.
``import biobiped`` does not import this module (nor matplotlib): ``from biobiped import
plot_hop``.
"""
from __future__ import annotations

import textwrap

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.figure import Figure

from . import hopping
from .curves import _Progress
from .structures import BSEA, JOINTS, SPANS, STRUCTURES, USEA

__all__ = ["angles", "torques", "grf", "voltage", "energy_bars", "figures", "pose",
           "animation", "sweep_map"]

LEGS = ("left", "right")
CONTACTS = ("heel", "toe")
#: Colours of the left and right leg in the stick figure, and of a loaded contact point.
LEG_COLOURS = ("tab:blue", "tab:orange")
CONTACT_COLOUR = "tab:red"


def _check_leg(leg):
    if leg not in (0, 1):
        raise ValueError(f"leg: expected 0 (left) or 1 (right), got {leg!r}")


def _span(result, window):
    """The samples of ``result`` inside ``window`` = (t0, t1) [s] (all when None)."""
    if window is None:
        return slice(None)
    t0, t1 = window
    if not t0 < t1:
        raise ValueError(f"window: expected (t0, t1) with t0 < t1 [s], got {window!r}")
    i0 = int(np.searchsorted(result.t, t0, side="left"))
    i1 = int(np.searchsorted(result.t, t1, side="right"))
    if i1 - i0 < 2:
        raise ValueError(f"window: {window!r} holds fewer than two samples of the run "
                         f"(t = {result.t[0]:g} .. {result.t[-1]:g} s)")
    return slice(i0, i1)


def _need_samples(result):
    if len(result.t) < 2:
        raise ValueError("result: has no time series (simulate with rate > 0)")


def _title(result, what, leg=None):
    n = result.config.experiment
    run = f"Experiment {n}" if n is not None else "Simulation"
    side = f", {LEGS[leg]} leg" if leg is not None else ""
    return f"{run}{side}: {what}"


def _grid(rows, cols, size):
    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    return fig, axes


def angles(result, leg=0, window=None):
    """Joint angles q (top row) with the stretched and bent postures the motors aim at, and
    motor angles theta with their desired trajectory theta_des (bottom row), per joint [deg]."""
    _check_leg(leg)
    _need_samples(result)
    s, cfg = _span(result, window), result.config
    t = result.t[s]
    fig, axes = _grid(2, 3, (13.0, 6.0))
    for j, joint in enumerate(JOINTS):
        top, bottom = axes[0, j], axes[1, j]
        top.plot(t, np.degrees(result.q[s, leg, j]), label="q")
        for posture, style in (("stretched", ":"), ("bent", "--")):
            value = getattr(cfg, f"posture_{posture}")[leg, j]
            top.axhline(np.degrees(value), color="0.4", linestyle=style, linewidth=1,
                        label=f"{posture} posture")
        bottom.plot(t, np.degrees(result.theta[s, leg, j]), label="θ")
        bottom.plot(t, np.degrees(result.theta_des[s, leg, j]), color="black", linestyle="--",
                    linewidth=1, label="θ desired")
        top.set_title(joint)
        top.set_ylabel("joint angle q [deg]")
        bottom.set_ylabel("motor angle θ [deg]")
    axes[0, 0].legend(fontsize="small")
    axes[1, 0].legend(fontsize="small")
    fig.suptitle(_title(result, "joint and motor angles", leg))
    return fig


def _joint_torques(result, leg):
    """(joint index, label, array over samples) of every attached structure's torque on each
    joint it spans: ``tau`` on the proximal joint, ``tau2`` on the distal one [N m]."""
    out = []
    for name in result.config.legs[leg].structures:
        k = STRUCTURES.index(name)
        for which, joint in enumerate(SPANS[name]):
            series = result.tau if which == 0 else result.tau2
            out.append((JOINTS.index(joint), name.upper(), series[:, leg, k]))
    return out


def _motor_structures(result, leg):
    """(joint index, name, equation) of the structures a motor drives: the b-SEA, whose motor
    torque is eq. (3), and the u-SEAs, eq. (10)."""
    out = []
    for name, structure in result.config.legs[leg].structures.items():
        if isinstance(structure, (BSEA, USEA)):
            out.append((JOINTS.index(SPANS[name][0]), name, 3 if isinstance(structure, BSEA)
                        else 10))
    return out


def torques(result, leg=0, window=None):
    """Top row: the torque of each attached structure on each joint it spans and their sum, the
    joint output torque (24)-(26); bottom row: the motor torque k_t i and the torque of the
    motor's structure as the paper defines it, eq. (3) for the b-SEA and (10) for the u-SEAs
    (opposite sign conventions, docs/conventions.md) [N·m]."""
    _check_leg(leg)
    _need_samples(result)
    s = _span(result, window)
    t = result.t[s]
    fig, axes = _grid(2, 3, (13.0, 6.0))
    for j, label, series in _joint_torques(result, leg):
        axes[0, j].plot(t, series[s], label=label)
    for j, name, eq in _motor_structures(result, leg):
        axes[1, j].plot(t, result.taum[s, leg, STRUCTURES.index(name)],
                        label=f"{name.upper()} τ_M ({eq})")
    for j, joint in enumerate(JOINTS):
        # The sum wide and pale beneath: where one structure acts alone, both stay visible.
        axes[0, j].plot(t, result.tau_joint[s, leg, j], color="0.7", linewidth=3.5, zorder=1,
                        label="sum")
        axes[1, j].plot(t, result.tau_m[s, leg, j], color="black", linewidth=1.2,
                        label="motor k_t i")
        axes[0, j].set_title(joint)
        axes[0, j].set_ylabel("joint torque [N·m]")
        axes[1, j].set_ylabel("motor torque [N·m]")
        for ax in axes[:, j]:
            ax.legend(fontsize="small")
    fig.suptitle(_title(result, "torques of the structures and the motors", leg))
    return fig


def grf(result, window=None):
    """Vertical (top) and horizontal (bottom) ground reaction force of each contact point of
    both legs and their total [N]; the right axis of the top panel is in body weights
    (:func:`biobiped.hopping.body_weight`)."""
    _need_samples(result)
    s = _span(result, window)
    t = result.t[s]
    fig, axes = _grid(2, 1, (10.0, 6.0))
    top, bottom = axes[:, 0]
    for leg in range(2):
        for c, contact in enumerate(CONTACTS):
            style = dict(color=f"C{c}", linestyle="-" if leg == 0 else "--",
                         label=f"{LEGS[leg]} {contact}")
            top.plot(t, result.grf_y[s, leg, c], **style)
            bottom.plot(t, result.grf_x[s, leg, c], **style)
    top.plot(t, result.grf[s], color="black", linewidth=1.2, label="total")
    bottom.plot(t, result.grf_x[s].sum(axis=(1, 2)), color="black", linewidth=1.2,
                label="total")
    weight = hopping.body_weight(result.config)
    top.secondary_yaxis("right", functions=(lambda f: f / weight, lambda b: b * weight)) \
        .set_ylabel("vertical force [body weights]")
    top.set_ylabel("vertical force [N]")
    bottom.set_ylabel("horizontal force [N]")
    top.legend(fontsize="small", ncols=5)
    if not result.config.ground_enabled:
        top.text(0.5, 0.5, "no ground in this run (held in the air)", transform=top.transAxes,
                 ha="center")
    fig.suptitle(_title(result, f"ground reaction forces (body weight {weight:.1f} N, peak "
                                f"{result.peak_grf:.2f} body weights)"))
    return fig


def voltage(result, leg=0, window=None):
    """Motor voltages u of one leg [V] with the supply limit +-voltage_limit."""
    _check_leg(leg)
    _need_samples(result)
    s, cfg = _span(result, window), result.config
    fig, axes = _grid(1, 1, (10.0, 4.0))
    ax = axes[0, 0]
    for j, joint in enumerate(JOINTS):
        ax.plot(result.t[s], result.u[s, leg, j], label=joint)
    limit = cfg.voltage_limit
    for sign in (1, -1):
        ax.axhline(sign * limit, color="tab:red", linestyle="--", linewidth=1,
                   label=f"±{limit:g} V limit" if sign > 0 else None)
    ax.set_ylim(-1.15 * limit, 1.15 * limit)
    ax.set_ylabel("voltage u [V]")
    ax.legend(fontsize="small", ncols=4)
    at_limit = result.metrics["time_at_limit"][leg].max()
    fig.suptitle(_title(result, f"motor voltages (largest |u| {result.max_voltage:.1f} V; "
                                f"{at_limit:.3f} s at the limit)", leg))
    return fig


def energy_bars(results):
    """Consumed energy per joint and leg, eq. (27), of one or more runs (a
    :class:`SimResult`, a mapping experiment -> result or an iterable of results), each beside
    the paper's Table V where it reports the experiment [J, one leg]."""
    if hasattr(results, "energy"):
        results = [results]
    rows = hopping.table5(results)
    if not rows:
        raise ValueError("results: expected at least one simulation result")
    fig = Figure(figsize=(max(7.0, 3.2 * len(rows) + 1.5), 4.6), layout="constrained")
    axes = fig.subplots(1, len(rows), sharey=True, squeeze=False)[0]
    keys = ("hip", "knee", "ankle", "leg")
    x = np.arange(len(keys))
    for ax, row in zip(axes, rows):
        ax.bar(x - 0.2, [row["ours"][k] for k in keys], 0.4, color="tab:blue",
               label=f"ours ({row['duration_s']:g} s)")
        if row["paper"]["leg"] is not None:
            ax.bar(x + 0.2, [row["paper"][k] for k in keys], 0.4, color="0.6",
                   label="paper, Table V")
        ax.set_xticks(x, keys)
        ax.set_title(f"experiment {row['experiment']}")
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize="small")
    axes[0].set_ylabel("consumed energy, one leg [J]")
    fig.suptitle("Consumed energy per joint (positive motor power only, eq. (27))")
    fig.get_layout_engine().set(rect=(0, 0.09, 1, 0.91))
    fig.text(0.5, 0.01, textwrap.fill(hopping.TABLE5_NOTE, 100), ha="center", fontsize="small",
             style="italic")
    return fig


#: The sinks of :func:`energy_budget`'s bars: label -> (budget entries, colour).
BUDGET_SINKS = {
    "copper loss": (("copper",), "tab:red"),
    "gear loss": (("gear",), "tab:orange"),
    "rotor friction": (("rotor_viscous", "rotor_coulomb"), "tab:brown"),
    "joint friction": (("joint_friction", "limit_damping"), "tab:olive"),
    "b-SEA damper": (("bsea_damping",), "tab:pink"),
    "ground contact": (("ground_damping", "ground_tangential"), "tab:green"),
    "k_v - k_t, limits": (("conversion",), "0.7"),
    "returned to the supply": (("electrical_negative",), "tab:cyan"),
    "stored (change)": (("rotor_kinetic", "limit_elastic", "elastic", "ground_elastic",
                         "link_kinetic", "link_potential", "trunk_kinetic", "trunk_potential"),
                        "tab:purple"),
}


def energy_budget(results):
    """Where the consumed energy goes: per run (a :class:`SimResult`, a mapping experiment ->
    result or an iterable of results) one stacked bar of one leg's consumed energy (eq. (27),
    Table V's figure) split into its sinks (:data:`BUDGET_SINKS`): the losses, the energy
    the motors give back to the supply (regeneration, which eq. (27) does not credit) and
    the change of the stored energies; beside it the paper's Table V bar [J, one leg: the
    mean over both legs, the trunk's entries halved]. docs/energy.md. The runs need the
    budget (``simulate(..., budget=True)``); one without it is an AttributeError that says
    so."""
    from .sim import SimResult
    if isinstance(results, SimResult):
        results = [results]
    items = list(results.items()) if hasattr(results, "items") else \
        [(r.config.experiment, r) for r in results]
    if not items:
        raise ValueError("results: expected at least one simulation result")
    fig = Figure(figsize=(max(6.5, 1.6 * len(items) + 4.0), 5.0), layout="constrained")
    ax = fig.subplots()
    x = np.arange(len(items))
    bottom_pos, bottom_neg = np.zeros(len(items)), np.zeros(len(items))
    for label, (names, colour) in BUDGET_SINKS.items():
        vals = []
        for _, r in items:
            b = r.energy_budget
            v = sum(b.total(k) for k in names) / 2.0  # one leg
            vals.append(-v if names == ("electrical_negative",) else v)
        vals = np.array(vals)
        pos, neg = np.where(vals > 0, vals, 0.0), np.where(vals < 0, vals, 0.0)
        ax.bar(x - 0.18, pos, 0.36, bottom=bottom_pos, color=colour, label=label)
        ax.bar(x - 0.18, neg, 0.36, bottom=bottom_neg, color=colour)
        bottom_pos += pos
        bottom_neg += neg
    consumed = [r.energy["leg"] for _, r in items]
    ax.plot(x - 0.18, consumed, "k_", markersize=30, mew=2, label="consumed, eq. (27)")
    from .sim import PAPER_TABLE5
    paper = [PAPER_TABLE5.get(n, {}).get("leg", np.nan) for n, _ in items]
    ax.bar(x + 0.2, paper, 0.3, color="0.6", label="paper, Table V")
    ax.set_xticks(x, [f"run {n}\n{r.duration:g} s" for n, r in items])
    ax.set_ylabel("energy, one leg [J]")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize="small", loc="upper left")
    ax.set_title("Where the consumed energy goes (one leg)")
    return fig


def figures(result, leg=0, window=None) -> dict:
    """Every figure of one run: name -> Figure for ``angles``, ``torques``, ``grf`` (runs with
    ground only), ``voltage`` and ``energy``."""
    figs = {"angles": angles(result, leg, window), "torques": torques(result, leg, window)}
    if result.config.ground_enabled:
        figs["grf"] = grf(result, window)
    figs["voltage"] = voltage(result, leg, window)
    figs["energy"] = energy_bars(result)
    return figs


class _Stick:
    """The artists of the stick figure in ``ax``, moved to sample i by :meth:`draw`."""

    def __init__(self, ax, result, span):
        self.result, self.pts = result, hopping.stick_figure(result)
        self.weight = hopping.body_weight(result.config)
        p = self.pts
        xs = np.concatenate([p[k][span, ..., 0].ravel() for k in p])
        ys = np.concatenate([p[k][span, ..., 1].ravel() for k in p])
        ground = bool(result.config.ground_enabled)
        ax.set_xlim(min(xs.min() - 0.1, -0.45), max(xs.max() + 0.1, 0.45))
        ax.set_ylim(min(ys.min(), 0.0) - 0.05, ys.max() + 0.05)
        ax.set_aspect("equal")
        ax.axhline(0.0, color="black" if ground else "0.6", linewidth=1.5,
                   linestyle="-" if ground else "--")
        if ground:
            ax.axhspan(ax.get_ylim()[0], 0.0, color="0.9", zorder=0)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        # The right leg behind the left one (both coincide in synchronous hopping).
        self.legs = [ax.plot([], [], "-o", color=LEG_COLOURS[leg], linewidth=3, markersize=4,
                             zorder=3 - leg, label=label)[0]
                     for leg, label in enumerate(("left leg", "right leg (behind)"))]
        self.trunk = ax.plot([], [], color="0.25", linewidth=6, solid_capstyle="round",
                             label="trunk")[0]
        self.contacts = ax.scatter(np.zeros(4), np.zeros(4), s=30, zorder=5, edgecolors="black")
        self.time = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top")
        ax.legend(loc="upper right", fontsize="small")
        ax.set_title(_title(result, "stick figure" + ("" if ground else " (held in the air, "
                                                                       "no ground)")))

    def leg_xy(self, i, leg):
        """x and y [m] of the polyline hip, knee, ankle, heel, toe, ankle of ``leg`` at i."""
        p = self.pts
        chain = [p["hip"][i], p["knee"][i, leg], p["ankle"][i, leg], p["heel"][i, leg],
                 p["toe"][i, leg], p["ankle"][i, leg]]
        return np.array(chain).T

    def draw(self, i):
        p, res = self.pts, self.result
        for leg, line in enumerate(self.legs):
            line.set_data(*self.leg_xy(i, leg))
        self.trunk.set_data(*np.array([p["hip"][i], p["trunk_top"][i]]).T)
        feet = np.array([p[c][i, leg] for leg in range(2) for c in CONTACTS])
        loaded = res.grf_y[i].ravel() > 0.0
        self.contacts.set_offsets(feet)
        self.contacts.set_facecolors([CONTACT_COLOUR if f else "white" for f in loaded])
        self.time.set_text(f"t = {res.t[i]:.2f} s\nGRF {res.grf[i] / self.weight:.2f} BW")


def _nearest(t, times):
    """Indices of the samples of ``t`` nearest to ``times``."""
    i = np.clip(np.searchsorted(t, times), 1, len(t) - 1)
    return np.where(times - t[i - 1] <= t[i] - times, i - 1, i)


def pose(result, t=0.0, ax=None):
    """The stick figure at the sample nearest to time ``t`` [s]: trunk, both legs (hip, knee,
    ankle, heel, toe), the ground, and the contact points in red while they carry load."""
    _need_samples(result)
    ax = Figure(figsize=(4.5, 5.0), layout="constrained").add_subplot() if ax is None else ax
    stick = _Stick(ax, result, slice(None))
    stick.draw(int(_nearest(result.t, np.array([float(t)]))[0]))
    return ax.figure


def animation(result, path, *, fps=25, start=0.0, length=4.0, speed=1.0, size=(4.0, 4.4),
              dpi=72, progress=True) -> int:
    """Write the stick figure (as :func:`pose`) as a GIF at ``path``: ``length`` simulated
    seconds from ``start`` [s] at ``fps`` frames per second, played ``speed`` times real time
    (0.25: four times slower), ``size`` [in] at ``dpi``. Frames show the nearest sample, so the
    result's rate should be at least fps / speed. ``progress`` shows a bar on a terminal's
    stderr for long exports. Returns the number of frames."""
    _need_samples(result)
    if not (fps > 0 and speed > 0 and length > 0):
        raise ValueError(f"fps, speed, length: expected numbers > 0, got {fps!r}, {speed!r}, "
                         f"{length!r}")
    end = min(start + length, result.t[-1])
    times = np.arange(start, end + 1e-9, speed / fps)
    if len(times) < 2:
        raise ValueError(f"start, length: the run (t = {result.t[0]:g} .. {result.t[-1]:g} s) "
                         f"has fewer than two frames from t = {start:g} s")
    frames = _nearest(result.t, times)
    fig = Figure(figsize=size, layout="constrained")
    stick = _Stick(fig.add_subplot(), result, slice(frames[0], frames[-1] + 1))
    # Lay the figure out once: the axes do not change from frame to frame.
    stick.draw(int(frames[0]))
    fig.draw_without_rendering()
    fig.set_layout_engine("none")
    bar = _Progress(len(frames), "gif", progress)
    writer = PillowWriter(fps=fps)
    try:
        with writer.saving(fig, str(path), dpi):
            for i in frames:
                stick.draw(int(i))
                writer.grab_frame()
                bar.update()
    finally:
        bar.close()
    return len(frames)


def _paper(values, unit):
    from .curves import paper_units
    v, u = paper_units(np.asarray(values, dtype=float), unit)
    return np.asarray(v, dtype=float), u


def _edges(x):
    """Cell edges around the centres x (for pcolormesh)."""
    x = np.asarray(x, dtype=float)
    if x.size == 1:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[2 * x[0] - mid[0]], mid, [2 * x[-1] - mid[-1]]])


def sweep_map(sweep, energy="energy.leg", contours=("duty_factor", "ground_clearance"),
              marks=None, levels=5, size=(7.0, 5.2)):
    """A 2-D sweep (:func:`biobiped.sweep_hop`) as a heat map: ``energy`` in colour, contour
    lines of ``contours`` (duty factor and ground clearance by default, labelled in their
    units), runs that failed or do not hop (no flight phase) hatched. The first grid axis runs
    along x, the second along y, in the paper's units (N/mm, mm, deg). ``marks`` maps labels
    to points ``{name: value}`` of the grid's parameters (SI), drawn as markers, for
    example Table III's design and an optimiser's answer; ``levels`` is the number of contour
    lines per metric (or their values). Returns a Figure."""
    if len(sweep.axes) != 2:
        raise ValueError(f"sweep: a map needs a 2-D sweep, this one has {len(sweep.axes)} axes "
                         f"({', '.join(sweep.names)}); select a slice or sweep two parameters")
    ax_x, ax_y = sweep.axes
    x, ux = _paper(ax_x.values, ax_x.unit)
    y, uy = _paper(ax_y.values, ax_y.unit)
    fig = Figure(figsize=size, layout="constrained")
    ax = fig.add_subplot()
    e = sweep[energy]
    bad = ~sweep.hopping
    z = np.where(bad, np.nan, e.values).T
    mesh = ax.pcolormesh(_edges(x), _edges(y), np.ma.masked_invalid(z), cmap="viridis",
                         shading="flat")
    fig.colorbar(mesh, ax=ax, label=f"{e.label} [{e.unit}]")
    from matplotlib.patches import Patch, Rectangle
    ex, ey = _edges(x), _edges(y)
    for i, j in zip(*np.nonzero(bad)):
        ax.add_patch(Rectangle((ex[i], ey[j]), ex[i + 1] - ex[i], ey[j + 1] - ey[j],
                               facecolor="0.85", edgecolor="0.4", hatch="///", linewidth=0.0))
    from matplotlib import patheffects
    from matplotlib.lines import Line2D
    outline = [patheffects.withStroke(linewidth=2.2, foreground="black")]
    handles = []
    for c, colour in zip(contours, ("white", "tab:orange", "tab:red")):
        if c not in sweep.metrics:
            raise ValueError(f"contours: {c!r} is not a metric of this sweep "
                             f"({', '.join(sweep.metrics)})")
        v, u = _paper(sweep[c].values, sweep[c].unit)
        v = np.where(sweep.hopping, v, np.nan).T
        if np.isfinite(v).sum() >= 4 and len(x) > 1 and len(y) > 1 and np.nanmax(v) > np.nanmin(v):
            cs = ax.contour(x, y, v, levels=levels, colors=colour, linewidths=1.0)
            for artist in getattr(cs, "collections", [cs]):
                artist.set_path_effects(outline)
            ax.clabel(cs, fontsize=7, fmt="%.3g")
            handles.append(Line2D([], [], color=colour, path_effects=outline,
                                  label=f"{sweep[c].label} [{u}]"))
    if bad.any():
        handles.append(Patch(facecolor="none", edgecolor="black", hatch="///",
                             label=f"failed or not hopping ({int(bad.sum())} runs)"))
    for (label, point), marker in zip((marks or {}).items(), "o*sD^v"):
        px, _ = _paper([point[ax_x.name]], ax_x.unit)
        py, _ = _paper([point[ax_y.name]], ax_y.unit)
        h, = ax.plot(px, py, marker, color="black", markerfacecolor="white", markersize=10,
                     linestyle="none", label=label)
        handles.append(h)
    if handles:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=2,
                  fontsize=8, frameon=False)
    ax.set_xlabel(f"{ax_x.label} [{ux}]")
    ax.set_ylabel(f"{ax_y.label} [{uy}]")
    exp = sweep.info.get("experiment")
    ax.set_title(f"{'run ' + str(exp) + ': ' if exp is not None else ''}{e.label} over "
                 f"{ax_x.name} x {ax_y.name}, {sweep.duration:g} s runs", fontsize=10)
    return fig
