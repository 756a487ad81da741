"""Results as JSON-ready data and as a readable text table.

Numbers keep SI units and radians; every key says its unit (``_radps``, ``_s``,
``_mps``, ...). Eigenvalues are [real, imaginary] pairs in 1/s.
"""

from __future__ import annotations

import math

from fcs_design.laws.registry import LAWS, in_order
from fcs_design.qualities.criteria import MODAL, registered_criterion
from fcs_design.qualities.flying_qualities import WORSE_THAN_LEVEL_3
from fcs_design.qualities.time_response import row_of

__all__ = ["margins_record", "responses_record", "equivalents_record", "condition_record", "modal_record", "analysis_record", "solve_record", "check_record", "format_table",
           "to_json", "JsonDocument"]

_MODE_ORDER = MODAL


def _rounded(x, digits=6, _isfinite=math.isfinite):
    if x is None:
        return None
    x = float(x)
    return round(x, digits) if _isfinite(x) else None


def _degrees(x):
    return _rounded(math.degrees(float(x)), 6)


def margins_record(loops):
    """{loop: {...}} for results.json (None: an infinite margin, no crossover)."""
    from fcs_design.qualities import margins
    return {name: {"gain_margin_db": _rounded(m.gain_margin_db), "phase_margin_deg": _rounded(m.phase_margin_deg),
                   "crossover_radps": _rounded(m.crossover_radps), "delay_margin_s": _rounded(m.delay_margin_s),
                   "disk_margin": _rounded(m.disk_margin),
                   "gain_margin_frequency_radps": _rounded(m.gain_margin_frequency_radps),
                   "gain_reduction_margin_db": _rounded(m.gain_reduction_margin_db),
                   "crossovers_radps": [_rounded(w) for w in m.crossovers_radps],
                   "disk_gain_margin_db": _rounded(m.disk_gain_margin_db),
                   "disk_phase_margin_deg": _rounded(m.disk_phase_margin_deg),
                   "unstable_poles": m.unstable_poles, "ok": m.ok, "failures": list(m.failures),
                   "gain_increase_margin_db": _rounded(m.gain_increase_margin_db),
                   "disk_frequency_radps": _rounded(m.disk_frequency_radps),
                   "disk_margin_required": _rounded(margins.REQUIRED_DISK_MARGIN),
                   "closed_loop_stable": m.closed_loop_stable,
                   "closed_loop_unstable_poles": m.closed_loop_unstable_poles,
                   "stability_method": m.stability_method}
            for name, m in loops.items()}


def responses_record(responses, condition):
    """{manoeuvre: {"open_loop"|"closed_loop": {surface: peaks}}} of one condition for results.json."""
    rec = {}
    for name, flown in responses.items():
        k = row_of(flown, condition)
        if k is None:
            continue
        entry = {}
        for which in ("open_loop", "closed_loop"):
            r = flown[which]
            entry[which] = {s: {"peak_deg": _degrees(h.peak_rad[k]),
                                "peak_rate_degps": None if h.rate_radps is None else _degrees(h.peak_rate_radps[k]),
                                "position_limit_reached": bool(h.position_limit_reached[k]),
                                "rate_limit_reached": bool(h.rate_limit_reached[k])}
                            for s, h in r.surfaces.items()}
        closed = flown["closed_loop"]
        if name == "turn_entry" and "r" in closed.states and "K_r" in closed.signals:
            r_end = float(closed.final_state("r")[k])
            measured = float(closed.final_signal("K_r")[k])
            finite = math.isfinite(r_end) and math.isfinite(measured)
            entry["final_yaw_rate_radps"] = round(r_end, 8) if finite else None
            # the share of the turn's yaw rate the damper still feeds back (1 without washout)
            entry["yaw_rate_fed_back_fraction"] = round(measured / r_end, 6) if finite and r_end != 0.0 else None
        rec[name] = entry
    return rec


def _pairs(values):
    return [[_rounded(complex(v).real, 6), _rounded(complex(v).imag, 6)] for v in values]


