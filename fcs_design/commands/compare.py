"""``python -m fcs_design.compare PROBLEM.yaml [--designers NAME ...] [--out DIR]``: designers side by side.

Each designer named (registered in :mod:`fcs_design.design.designers`) designs the
problem's laws through the same ``solve`` (the same plants, the same independent check,
margins and time responses); the comparison writes one table (``comparison.md``, also
printed), its numbers (``comparison.json``) and one figure (``figures/comparison.png``):

* control effort: the largest Euclidean norm of a condition's gains, and per surface the
  peak of the laws' own command Σ K_g y_g [deg] in the standard manoeuvres
  (:data:`fcs_design.qualities.time_response.MANOEUVRES`, closed loop; the pilot's
  command, the same for every designer, left out). For a design with a dynamic
  compensator (LQG/LTR) the norm is the largest ‖[C D]‖ of its compensators at a condition
  (its static gains are zero), the command its surfaces' deflection less the pilot's
  command where the surface is ideal (with an actuator: not measured, "-");
* the Level of each criterion, the worst over the conditions;
* the worst gain and phase margins over conditions and loops (MIL-F-9490D: 6 dB, 45°);
* the ±20 % robustness fraction: the independent check on fresh Monte Carlo plants
  (:data:`ROBUSTNESS_SAMPLES` per condition, seed :data:`ROBUSTNESS_SEED`, the default
  derivatives of :mod:`fcs_design.plant.perturbation`) and the worst plant's limiting
  requirement;
  (not for a problem whose conditions bring their own state-space models: "-");
* the solve time (models, design, check, margins and responses);
* for the autopilot examples (an outer loop on θ or φ), the reference responses of
  :mod:`fcs_design.qualities.command_tracking`: the worst θ/θc or φ/φc 20 s after a step of
  the reference (1 is perfect tracking), the slowest 90 % rise time and, in the turn, the
  largest sideslip per unit φc.

Exit 0 when the comparison is written (whatever the designers reach), 2 on bad input,
3 when the outputs cannot be written.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

from fcs_design.commands import cli

__all__ = ["main", "compare", "DEFAULT_DESIGNERS", "ROBUSTNESS_SAMPLES", "ROBUSTNESS_SEED"]

DEFAULT_DESIGNERS = ("pole_matching", "lqr", "eigenstructure")
ROBUSTNESS_SAMPLES = 24
ROBUSTNESS_SEED = 2021     # not any design set's seed: fresh plants
EXIT_CODES = "0 the comparison written; 2 bad input (one line, nothing written); 3 the outputs could not be written."


def _norm(values):
    return math.sqrt(sum(v * v for v in values))


def _worst_margins(margins):
    gm, pm = math.inf, math.inf
    for loops in (margins or {}).values():
        for m in loops.values():
            if m.gain_margin_db is not None:
                gm = min(gm, m.gain_margin_db)
            if m.phase_margin_deg is not None:         # signed as python-control gives it: its size counts
                pm = min(pm, abs(m.phase_margin_deg))
    return gm, pm


def _peak_feedback(responses, gains):
    """surface -> peak |Σ K_g y_g| [deg]: the laws' own command in the standard manoeuvres, closed loop.

    The pilot's command is left out: it is the same for every designer.
    """
    import numpy as np

    from fcs_design.laws.registry import LAWS

    peaks = {}
    for flown in (responses or {}).values():
        closed = flown["closed_loop"]
        if closed.summary is not None:
            # every condition's peak per surface, made as its block was flown (the histories are not kept)
            for surface, per_row in closed.summary["feedback_peak_rad"].items():
                if per_row.size and np.all(np.isfinite(per_row)):
                    peaks[surface] = max(peaks.get(surface, 0.0), float(np.degrees(np.max(per_row))))
            continue
        by_surface = {}
        for g, y in closed.signals.items():
            k = np.array([gains[c].get(g, 0.0) for c in flown["conditions"]])
            by_surface.setdefault(LAWS[g].surface, []).append(k[:, None] * np.asarray(y, dtype=float))
        for surface, parts in by_surface.items():
            u = np.sum(parts, axis=0)
            if u.size and np.all(np.isfinite(u)):
                peaks[surface] = max(peaks.get(surface, 0.0), float(np.degrees(np.max(np.abs(u)))))
    return peaks


def _levels(checks):
    """criterion -> the worst Level over the conditions (None: not graded anywhere)."""
    out = {}
    for c in checks:
        for name, grade in c.closed_loop.grade.items():
            if grade.level is None:
                out.setdefault(name, None)
            else:
                out[name] = max(out.get(name) or 0, grade.level)
    return out


def compare(problem, designers):
    """{designer: row} for ``problem``: each designer's solve, graded and measured alike."""
    from fcs_design.design.robustness import robustness
    from fcs_design.design.run import solve_problem
    from fcs_design.plant.perturbation import PerturbationSpec
    from fcs_design.qualities.analysis import analyze_problem

    analysis = analyze_problem(problem)
    spec = PerturbationSpec(fraction=0.20, max_vertices=1, samples=ROBUSTNESS_SAMPLES, seed=ROBUSTNESS_SEED)
    rows = {}
    for name in designers:
        t0 = time.perf_counter()
        outcome = solve_problem(problem, analysis, designer=name)
        solve_s = time.perf_counter() - t0
        gains = {c.name: c.gains for c in outcome.checks}
        loop = outcome.analysis.problem.loop          # with a design's compensators
        fresh = _perturbable(lambda: robustness(problem, gains, spec, elements=loop))
        worst = None if fresh is None else min(fresh, key=lambda r: (r.fraction_level1, r.worst.margin))
        gm, pm = _worst_margins(outcome.margins)
        n_level1 = sum(c.level1 for c in outcome.checks)
        rows[name] = {
            "designer": name, "success": bool(outcome.design.success), "relaxed": bool(outcome.design.relaxed),
            "level1_conditions": f"{n_level1}/{len(outcome.checks)}", "ready": bool(outcome.ready),
            "levels": _levels(outcome.checks),
            "gains": gains,
            "gain_norm_max": (max(_norm(g.values()) for g in gains.values()) if not loop.compensators
                              else _compensator_norm(loop, gains)),
            "peak_feedback_deg": (_peak_feedback(outcome.responses, gains) if not loop.compensators
                                  else _peak_compensated(outcome.responses, loop)),
            "gain_margin_min_db": None if gm == math.inf else gm,
            "phase_margin_min_deg": None if pm == math.inf else pm,
            "robust_fraction": None if fresh is None else
            sum(r.fraction_level1 * r.samples for r in fresh) / sum(r.samples for r in fresh),
            "robust_worst": "-" if worst is None else f"{worst.name}: {worst.worst.requirement} ({worst.worst.margin:+.2f})",
            "solve_time_s": solve_s,
            "designer_report": outcome.design.report,     # e.g. the LQR's guaranteed margins, the eigenvectors
            "misses": sorted({line.split(": ", 1)[1].split(" = ")[0].split(" is Level")[0]
                              for c in outcome.checks for line in c.failures}),
            "tracking": _tracking(outcome, gains, loop),
        }
    return rows


