"""Figures of a stability-augmentation design: before/after against the MIL-F-8785C Levels.

:func:`design_figures` turns the per-condition design records (open loop and
closed loop, already JSON-ready) into four figures, each also drawn by its own
function (``poles_figure``, ``cap_figure`` and ``dutch_roll_figure`` take ``ax=``).
They are plain :class:`matplotlib.figure.Figure` objects: nothing here touches pyplot
or the backend, so a notebook's open figures are left alone; the report renders PNGs:

* ``poles.png``: the s-plane, longitudinal and lateral, with the Level 1
  damping rays and the Dutch-roll frequency floor;
* ``cap_zeta.png``: the CAP–ζsp chart (3.2.2.1.1 / 3.2.2.1.2);
* ``dutch_roll.png``: the ζd–ωd chart (3.3.1.1 Table VI);
* ``gains_qbar.png``: the scheduled gains against dynamic pressure.

Any numeric field of a record may be None (mode not identified): its marker
is simply not drawn.
"""

from __future__ import annotations

import functools

import math

import numpy as np

from fcs_design.laws.registry import LAWS

__all__ = ["gain_label", "design_figures", "poles_figure", "cap_figure", "dutch_roll_figure", "gains_figure",
           "phi_beta_floors"]

# The feedback gains, with units: a rate gain is control deflection per body
# rate, rad/(rad/s) = s; an angle gain is rad/rad.
_UNIT_LABELS = {"rad per rad/s": "rad/(rad/s) = s"}


def gain_label(gain):
    """(symbol, unit) of a gain for an axis label, from the law registry."""
    law = LAWS.get(gain)
    if law is None:
        return gain.replace("_", r"\_"), "-"
    return law.symbol, _UNIT_LABELS.get(law.gain_unit, law.gain_unit)

_LEVEL_COLOURS = {1: "#b7e4b0", 2: "#fbe7a1", 3: "#f9c29a"}
_WORSE_COLOUR = "#f4f4f4"
_DPI = 100


def new_figure(figsize):
    """A Figure of our own: not pyplot's, so no backend or open figure of the caller's
    changes. It carries an Agg canvas, whose renderer the label placement measures
    text with (any backend's canvas with ``get_renderer`` serves for a caller's axes)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=_DPI)
    FigureCanvasAgg(fig)
    return fig


def _axes(ax, figsize):
    """The caller's axes, or those of a new figure."""
    if ax is not None:
        return ax.figure, ax
    fig = new_figure(figsize)
    return fig, fig.subplots()


# --- reading the records ------------------------------------------------------

def _finite_or_none(value):
    """A finite float, or None (missing, None, NaN, inf or not a number)."""
    if value is None or isinstance(value, bool):
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _field(record, loop, mode, key):
    block = record.get(loop) or {}
    return _finite_or_none((block.get(mode) or {}).get(key))


def _roots(record, loop, kind):
    """The eigenvalues [(re, im), ...] of one loop and axis; both conjugates as stored."""
    block = record.get(loop) or {}
    values = (block.get("eigenvalues") or {}).get(kind) or []
    out = []
    for pair in values:
        try:
            re, im = _finite_or_none(pair[0]), _finite_or_none(pair[1])
        except (TypeError, IndexError, KeyError):
            continue
        if re is not None and im is not None:
            out.append((re, im))
    return out


def _bound(bounds_by_level, level, name):
    b = bounds_by_level.get(level) if bounds_by_level else None
    return None if b is None else _finite_or_none(getattr(b, name, None))


def _colours(n):
    return list(_colour_table(n))


@functools.lru_cache(maxsize=16)
def _colour_table(n):
    import matplotlib
    import numpy as np

    if n <= 10:
        cmap = matplotlib.colormaps["tab10"]
        return tuple(cmap(i) for i in range(n))
    # one colormap call for all, once per n (a call per colour, and the registry's copy of
    # the colormap per figure, cost 0.3 s at 1000 conditions)
    return tuple(tuple(c) for c in matplotlib.colormaps["turbo"](0.05 + 0.9 * np.arange(n) / max(n - 1, 1)))


def _fmt(x):
    return f"{x:.3g}"


# --- placing condition names without overlap ------------------------------------

# Names drawn on a chart: every condition's up to this many, else the first few and the
# extremes (a chart of 1000 names is unreadable, and placing each costs a search).
MAX_LABELS = 12
_FIRST_LABELS = 6


def _labels_to_draw(labels):
    """All labels if few, else the first few in problem order and those at the extremes of x and y.

    >>> pts = [(float(i), float(-i), f"P{i}", "k") for i in range(100)]
    >>> [t for _, _, t, _ in _labels_to_draw(pts)]
    ['P0', 'P1', 'P2', 'P3', 'P4', 'P5', 'P99']
    """
    if len(labels) <= MAX_LABELS:
        return list(labels)
    keep = set(range(_FIRST_LABELS))
    xs = np.array([x for x, _, _, _ in labels], dtype=float)
    ys = np.array([y for _, y, _, _ in labels], dtype=float)
    for v in (xs, ys):
        keep.update((int(np.nanargmin(v)), int(np.nanargmax(v))))
    return [labels[i] for i in sorted(keep)[:MAX_LABELS]]