def _mode_record(mode, grade, extra=None):
    rec = {}
    if mode is not None:
        rec.update({
            "shape": mode.shape,
            "eigenvalues": _pairs(mode.eigenvalues),
            "natural_frequency_radps": _rounded(mode.natural_frequency_radps),
            "damping_ratio": _rounded(mode.damping_ratio),
            "time_constant_s": _rounded(mode.time_constant_s),
            "time_to_double_s": _rounded(mode.time_to_double_s),
            "time_to_half_s": _rounded(mode.time_to_half_s),
        })
    else:
        rec.update({k: None for k in ("shape", "eigenvalues", "natural_frequency_radps", "damping_ratio",
                                      "time_constant_s", "time_to_double_s", "time_to_half_s")})
    rec.update(extra or {})
    rec.update(_grade_fields(grade))
    notes = [n for n in ((mode.note if mode else None), (grade.note if grade else None)) if n]
    if mode is None and not notes:
        notes = ["mode absent or not identified"]
    rec["note"] = "; ".join(notes) if notes else None
    return rec


def _grade_fields(grade):
    return {"level": None if grade is None else grade.level,
            "margin": None if grade is None else _rounded(grade.margin, 4),
            "limiting": None if grade is None else grade.limiting,
            "checks": [] if grade is None else [
                {"parameter": c.parameter, "value": _rounded(c.value), "level": c.level,
                 "level1_bound": c.level1_bound, "level1_min": _rounded(c.level1_min),
                 "level1_max": _rounded(c.level1_max), "margin": _rounded(c.margin, 4)} for c in grade.checks]}


def grade_record(name, grade, values=None):
    """A criterion's grade as results.json holds it (any criterion beyond the modal checklist)."""
    criterion = registered_criterion(name)
    rec = {"title": criterion.title, "source": criterion.source, "designed": criterion.designed}
    rec.update({k: _rounded(v) for k, v in (values or {}).items()})
    rec.update(_grade_fields(grade))
    rec["note"] = grade.note
    return rec


def modal_record(modal, approximations=None):
    """The ``open_loop`` / ``closed_loop`` section of one condition."""
    lon, lat, g = modal.longitudinal_modes, modal.lateral_modes, modal.grade
    sp = lon.short_period if lon else None
    n_alpha = modal.longitudinal.n_alpha_g_per_rad if modal.longitudinal is not None else None
    cap = None
    if sp is not None and sp.natural_frequency_radps is not None and n_alpha:
        cap = sp.natural_frequency_radps**2 / n_alpha
    dr = lat.dutch_roll if lat else None
    zeta_omega = phi_beta = omega2_phi_beta = None
    if dr is not None and dr.damping_ratio is not None and dr.natural_frequency_radps is not None:
        zeta_omega = dr.damping_ratio * dr.natural_frequency_radps
    if dr is not None and dr.phi_beta_ratio is not None:
        phi_beta = dr.phi_beta_ratio
        if dr.natural_frequency_radps is not None:
            omega2_phi_beta = dr.natural_frequency_radps ** 2 * phi_beta
    zeta_omega_check = next((c for c in (g.dutch_roll.checks if g.dutch_roll else ()) if c.parameter == "zeta_omega"),
                            None)    # None where the Dutch-roll criterion is not selected
    spiral = lat.spiral if lat else None
    a = approximations
    rec = {
        "short_period": _mode_record(sp, g.short_period, {
            "cap": _rounded(cap), "n_alpha_g_per_rad": _rounded(n_alpha),
            "n_alpha_basis": modal.longitudinal.n_alpha_basis if modal.longitudinal is not None else None}),
        "phugoid": _mode_record(lon.phugoid if lon else None, g.phugoid),
        "roll_subsidence": _mode_record(lat.roll_subsidence if lat else None, g.roll_subsidence),
        "dutch_roll": _mode_record(dr, g.dutch_roll, {
            "zeta_omega_radps": _rounded(zeta_omega), "phi_beta_ratio": _rounded(phi_beta),
            "omega2_phi_beta_rad2ps2": _rounded(omega2_phi_beta),
            # Level 1 ζd·ωd minimum with Table VI's φ/β increase, as graded
            "zeta_omega_min_radps": None if zeta_omega_check is None else _rounded(zeta_omega_check.level1_min)}),
        "spiral": _mode_record(spiral, g.spiral, {
            "eigenvalue": _rounded(spiral.eigenvalues[0].real) if spiral is not None else None}),
    }
    if lat is not None and lat.roll_spiral is not None:
        rec["roll_spiral"] = _mode_record(lat.roll_spiral, g.roll_spiral)
    from fcs_design.qualities.criteria import Evidence

    for name, grade in g.items():        # criteria beyond the modal checklist (a user's own)
        if name not in MODAL:
            evidence = Evidence(lon, lat, n_alpha, modal.longitudinal, modal.lateral)
            rec[name] = grade_record(name, grade, registered_criterion(name).values(evidence, grade))
    # an axis with no model has no modes to identify: say so, rather than "not identified"
    for axis_model, names in ((modal.longitudinal, ("short_period", "phugoid")),
                              (modal.lateral, ("roll_subsidence", "dutch_roll", "spiral"))):
        if axis_model is None:
            for name in names:
                rec[name]["modelled"] = False
    if a is not None:
        approx = {
            "short_period": {"natural_frequency_radps": a.short_period_frequency_radps,
                             "damping_ratio": a.short_period_damping_ratio},
            "phugoid": {"natural_frequency_radps": a.phugoid_frequency_radps,
                        "damping_ratio": a.phugoid_damping_ratio},
            "roll_subsidence": {"time_constant_s": a.roll_time_constant_s},
            "dutch_roll": {"natural_frequency_radps": a.dutch_roll_frequency_radps,
                           "damping_ratio": a.dutch_roll_damping_ratio},
            "spiral": {"eigenvalue": a.spiral_eigenvalue},
        }
        for name, values in approx.items():
            rec[name]["approximate"] = {k: _rounded(v) for k, v in values.items()}
            if name == "short_period" and a.short_period_frequency_radps and n_alpha:
                rec[name]["approximate"]["cap"] = _rounded(a.short_period_frequency_radps**2 / n_alpha)
    rec["level"] = g.level
    rec["eigenvalues"] = {
        "longitudinal": _pairs(lon.eigenvalues) if lon else None,
        "lateral": _pairs(lat.eigenvalues) if lat else None,
    }
    notes = list(lon.notes if lon else ()) + list(lat.notes if lat else ())
    if notes:
        rec["notes"] = notes
    return rec


