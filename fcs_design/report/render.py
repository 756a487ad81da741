"""The report (Markdown with figures) and the set of files a command writes."""

from __future__ import annotations

from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3

__all__ = ["analysis_files", "solve_files", "check_files", "gain_schedule", "modes_markdown", "margins_markdown",
           "responses_markdown", "png"]


def png(fig, dpi=110):
    """Render a Figure to PNG bytes with the non-interactive Agg canvas (the report's choice alone)."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    import matplotlib

    FigureCanvasAgg(fig)            # attaches itself to the figure
    # the tight box from the artists' extents, then one draw: bbox_inches="tight" draws the
    # whole figure once more only to find it (the same pixels, measured; 0.62 -> 0.39 s
    # on a figure of 256 lines of 1500 points)
    fig.set_dpi(dpi)
    box = fig.get_tightbbox(fig.canvas.get_renderer()).padded(matplotlib.rcParams["savefig.pad_inches"])
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches=box)
    return buffer.getvalue()


def _rendered(figures):
    return [(name, caption, png(fig)) for name, caption, fig in figures]


# At this many conditions and more, the figures that do not depend on the number of
# conditions (the aircraft's static derivatives and the time responses of a few
# conditions, about 3 s) are drawn in a forked worker while this process draws the
# design figures (measured at 1000 conditions on 2 cores: report 5.2 s, design 5-6 s).
PARALLEL_MIN_CONDITIONS = 100
_FIXED = {}     # what the forked worker draws, handed over by the fork itself (no pickling)


def _fixed_figures(outcome):
    from fcs_design.plotting.static import static_stability_figures

    p = outcome.analysis.problem
    out = _rendered(static_stability_figures(p.aircraft)) if p.aircraft is not None else []
    if outcome.responses:
        from fcs_design.plotting.responses import response_figures

        out += _rendered(response_figures(outcome.responses))
    return out


def _fixed_in_worker():
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)     # the parent alone answers Ctrl-C
    return _fixed_figures(_FIXED["outcome"])


def _start_fixed(outcome):
    """A pending result of :func:`_fixed_figures`: a forked worker's where it pays, else None."""
    import multiprocessing

    if (len(outcome.analysis.conditions) < PARALLEL_MIN_CONDITIONS or (multiprocessing.cpu_count() or 1) < 2
            or "fork" not in multiprocessing.get_all_start_methods()):
        return None
    _FIXED["outcome"] = outcome
    try:
        pool = multiprocessing.get_context("fork").Pool(1)
    except OSError:
        return None
    finally:
        _FIXED.clear()
    return pool, pool.apply_async(_fixed_in_worker)


def _finish_fixed(pending, outcome):
    if pending is None:
        return _fixed_figures(outcome)
    pool, result = pending
    try:
        return result.get()
    except Exception:            # the worker failed (e.g. out of memory): draw them here
        return _fixed_figures(outcome)
    finally:
        pool.terminate()

def _rows():
    """(criterion, title, the record values shown) of every modal criterion, in registry order."""
    from fcs_design.qualities.criteria import registered

    return [(c.name, c.title, c.report_parameters) for c in registered() if set(c.needs) == {"modes"}]


_NAMES = {"natural_frequency_radps": "ωn", "damping_ratio": "ζ", "cap": "CAP", "time_to_double_s": "T2",
          "time_constant_s": "T", "zeta_omega_radps": "ζωn", "eigenvalue": "λ",
          "n_alpha_g_per_rad": "n/α [g/rad]", "phi_beta_ratio": "|φ/β|",
          "omega2_phi_beta_rad2ps2": "ωn²|φ/β|", "zeta_omega_min_radps": "Level 1 ζωn min"}


_LINEAR_MODEL_TEXT = {
    "standard": "The lateral model carries no fictitious sideslip-rate derivatives (ξ3, ξ4 from Clβ̇, Cnβ̇, "
                "zero unless the table gives them) and n/α is MIL-F-8785C's (U0/g)/Tθ2, the steady normal load "
                "per unit α for an elevator step at constant speed.",
    "report": "As the founding report prints it: eq. (45) ξ3 = I'z1·Clβ, ξ4 = I'x1·Cnβ and CAP with the "
              "shortcut n/α = q̄S·CLα/W (reproduces the report's figures; not the consistent model).",
}


def _phase(spec):
    return "" if spec.flight_phase is None else f", flight phase {spec.flight_phase}"


def _fmt(x):
    return "–" if x is None else f"{x:.4f}"


def _level(level):
    return "–" if level is None else ("worse than 3" if level == WORSE_THAN_LEVEL_3 else str(level))