def _place_labels(ax, labels, obstacles=(), avoid=(), draw=True):
    """Annotate points with names, choosing for each the first nearby offset that is clear.

    The charts put several conditions close together (two flight conditions
    can share a CAP within a few per cent), and names drawn at a fixed offset
    then print over each other; a greedy search over a ring of offsets, in
    display coordinates, against names already placed and all the markers,
    keeps them apart without a layout library. At most :data:`MAX_LABELS` names
    are drawn (the first few and the extremes, see :func:`_labels_to_draw`), and the
    overlap with all markers is one vectorised sum, so the cost is linear in the
    number of conditions; a note on the chart says when names were left out.

    Parameters
    ----------
    ax : matplotlib Axes
        With its limits already final.
    labels : list of (x, y, text, colour)
        In data coordinates.
    obstacles : iterable of (x, y)
        Further data points (markers, arrow samples) not to write over.
    avoid : iterable of matplotlib Artist
        Texts already drawn (region names) not to write over.
    draw : bool, optional
        Draw the figure first (False when it is already drawn with its final layout).
    """
    fig = ax.figure
    if draw:
        # the layout (ticks, text extents) without rasterising: a full draw per chart was
        # most of this function's time at 1000 conditions
        fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    clip = ax.get_window_extent(renderer)
    half = 6.0  # marker half-size in pixels
    points = [(x, y) for x, y in obstacles] + [(x, y) for x, y, _, _ in labels]
    px = ax.transData.transform(np.array(points, dtype=float).reshape(-1, 2)) if points else np.zeros((0, 2))
    boxes = [np.column_stack([px[:, 0] - half, px[:, 1] - half, px[:, 0] + half, px[:, 1] + half])]
    for artist in avoid:
        e = artist.get_window_extent(renderer)
        boxes.append(np.array([[e.x0, e.y0, e.x1, e.y1]]))
    taken = np.vstack(boxes) if boxes else np.zeros((0, 4))
    shown = _labels_to_draw(labels)
    if len(shown) < len(labels):
        ax.text(0.99, 0.01, f"names of {len(shown)} of {len(labels)} conditions shown (first and extremes)",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.3", zorder=7)
    directions = [(1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1)]
    for x, y, text, colour in shown:
        best = None
        for radius in (8, 16, 26, 38, 52):
            for dx, dy in directions:
                ann = ax.annotate(
                    text, (x, y), xytext=(dx * radius, dy * radius), textcoords="offset points",
                    ha="left" if dx > 0 else "right" if dx < 0 else "center",
                    va="bottom" if dy > 0 else "top" if dy < 0 else "center",
                    fontsize=8, color=colour, fontweight="bold",
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.75),
                    arrowprops=(None if radius <= 16 else
                                dict(arrowstyle="-", color=colour, lw=0.6, shrinkA=0, shrinkB=3)),
                    zorder=6,
                )
                e = ann.get_window_extent(renderer)
                box = (e.x0, e.y0, e.x1, e.y1)
                outside = (clip.x0 > box[0]) or (clip.y0 > box[1]) or (clip.x1 < box[2]) or (clip.y1 < box[3])
                cost = _overlaps(box, taken) + (1e6 if outside else 0.0)
                if best is None or cost < best[0]:
                    if best is not None:
                        best[1].remove()
                    best = (cost, ann, box)
                else:
                    ann.remove()
                if cost == 0.0:
                    break
            if best[0] == 0.0:
                break
        taken = np.vstack([taken, np.array([best[2]])])


def _overlaps(box, taken):
    """Total overlap area of one box with every row of ``taken`` (N x 4: x0, y0, x1, y1)."""
    if not len(taken):
        return 0.0
    w = np.clip(np.minimum(box[2], taken[:, 2]) - np.maximum(box[0], taken[:, 0]), 0.0, None)
    h = np.clip(np.minimum(box[3], taken[:, 3]) - np.maximum(box[1], taken[:, 1]), 0.0, None)
    return float(np.sum(w * h))


def _arrow(ax, before, after, colour):
    if before is None or after is None or before == after:
        return
    ax.annotate("", xy=after, xytext=before,
                arrowprops=dict(arrowstyle="-|>", color=colour, lw=1.3, shrinkA=5, shrinkB=5,
                                mutation_scale=12), zorder=4)


def _marker_legend_handles():
    from matplotlib.lines import Line2D

    return [
        Line2D([], [], ls="none", marker="o", mfc="none", mec="k", mew=1.5, ms=8, label="open loop (hollow)"),
        Line2D([], [], ls="none", marker="o", mfc="k", mec="k", ms=7, label="closed loop (filled)"),
    ]


def _draw_moves(ax, moves):
    """Open- and closed-loop markers and the arrows between them, for every condition at once.

    ``moves`` is a list of (before, after, colour), either point None. The markers are two
    scatter collections whatever the number of conditions; the arrows are drawn one by one
    when there are few (arrowheads), as one line collection when there are many, so that
    the cost stays linear and small. Returns the points labels must avoid (ends and
    samples along each arrow).
    """
    from matplotlib.collections import LineCollection

    before = [(b, c) for b, _, c in moves if b is not None]
    after = [(a, c) for _, a, c in moves if a is not None]
    if before:
        ax.scatter([p[0] for p, _ in before], [p[1] for p, _ in before], s=9.0**2, facecolors="white",
                   edgecolors=[c for _, c in before], linewidths=1.8, zorder=5)
    if after:
        ax.scatter([p[0] for p, _ in after], [p[1] for p, _ in after], s=8.0**2,
                   facecolors=[c for _, c in after], edgecolors="k", linewidths=0.6, zorder=5)
    pairs = [(b, a, c) for b, a, c in moves if b is not None and a is not None and b != a]
    if len(pairs) <= MAX_LABELS:
        for b, a, c in pairs:
            _arrow(ax, b, a, c)
    else:
        ax.add_collection(LineCollection([[b, a] for b, a, _ in pairs], colors=[c for _, _, c in pairs],
                                         linewidths=0.8, alpha=0.8, zorder=4))
    if not pairs:
        return []
    start = ax.transData.transform(np.array([b for b, _, _ in pairs], dtype=float))
    end = ax.transData.transform(np.array([a for _, a, _ in pairs], dtype=float))
    t = np.arange(1, 8) / 8.0           # evenly spaced on screen, so on log axes too
    samples = (start[:, None, :] + (end - start)[:, None, :] * t[None, :, None]).reshape(-1, 2)
    points = ax.transData.inverted().transform(samples)
    return [tuple(p) for p in points] + [a for _, a, _ in pairs]