def _matrix(m, _isfinite=math.isfinite):
    # _rounded(x, 10) of each entry (as floats, which tolist gives)
    if m is None:
        return None
    return [[round(x, 10) if _isfinite(x) else None for x in row] for row in m.astype(float, copy=False).tolist()]


def condition_record(ca):
    """One condition's record: flight condition, extrapolation, models, open loop."""
    c = ca.condition
    lon, lat = ca.open_loop.longitudinal, ca.open_loop.lateral
    return {
        "name": ca.name,
        "altitude_m": c.altitude_m,
        "mach": c.mach,
        "airspeed_mps": _rounded(c.airspeed_mps),
        "density_kgpm3": _rounded(c.density_kgpm3, 8),
        "dynamic_pressure_pa": _rounded(c.dynamic_pressure_pa, 4),
        "temperature_K": _rounded(c.temperature_K),
        "pressure_Pa": _rounded(c.pressure_Pa, 4),
        "extrapolation": {e.table: {"extrapolated": e.extrapolated, "policy": e.policy,
                                    "mach_beyond": _rounded(e.mach_beyond), "altitude_beyond_km": _rounded(e.altitude_beyond_km),
                                    "sign_changes": list(e.sign_changes)} for e in ca.extrapolation},
        "models": {
            axis: None if m is None else {"source": m.source, "states": list(m.states), "inputs": list(m.inputs),
                                          "A": _matrix(m.A), "B": _matrix(m.B),
                                          **({"n_alpha_g_per_rad": _rounded(m.n_alpha_g_per_rad),
                                              "n_alpha_basis": m.n_alpha_basis} if axis == "longitudinal" else {})}
            for axis, m in (("longitudinal", lon), ("lateral", lat))},
        "notes": list(ca.notes),
        "open_loop": modal_record(ca.open_loop, ca.approximations),
    }