def _tracking(outcome, gains, loop):
    """{law: {worst_final, slowest_rise_s, beta_peak_per_phi}} over the conditions (the outer loops only)."""
    from fcs_design.qualities.command_tracking import tracking

    per = tracking(outcome.analysis, gains, loop)
    out = {}
    for rows in per.values():
        for law, f in rows.items():
            w = out.setdefault(law, {"worst_final": None, "slowest_rise_s": None, "beta_peak_per_phi": None})
            if w["worst_final"] is None or abs(f["final"] - 1.0) > abs(w["worst_final"] - 1.0):
                w["worst_final"] = f["final"]
            rise = f["rise_time_s"]
            w["slowest_rise_s"] = rise if w["slowest_rise_s"] is None or (rise or math.inf) > w["slowest_rise_s"] \
                else w["slowest_rise_s"]
            if "beta_peak_per_phi" in f:
                w["beta_peak_per_phi"] = max(w["beta_peak_per_phi"] or 0.0, f["beta_peak_per_phi"])
    return out


def _perturbable(run):
    """``run()``, or None where the problem's models cannot be perturbed (a condition's own state space)."""
    from fcs_design.errors import InputError

    try:
        return run()
    except InputError:
        return None


def _compensator_norm(loop, gains):
    """The largest over the conditions of ‖[C D]‖ (Frobenius) of its compensators together."""
    import numpy as np

    def norm(name):
        return math.sqrt(sum(float(np.sum(M ** 2)) for c in loop.compensators for M in c.at(name).statespace()[2:]))
    return max(norm(name) for name in gains)