def modes_markdown(records, sections=("open_loop",)):
    """A Markdown table of every mode of every condition, with its level."""
    header = "| condition | mode | " + " | ".join(f"{s.replace('_', ' ')} | level" for s in sections) + " |"
    lines = [header, "|" + "---|" * (2 + 2 * len(sections))]
    for rec in records:
        for key, title, params in _rows():
            cells = []
            present = False
            for s in sections:
                m = rec[s].get(key)
                if m is None or m.get("modelled") is False:
                    cells += ["–", "–"]
                    continue
                present = True
                text = ", ".join(f"{_NAMES.get(p, p)} {_fmt(m.get(p))}" for p in params if m.get(p) is not None)
                if m.get("note"):
                    text += f" ({m['note']})"
                cells += [text or "not identified", _level(m.get("level"))]
            if present:
                lines.append(f"| {rec['name']} | {title} | " + " | ".join(cells) + " |")
        lines.append(f"| {rec['name']} | **worst** | " + " | ".join(f" | **{_level(rec[s]['level'])}**"
                                                                     for s in sections).lstrip(" |") + " |")
    return "\n".join(lines)


def _designer_text(name):
    from fcs_design.design.designers import designers

    return next((e.description for e in designers() if e.name == name), "a designer given through the API")


def criteria_markdown(record):
    """Every criterion graded on the closed loop: its Level per condition, its source, designed for or checked."""
    from fcs_design.qualities.criteria import MODAL, registered_criterion

    names = []
    for r in record["conditions"]:
        graded = [n for n, m in r.get("closed_loop", {}).items()
                  if isinstance(m, dict) and "level" in m and "checks" in m]
        for n in graded + list(r.get("criteria", {})):
            if n not in names:
                names.append(n)
    if not names:
        return "No criterion was graded."
    rows = ["| criterion | source | design | " + " | ".join(r["name"] for r in record["conditions"]) + " |",
            "|---|---|---|" + "---|" * len(record["conditions"])]
    for n in names:
        c = registered_criterion(n)
        levels = []
        for r in record["conditions"]:
            m = r.get("criteria", {}).get(n) or r.get("closed_loop", {}).get(n)
            levels.append("–" if not m or m.get("modelled") is False else
                          _level(m.get("level")) + ("" if m.get("margin") is None else f" ({m['margin']:+.3f})"))
        recorded = next((r.get("criteria", {}).get(n, {}).get("designed") for r in record["conditions"]
                         if r.get("criteria", {}).get(n, {}).get("designed")), None)
        design = (recorded or c.designed) + ("" if c.gating or n in MODAL else ", not gating")
        rows.append(f"| {c.title} | {c.source} | {design} | " + " | ".join(levels) + " |")
    return "\n".join(rows + ["", "Level (margin to the Level 1 boundary, normalised; positive inside). "
                              "`posed`: the designer constrains it; `checked only`: the independent check grades it."])


def _condition_table(records):
    lines = ["| condition | H [m] | Mach | V [m/s] | ρ [kg/m³] | q̄ [Pa] | extrapolation |", "|---|---|---|---|---|---|---|"]
    for r in records:
        ex = [f"{t}: {e['mach_beyond']:.3f} Mach, {e['altitude_beyond_km']:.2f} km ({e['policy']})"
              + (f", sign changed: {', '.join(e['sign_changes'])}" if e["sign_changes"] else "")
              for t, e in r["extrapolation"].items() if e["extrapolated"] or e["sign_changes"]]
        lines.append(f"| {r['name']} | {r['altitude_m']:g} | {r['mach']:g} | {r['airspeed_mps']:.2f} | "
                     f"{r['density_kgpm3']:.4f} | {r['dynamic_pressure_pa']:.1f} | {'; '.join(ex) or 'none'} |")
    return "\n".join(lines)


def _approximations_table(records):
    """Exact values beside the report's approximate formulas (48)-(54)."""
    rows = [("short_period", "damping_ratio", "ζsp (48)"), ("short_period", "natural_frequency_radps", "ωsp [rad/s] (48)"),
            ("phugoid", "damping_ratio", "ζp (49)"), ("phugoid", "natural_frequency_radps", "ωp [rad/s] (49)"),
            ("roll_subsidence", "time_constant_s", "T_R [s] (51)-(52)"),
            ("dutch_roll", "damping_ratio", "ζd (53)"), ("dutch_roll", "natural_frequency_radps", "ωd [rad/s] (53)"),
            ("spiral", "eigenvalue", "λs [1/s] (54)")]
    lines = ["| condition | parameter | exact | approximate |", "|---|---|---|---|"]
    for r in records:
        ol = r["open_loop"]
        for mode, key, label in rows:
            approx = ol.get(mode, {}).get("approximate", {}).get(key)
            if approx is not None or ol.get(mode, {}).get(key) is not None:
                lines.append(f"| {r['name']} | {label} | {_fmt(ol[mode].get(key))} | {_fmt(approx)} |")
    return "\n".join(lines)