def analysis_record(analysis):
    """The whole ``results.json`` of an analysis."""
    p = analysis.problem
    return {
        "problem": p.name,
        "atmosphere": p.atmosphere,
        "extrapolation_policy": p.extrapolation,
        "linear_model": getattr(p, "linear_model", "standard"),
        "flying_qualities": {"class": p.flying_qualities.aircraft_class, "category": p.flying_qualities.category,
                             "flight_phase": p.flying_qualities.flight_phase},
        "units": "SI; angles rad, rates rad/s, eigenvalues [re, im] 1/s; states longitudinal "
                 "[du/U0, alpha, q, theta], lateral [beta, phi, p, r]",
        "conditions": [condition_record(c) for c in analysis.conditions],
        "warnings": analysis.warnings,
    }


# Up to this many conditions results.json is indented for people to read; above it, compact
# (issue 24: at 1000 conditions indent=2 took 1.6 s to write against 0.33 s compact, and a
# file of thousands of conditions is read by programs)
INDENTED_MAX_CONDITIONS = 100


def to_json(record):
    """results.json's text: indented up to :data:`INDENTED_MAX_CONDITIONS` conditions, compact above."""
    import json

    if len(record.get("conditions", ())) > INDENTED_MAX_CONDITIONS:
        return json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n"
    return json.dumps(record, indent=2, allow_nan=False) + "\n"


# The levels of containers JsonDocument writes piece by piece (the record, its lists such as
# "conditions", their items); what lies deeper is encoded a value at a time.
_STREAMED_LEVELS = 3


class JsonDocument:
    """results.json written to its file in pieces, byte for byte the text :func:`to_json` makes.

    At envelope scale the whole text is ~25 MB, and ``json.dumps`` holds its pieces and the
    joined string at once (and the file's bytes were a third copy) while the record itself
    is still alive: the peak of a 1000-condition ``solve`` (issue 24). Here the record's
    first :data:`_STREAMED_LEVELS` levels of dicts and lists are written by hand and each
    value below them is encoded on its own by the same encoder, so at most one condition's
    text exists at a time. ``str()`` gives the whole text (for a caller that wants it).
    """

    __slots__ = ("record",)

    def __init__(self, record):
        self.record = record

    def pieces(self):
        """The text in order, as str pieces (joined, exactly :func:`to_json`'s text)."""
        import json

        if len(self.record.get("conditions", ())) > INDENTED_MAX_CONDITIONS:
            encoder, indent = json.JSONEncoder(separators=(",", ":"), allow_nan=False), None
        else:
            encoder, indent = json.JSONEncoder(indent=2, allow_nan=False), 2
        yield from _pieces(self.record, encoder, indent, 0, _STREAMED_LEVELS)
        yield "\n"

    def write_to(self, stream, chunk_chars=1 << 20):
        """Write the text to a binary stream in chunks of about ``chunk_chars`` characters."""
        batch, size = [], 0
        for piece in self.pieces():
            batch.append(piece)
            size += len(piece)
            if size >= chunk_chars:
                stream.write("".join(batch).encode("utf-8"))
                batch, size = [], 0
        stream.write("".join(batch).encode("utf-8"))

    def __str__(self):
        return "".join(self.pieces())


def _by_hand(value):
    """A dict or list whose JSON this module may write itself (str keys: json would convert others)."""
    if type(value) is dict:
        return bool(value) and all(type(k) is str for k in value)
    return type(value) in (list, tuple) and bool(value)


def _pieces(value, encoder, indent, depth, levels):
    """JSON of ``value`` at nesting ``depth`` as json.dumps would write it inside its parent."""
    if levels == 0 or not _by_hand(value):
        text = encoder.encode(value)
        # json indents a nested value by its depth; strings hold no raw newline (json escapes it)
        yield text.replace("\n", "\n" + " " * (indent * depth)) if indent and depth else text
        return
    inner = "\n" + " " * (indent * (depth + 1)) if indent else ""
    outer = "\n" + " " * (indent * depth) if indent else ""
    key_separator = ": " if indent else ":"
    is_dict = type(value) is dict
    yield "{" if is_dict else "["
    for i, item in enumerate(value.items() if is_dict else value):
        lead = inner if i == 0 else "," + inner
        if is_dict:
            key, item = item
            lead += encoder.encode(key) + key_separator
        yield lead
        yield from _pieces(item, encoder, indent, depth + 1, levels - 1)
    yield outer + ("}" if is_dict else "]")


def _f(x, fmt="{:.4f}"):
    return "-" if x is None else fmt.format(x)


