"""Charts of the criteria for augmented aircraft, from results.json's condition records.

* ``bandwidth.png``: phase delay τ_p against pitch-attitude bandwidth ω_BW, with the
  Level 1 and 2 regions of :data:`fcs_design.qualities.criteria.bandwidth.BANDWIDTH_BOUNDS`
  (MIL-STD-1797A 4.2.1.2; the Level 2 limits unverified);
* ``dropback.png``: Gibson's q_m/q_ss against DB/q_ss, with the regions of
  :mod:`fcs_design.qualities.criteria.dropback` (unverified boundaries);
* ``stick_force_per_g.png``: Fs/n against n/α with the Levels of MIL-F-8785C 3.2.2.2.1
  Table V (:mod:`fcs_design.qualities.criteria.stick_force`, unverified) for the problem's
  controller and n_L;
* ``roll_performance.png``: the time to bank of the full-stick roll, open and closed loop,
  per condition, against the Levels of MIL-F-8785C 3.3.4.

Each ``*_points`` function computes, each ``*_figure`` draws (``ax=`` accepted, the
Figure returned); a condition without the value is simply not drawn.
"""

from __future__ import annotations

__all__ = ["bandwidth_points", "bandwidth_figure", "dropback_points", "dropback_figure", "roll_performance_points",
           "roll_performance_figure", "stick_force_points", "stick_force_figure", "pilot_figures"]

_COLOURS = {1: "#b7e4b0", 2: "#fbe7a1", 3: "#f9c29a"}


def _axes(ax, figsize=(6.0, 4.5)):
    from fcs_design.plotting.design import new_figure

    if ax is not None:
        return ax.figure, ax
    fig = new_figure(figsize)
    return fig, fig.add_subplot(111)


def bandwidth_points(records):
    """[(condition, ω_BW [rad/s], τ_p [s])] of the conditions graded on pitch bandwidth."""
    out = []
    for r in records:
        g = r.get("criteria", {}).get("pitch_bandwidth")
        if g and g.get("omega_bw_radps") is not None:
            out.append((r["name"], g["omega_bw_radps"], g.get("phase_delay_s") or 0.0))
    return out


