"""Figures of an envelope design over altitude x Mach: level maps and gain surfaces.

* ``level_maps.png``: for each mode, its level at every design point (circles; added
  design points squares) and every point checked between them (small diamonds), open
  loop beside closed loop;
* ``gain_surfaces.png``: each scheduled gain over the envelope, evaluated by the same
  interpolation the export writes (:mod:`fcs_design.design.schedule`), design points marked.

Compute (:func:`gain_surface_data`) is separate from drawing; the drawing functions take
``ax=`` and the figures are plain Figures from :func:`fcs_design.plotting.design.new_figure`.
"""

from __future__ import annotations

import numpy as np

from fcs_design.plotting.design import gain_label, new_figure

__all__ = ["MODES", "gain_surface_data", "level_map", "gain_surface", "level_maps_figure",
           "gain_surfaces_figure", "envelope_figures"]

MODES = (("short_period", "Short period"), ("phugoid", "Phugoid"), ("roll_subsidence", "Roll subsidence"),
         ("dutch_roll", "Dutch roll"), ("spiral", "Spiral"))
_COLOURS = {1: "#3a9b3a", 2: "#e0c020", 3: "#e07020", 4: "#c02020", None: "white"}
_LOOPS = (("open_loop", "open loop"), ("closed_loop", "closed loop"))


def gain_surface_data(conditions, gain, n_altitude=81, n_mach=121):
    """The schedule of ``gain`` over the envelope the design points span.

    Parameters
    ----------
    conditions : list of dict
        Design points with ``altitude_m``, ``mach`` and ``gains``.
    gain : str

    Returns
    -------
    (altitude_km, mach, values) : numpy arrays
        Grids of shape (n_altitude, n_mach); ``values`` is NaN outside the envelope
        (each altitude between two design rows spans the Mach range interpolated
        between the rows' ranges).
    """
    from fcs_design.design.schedule import AltitudeMachSchedule

    s = AltitudeMachSchedule.from_points([(c["altitude_m"], c["mach"], c["gains"]) for c in conditions], (gain,))
    h = np.linspace(s.altitudes_m[0], s.altitudes_m[-1], n_altitude)
    lo = np.interp(h, s.altitudes_m, [m[0] for m in s.machs])
    hi = np.interp(h, s.altitudes_m, [m[-1] for m in s.machs])
    m = np.linspace(min(r[0] for r in s.machs), max(r[-1] for r in s.machs), n_mach)
    H, M = np.meshgrid(h, m, indexing="ij")
    values = np.array([[s.gain(gain, hh, mm) for mm in m] for hh in h])
    inside = (M >= lo[:, None] - 1e-12) & (M <= hi[:, None] + 1e-12)
    return H / 1000.0, M, np.where(inside, values, np.nan)


def _level(x):
    return x if x in _COLOURS else 4