def _lv(level):
    return "-" if level is None else ("L>3" if level == WORSE_THAN_LEVEL_3 else f"L{level}")


def _extra_columns(name, m):
    """(CAP or T2, n/α or |φ/β|) for the table: CAP and n/α for the short period (its time
    to double instead of CAP when it is unstable), T2 for the spiral, |φ/β| for the Dutch roll."""
    if name == "short_period":
        first = m.get("cap") if m.get("time_to_double_s") is None else m.get("time_to_double_s")
        return first, m.get("n_alpha_g_per_rad")
    if name == "spiral":
        return m.get("time_to_double_s"), None
    if name == "dutch_roll":
        return None, m.get("phi_beta_ratio")
    return None, None


def format_table(records, section="open_loop"):
    """A readable per-condition table of modes and levels.

    ``CAP/T2`` holds the short period's CAP [1/(s² g)] (its time to double [s] when it is
    unstable) and the spiral's time to double; ``n/α|φ/β`` the short period's n/α [g/rad]
    and the Dutch roll's |φ/β|d.
    """
    head = (f"{'cond':<6} {'mode':<16} {'eigenvalue(s) [1/s]':<26} {'wn[rad/s]':>9} {'zeta':>8} "
            f"{'T[s]':>8} {'CAP/T2':>8} {'n/α|φ/β':>8} {'level':>5}")
    lines = [head, "-" * len(head)]
    for rec in records:
        sec = rec[section]
        for name in _MODE_ORDER:
            m = sec.get(name)
            if m is None or m.get("modelled") is False:
                continue
            eig = m["eigenvalues"]
            if not eig:
                ev = "not identified"
            elif len(eig) == 2 and eig[0][1]:
                ev = f"{eig[0][0]:.4f} ± {abs(eig[0][1]):.4f}i"
            else:
                ev = ", ".join(f"{e[0]:.4f}" for e in eig)
            extra, ratio = _extra_columns(name, m)
            lines.append(f"{rec['name']:<6} {name:<16} {ev:<26} {_f(m['natural_frequency_radps']):>9} "
                         f"{_f(m['damping_ratio']):>8} {_f(m['time_constant_s']):>8} {_f(extra):>8} "
                         f"{_f(ratio):>8} {_lv(m['level']):>5}")
        lines.append(f"{rec['name']:<6} {'worst level':<16} {'':<26} {'':>9} {'':>8} {'':>8} {'':>8} {'':>8} "
                     f"{_lv(sec['level']):>5}")
    return "\n".join(lines)


def _json_ready(d):
    return {k: (_json_ready(v) if isinstance(v, dict) else (round(float(v), 6) if isinstance(v, float) else v))
            for k, v in d.items()}


def equivalents_record(equivalents):
    """A condition's :class:`~fcs_design.qualities.equivalent_systems.ConditionEquivalents`, JSON-ready."""
    import dataclasses

    out = {}
    for axis, e in equivalents.items():
        fields = {}
        for f in dataclasses.fields(e):
            value = getattr(e, f.name)
            if f.name == "muad":
                value = value.summary()
            elif f.name == "note" and value is None:
                continue
            fields[f.name] = value
        out[axis] = _json_ready(fields)
    return out


def _add_loop_criteria(rec, loop_criteria):
    """A condition's equivalent systems and its margin / equivalent-system criteria (computed by the pipeline)."""
    if loop_criteria is None:
        return
    name = rec["name"]
    if name in loop_criteria.equivalents:
        rec["equivalent_systems"] = equivalents_record(loop_criteria.equivalents[name])
    values = (loop_criteria.values or {}).get(name, {})
    rec["criteria"] = {n: grade_record(n, g, values.get(n)) for n, g in loop_criteria.grades.get(name, {}).items()}
    if loop_criteria.authority:
        from fcs_design.qualities.authority import authority_record

        rec["authority"] = authority_record(loop_criteria.authority, name)


def _add_equivalents_fitted(record, loop_criteria):
    if loop_criteria is not None and loop_criteria.equivalents_max_conditions is not None:
        record["equivalent_systems"] = {"max_conditions": loop_criteria.equivalents_max_conditions,
                                        "fitted": list(loop_criteria.equivalents_fitted),
                                        "of": len(record["conditions"])}