# --- figure 1: the s-plane ------------------------------------------------------

def _damping_ray(ax, zeta, label, colour, far):
    """The ray of constant damping ζ, shading the side of lower damping (including the RHP)."""
    zeta = min(max(zeta, 0.0), 1.0)
    c, s = -zeta, math.sqrt(1 - zeta ** 2)
    big = 10 * far
    ax.fill([0, big * c, big, big, big * c], [0, big * s, big * s, -big * s, -big * s],
            color="tab:red", alpha=0.07, lw=0, zorder=0)
    ax.plot([big * c, 0, big * c], [big * s, 0, -big * s], color=colour, ls="--", lw=1.3, zorder=2,
            label=label)


def _ray_text(ax, zeta, text, colour):
    """Write a ray's value next to it, where it leaves the upper part of the view."""
    x0, y1 = ax.get_xlim()[0], ax.get_ylim()[1]
    c, s = -max(zeta, 1e-9), math.sqrt(max(1 - zeta ** 2, 0.0))
    t = min(y1 / s if s > 0 else math.inf, x0 / c if c < 0 else math.inf) * 0.82
    ax.text(t * c, t * s, text, color=colour, fontsize=8, ha="left", va="center",
            bbox=dict(boxstyle="round,pad=0.2", fc="white", ec=colour, lw=0.6, alpha=0.9), zorder=7)


def _zoom_radius(records, kind, roots_all, bounds_by_level):
    """Half-width of the near-origin window: a few times the phugoid / spiral root."""
    slow = []
    for r in records:
        for loop in ("open_loop", "closed_loop"):
            if kind == "longitudinal":
                w = _field(r, loop, "phugoid", "natural_frequency_radps")
            else:
                w = _field(r, loop, "spiral", "eigenvalue")
            if w is not None:
                slow.append(abs(w))
    if kind == "lateral":
        t2 = _bound(bounds_by_level, 1, "spiral_time_to_double_min_s")
        floor = math.log(2) / t2 if t2 else 0.0
        if slow:
            return max(2.5 * max(slow), 1.25 * floor, 1e-3)
    elif slow:
        return max(1.8 * max(slow), 1e-3)
    # no mode data: take the cluster of roots much slower than the fastest
    mags = sorted(math.hypot(*z) for z in roots_all)
    small = [m for m in mags if m < 0.1 * mags[-1]] if mags else []
    return 1.5 * max(small) if small and max(small) > 0 else None