def level_map(design, between, mode, loop, ax=None, added=()):
    """One mode's level over altitude x Mach, at the design points and the points between them."""
    fig = ax.figure if ax is not None else new_figure((5.0, 3.6))
    ax = ax if ax is not None else fig.add_subplot()
    for pts, marker, size, edge in (([p for p in design if p["name"] not in added], "o", 46, "k"),
                                    ([p for p in design if p["name"] in added], "s", 46, "k"),
                                    (between, "D", 16, "0.3")):
        if not pts:
            continue
        levels = [_level(p["levels"].get(mode, {}).get(loop)) if p["levels"].get(mode, {}).get(loop) is not None
                  else None for p in pts]
        ax.scatter([p["mach"] for p in pts], [p["altitude_m"] / 1000.0 for p in pts], s=size, marker=marker,
                   c=[_COLOURS[lv] for lv in levels], edgecolors=edge, linewidths=0.6, zorder=3)
    ax.set_xlabel("Mach", fontsize=8)
    ax.set_ylabel("altitude [km]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, alpha=0.3)
    return ax


def gain_surface(data, gain, design, ax=None, added=()):
    """A gain's schedule as filled contours over Mach x altitude, design points marked."""
    fig = ax.figure if ax is not None else new_figure((5.0, 3.6))
    ax = ax if ax is not None else fig.add_subplot()
    H, M, V = data
    if np.isfinite(V).any():
        filled = ax.contourf(M, H, np.ma.masked_invalid(V), levels=14, cmap="viridis")
        symbol, unit = gain_label(gain)
        fig.colorbar(filled, ax=ax, label=f"{symbol} [{unit}]")
    ax.scatter([p["mach"] for p in design if p["name"] not in added],
               [p["altitude_m"] / 1000.0 for p in design if p["name"] not in added], s=18, c="white",
               edgecolors="k", linewidths=0.6, zorder=3)
    ax.scatter([p["mach"] for p in design if p["name"] in added],
               [p["altitude_m"] / 1000.0 for p in design if p["name"] in added], s=22, marker="s", c="white",
               edgecolors="r", linewidths=0.8, zorder=3)
    ax.set_xlabel("Mach", fontsize=8)
    ax.set_ylabel("altitude [km]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.margins(0.04)
    return ax


def _design_points(records):
    return [{"name": r["name"], "altitude_m": r["altitude_m"], "mach": r["mach"], "gains": r.get("gains", {}),
             "levels": {m: {loop: (r.get(loop) or {}).get(m, {}).get("level") for loop, _ in _LOOPS}
                        for m, _ in MODES}} for r in records]


def _between_points(envelope):
    return [{"name": p["name"], "altitude_m": p["altitude_m"], "mach": p["mach"], "levels": p["modes"]}
            for p in envelope.get("points", [])]


def level_maps_figure(records, envelope):
    """Every mode's level map, open loop (left) beside closed loop (right)."""
    design, between, added = _design_points(records), _between_points(envelope), set(envelope.get("added_points", ()))
    fig = new_figure((9.0, 2.6 * len(MODES)))
    axes = fig.subplots(len(MODES), 2, sharex=True, sharey=True, squeeze=False)
    for row, (mode, title) in zip(axes, MODES):
        for ax, (loop, loop_title) in zip(row, _LOOPS):
            level_map(design, between, mode, loop, ax=ax, added=added)
            ax.set_title(f"{title}, {loop_title}", fontsize=9)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], ls="", marker="o", mfc=_COLOURS[lv], mec="k", label=f"Level {lv}" if lv < 4
                      else "worse than Level 3") for lv in (1, 2, 3, 4)]
    handles += [Line2D([], [], ls="", marker="o", mfc="white", mec="k", label="not graded / not identified"),
                Line2D([], [], ls="", marker="o", mfc="0.8", mec="k", label="design point"),
                Line2D([], [], ls="", marker="s", mfc="0.8", mec="k", label="design point added"),
                Line2D([], [], ls="", marker="D", ms=4, mfc="0.8", mec="0.3", label="checked between points")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def gain_surfaces_figure(records, gain_names, envelope):
    """Each gain's schedule over the envelope, one panel per gain."""
    design, added = _design_points(records), set(envelope.get("added_points", ()))
    gains = [g for g in gain_names if all(g in d["gains"] for d in design)]
    fig = new_figure((6.5, 3.2 * max(len(gains), 1)))
    axes = fig.subplots(max(len(gains), 1), 1, squeeze=False)[:, 0]
    for ax, g in zip(axes, gains):
        gain_surface(gain_surface_data(design, g), g, design, ax=ax, added=added)
        ax.set_title(f"{gain_label(g)[0]} as scheduled (and exported)", fontsize=9)
    fig.tight_layout()
    return fig


def envelope_figures(records, gain_names, envelope):
    """[(file name, caption, Figure)] of an envelope design (see the module)."""
    return [("level_maps.png",
             "Level of each mode over altitude x Mach, open loop (left) and closed loop (right), at the design "
             "points (circles; squares: design points added where a point between failed) and at the points "
             "checked between them (diamonds), by the independent eigenvalue check.",
             level_maps_figure(records, envelope)),
            ("gain_surfaces.png",
             "Scheduled gains over the envelope, as the exported JSBSim tables compute them (per altitude linear "
             "in Mach between its design points, linear in altitude between design altitudes); white circles: "
             "design points, red squares: added design points.",
             gain_surfaces_figure(records, gain_names, envelope))]