def solve_record(outcome, analysis_part=None):
    """The whole ``results.json`` of a solve: the analysis plus closed loops, gains and the solver.

    ``analysis_part``: :func:`analysis_record` of ``outcome.analysis`` where the caller has it
    already (a forked worker made it while the design ran: :mod:`fcs_design.forked`); this record
    takes it over."""

    record = analysis_record(outcome.analysis) if analysis_part is None else analysis_part
    checks = {c.name: c for c in outcome.checks}
    robust = {r.name: r for r in outcome.robustness}
    names = in_order(outcome.config.gains)
    commands = outcome.command_gains
    for rec in record["conditions"]:
        check = checks[rec["name"]]
        rec["gains"] = {g: _rounded(check.gains[g], 10) for g in names}
        if commands:
            rec["command_gains"] = {s: _rounded(k, 10) for s, k in commands[rec["name"]].items()}
        rec["closed_loop"] = modal_record(check.closed_loop)
        rec["closed_loop"]["level1"] = check.level1
        rec["closed_loop"]["failures"] = list(check.failures)
        if check.name in robust:
            rec["robustness"] = _robustness_record(robust[check.name])
        margins = outcome.margins
        if margins is not None:

            rec["margins"] = margins_record(margins[rec["name"]])
        if outcome.responses is not None:

            rec["responses"] = responses_record(outcome.responses, rec["name"])
        _add_loop_criteria(rec, outcome.loop_criteria)
        _designed_roll_performance(rec, outcome.design)
        _designed_pilot_criteria(rec, outcome.design)
    _add_equivalents_fitted(record, outcome.loop_criteria)
    d, cfg, t = outcome.design, outcome.config, outcome.targets
    record["all_level1"] = outcome.all_level1
    record["margins_ok"] = outcome.margins_ok
    record["criteria_ok"] = outcome.criteria_ok
    from fcs_design.io.loop_config import loop_record

    record["loop"] = loop_record(outcome.analysis.problem.loop)
    record["design"] = {
        "control_laws": {g: law.law for g, law in LAWS.items() if not law.outer or g in names},
        "gains": list(names),
        "gain_units": _gain_units(names),
        "designer": d.designer,
        "schedule": cfg.schedule,
        "objective": cfg.objective,
        "margin": cfg.margin,
        "limits": {g: list(cfg.limit(g)) for g in names},
        "targets": {
            "short_period_damping": list(t.short_period_damping), "cap": list(t.cap),
            "short_period_frequency_min_radps": t.short_period_frequency_min_radps,
            "phugoid_damping_min": t.phugoid_damping_min, "dutch_roll_damping_min": t.dutch_roll_damping_min,
            "dutch_roll_zeta_omega_min_radps": t.dutch_roll_zeta_omega_min_radps,
            "dutch_roll_frequency_min_radps": t.dutch_roll_frequency_min_radps,
            "roll_time_constant_max_s": t.roll_time_constant_max_s,
            "spiral_eigenvalue_max": t.spiral_eigenvalue_max},
        "feasible": outcome.first_attempt is None,
        "relaxed": d.relaxed,
        "coefficients": {g: (list(v) if isinstance(v, tuple) else v) for g, v in d.coefficients.items()},
        "qbar_ref_pa": _rounded(d.qbar_ref_pa, 4),
        "solver": _solver_record(d),
        "first_attempt": None if outcome.first_attempt is None else _solver_record(outcome.first_attempt),
        "size": {"conditions": len(record["conditions"]), "variables": d.report.get("variables"),
                 "constraints": d.report.get("constraints")},
        "diagnosis": list(outcome.diagnosis),
        "warnings": list(outcome.warnings),
        "robust": None if cfg.robust is None else {
            "perturbation": cfg.robust.perturbation, "derivatives": list(cfg.robust.derivatives),
            "design_set": "vertices" if cfg.robust.vertices else f"{cfg.robust.samples} samples, seed {cfg.robust.seed}",
            "fresh_samples": cfg.robust.check_samples, "fresh_seed": cfg.robust.check_seed},
        "certificate": [{"condition": c.condition, "axis": c.axis, "vertices": c.vertices,
                         "decay_rate_min_radps": c.decay_rate_min_radps, "damping_ratio_min": c.damping_ratio_min,
                         "lmi_feasible": c.feasible, "lmi_status": c.status, "lmi_gain_norm": _rounded(c.gain_norm, 6),
                         "lmi_all_in_region": c.lmi_all_in_region,
                         "structured_vertices_in_region": c.structured_in_region} for c in outcome.certificates],
        "total_time_s": _rounded(outcome.total_time_s, 3),
    }
    if getattr(outcome.analysis.problem, "pilot", None) is not None and outcome.analysis.problem.pilot.declared:
        from fcs_design.io.pilot_config import pilot_record

        record["design"]["pilot"] = pilot_record(outcome.analysis.problem.pilot)
        record["design"]["command_path"] = d.report.get("roll_performance") or {
            "designed": "not designed: the command gains are the problem's fixed ones"}
    rounds = _pilot_criteria_rounds(d)
    if rounds:
        record["design"]["pilot_criteria"] = rounds
    if cfg.interpolation == "altitude_mach":
        record["design"]["interpolation"] = cfg.interpolation
        record["envelope"] = envelope_record(outcome)
    return record