def poles_figure(records, bounds_by_level, category, colours=None, fig=None):
    """Open- and closed-loop poles with the damping rays: a :class:`~matplotlib.figure.Figure`.

    Drawn into ``fig`` (an empty Figure) when given; see :func:`design_figures` for the
    arguments.
    """
    from matplotlib.lines import Line2D

    colours = colours or _colours(max(len(records), 1))
    fig = fig if fig is not None else new_figure((12.5, 9.0))
    grid = fig.add_gridspec(2, 2, height_ratios=[2.0, 1.0], left=0.07, right=0.98, bottom=0.08,
                            top=0.93, wspace=0.18, hspace=0.28)
    panels = (
        ("longitudinal", "Longitudinal: short period (far), phugoid (near origin)",
         "short_period_damping_min", r"\zeta_{sp}", "phugoid_damping_min", r"\zeta_p"),
        ("lateral", "Lateral: Dutch roll, roll subsidence, spiral (near origin)",
         "dutch_roll_damping_min", r"\zeta_d", None, None),
    )
    for col, (kind, title, zeta_attr, zeta_sym, zoom_zeta_attr, zoom_sym) in enumerate(panels):
        main = fig.add_subplot(grid[0, col])
        zoom = fig.add_subplot(grid[1, col])
        roots_all = []
        for r in records:
            roots_all += _roots(r, "open_loop", kind) + _roots(r, "closed_loop", kind)

        # the fast roots set the view; the origin is always in it
        re_min = min([z[0] for z in roots_all] + [0.0])
        re_max = max([z[0] for z in roots_all] + [0.0])
        im_max = max([abs(z[1]) for z in roots_all] + [0.0])
        omega_d_min = _bound(bounds_by_level, 1, "dutch_roll_frequency_min_radps") if kind == "lateral" else None
        span = max(-re_min, im_max, omega_d_min or 0.0, 1e-3)
        xlim = (min(re_min, -(omega_d_min or 0.0)) - 0.12 * span, max(re_max, 0.0) + 0.15 * span)
        ylim = (-max(im_max, omega_d_min or 0.0) - 0.12 * span, max(im_max, omega_d_min or 0.0) + 0.12 * span)
        # the axes are not to equal scale: at 1:1 the tall short-period cluster would leave most of a
        # panel empty; the rays and the arc are still drawn in data coordinates, so they stay exact
        main.set_xlim(*xlim)
        main.set_ylim(*ylim)
        far = 10 * span

        zeta_min = _bound(bounds_by_level, 1, zeta_attr)
        if zeta_min is not None:
            _damping_ray(main, zeta_min, None, "tab:red", far)
        if omega_d_min is not None:
            th = [math.pi / 2 + math.pi * i / 100 for i in range(101)]
            main.plot([omega_d_min * math.cos(t) for t in th], [omega_d_min * math.sin(t) for t in th],
                      color="tab:purple", ls=":", lw=1.5, zorder=2)
            main.text(-omega_d_min * math.cos(math.radians(35)), omega_d_min * math.sin(math.radians(35)),
                      rf"$\omega_{{d,min}}$ = {_fmt(omega_d_min)} rad/s (L1)", color="tab:purple", fontsize=8,
                      ha="right", va="bottom",
                      bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="tab:purple", lw=0.6, alpha=0.9),
                      zorder=7)
        t_r_max = _bound(bounds_by_level, 1, "roll_time_constant_max_s") if kind == "lateral" else None
        if t_r_max:
            # the roll root must lie left of -1/T_R; a short tick on the real axis marks it
            sigma = -1.0 / t_r_max
            h = 0.06 * (main.get_ylim()[1] - main.get_ylim()[0])
            main.plot([sigma, sigma], [-h, h], color="tab:brown", lw=2.0, zorder=3)
            main.text(sigma, -h, rf"$T_{{R,max}}$ = {_fmt(t_r_max)} s ", color="tab:brown", fontsize=8,
                      ha="right", va="top", zorder=7,
                      bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))

        radius = _zoom_radius(records, kind, roots_all, bounds_by_level)
        if radius is not None:
            zoom.set_xlim(-radius, radius)
            zoom.set_ylim(-radius, radius)
        zoom_zeta = _bound(bounds_by_level, 1, zoom_zeta_attr) if zoom_zeta_attr else None
        if zoom_zeta is not None and radius is not None:
            _damping_ray(zoom, zoom_zeta, None, "tab:red", 10 * radius)
        t2 = _bound(bounds_by_level, 1, "spiral_time_to_double_min_s") if kind == "lateral" else None
        if t2 and radius is not None:
            sigma = math.log(2) / t2
            zoom.axvspan(sigma, 10 * radius, color="tab:red", alpha=0.07, lw=0, zorder=0)
            zoom.axvline(sigma, color="tab:red", ls="--", lw=1.3, zorder=2)

        for ax in (main, zoom):
            # one scatter per loop and panel, whatever the number of conditions
            for loop in ("open_loop", "closed_loop"):
                pts = [(z, c) for r, c in zip(records, colours) for z in _roots(r, loop, kind)]
                if not pts:
                    continue
                xs, ys, cs = [z[0] for z, _ in pts], [z[1] for z, _ in pts], [c for _, c in pts]
                if loop == "open_loop":
                    ax.scatter(xs, ys, s=8.0**2, facecolors="white", edgecolors=cs, linewidths=1.6, zorder=5)
                else:
                    ax.scatter(xs, ys, s=7.0**2, facecolors=cs, edgecolors="k", linewidths=0.5, zorder=5)
            ax.axhline(0, color="0.4", lw=0.7, zorder=1)
            ax.axvline(0, color="0.4", lw=0.7, zorder=1)
            ax.grid(True, alpha=0.4)
            ax.set_xlabel(r"real part $\sigma$ [1/s]")
            ax.set_ylabel(r"imaginary part $\omega$ [rad/s]")

        if zeta_min is not None:
            _ray_text(main, zeta_min, rf"${zeta_sym}$ = {_fmt(zeta_min)} (L1 min)", "tab:red")
        if zoom_zeta is not None and radius is not None:
            _ray_text(zoom, zoom_zeta, rf"${zoom_sym}$ = {_fmt(zoom_zeta)} (L1 min)", "tab:red")
        if t2 and radius is not None:
            zoom.text(math.log(2) / t2, 0.9 * zoom.get_ylim()[1],
                      rf"spiral $T_{{2,min}}$ = {_fmt(t2)} s (L1) ", color="tab:red", fontsize=8, ha="right",
                      va="top", zorder=7, bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="tab:red",
                                                    lw=0.6, alpha=0.9))
        main.set_title(title, fontsize=10)
        if radius is not None:
            zoom.set_title(f"zoom on the origin (phugoid / spiral), ±{_fmt(radius)} on both axes", fontsize=9)
        else:
            zoom.set_title("near the origin: no slow roots", fontsize=9)
            zoom.set_xlim(-1, 1)
            zoom.set_ylim(-1, 1)
        if not roots_all:
            main.text(0.5, 0.5, "no eigenvalues", transform=main.transAxes, ha="center", va="center")

    named = _labels_to_draw([(i, i, r.get("name", f"#{i + 1}"), c) for i, (r, c) in enumerate(zip(records, colours))])
    handles = [Line2D([], [], ls="none", marker="o", mfc=c, mec=c, ms=8, label=name) for _, _, name, c in named]
    if len(named) < len(records):
        handles.append(Line2D([], [], ls="none", label=f"... {len(records) - len(named)} more conditions "
                                                          "(colour runs with problem order)"))
    handles += _marker_legend_handles()
    handles += [Line2D([], [], color="tab:red", ls="--", label="Level 1 damping minimum (shaded: below it)")]
    handles += [Line2D([], [], color="tab:purple", ls=":", label=r"Level 1 $\omega_d$ minimum")]
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.015), ncol=min(len(handles), 6),
               fontsize=9, frameon=True)
    fig.suptitle(f"Open- and closed-loop poles, every flight condition (Category {category})", fontsize=12)
    return fig


# --- figures 2 and 3: the Level charts ------------------------------------------