def _peak_compensated(responses, loop):
    """surface -> peak |deflection − pilot's command| [deg] of the ideal surfaces a compensator drives."""
    import numpy as np

    from fcs_design.qualities.time_response import MANOEUVRES, _command_values

    by_name = {m.name: m for m in MANOEUVRES}
    driven = {s for c in loop.compensators for s in c.outputs}
    peaks = {}
    for name, flown in (responses or {}).items():
        closed = flown["closed_loop"]
        for surface, h in closed.surfaces.items():
            if surface not in driven or loop.actuator(surface) is not None:
                continue
            m = by_name.get(name)
            if h.summary is not None and m is not None:
                # every condition's peak, made as its block was flown (only a few histories are kept)
                u = h.summary["peak_less_command_rad"]
            else:
                pilot = _command_values(m, closed.time_s) if m is not None and m.surface == surface else 0.0
                u = np.asarray(h.deflection_rad, dtype=float) - pilot
            if u.size and np.all(np.isfinite(u)):
                peaks[surface] = max(peaks.get(surface, 0.0), float(np.degrees(np.max(np.abs(u)))))
    return peaks


def _fmt(x, digits=2, unit=""):
    if x is None:
        return "inf" if unit in (" dB", " deg") else "-"
    return f"{x:.{digits}f}{unit}"