def analysis_files(analysis, record):
    """Every file ``analyze`` writes, rendered in memory: {relative name: content}."""
    from fcs_design.plotting.static import static_stability_figures
    from fcs_design.io.results import JsonDocument

    p = analysis.problem
    figures = _rendered(static_stability_figures(p.aircraft)) if p.aircraft is not None else []
    md = [f"# {p.name}: open-loop flying qualities",
          "",
          f"Aircraft class {p.flying_qualities.aircraft_class}, flight-phase category {p.flying_qualities.category}"
          + _phase(p.flying_qualities) + f" (MIL-F-8785C). Atmosphere: `{p.atmosphere}`; table extrapolation "
          f"policy: `{p.extrapolation}`; linear model: `{getattr(p, 'linear_model', 'standard')}`.",
          "", _LINEAR_MODEL_TEXT[getattr(p, "linear_model", "standard")], "",
          "## Flight conditions", "", _condition_table(record["conditions"]), "",
          "## Modes and levels", "", modes_markdown(record["conditions"]), "",
          "Levels: 1 best, 4 = worse than Level 3. Exact values come from the eigenvalues of A.", "",
          "## Exact values and the report's approximate formulas", "",
          "Equation (53) is evaluated as printed, with its own approximate ωd (the report's code divided "
          "by the exact ωd instead).", "", _approximations_table(record["conditions"]), ""]
    if analysis.warnings:
        md += ["## Warnings", ""] + [f"- {w}" for w in analysis.warnings] + [""]
    if figures:
        md += ["## Static stability and control effectiveness", ""]
        md += [f"![{caption}](figures/{name})\n\n*{caption}*\n" for name, caption, _ in figures]
    files = {"results.json": JsonDocument(record), "report.md": "\n".join(md) + "\n"}
    files.update({f"figures/{name}": data for name, _, data in figures})
    return files


def _source_lines(problem):
    """A JSBSim source's paragraph (trim, cross-check, augmentation), or nothing."""
    if getattr(problem, "source", None) is None:
        return []
    from fcs_design.sources.jsbsim_problem import report_paragraph

    return [report_paragraph(problem.source), ""]


def gain_schedule(outcome, record):
    """The designed gains as an export schedule."""
    from fcs_design.io.export import GainSchedule, ScheduledCondition, export_aircraft

    d = outcome.design
    names = tuple(record["design"]["gains"])
    conditions = tuple(ScheduledCondition(name=r["name"], altitude_m=r["altitude_m"], mach=r["mach"],
                                          dynamic_pressure_pa=c.condition.dynamic_pressure_pa,
                                          gains={g: float(check.gains[g]) for g in names},
                                          command_gains=outcome.command_gains.get(check.name),
                                          prefilters=outcome.prefilters.get(check.name))
                       for r, c, check in zip(record["conditions"], outcome.analysis.conditions, outcome.checks))
    return GainSchedule(problem=record["problem"], schedule=d.schedule, gain_names=names,
                        conditions=conditions, coefficients=dict(d.coefficients), qbar_ref_pa=d.qbar_ref_pa,
                        interpolation=outcome.config.interpolation, loop=outcome.analysis.problem.loop,
                        aircraft=export_aircraft(outcome.analysis),
                        pilot=getattr(outcome.analysis.problem, "pilot", None))


def solve_files(outcome, record, with_report=True):
    """Every file ``solve`` writes, rendered in memory: {relative name: content}.

    Gain files only when every condition is Level 1 by the independent check.

    Raises
    ------
    InputError
        When the gains cannot be exported (e.g. two conditions at one q̄ with different gains).
    """
    from fcs_design.errors import InputError
    from fcs_design.io.results import JsonDocument

    files = {"results.json": JsonDocument(record)}
    if outcome.ready:
        from fcs_design.io.export import export_files

        try:
            files.update(export_files(gain_schedule(outcome, record)))
        except ValueError as exc:
            raise InputError(f"cannot export the gain schedule: {exc}", file=outcome.analysis.problem.path,
                             field="conditions") from None
    if with_report:
        files.update(_solve_report(outcome, record))
    return files


_MUAD_BOUND_TEXT = {"gain_upper": ("gain above its upper bound", "dB"),
                    "gain_lower": ("gain below its lower bound", "dB"),
                    "phase_upper": ("phase above its upper bound", "°"),
                    "phase_lower": ("phase below its lower bound", "°")}


def _muad_text(e):
    """'within MUAD' or where the mismatch leaves the envelopes (each bound: its frequencies, worst point)."""
    muad = e.get("muad")
    if muad is None:
        return "noticeable" if e.get("mismatch_noticeable") else ""
    if muad["within"]:
        return "within MUAD"
    parts = []
    for b in muad["breaches"]:
        what, unit = _MUAD_BOUND_TEXT[b["bound"]]
        f = b["frequencies_radps"]
        where = f"{f[0]:.2f} rad/s" if len(f) == 1 else f"{len(f)} points, {f[0]:.2f}-{f[-1]:.2f} rad/s"
        parts.append(f"{what} at {where} (worst {b['worst_mismatch']:+.1f} {unit} against "
                     f"{b['worst_limit']:+.1f} at {b['worst_frequency_radps']:.2f} rad/s)")
    return "**outside MUAD**: " + "; ".join(parts)