def _robustness_record(r):
    """Fresh perturbed plants (not the design set) graded with the design's gains: the samples
    (the keys as before), and every vertex of the box with the worst vertex's margins."""
    w = r.worst
    rec = {"perturbation": r.fraction, "method": r.method, "samples": r.samples, "seed": r.seed,
           "fraction_level1": _rounded(r.fraction_level1, 6),
           "worst": {"factors": {k: _rounded(v, 6) for k, v in w.factors.items()}, "level": w.level,
                     "level1": w.level1, "requirement": w.requirement, "margin": _rounded(w.margin, 6),
                     "failures": list(w.failures)}}
    if r.sampled is not None:
        rec["sampled"] = _plant_set_record(r.sampled)
    if r.vertices is not None:
        rec["vertices"] = _plant_set_record(r.vertices)
    return rec


def _plant_set_record(s):
    """One set of perturbed plants: fractions, the worst plant with its margins, the worst margins."""

    w = s.worst
    return {"method": s.method, "plants": s.samples, "fraction_level1": _rounded(s.fraction_level1, 6),
            "fraction_margins_ok": _rounded(s.fraction_margins_ok, 6), "fraction_all": _rounded(s.fraction_all, 6),
            "worst": {"factors": {k: _rounded(v, 6) for k, v in w.factors.items()}, "level": w.level,
                      "level1": w.level1, "margins_ok": w.margins_ok, "requirement": w.requirement,
                      "margin": _rounded(w.margin, 6), "failures": list(w.failures),
                      "margins": None if w.margins is None else margins_record(w.margins)},
            "worst_margins": {loop: {k: (_rounded(v, 6) if isinstance(v, float) else v) for k, v in m.items()}
                              for loop, m in s.worst_margins.items()},
            "roll_performance": None if s.roll_performance is None else _roll_set_record(s.roll_performance)}


def _roll_set_record(r):
    w = r["worst"]
    return {**{k: v for k, v in r.items() if k != "worst"}, "fraction_level1": _rounded(r["fraction_level1"], 6),
            "worst": {"time_s": _rounded(w["time_s"], 6), "level": w["level"],
                      "factors": {k: _rounded(v, 6) for k, v in w["factors"].items()}}}


def _between_record(b, names):
    grade, open_grade = b.check.closed_loop.grade, b.open_loop.grade
    p = b.point
    return {"name": p.name, "kind": p.kind, "altitude_m": _rounded(p.altitude_m, 6), "mach": _rounded(p.mach, 9),
            "between": list(p.between), "dynamic_pressure_pa": _rounded(b.dynamic_pressure_pa, 4),
            "extrapolated": b.extrapolated, "gains": {g: _rounded(b.gains[g], 10) for g in names},
            "open_loop_level": open_grade.level, "closed_loop_level": grade.level, "level1": b.level1,
            "margin": _rounded(b.margin, 4), "failures": list(b.check.failures),
            "modes": {m: {"open_loop": getattr(getattr(open_grade, m), "level", None),
                          "closed_loop": getattr(getattr(grade, m), "level", None)} for m in _MODE_ORDER[:5]}}