def _region_labels(ax, level_at, levels, obstacles=()):
    """Name each Level's region inside the part of it that no stricter Level covers.

    Nested regions leave each Level a part of its own whose shape depends on
    the bounds (for the Dutch roll, a thin strip or a wedge under the
    hyperbola); the name goes at the highest spot of that part where the
    whole name fits and no marker lies, found on a grid over the axes. A
    Level with no such spot is named in the legend only.

    Parameters
    ----------
    ax : matplotlib Axes
        With its limits final.
    level_at : callable
        ``level_at(x, y)`` -> numpy array of Levels (4 outside Level 3), data coordinates.
    levels : iterable of int
    obstacles : iterable of (x, y)
        Markers, data coordinates.

    Returns
    -------
    list of matplotlib Text
    """
    import numpy as np

    n = 120
    fig = ax.figure
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    u = (np.arange(n) + 0.5) / n
    U, V = np.meshgrid(u, u)  # V[i, j] = u[i]: rows go up the axes
    data = ax.transData.inverted().transform(ax.transAxes.transform(np.c_[U.ravel(), V.ravel()]))
    grid = level_at(data[:, 0], data[:, 1]).reshape(n, n)
    blocked = np.zeros((n, n), dtype=bool)
    for x, y in obstacles:
        fx, fy = ax.transAxes.inverted().transform(ax.transData.transform((x, y)))
        i, j = int(fy * n), int(fx * n)
        blocked[max(i - 3, 0):i + 4, max(j - 3, 0):j + 4] = True
    axes_box = ax.get_window_extent(renderer)
    out = []
    for level in levels:
        text = ax.text(0, 0, f"Level {level}", fontsize=9, fontweight="bold", color="0.2", ha="center",
                       va="center", transform=ax.transAxes, zorder=2)
        e = text.get_window_extent(renderer)
        wc = int(np.ceil(e.width / axes_box.width * n)) + 2
        hc = int(np.ceil(e.height / axes_box.height * n)) + 2
        free = ((grid == level) & ~blocked).astype(int)
        table = np.zeros((n + 1, n + 1), dtype=int)
        table[1:, 1:] = free.cumsum(0).cumsum(1)
        # window sums: a window of hc x wc cells whose lower-left cell is (i, j)
        sums = table[hc:, wc:] - table[:-hc, wc:] - table[hc:, :-wc] + table[:-hc, :-wc]
        fits = np.argwhere(sums == hc * wc)
        if len(fits) == 0:
            text.remove()
            continue
        top = fits[fits[:, 0] == fits[:, 0].max()]
        i, j = top[len(top) // 2]
        text.set_position(((j + wc / 2) / n, (i + hc / 2) / n))
        out.append(text)
    return out



def _log_limits(values, lo, hi):
    positive = [v for v in values if v is not None and v > 0]
    if positive:
        lo = min(lo, min(positive) / 1.3)
        hi = max(hi, max(positive) * 1.3)
    return lo, hi


def _clamp_log(value, lo):
    """A non-positive value cannot go on a log axis: pin it to the axis edge."""
    if value is None:
        return None
    return value if value > lo else lo * 1.02


def cap_figure(records, bounds_by_level, category, colours=None, ax=None):
    """CAP against ζsp on the Level regions, open to closed loop; returns the Figure (see :func:`design_figures`)."""
    colours = colours or _colours(max(len(records), 1))
    from matplotlib.patches import Patch, Rectangle
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    points = []
    for r, c in zip(records, colours):
        z0, p0 = (_field(r, "open_loop", "short_period", k) for k in ("damping_ratio", "cap"))
        z1, p1 = (_field(r, "closed_loop", "short_period", k) for k in ("damping_ratio", "cap"))
        points.append((r.get("name", "?"), c, z0, p0, z1, p1))
    x0, x1 = _log_limits([p[2] for p in points] + [p[4] for p in points], 0.1, 3.0)
    y0, y1 = _log_limits([p[3] for p in points] + [p[5] for p in points], 0.05, 20.0)

    fig, ax = _axes(ax, (8.0, 6.2))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color=_WORSE_COLOUR, zorder=0))
    handles, region_names = [], []
    for level in (3, 2, 1):
        zmin, zmax = (_bound(bounds_by_level, level, a) for a in ("short_period_damping_min",
                                                                  "short_period_damping_max"))
        cmin, cmax = (_bound(bounds_by_level, level, a) for a in ("cap_min", "cap_max"))
        if all(v is None for v in (zmin, zmax, cmin, cmax)):
            continue
        bx0, bx1 = zmin if zmin is not None else x0, zmax if zmax is not None else x1
        by0, by1 = cmin if cmin is not None else y0, cmax if cmax is not None else y1
        ax.add_patch(Rectangle((bx0, by0), bx1 - bx0, by1 - by0, fc=_LEVEL_COLOURS[level], ec="0.25",
                               lw=1.0, zorder=1))
        region_names.append(ax.text(bx0 * 1.03, by1 / 1.06, f"Level {level}", fontsize=10, fontweight="bold",
                                    color="0.2", ha="left", va="top", zorder=2))
        zeta_text = (f"{_fmt(zmin)} ≤ ζsp" if zmin is not None else "ζsp") + \
                    (f" ≤ {_fmt(zmax)}" if zmax is not None else "")
        cap_text = (f"{_fmt(cmin)} ≤ CAP" if cmin is not None else "CAP") + \
                   (f" ≤ {_fmt(cmax)}" if cmax is not None else "")
        handles.append(Patch(fc=_LEVEL_COLOURS[level], ec="0.25", label=f"Level {level}: {zeta_text}, {cap_text}"))
    handles = handles[::-1] + [Patch(fc=_WORSE_COLOUR, ec="0.25", label="worse than Level 3")]

    labels, moves = [], []
    for name, c, z0, p0, z1, p1 in points:
        before = (_clamp_log(z0, x0), _clamp_log(p0, y0)) if z0 is not None and p0 is not None else None
        after = (_clamp_log(z1, x0), _clamp_log(p1, y0)) if z1 is not None and p1 is not None else None
        moves.append((before, after, c))
        anchor = before or after
        pinned = [f"{sym} = {_fmt(v)}" for sym, v, lo in (("ζsp", z0, x0), ("CAP", p0, y0)) if v is not None
                  and v <= lo] if before else []
        if anchor is not None:
            labels.append((*anchor, name + (f" ({', '.join(pinned)}, off scale)" if pinned else ""), c))
    obstacles = _draw_moves(ax, moves)
    # plain numbers at 1-2-5 steps: over less than two decades matplotlib's default labels the
    # minor ticks in powers of ten that print over each other
    for axis, (lo, hi) in ((ax.xaxis, (x0, x1)), (ax.yaxis, (y0, y1))):
        ticks = [m * 10.0 ** e for e in range(-3, 4) for m in (1, 2, 5) if lo <= m * 10.0 ** e <= hi]
        axis.set_major_locator(FixedLocator(ticks))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(r"short-period damping ratio $\zeta_{sp}$ [-]")
    ax.set_ylabel(r"CAP = $\omega_{sp}^2/(n/\alpha)$ [g$^{-1}$ s$^{-2}$]")
    ax.set_title(f"Control anticipation parameter vs short-period damping\n"
                 f"MIL-F-8785C 3.2.2.1.1 / 3.2.2.1.2, Category {category}", fontsize=11)
    ax.grid(True, which="major", alpha=0.5, zorder=1.5)
    ax.grid(True, which="minor", alpha=0.15, zorder=1.5)
    ax.set_axisbelow(False)
    ax.legend(handles=handles + _marker_legend_handles(), loc="upper left", bbox_to_anchor=(1.02, 1.0),
              fontsize=8.5, title="regions / markers", title_fontsize=9)
    _place_labels(ax, labels, obstacles, avoid=region_names)
    return fig