def _equivalent_text(axis, e):
    if axis == "pitch":
        return f"ζsp {e['damping_ratio']:.3f}, ωsp {e['natural_frequency_radps']:.3f} rad/s, CAP {e['cap']:.3f}"
    if e.get("form") == "dutch_roll":
        return (f"T_R {e['roll_time_constant_s']:.3f} s, ζd {e['dutch_roll_damping_ratio']:.3f}, "
                f"ωd {e['dutch_roll_frequency_radps']:.3f} rad/s (ζd·ωd {e['dutch_roll_zeta_omega_radps']:.3f}), "
                f"ζφ {e['numerator_damping_ratio']:.3f}, ωφ {e['numerator_frequency_radps']:.3f} rad/s, "
                f"1/T_S {e['inv_spiral_time_constant_per_s']:.4f} 1/s" + (" (fixed)" if e["spiral_fixed"] else ""))
    return f"T_R {e['roll_time_constant_s']:.3f} s (first-order form)"


def _levels_text(axis, e):
    text = f"{_level(e['level'])} / {_level(e['modal_level'])}"
    if axis == "roll" and e.get("form") == "dutch_roll":
        text += (f" (roll {_level(e['roll_level'])}, Dutch roll {_level(e['dutch_roll_level'])}, "
                 f"delay {_level(e['delay_level'])} / modes: roll {_level(e['modal_roll_level'])}, "
                 f"Dutch roll {_level(e['modal_dutch_roll_level'])})")
    return text + ("" if e["levels_agree"] else " **differ**")


def equivalent_systems_markdown(record):
    """The equivalent systems of every condition that has them, beside the modal levels."""
    rows = ["MIL-STD-1797A low-order equivalent systems fitted to the closed loop's q/δe and p/δa "
            "(0.1-10 rad/s, 20 points, gain and phase cost M). Roll: K s (s² + 2ζφωφ s + ωφ²) e^(-τs) / "
            "((s + 1/T_S)(s + 1/T_R)(s² + 2ζdωd s + ωd²)), 1/T_S fixed to the closed loop's spiral root. "
            "Level of the equivalent: the worse of its parameters' (ζsp and CAP; T_R and ζd, ωd, ζd·ωd with "
            "the closed loop's |φ/β|) and its delay's (≤ 0.10 / 0.20 / 0.25 s). The mismatch HOS/LOES is "
            "judged by the maximum-unnoticeable-added-dynamics (MUAD) envelopes at every fitted frequency "
            "(envelope coefficients as commonly quoted, not verified against a source: see "
            "fcs_design/qualities/equivalent_systems.py).", "",
            "| condition | axis | equivalent | delay [s] | mismatch M, MUAD | level (equivalent / modes) |",
            "|---|---|---|---|---|---|"]
    shown = 0
    notes = []
    for r in record["conditions"]:
        eq = r.get("equivalent_systems")
        if not eq:
            continue
        shown += 1
        for axis, e in eq.items():
            rows.append(f"| {r['name']} | {axis} | {_equivalent_text(axis, e)} | {e['delay_s']:.3f} | "
                        f"{e['mismatch']:.2f}, {_muad_text(e)} | {_levels_text(axis, e)} |")
            if e.get("note"):
                notes.append(f"{r['name']} {axis}: {e['note']}.")
    if not shown:
        return ("Ideal loops: each closed loop is of the airframe's own order, and its modes above are "
                "its equivalent system.")
    if notes:
        rows.append("\n" + "\n".join(notes))
    if shown < len(record["conditions"]):
        rows.append(f"\nFitted for the first {shown} of {len(record['conditions'])} conditions.")
    return "\n".join(rows)