def bandwidth_figure(records, category, ax=None):
    from matplotlib.patches import Rectangle

    from fcs_design.qualities.criteria.bandwidth import BANDWIDTH_BOUNDS

    fig, ax = _axes(ax)
    points = bandwidth_points(records)
    w_hi = max([15.0] + [1.2 * w for _, w, _ in points])
    t_hi = max([0.3] + [1.2 * t for _, _, t in points])
    ax.set_facecolor("#f4f4f4")
    if category in BANDWIDTH_BOUNDS:
        w_min, tau_max = BANDWIDTH_BOUNDS[category]
        for level in (2, 1):
            w0, t0 = w_min[level - 1], tau_max[level - 1]
            ax.add_patch(Rectangle((w0, 0.0), w_hi - w0, t0, color=_COLOURS[level], zorder=0,
                                   label=f"Level {level}" + (" (unverified)" if level == 2 else "")))
    for name, w, t in points:
        ax.plot([w], [t], "ko", zorder=3)
        ax.annotate(name, (w, t), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xlim(0.0, w_hi)
    ax.set_ylim(0.0, t_hi)
    ax.set_xlabel(r"pitch-attitude bandwidth $\omega_{BW}$ [rad/s]")
    ax.set_ylabel(r"phase delay $\tau_p$ [s]")
    ax.set_title(f"Bandwidth and phase delay, Category {category} (MIL-STD-1797A 4.2.1.2)")
    ax.legend(loc="upper right", fontsize=8)
    return fig


def dropback_points(records):
    """[(condition, DB/q_ss [s], q_m/q_ss)]."""
    out = []
    for r in records:
        g = r.get("criteria", {}).get("pitch_dropback")
        if g and g.get("dropback_over_qss_s") is not None:
            out.append((r["name"], g["dropback_over_qss_s"], g["qm_over_qss"]))
    return out


def dropback_figure(records, ax=None):
    from matplotlib.patches import Rectangle

    from fcs_design.qualities.criteria.dropback import DROPBACK_MAX_S, OVERSHOOT_MAX

    fig, ax = _axes(ax)
    points = dropback_points(records)
    x_lo = min([-0.5] + [p[1] - 0.2 for p in points])
    x_hi = max([1.0] + [p[1] + 0.2 for p in points])
    y_hi = max([5.0] + [p[2] + 0.5 for p in points])
    ax.set_facecolor("#f4f4f4")
    ax.add_patch(Rectangle((x_lo, 1.0), DROPBACK_MAX_S[1] - x_lo, OVERSHOOT_MAX[1] - 1.0, color=_COLOURS[2],
                           zorder=0, label="Level 2 (unverified)"))
    ax.add_patch(Rectangle((0.0, 1.0), DROPBACK_MAX_S[0], OVERSHOOT_MAX[0] - 1.0, color=_COLOURS[1], zorder=0,
                           label="Level 1: satisfactory (unverified)"))
    for name, db, qm in points:
        ax.plot([db], [qm], "ko", zorder=3)
        ax.annotate(name, (db, qm), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(1.0 if not points else min(1.0, min(p[2] for p in points) - 0.1), y_hi)
    ax.set_xlabel(r"attitude dropback $DB/q_{ss}$ [s]")
    ax.set_ylabel(r"pitch-rate overshoot $q_m/q_{ss}$")
    ax.set_title("Pitch dropback (Gibson)")
    ax.legend(loc="upper right", fontsize=8)
    return fig


def roll_performance_points(records):
    """[(condition, bank [deg], open-loop time [s] or None, closed-loop time [s] or None, Level 1 time [s])]."""
    out = []
    for r in records:
        g = r.get("criteria", {}).get("roll_performance")
        roll = r.get("authority", {}).get("full_stick_roll")
        if not g or not roll or not g.get("checks"):
            continue
        check = g["checks"][0]
        bank = check["parameter"].removeprefix("time_to_bank_").removesuffix("deg_s")
        out.append((r["name"], float(bank), roll["open_loop"].get("time_to_bank_s", {}).get(bank),
                    roll["closed_loop"].get("time_to_bank_s", {}).get(bank), check.get("level1_max")))
    return out


def roll_performance_figure(records, spec, ax=None):
    from fcs_design.qualities.criteria.roll_performance import roll_requirement

    fig, ax = _axes(ax)
    points = roll_performance_points(records)
    req = roll_requirement(spec)
    x = list(range(len(points)))
    if req is not None:
        bank, times, _ = req
        edges = [0.0] + list(times)
        for level in (1, 2, 3):
            ax.axhspan(edges[level - 1], edges[level], color=_COLOURS[level], zorder=0, label=f"Level {level}")
        ax.set_title(f"Time to bank {bank:g}° with full stick and the limits (MIL-F-8785C 3.3.4)")
    width = 0.35
    ax.bar([i - width / 2 for i in x], [p[2] or 0.0 for p in points], width, color="#8da0cb", label="open loop")
    ax.bar([i + width / 2 for i in x], [p[3] or 0.0 for p in points], width, color="#444444", label="closed loop")
    ax.set_xticks(x)
    ax.set_xticklabels([p[0] for p in points])
    ax.set_ylabel("time to bank [s]")
    ax.legend(loc="upper left", fontsize=8)
    return fig


def stick_force_points(records):
    """[(condition, n/α [g/rad], Fs/n [N/g], n_L [g])] of the conditions graded on stick force per g."""
    out = []
    for r in records:
        g = r.get("criteria", {}).get("stick_force_per_g")
        if g and g.get("stick_force_per_g_n_per_g") is not None:
            out.append((r["name"], g["n_alpha_g_per_rad"], g["stick_force_per_g_n_per_g"], g["limit_load_factor_g"]))
    return out


def stick_force_figure(records, controller="centerstick", ax=None):
    import numpy as np

    from fcs_design.qualities.criteria.stick_force import table_v_bounds_n_per_g

    fig, ax = _axes(ax)
    points = stick_force_points(records)
    n_l = points[0][3] if points else 7.33
    x = np.logspace(0.0, 2.0, 200)
    bounds = [table_v_bounds_n_per_g(controller, v, n_l) for v in x]
    ax.set_facecolor("#f4f4f4")
    for level in (3, 2, 1):
        ax.fill_between(x, [b[1][level - 1] for b in bounds], [b[0][level - 1] for b in bounds],
                        color=_COLOURS[level], zorder=0, label=f"Level {level}")
    for name, n_alpha, f, _ in points:
        ax.plot([n_alpha], [f], "ko", zorder=3)
        ax.annotate(name, (n_alpha, f), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$n/\alpha$ [g/rad]")
    ax.set_ylabel(r"stick force per g $F_s/n$ [N/g]")
    ax.set_title(f"Stick force per g, {controller}, $n_L$ = {n_l:g} g (MIL-F-8785C Table V, unverified)")
    ax.legend(loc="upper right", fontsize=8)
    return fig


def pilot_figures(records, spec, pilot=None):
    """[(file name, caption, Figure)] of the charts whose criteria were graded (``pilot``: the problem's
    pilot side, for the stick-force chart's controller)."""
    out = []
    if roll_performance_points(records):
        out.append(("roll_performance.png", "Time to bank with full stick, open and closed loop, against the "
                                            "MIL-F-8785C 3.3.4 Levels", roll_performance_figure(records, spec)))
    if bandwidth_points(records):
        out.append(("bandwidth.png", "Pitch-attitude bandwidth and phase delay against the MIL-STD-1797A "
                                     "4.2.1.2 boundaries", bandwidth_figure(records, spec.category)))
    if dropback_points(records):
        out.append(("dropback.png", "Gibson's pitch dropback and pitch-rate overshoot", dropback_figure(records)))
    if stick_force_points(records):
        axis = None if pilot is None else pilot.of("elevator")
        controller = "centerstick" if axis is None or axis.controller is None else axis.controller
        out.append(("stick_force_per_g.png", "Stick force per g against n/alpha with the MIL-F-8785C 3.2.2.2.1 "
                                             "Table V Levels (unverified)", stick_force_figure(records, controller)))
    return out