def _dutch_roll_floor(zeta, omega_min, zeta_omega_min):
    """ωd lower boundary of a Level at ζd: the larger of the ωd floor and the ζd·ωd hyperbola."""
    floor = omega_min or 0.0
    if zeta_omega_min:
        floor = max(floor, zeta_omega_min / zeta if zeta > 0 else math.inf)
    return floor


_MAX_FLOOR_ENTRIES = 6     # legend entries for the φ/β-raised floors


def phi_beta_floors(records, bounds_by_level, colours, omega_max_radps, n=300):
    """The Level 1 Dutch-roll floors raised by Table VI's φ/β rule, one per condition where it applies.

    MIL-F-8785C Table VI raises the ζd·ωd minimum by ``slope·(ωd²|φ/β|d − 20)``
    where ωd²|φ/β|d exceeds 20 (rad/s)²; the plain floor of the Level regions is
    then not the one the condition is graded against. For each condition whose
    closed-loop Dutch roll has ωd²|φ/β|d above the threshold, the raised floor for
    its |φ/β|d, ζd = required(ωd)/ωd, from the ωd where the increase starts up to
    ``omega_max_radps`` (and not below Level 1's ζd and ωd minima).

    Returns
    -------
    list of (name, colour, phi_beta_ratio, zetas, omegas)
    """
    import numpy as np

    b1 = bounds_by_level.get(1) if bounds_by_level else None
    if b1 is None or not hasattr(b1, "dutch_roll_zeta_omega_required_radps"):
        return []
    threshold = b1.dutch_roll_phi_beta_threshold_rad2ps2
    zmin = _bound(bounds_by_level, 1, "dutch_roll_damping_min") or 0.0
    wmin = _bound(bounds_by_level, 1, "dutch_roll_frequency_min_radps") or 0.0
    floors = []
    for r, c in zip(records, colours):
        ratio = _field(r, "closed_loop", "dutch_roll", "phi_beta_ratio")
        wd = _field(r, "closed_loop", "dutch_roll", "natural_frequency_radps")
        if not ratio or wd is None or wd * wd * ratio <= threshold:
            continue
        start = max(math.sqrt(threshold / ratio), wmin)
        if start >= omega_max_radps:
            continue
        omegas = np.linspace(start, omega_max_radps, n)
        required = np.nan_to_num(b1.dutch_roll_zeta_omega_required_radps(omegas, ratio), nan=0.0)
        zetas = np.maximum(zmin, required / omegas)
        floors.append((r.get("name", "?"), c, ratio, zetas, omegas))
    return floors