def envelope_record(outcome):
    """The ``envelope`` section: points checked between the design points, and points added."""
    from fcs_design.design.between import worst

    names = in_order(outcome.config.gains)
    between = [_between_record(b, names) for b in outcome.between]
    w = worst(outcome.between)
    return {
        "interpolation": "per design altitude linear in Mach between its own design points and held beyond "
                         "them; linear in altitude between design altitudes and held beyond (fcs_design.design.schedule), "
                         "as the exported JSBSim tables compute",
        "checked": len(between),
        "not_level1": sum(not b["level1"] for b in between),
        "worst": None if w is None else next(b for b in between if b["name"] == w.point.name),
        "added_points": list(outcome.added),
        "max_added_points": outcome.config.max_added_points,
        "points": between,
    }


def _gain_units(names=()):
    """The gains' units, every law's but the outer loops' a problem does not close (its records stay as they were)."""
    by_unit = {}
    for g, law in LAWS.items():
        if law.outer and g not in names:
            continue
        by_unit.setdefault(law.gain_unit, []).append(g)
    return "; ".join(f"{', '.join(gs)}: {unit}" for unit, gs in by_unit.items()) + \
        "; surfaces in the tables' sign convention"


def _designed_roll_performance(rec, design):
    """Roll performance says it was designed for where the command gain was (the designer posed it)."""
    posed = (design.report or {}).get("roll_performance")
    criteria = rec.get("criteria") or {}
    if posed and "roll_performance" in criteria:
        criteria["roll_performance"]["designed"] = ("posed (the command gain and the dampers, through the linear "
                                                    "closed-loop response); checked by the saturating simulation")


# the cockpit criteria a design can pose or re-solve for (issue 19), by the design report's key
_POSED_PILOT_CRITERIA = ("pitch_bandwidth", "pitch_dropback", "roll_rate_oscillation", "bank_oscillation")


def _designed_pilot_criteria(rec, design):
    """Each cockpit criterion the design posed or re-solved for says how, in its ``designed``."""
    criteria = rec.get("criteria") or {}
    for name in _POSED_PILOT_CRITERIA:
        posed = (design.report or {}).get(name)
        if posed and name in criteria:
            criteria[name]["designed"] = posed["designed"]


def _pilot_criteria_rounds(d):
    """{criterion: how it was designed for, its rounds}: the cockpit criteria the design posed or re-solved for."""
    return {name: d.report[name] for name in _POSED_PILOT_CRITERIA if (d.report or {}).get(name)}


def _solver_record(d):
    return {"name": d.report.get("name", d.designer), "status": d.report.get("status"), "success": d.success,
            "iterations": d.report.get("iterations"), "solve_time_s": _rounded(d.solve_time_s, 4),
            "build_time_s": _rounded(d.build_time_s, 4), "relaxed": d.relaxed}


def check_record(outcome, gains_file):
    """The whole ``results.json`` of ``check``: the analysis plus the given gains' closed loops, margins, responses."""
    from fcs_design.io.loop_config import loop_record

    record = analysis_record(outcome.analysis)
    checks = {c.name: c for c in outcome.checks}
    for rec in record["conditions"]:
        check = checks[rec["name"]]
        rec["gains"] = {g: _rounded(v, 10) for g, v in outcome.gains[rec["name"]].items()}
        if getattr(outcome, "command_gains", None):
            rec["command_gains"] = {s: _rounded(k, 10) for s, k in outcome.command_gains[rec["name"]].items()}
        rec["closed_loop"] = modal_record(check.closed_loop)
        rec["closed_loop"]["level1"] = check.level1
        rec["closed_loop"]["failures"] = list(check.failures)
        rec["margins"] = margins_record(outcome.margins[rec["name"]])
        rec["responses"] = responses_record(outcome.responses, rec["name"])
        _add_loop_criteria(rec, outcome.loop_criteria)
    _add_equivalents_fitted(record, outcome.loop_criteria)
    record["checked_gains_file"] = str(gains_file)
    record["loop"] = loop_record(outcome.problem.loop)
    record["dropped_gains"] = [{"condition": c, "gain": g} for c, g in outcome.dropped]
    record["all_level1"] = outcome.all_level1
    record["margins_ok"] = outcome.margins_ok
    record["criteria_ok"] = outcome.criteria_ok
    record["ready"] = outcome.ready
    record["diagnosis"] = list(outcome.diagnosis)
    return record