def table(problem_name, rows):
    """The comparison as one markdown table (a row per measure, a column per designer)."""
    names = list(rows)
    criteria = list(dict.fromkeys(k for r in rows.values() for k in r["levels"]))
    surfaces = list(dict.fromkeys(s for r in rows.values() for s in r["peak_feedback_deg"]))
    lines = [f"| {problem_name} | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]

    def add(label, cells):
        lines.append(f"| {label} | " + " | ".join(cells) + " |")

    add("Level 1 conditions (independent check)", [rows[n]["level1_conditions"] for n in names])
    for c in criteria:
        add(f"Level: {c}", ["-" if rows[n]["levels"].get(c) is None else str(rows[n]["levels"][c]) for n in names])
    add("largest gain norm", [_fmt(rows[n]["gain_norm_max"], 3) for n in names])
    for s in surfaces:
        add(f"peak {s} feedback command in the manoeuvres [deg]", [_fmt(rows[n]["peak_feedback_deg"].get(s), 2) for n in names])
    add("worst gain margin [dB]", [_fmt(rows[n]["gain_margin_min_db"], 1, " dB").replace(" dB", "") for n in names])
    add("worst phase margin [deg]", [_fmt(rows[n]["phase_margin_min_deg"], 1, " deg").replace(" deg", "")
                                     for n in names])
    add(f"Level 1 on ±20 % plants ({ROBUSTNESS_SAMPLES}/condition)",
        ["-" if rows[n]["robust_fraction"] is None else f"{rows[n]['robust_fraction']:.0%}" for n in names])
    add("worst perturbed plant", [rows[n]["robust_worst"] for n in names])
    tracked = list(dict.fromkeys(law for r in rows.values() for law in r.get("tracking", {})))
    for law in tracked:
        what = {"K_theta": "θ/θc", "K_phi": "φ/φc"}.get(law, law)
        cells = [rows[n].get("tracking", {}).get(law) for n in names]
        add(f"worst {what} 20 s after a reference step", ["-" if c is None else _fmt(c["worst_final"], 3) for c in cells])
        add(f"slowest 90 % rise of {what} [s]", ["-" if c is None else _fmt(c["slowest_rise_s"], 2) for c in cells])
        if any(c is not None and c["beta_peak_per_phi"] is not None for c in cells):
            add("largest sideslip per unit φc in the turn [rad/rad]", ["-" if c is None or c["beta_peak_per_phi"] is None
                                                        else _fmt(c["beta_peak_per_phi"], 3) for c in cells])
    add("solve time [s]", [_fmt(rows[n]["solve_time_s"], 2) for n in names])
    return "\n".join(lines) + "\n"


def figure(problem_name, rows):
    """One figure: effort, margins, robustness and time per designer (PNG bytes)."""
    from matplotlib.figure import Figure

    from fcs_design.report.render import png

    names = list(rows)
    fig = Figure(figsize=(10, 7), layout="constrained")
    panels = [("largest gain norm", [rows[n]["gain_norm_max"] for n in names]),
              ("peak feedback command [deg]", [max(rows[n]["peak_feedback_deg"].values(), default=0.0)
                                                 for n in names]),
              ("worst phase margin [deg] (45 required)", [rows[n]["phase_margin_min_deg"] or 0.0 for n in names]),
              ("Level 1 on ±20 % plants [%]", [100.0 * (rows[n]["robust_fraction"] or 0.0) for n in names]),
              ("Level 1 conditions", [int(rows[n]["level1_conditions"].split("/")[0]) for n in names]),
              ("solve time [s]", [rows[n]["solve_time_s"] for n in names])]
    for i, (title, values) in enumerate(panels):
        ax = fig.add_subplot(2, 3, i + 1)
        ax.bar(range(len(names)), values, color=["C0", "C1", "C2", "C3", "C4"][:len(names)])
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(names, rotation=20, fontsize=8)
        ax.set_title(title, fontsize=9)
        if "phase" in title:
            ax.axhline(45.0, color="k", lw=0.8, ls="--")
    fig.suptitle(f"{problem_name}: designers compared (same plants, same independent check)")
    return png(fig)


def main(argv=None):
    p = cli.parser("python -m fcs_design.compare",
                   "Design the same problem with several designers and compare effort, Levels, margins, "
                   "robustness and time.", EXIT_CODES)
    p.add_argument("--designers", nargs="+", metavar="NAME", default=list(DEFAULT_DESIGNERS),
                   help=f"registered designers (default: {' '.join(DEFAULT_DESIGNERS)})")
    args = p.parse_args(argv)
    from fcs_design.design.designers import designer_entry
    from fcs_design.io.outputs import check_output_folder, write_all
    from fcs_design.io.problem import load_problem

    problem = load_problem(args.problem)
    for name in args.designers:
        designer_entry(name)               # an unknown name is bad input, before any work
    folder = Path(args.out) if args.out else Path("reports") / f"{problem.name}_compare"
    check_output_folder(folder)            # refused before any work

    rows = compare(problem, tuple(dict.fromkeys(args.designers)))
    text = table(problem.name, rows)
    files = {"comparison.md": f"# {problem.name}: designers compared\n\n{text}",
             "comparison.json": json.dumps(rows, indent=1, default=float) + "\n",
             "figures/comparison.png": figure(problem.name, rows)}
    print(text, end="")
    write_all(folder, files)
    print(f"wrote comparison.md, comparison.json, figures/comparison.png in {folder}/")
    return 0


if __name__ == "__main__":
    cli.run(main)