def dutch_roll_figure(records, bounds_by_level, category, colours=None, ax=None):
    """ωd against ζd on the Level regions, open to closed loop; returns the Figure (see :func:`design_figures`).

    Where a condition's closed-loop Dutch roll falls under Table VI's φ/β rule, its
    raised Level 1 floor (:func:`phi_beta_floors`) is drawn dashed in its colour.
    """
    colours = colours or _colours(max(len(records), 1))
    import numpy as np
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    points = []
    for r, c in zip(records, colours):
        z0, w0 = (_field(r, "open_loop", "dutch_roll", k) for k in ("damping_ratio", "natural_frequency_radps"))
        z1, w1 = (_field(r, "closed_loop", "dutch_roll", k) for k in ("damping_ratio", "natural_frequency_radps"))
        points.append((r.get("name", "?"), c, z0, w0, z1, w1))
    zetas = [v for p in points for v in (p[2], p[4]) if v is not None]
    omegas = [v for p in points for v in (p[3], p[5]) if v is not None]
    zeta_mins = [v for v in (_bound(bounds_by_level, lv, "dutch_roll_damping_min") for lv in (1, 2, 3))
                 if v is not None]
    omega_mins = [v for v in (_bound(bounds_by_level, lv, "dutch_roll_frequency_min_radps") for lv in (1, 2, 3))
                  if v is not None]
    x0 = min([0.0] + zetas) - 0.03
    x1 = max([0.5] + [1.25 * z for z in zetas] + [2.0 * z for z in zeta_mins])
    y1 = max([2.5] + [1.25 * w for w in omegas] + [2.0 * w for w in omega_mins])

    fig, ax = _axes(ax, (8.0, 6.2))
    ax.set_xlim(x0, x1)
    ax.set_ylim(0.0, y1)
    ax.axhspan(0.0, y1, color=_WORSE_COLOUR, zorder=0)
    handles, drawn = [], []
    for level in (3, 2, 1):
        zmin = _bound(bounds_by_level, level, "dutch_roll_damping_min")
        wmin = _bound(bounds_by_level, level, "dutch_roll_frequency_min_radps")
        zwmin = _bound(bounds_by_level, level, "dutch_roll_zeta_omega_min_radps")
        if all(v is None for v in (zmin, wmin, zwmin)):
            continue
        start = zmin if zmin is not None else x0
        zs = np.linspace(start, x1, 600)
        floor = np.array([min(_dutch_roll_floor(z, wmin, zwmin), y1) for z in zs])
        ax.fill_between(zs, floor, y1, color=_LEVEL_COLOURS[level], zorder=1, lw=0)
        ax.plot(np.r_[start, zs], np.r_[y1, floor], color="0.25", lw=1.0, zorder=2)
        parts = [f"ζd ≥ {_fmt(zmin)}" if zmin is not None else None,
                 f"ωd ≥ {_fmt(wmin)} rad/s" if wmin is not None else None,
                 f"ζd·ωd ≥ {_fmt(zwmin)} rad/s" if zwmin is not None else None]
        handles.append(Patch(fc=_LEVEL_COLOURS[level], ec="0.25",
                             label=f"Level {level}: " + ", ".join(p for p in parts if p)))
        drawn.append((level, zmin, wmin, zwmin))
    handles = handles[::-1] + [Patch(fc=_WORSE_COLOUR, ec="0.25", label="worse than Level 3")]
    floors = phi_beta_floors(records, bounds_by_level, colours, y1)
    for name, c, ratio, zs, ws in floors[:_MAX_FLOOR_ENTRIES]:
        label = f"{name}: Level 1 floor raised by |φ/β|d = {ratio:.3g} (ωd²|φ/β|d > 20)"
        ax.plot(zs, ws, color=c, lw=1.4, ls="--", zorder=2.5, label=label, gid="phi_beta_floor")
        # the legend names a few; a thousand entries would take seconds to lay out and
        # cover the chart (the labels are capped alike)
        handles.append(Line2D([], [], color=c, lw=1.4, ls="--", label=label))
    if len(floors) > _MAX_FLOOR_ENTRIES:
        # the others in one collection: a thousand Line2D artists took 2 s to make and draw
        from matplotlib.collections import LineCollection

        rest = floors[_MAX_FLOOR_ENTRIES:]
        ax.add_collection(LineCollection([np.column_stack([zs, ws]) for _, _, _, zs, ws in rest],
                                         colors=[c for _, c, _, _, _ in rest], linewidths=1.4, linestyles="--",
                                         zorder=2.5, gid="phi_beta_floors_more"))
        handles.append(Line2D([], [], color="0.4", lw=1.4, ls="--",
                              label=f"and {len(floors) - _MAX_FLOOR_ENTRIES} more conditions' raised floors"))

    labels, moves = [], []
    for name, c, z0, w0, z1, w1 in points:
        before = (z0, w0) if z0 is not None and w0 is not None else None
        after = (z1, w1) if z1 is not None and w1 is not None else None
        moves.append((before, after, c))
        anchor = before or after
        if anchor is not None:
            labels.append((*anchor, name, c))
    obstacles = _draw_moves(ax, moves)

    # the regions' Levels by the grading's own implementation, on the bounds drawn
    from fcs_design.qualities.flying_qualities import level_map

    floors_of = {lv: (zmin, wmin, zwmin) for lv, zmin, wmin, zwmin in drawn}
    per_parameter = {parameter: tuple((floors_of.get(lv, (None, None, None))[k], None) for lv in (1, 2, 3))
                     for k, parameter in enumerate(("damping_ratio", "natural_frequency_radps", "zeta_omega"))}

    def level_at(z, w):
        return level_map({"damping_ratio": z, "natural_frequency_radps": w, "zeta_omega": z * w}, per_parameter)

    markers = [p for name, c, z0, w0, z1, w1 in points for p in ((z0, w0), (z1, w1)) if None not in p]
    region_names = _region_labels(ax, level_at, [lv for lv, *_ in drawn], markers + obstacles)
    ax.set_xlabel(r"Dutch-roll damping ratio $\zeta_d$ [-]")
    ax.set_ylabel(r"Dutch-roll natural frequency $\omega_d$ [rad/s]")
    ax.set_title(f"Dutch-roll frequency vs damping\nMIL-F-8785C 3.3.1.1 Table VI, Category {category}",
                 fontsize=11)
    ax.grid(True, alpha=0.5)
    ax.set_axisbelow(False)
    ax.legend(handles=handles + _marker_legend_handles(), loc="upper left", bbox_to_anchor=(1.02, 1.0),
              fontsize=8.5, title="regions / markers", title_fontsize=9)
    _place_labels(ax, labels, obstacles, avoid=region_names)
    return fig


# --- figure 4: gains ------------------------------------------------------------