def margins_markdown(record):
    """The loop-at-a-time margins of every condition as a Markdown table."""
    rows = ["Each loop broken at its actuator input, the other loops closed; crossovers and the disk margin from "
            "0.06 Hz up. The closed loop's stability is decided first (eigenvalues of the closed loop, or with a "
            "delay the Nyquist count): an unstable closed loop is never met. GM and PM are python-control's "
            "(the gain margin nearest 0 dB, negative when a crossover has |L| > 1; the phase margin smallest in "
            "magnitude, signed: negative where the loop crosses |L| = 1 with phase lead). '-' is an infinite "
            "margin (no crossover). Required: a stable closed loop, a gain-increase margin >= 6 dB (and a "
            "gain-reduction margin <= -6 dB where a crossover has |L| > 1), |PM| >= 45° (MIL-F-9490D) and a disk "
            "margin >= 0.665, the balanced disk of ±6 dB (no specification text for it was found).", "",
            "| condition | loop | closed loop | GM [dB] | at [rad/s] | GRM [dB] | PM [°] | crossover [rad/s] "
            "| delay margin [s] | disk margin | met |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in record["conditions"]:
        for loop, m in r.get("margins", {}).items():
            cells = [_fmt2(m[k]) for k in ("gain_margin_db", "gain_margin_frequency_radps", "gain_reduction_margin_db",
                                           "phase_margin_deg", "crossover_radps", "delay_margin_s", "disk_margin")]
            stable = m.get("closed_loop_stable", True)
            state = "stable" if stable else f"**unstable ({m.get('closed_loop_unstable_poles')} RHP)**"
            rows.append(f"| {r['name']} | {loop} | {state} | " + " | ".join(cells)
                        + f" | {'yes' if m['ok'] else '**no**'} |")
    return "\n".join(rows)


def loop_markdown(loop):
    """The actuators, filters and delay between the laws and the airframe, in the problem file's names."""
    compensators = _compensator_lines((loop or {}).get("compensators"))
    if not loop or not (loop["actuators"] or loop["washout"] or loop["sensors"] or loop["delay_s"]
                        or loop.get("filters")):
        return "\n".join(["Ideal loops: no actuator, filter, sensor lag or delay (the laws drive the surfaces "
                          "directly)."] + compensators)
    lines = []
    for surface, a in loop["actuators"].items():
        dyn = (f"first order, {a['bandwidth_radps']:g} rad/s" if "bandwidth_radps" in a else
               f"second order, ωn {a['natural_frequency_radps']:g} rad/s, ζ {a['damping_ratio']:g}")
        limits = ", ".join(x for x in (f"±{a['position_limit_deg']:g}°" if "position_limit_deg" in a else "",
                                       f"±{a['rate_limit_degps']:g}°/s" if "rate_limit_degps" in a else "") if x)
        lines.append(f"- {surface} actuator: {dyn}{'; limits ' + limits if limits else ''}")
    for loop_name, w in loop["washout"].items():
        lines.append(f"- {loop_name} washout s/(s + 1/τ), τ = {w['time_constant_s']:g} s")
    for signal, lag in loop["sensors"].items():
        lines.append(f"- {signal} sensor lag {lag['lag_s']:g} s")
    if loop["delay_s"]:
        lines.append(f"- transport delay {loop['delay_s']:g} s (Padé order {loop['pade_order']} in the design, "
                     "exact in the margins)")
    from fcs_design.io.loop_config import filter_lines

    lines += [f"- {line}" for line in filter_lines(loop)]     # each filter kind describes itself
    return "\n".join(lines + compensators)


def _compensator_lines(records):
    """A line per dynamic compensator (LQG/LTR) of a loop record: what it reads and drives, its order."""
    return [f"- {r['axis']} dynamic compensator ({_compensator_form(r)}, per condition; matrices in "
            f"results.json and gains.json): order {r['order']}, reads {', '.join(r['inputs'])}'s measured "
            f"signals{_told(r)}, adds its command to {', '.join(r['outputs'])}'s" for r in records or ()]


def _compensator_form(record):
    if record.get("pilot_inputs"):
        return "x' = A x + B y + B_pilot d, u = C x + D y + D_pilot d"
    return "x' = A x + B y, u = C x + D y"


def _told(record):
    """The pilot's commands an estimator is told (issue 21), if any."""
    pilot = record.get("pilot_inputs")
    return f" and the pilot's {', '.join(pilot)} commands d" if pilot else ""


def responses_markdown(record):
    """Peak surface deflection and rate of every manoeuvre, open and closed loop."""
    rows = ["Nonlinear simulation of the augmented loop (RK4), actuator position and rate limits applied; "
            "open loop = the same actuators, no feedback. 'pos'/'rate' = that limit reached.", "",
            "| condition | manoeuvre | loop | surface | peak [°] | peak rate [°/s] | limit reached |",
            "|---|---|---|---|---|---|---|"]
    turns = []
    for r in record["conditions"]:
        for name, flown in r.get("responses", {}).items():
            for which in ("open_loop", "closed_loop"):
                for surface, m in flown[which].items():
                    hit = [k for k, key in (("pos", "position_limit_reached"), ("rate", "rate_limit_reached")) if m[key]]
                    rows.append(f"| {r['name']} | {name} | {which.split('_')[0]} | {surface} | {_fmt2(m['peak_deg'])} | "
                                f"{_fmt2(m['peak_rate_degps'])} | {', '.join(hit) or 'no'} |")
            if "yaw_rate_fed_back_fraction" in flown:
                turns.append(f"- {r['name']}: 30 s into the turn entry the yaw rate is "
                             f"{_fmt2(flown['final_yaw_rate_radps'])} rad/s and the yaw damper feeds back "
                             f"{_fmt2(flown['yaw_rate_fed_back_fraction'])} of it (1 without a washout).")
    return "\n".join(rows + ([""] + turns if turns else []))


def _fmt2(x):
    return "-" if x is None else f"{x:.3g}"


def authority_markdown(record):
    """The full-stick manoeuvres: times to bank, peaks and how long each surface sat on a limit."""
    from fcs_design.qualities.authority import BANK_ANGLES_DEG

    banks = [f"{b:g}" for b in BANK_ANGLES_DEG]
    rows = ["Full stick / full pedal from trim (the surface's position limit, else 20°), flown with the "
            "actuators' position and rate limits (RK4), open loop (same actuators, no feedback) beside closed "
            "loop. Time on a limit: how long the surface sat on its position / rate limit.", "",
            "| condition | manoeuvre | loop | command [°] | " + " | ".join(f"t(φ={b}°) [s]" for b in banks)
            + " | surface | peak [°] | peak rate [°/s] | on position limit [s] | on rate limit [s] |",
            "|---|---|---|---|" + "---|" * len(banks) + "---|---|---|---|---|"]
    for r in record["conditions"]:
        for name, flown in r.get("authority", {}).items():
            for which in ("open_loop", "closed_loop"):
                f = flown[which]
                times = f.get("time_to_bank_s", {})
                surface = flown["surface"]
                m = f["surfaces"].get(surface, {})
                rows.append(f"| {r['name']} | {name} | {which.split('_')[0]} | {_fmt2(flown['command_deg'])} | "
                            + " | ".join(_fmt2(times.get(b)) for b in banks)
                            + f" | {surface} | {_fmt2(m.get('peak_deg'))} | {_fmt2(m.get('peak_rate_degps'))} | "
                              f"{_fmt2(m.get('time_on_position_limit_s'))} | {_fmt2(m.get('time_on_rate_limit_s'))} |")
    return "\n".join(rows) if len(rows) > 4 else "No full-authority manoeuvre was flown."


def criteria_values_markdown(record):
    """The values the criteria for augmented aircraft read, per condition (bandwidth, dropback, ...)."""
    rows = []
    for r in record["conditions"]:
        for n, g in r.get("criteria", {}).items():
            extra = {k: v for k, v in g.items() if k not in ("title", "source", "designed", "level", "margin",
                                                              "limiting", "checks", "note")}
            if extra:
                rows.append(f"| {r['name']} | {n} | " + ", ".join(f"{k} = {_fmt2(v)}" for k, v in extra.items())
                            + f" | {g.get('note') or ''} |")
    if not rows:
        return ""
    return "\n".join(["| condition | criterion | values | note |", "|---|---|---|---|"] + rows)


def _solve_report(outcome, record):
    from fcs_design.plotting.design import design_figures
    from fcs_design.qualities.flying_qualities import level_bounds

    p = outcome.analysis.problem
    spec = p.flying_qualities
    d = record["design"]
    envelope = record.get("envelope")
    pending = _start_fixed(outcome)
    try:
        figures = _rendered(design_figures(record["conditions"], {lv: level_bounds(spec, lv) for lv in (1, 2, 3)},
                                           spec.category, tuple(d["gains"])))
        from fcs_design.plotting.pilot import pilot_figures

        figures += _rendered(pilot_figures(record["conditions"], spec, getattr(p, "pilot", None)))
        if envelope is not None:
            from fcs_design.plotting.envelope import envelope_figures

            figures += _rendered(envelope_figures(record["conditions"], tuple(d["gains"]), envelope))
    except BaseException:
        if pending is not None:
            pending[0].terminate()
        raise
    statics = _finish_fixed(pending, outcome)
    verdict = ("**Every condition reaches Level 1** by the independent closed-loop eigenvalue check"
               + ((", with at least 6 dB and 45° of stability margin on every loop." if record.get("criteria_ok", True)
                   else ", with the stability margins met, **but the pilot's criteria are not all Level 1**: "
                        "not ready, see the diagnosis.") if record["margins_ok"] else
                  ", **but the stability margins are not met** (6 dB / 45°): not ready, see the diagnosis.")
               if record["all_level1"] else "**Level 1 is not reached** at every condition: see the diagnosis.")
    gains_rows = ["| condition | q̄ [Pa] | " + " | ".join(d["gains"]) + " |", "|---|---|" + "---|" * len(d["gains"])]
    for r in record["conditions"]:
        gains_rows.append(f"| {r['name']} | {r['dynamic_pressure_pa']:.1f} | "
                          + " | ".join(f"{r['gains'][g]:.4f}" for g in d["gains"]) + " |")
    s = d["solver"]
    md = [f"# {p.name}: stability augmentation design", "", verdict, "",
          f"Aircraft class {spec.aircraft_class}, category {spec.category}{_phase(spec)} (MIL-F-8785C). Control laws: "
          + "; ".join(d["control_laws"][g] for g in d["gains"]) + f" ({d['gain_units']}).", "",
          *_source_lines(p),
          f"Schedule `{d['schedule']}`, objective `{d['objective']}`, design margin {d['margin']:g} inside every "
          f"Level 1 boundary{' (not kept everywhere: see the design warnings)' if d['warnings'] else ''}. Designer "
          f"`{d['designer']}` ({_designer_text(d['designer'])}): one problem over {d['size']['conditions']} conditions "
          f"({d['size']['variables']} variables, {d['size']['constraints']} constraints): {s['status']} in "
          f"{s['iterations']} iterations, {s['solve_time_s']:.3f} s (build {s['build_time_s']:.3f} s)"
          + (f"; the whole solve (models, design, checks{' at and between the points' if envelope else ''}) "
             f"took {d['total_time_s']:.2f} s." if d.get("total_time_s") is not None else "."), "",
          "## Gains", "", "\n".join(gains_rows), "",
          "## Modes before and after", "", modes_markdown(record["conditions"], ("open_loop", "closed_loop")), "",
          "## Loop elements", "", loop_markdown(record.get("loop")), "",
          "## Stability margins", "", margins_markdown(record), "",
          "## Equivalent systems", "", equivalent_systems_markdown(record), "",
          "## Criteria", "", criteria_markdown(record), "", criteria_values_markdown(record), "",
          "## Authority: full-stick manoeuvres with the limits", "", authority_markdown(record), "",
          "## Time responses with surface limits", "", responses_markdown(record), ""]
    if envelope is not None:
        md += _envelope_markdown(envelope, d["gains"])
    if d.get("robust"):
        rb = d["robust"]
        md += ["## Robustness to the derivatives", "",
               f"Designed against the nominal plants and, per condition, {rb['design_set']} of ±"
               f"{100 * rb['perturbation']:g} % on {', '.join(rb['derivatives'])}, in the same problem. "
               f"Graded here on {rb['fresh_samples']} fresh plants (seed {rb['fresh_seed']}, not the design set) "
               "by the independent check:", "",
               "| condition | fresh plants Level 1 | worst plant: level, limiting requirement (margin) |",
               "|---|---|---|"]
        for r in record["conditions"]:
            rr = r.get("robustness")
            if rr:
                w = rr["worst"]
                md.append(f"| {r['name']} | {100 * rr['fraction_level1']:.1f} % of {rr['samples']} | "
                          f"{w['level']}, {w['requirement']} ({w['margin']:+.3f}) |")
        md.append("")
        md += _vertices_markdown(record)
    if d.get("certificate"):
        md += ["### Convex certificate (LMI, cvxpy + Clarabel)", "",
               "One full state feedback common to every vertex of the derivative box, placing all poles in "
               "Re s ≤ −α and ζ ≥ ζmin, found by an LMI pole-region design (convex: *infeasible* proves no state "
               "feedback can). It certifies what any state feedback achieves; the structured dampers above are "
               "static output feedback (not convex) and are checked on the same vertices:", "",
               "| condition | axis | vertices | region (α [1/s], ζmin) | LMI state feedback | structured dampers in region |",
               "|---|---|---|---|---|---|"]
        for c in d["certificate"]:
            lmi = (f"feasible, ‖K‖ {c['lmi_gain_norm']:.3g} ({c['lmi_status']})" if c["lmi_feasible"]
                   else f"infeasible ({c['lmi_status']})")
            md.append(f"| {c['condition']} | {c['axis']} | {c['vertices']} | {c['decay_rate_min_radps']:g}, "
                      f"{c['damping_ratio_min']:g} | {lmi} | {c['structured_vertices_in_region']} of {c['vertices']} |")
        md.append("")
    if d["diagnosis"]:
        md += ["## Diagnosis", ""] + [f"- {line}" for line in d["diagnosis"]] + [""]
    if d["warnings"]:
        md += ["## Design warnings", "", "Level 1 holds where these say so; the design margin or a gain "
               "limit does not:", ""] + [f"- {line}" for line in d["warnings"]] + [""]
    if outcome.analysis.warnings:
        md += ["## Warnings", ""] + [f"- {w}" for w in outcome.analysis.warnings] + [""]
    md += ["## Figures", ""] + [f"![{c}](figures/{n})\n\n*{c}*\n" for n, c, _ in figures + statics]
    files = {"report.md": "\n".join(md) + "\n"}
    files.update({f"figures/{n}": data for n, _, data in figures + statics})
    return files


def check_files(outcome, record, with_report=True):
    """Every file ``check`` writes, rendered in memory: results.json and report.md."""
    from fcs_design.io.results import JsonDocument

    files = {"results.json": JsonDocument(record)}
    if not with_report:
        return files
    p = outcome.problem
    verdict = ("**Ready: Level 1 at every condition** by the independent closed-loop check, with at least "
               "6 dB and 45° on every loop." if record["ready"] else
               "**Not ready**: " + (("the modes are Level 1 but the stability margins are not met."
                                     if not record["margins_ok"] else "the modes are Level 1 and the margins "
                                     "met, but the pilot's criteria are not all Level 1.")
                                    if record["all_level1"] else "Level 1 is not reached everywhere.")
               + " See the diagnosis.")
    names = sorted({g for r in record["conditions"] for g in r["gains"]}, key=list(_law_order()).index)
    rows = ["| condition | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for r in record["conditions"]:
        rows.append(f"| {r['name']} | " + " | ".join(_fmt2(r["gains"].get(g)) for g in names) + " |")
    md = [f"# {p.name}: check of the gains in `{record['checked_gains_file']}`", "", verdict, "",
          f"Aircraft class {p.flying_qualities.aircraft_class}, category {p.flying_qualities.category} "
          "(MIL-F-8785C), on this problem's plants and loop elements.", "",
          "## Gains", "", "\n".join(rows), ""]
    if record["dropped_gains"]:
        md += ["Dropped (the condition has no model of that axis): "
               + ", ".join(f"{d['gain']} at {d['condition']}" for d in record["dropped_gains"]) + ".", ""]
    md += ["## Modes before and after", "", modes_markdown(record["conditions"], ("open_loop", "closed_loop")), "",
           "## Loop elements", "", loop_markdown(record.get("loop")), "",
           "## Stability margins", "", margins_markdown(record), "",
           "## Equivalent systems", "", equivalent_systems_markdown(record), "",
           "## Criteria", "", criteria_markdown(record), "", criteria_values_markdown(record), "",
           "## Authority: full-stick manoeuvres with the limits", "", authority_markdown(record), "",
           "## Time responses with surface limits", "", responses_markdown(record), ""]
    if record["diagnosis"]:
        md += ["## Diagnosis", ""] + [f"- {line}" for line in record["diagnosis"]] + [""]
    if outcome.analysis.warnings:
        md += ["## Warnings", ""] + [f"- {w}" for w in outcome.analysis.warnings] + [""]
    files["report.md"] = "\n".join(md) + "\n"
    return files


def _law_order():
    from fcs_design.laws.registry import LAWS

    return LAWS


def _envelope_markdown(envelope, gains):
    """The section on the points checked between the design points."""
    w = envelope["worst"]
    md = ["## Between the design points", "",
          f"Gains scheduled on altitude and Mach: {envelope['interpolation']}. Level 1 was checked, with the "
          f"gains interpolated so, at {envelope['checked']} points between the design points (halfway along Mach "
          "at each design altitude, halfway between design altitudes at the Mach points of either inside the "
          "Mach range both cover, and at the cells' centres), by the same independent eigenvalue check as the "
          f"design points: {envelope['checked'] - envelope['not_level1']} of {envelope['checked']} are Level 1.", ""]
    if w is not None:
        md += [f"Worst point: `{w['name']}` ({w['kind']}, {w['altitude_m']:g} m, Mach {w['mach']:g}), closed loop "
               f"Level {_level(w['closed_loop_level'])}, smallest margin {w['margin']}.", ""]
    added = envelope["added_points"]
    md += [(f"Design points added where a point between failed ({len(added)}, limit {envelope['max_added_points']}): "
            + ", ".join(f"`{a}`" for a in added) + ".") if added else
           f"No design point was added (limit {envelope['max_added_points']}).", ""]
    md += ["| point | kind | H [m] | Mach | between | " + " | ".join(gains) + " | open loop | closed loop | margin |",
           "|---|---|---|---|---|" + "---|" * len(gains) + "---|---|---|"]
    for b in envelope["points"]:
        md.append(f"| {b['name']} | {b['kind']} | {b['altitude_m']:g} | {b['mach']:g} | {' / '.join(b['between'])} | "
                  + " | ".join(f"{b['gains'][g]:.4f}" for g in gains)
                  + f" | {_level(b['open_loop_level'])} | {_level(b['closed_loop_level'])}"
                  + ("" if b["level1"] else " (not Level 1)") + f" | {b['margin']} |")
    return md + [""]


def _vertices_markdown(record):
    """Every vertex of the derivative box: the fractions, the worst vertex and its margins."""
    rows = [(r["name"], r["robustness"]) for r in record["conditions"]
            if r.get("robustness") and r["robustness"].get("vertices")]
    if not rows:
        return []
    md = ["Every vertex of the box (2^k plants per condition), graded by the independent check and by each vertex "
          "plant's own loop-at-a-time margins; beside them the fresh samples' margins:", "",
          "| condition | vertices Level 1 | margins met | both | worst vertex: level, limiting requirement (margin) "
          "| its smallest disk margin, \\|PM\\| [°] | samples: margins met |", "|---|---|---|---|---|---|---|"]
    for name, rr in rows:
        v, s = rr["vertices"], rr.get("sampled")
        w = v["worst"]
        loops = (w.get("margins") or {}).values()
        disk = min((m["disk_margin"] for m in loops if m["disk_margin"] is not None), default=None)
        pm = min((abs(m["phase_margin_deg"]) for m in loops if m["phase_margin_deg"] is not None), default=None)
        sampled = "-" if s is None else f"{100 * s['fraction_margins_ok']:.1f} %"
        md.append(f"| {name} | {100 * v['fraction_level1']:.1f} % of {v['plants']} | "
                  f"{100 * v['fraction_margins_ok']:.1f} % | {100 * v['fraction_all']:.1f} % | "
                  f"{w['level']}, {w['requirement']} ({w['margin']:+.3f}) | {_fmt2(disk)}, {_fmt2(pm)} | "
                  f"{sampled} |")
    md += ["", "Worst vertex, factors on the derivatives: " + "; ".join(
        f"{name}: " + ", ".join(f"{k} {v:g}" for k, v in rr["vertices"]["worst"]["factors"].items())
        for name, rr in rows) + ".", ""]
    rolls = [(name, rr["vertices"].get("roll_performance")) for name, rr in rows]
    if any(roll for _, roll in rolls):
        md += ["Full-stick roll (MIL-F-8785C 3.3.4, the actuators' limits) flown on every vertex: " + "; ".join(
            f"{name}: {100 * roll['fraction_level1']:.1f} % bank {roll['bank_deg']:g} deg within "
            f"{roll['level1_time_s']:g} s, the slowest "
            + ("never" if roll["worst"]["time_s"] is None else f"in {roll['worst']['time_s']:.3f} s")
            + f" (Level {roll['worst']['level']})" + ("" if roll["gating"] else ", reported, not counted: unverified row")
            for name, roll in rolls if roll) + ".", ""]
    return md