def gains_figure(records, gain_names, category, fig=None):
    """Each gain against q̄, one panel per gain; returns the Figure (drawn into ``fig`` when given)."""

    rows = sorted(((q, r) for r in records if (q := _finite_or_none(r.get("dynamic_pressure_pa"))) is not None),
                  key=lambda qr: qr[0])
    present = [g for g in gain_names if any(_finite_or_none((r.get("gains") or {}).get(g)) is not None for _, r in rows)]
    n = max(len(present), 1)
    fig = fig if fig is not None else new_figure((7.5, 1.2 + 2.1 * n))
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)
    axes = axes[:, 0]
    q_kpa = [q / 1000.0 for q, _ in rows]
    if q_kpa:
        pad = max(0.08 * (max(q_kpa) - min(q_kpa)), 0.05 * max(abs(max(q_kpa)), 1.0))
        axes[0].set_xlim(min(q_kpa) - pad, max(q_kpa) + pad)
    for ax, g in zip(axes, present):
        pts = [(q / 1000.0, v, r.get("name", "?")) for q, r in rows
               if (v := _finite_or_none((r.get("gains") or {}).get(g))) is not None]
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        ax.plot(xs, ys, marker="o", ms=6, lw=1.4, color="tab:blue")
        lo, hi = min(ys + [0.0]), max(ys + [0.0])
        pad = 0.2 * (hi - lo) if hi > lo else 0.5 * max(abs(hi), 1e-3)
        ax.set_ylim(lo - pad, hi + pad)
        ax.axhline(0, color="0.4", lw=0.7)
        symbol, unit = gain_label(g)
        ax.set_ylabel(f"{symbol} [{unit}]", fontsize=9)
        ax.grid(True, alpha=0.4)
        ax.legend([f"{symbol}, one point per condition"], loc="best", fontsize=8)
    if not present:
        axes[0].text(0.5, 0.5, "no gains with a dynamic pressure", transform=axes[0].transAxes,
                     ha="center", va="center")
    axes[-1].set_xlabel(r"dynamic pressure $\bar q$ [kPa]")
    axes[0].set_title(f"Scheduled feedback gains vs dynamic pressure (Category {category})", fontsize=11)
    # names are placed in screen space, so only once the layout has settled
    fig.tight_layout()
    fig.draw_without_rendering()
    for ax, g in zip(axes, present):
        pts = [(q / 1000.0, v, r.get("name", "?")) for q, r in rows
               if (v := _finite_or_none((r.get("gains") or {}).get(g))) is not None]
        _place_labels(ax, [(x, y, name, "0.15") for x, y, name in pts], draw=False)
    return fig


# --- the figures ----------------------------------------------------------------

def design_figures(records, bounds_by_level, category, gain_names=None):
    """The design figures: poles, CAP–ζsp, Dutch roll ζd–ωd and gains against q̄.

    Parameters
    ----------
    records : list of dict
        One per flight condition, JSON-ready: ``name``, ``dynamic_pressure_pa``,
        ``gains`` (``{"K_q": ..., ...}``) and ``open_loop`` / ``closed_loop``,
        each with the modes (``short_period``, ``phugoid``, ``roll_subsidence``,
        ``dutch_roll``, ``spiral``) and ``eigenvalues`` (``longitudinal``,
        ``lateral``: ``[[re, im], ...]`` or None). A None or missing number
        leaves its marker out.
    bounds_by_level : dict
        ``{1: b1, 2: b2, 3: b3}``, each as returned by
        :func:`fcs_design.qualities.flying_qualities.level_bounds` (attributes None where
        the Level sets no bound). A missing Level is not drawn.
    category : str
        Flight Phase Category, "A", "B" or "C", for the titles.
    gain_names : sequence of str, optional
        Gains to plot, in order; default: those of the law registry that any
        record has, then any others. A gain no record has is left out.

    Returns
    -------
    list of (str, str, matplotlib.figure.Figure)
        (file name, caption, figure) for ``poles.png``, ``cap_zeta.png``,
        ``dutch_roll.png`` and ``gains_qbar.png``, in that order. The figures are
        plain :class:`~matplotlib.figure.Figure` objects, not pyplot's: render them
        with ``fig.savefig`` (the report does, to PNG) or show them in a notebook.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> b = SimpleNamespace(short_period_damping_min=0.35, short_period_damping_max=1.3,
    ...                     cap_min=0.28, cap_max=3.6, dutch_roll_damping_min=0.19)
    >>> rec = {"name": "C1", "dynamic_pressure_pa": 2.0e4, "gains": {"K_q": 0.3},
    ...        "open_loop": {"short_period": {"damping_ratio": 0.3, "cap": 0.37}},
    ...        "closed_loop": {"short_period": {"damping_ratio": 0.5, "cap": 0.42}}}
    >>> figs = design_figures([rec], {1: b}, "A")
    >>> [name for name, _, _ in figs]
    ['poles.png', 'cap_zeta.png', 'dutch_roll.png', 'gains_qbar.png']
    >>> type(figs[1][2]).__name__
    'Figure'
    """
    records = list(records or [])
    bounds_by_level = dict(bounds_by_level or {})
    if gain_names is None:
        seen = [g for r in records for g in (r.get("gains") or {})]
        gain_names = [g for g in LAWS if g in seen] + list(dict.fromkeys(g for g in seen if g not in LAWS))
    colours = _colours(max(len(records), 1))

    out = []
    fig = poles_figure(records, bounds_by_level, category, colours)
    out.append(("poles.png",
                f"Open-loop (hollow) and closed-loop (filled) poles of every flight condition, "
                f"longitudinal and lateral, with the Category {category} Level 1 damping rays (ζsp,min; "
                f"ζd,min) and the ωd,min arc; the upper panels are scaled to the short-period, Dutch-roll "
                f"and roll roots (axes not to equal scale), the lower panels zoom on the square around the origin that holds "
                f"the phugoid and spiral roots (with ζp,min and the spiral time-to-double limit).",
                fig))
    fig = cap_figure(records, bounds_by_level, category, colours)
    out.append(("cap_zeta.png",
                f"CAP against short-period damping, open loop (hollow) to closed loop (filled), on the "
                f"MIL-F-8785C Category {category} Level 1/2/3 regions (ζsp and CAP bands; the ωsp floors "
                f"are not drawn).",
                fig))
    fig = dutch_roll_figure(records, bounds_by_level, category, colours)
    out.append(("dutch_roll.png",
                f"Dutch-roll frequency against damping, open loop (hollow) to closed loop (filled), on the "
                f"MIL-F-8785C Category {category} Level 1/2/3 regions (ζd, ωd and ζd·ωd minima).",
                fig))
    fig = gains_figure(records, list(gain_names), category)
    out.append(("gains_qbar.png",
                "Scheduled feedback gains against dynamic pressure, one point per flight condition "
                "(rate gains in rad/(rad/s) = s, angle gains in rad/rad).",
                fig))
    return out
