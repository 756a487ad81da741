"""The ``design`` section of a problem file: control laws, schedule, objective, limits.

The laws a problem may close are those of :mod:`fcs_design.laws.registry`, chosen per
loop by the state they feed back (``feedback: {pitch: [q, alpha], roll: [p], yaw: [r,
beta]}``); the default closes the three dampers K_q, K_p and K_r.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from fcs_design.errors import excerpt
from fcs_design.fields import real_number
from fcs_design.laws.registry import LAWS, LOOPS, laws_of_loop

__all__ = ["DESIGN_KEYS", "design_keys", "SCHEDULES", "OBJECTIVES", "INTERPOLATIONS", "DesignConfig", "parse_design"]

DESIGN_KEYS = ("schedule", "objective", "margin", "feedback", "limits", "smoothness", "weights", "max_iter",
               "signs", "roll_time_constant_min_s", "robust", "interpolation",
               "max_added_points", "stability_margins", "designer", "pitch_bandwidth", "lateral_response")
MARGIN_KEYS = ("designed", "frequencies")
BANDWIDTH_KEYS = ("designed",)


def design_keys():
    """The keys a ``design`` section may hold: :data:`DESIGN_KEYS` and each designer's own section."""
    from fcs_design.design.designers import designers

    return DESIGN_KEYS + tuple(d.name for d in designers())

ROBUST_KEYS = ("perturbation", "derivatives", "vertices", "samples", "seed", "check_samples", "check_seed",
               "margin", "check_vertices")


@dataclass(frozen=True)
class RobustConfig:
    """``design.robust``: design against the nominal and perturbed plants jointly.

    Attributes
    ----------
    perturbation : float
        Relative half-width of the box of derivative errors (0.2 = ±20 %).
    derivatives : tuple of str
        Table columns perturbed.
    vertices : bool
        Design against the box's 2^k vertices instead of ``samples`` random plants, for at
        most :data:`fcs_design.plant.perturbation.MAX_DESIGN_VERTICES` (2^9 = 512) of them per
        condition: every vertex plant is posed in the one NLP, so the cost grows with 2^k.
        Measured on ``seed_fighter_robust.yaml``'s three conditions (load average 8 on two
        cores): 2^6 = 64 vertices, IPOPT 4.0 s, the solve 16 s; 2^9 = 512 vertices, 36 945
        variables and 84 654 constraints: the first attempt ends Infeasible_Problem_Detected
        after 90 s (no design keeps the full margin at every vertex), the relaxed one solves
        in 56 s, every vertex then Level 1; the solve 255 s and 350 MB, affordable once.
    samples, seed : int
        The design set: seeded Monte Carlo plants per condition.
    check_samples, check_seed : int
        Fresh plants (another seed) on which the design's Level 1 fraction is reported.
    margin : float or None
        The design margin the perturbed plants keep inside the Level 1 bounds (None: the
        design's own ``margin``). A large design set may admit no design at the full
        margin on every plant; 0 asks Level 1 of them and the margin of the nominal ones.
    check_vertices : bool
        Also grade the gains on every vertex of the box (2^k plants per condition, the modes
        and each vertex plant's own stability margins), beside the fresh samples.
    """

    perturbation: float = 0.20
    derivatives: tuple = ("Cm_alpha", "Cm_q", "Cm_de", "Cn_beta", "Cn_r", "Cl_p", "Cl_beta", "Cn_dr", "Cl_da")
    vertices: bool = False
    samples: int = 16
    seed: int = 1
    check_samples: int = 200
    check_seed: int = 2
    margin: float | None = None
    check_vertices: bool = True

    def design_spec(self):
        from fcs_design.plant.perturbation import MAX_DESIGN_VERTICES, PerturbationSpec

        return PerturbationSpec(self.derivatives, self.perturbation, MAX_DESIGN_VERTICES if self.vertices else 1,
                                self.samples, self.seed)

    def check_spec(self):
        from fcs_design.plant.perturbation import PerturbationSpec

        return PerturbationSpec(self.derivatives, self.perturbation, 1, self.check_samples, self.check_seed)
SIGN_RULES = ("damping", "free")
SCHEDULES = ("per_condition", "fixed", "qbar")
OBJECTIVES = ("min_effort", "max_margin")
# How a per_condition schedule's gains are interpolated between its conditions (see
# fcs_design.design.schedule): over q̄ alone, or over altitude and Mach (checked between points).
INTERPOLATIONS = ("qbar", "altitude_mach")
MAX_ADDED_POINTS = 100

# The laws a problem closes when its design section names none: the three dampers.
_DEFAULT_FEEDBACK = {"pitch": ["q"], "roll": ["p"], "yaw": ["r"]}
# A gain limit beyond this is no limit but a typo: 100 rad of surface per rad/s of rate.
LIMIT_MAX = 100.0


@dataclass(frozen=True)
class DesignConfig:
    """A validated design section.

    Attributes
    ----------
    schedule : str
        ``per_condition`` (each condition its own gains, with a smoothness penalty
        between neighbours over altitude x Mach, see
        :func:`fcs_design.design.envelope.neighbour_pairs`), ``fixed`` (one gain set for all), or
        ``qbar`` (K = k0 + k1 q̄_ref/q̄, the coefficients designed).
    objective : str
        ``min_effort`` (weighted squared gains) or ``max_margin`` (maximise the
        worst normalised margin to the Level 1 boundaries).
    margin : float
        Design margin inside every Level 1 boundary: a fraction of the band where
        the requirement is a band (ζsp linearly; CAP on its logarithmic chart), else
        a fraction of the bound itself.
    gains : tuple of str
        Gains designed, e.g. ``("K_q", "K_p", "K_r")``.
    limits : dict
        gain -> (min, max).
    smoothness : float
        Weight of the per-condition smoothness penalty.
    weights : dict
        gain -> effort weight.
    max_iter : int
        IPOPT iteration limit.
    signs : str
        ``damping`` (default): a rate gain may not take the sign that removes damping
        from its own mode; the stabilising sign is read from the plant's control
        derivative at each condition (K · Mδe ≤ 0 for K_q, K · Lδa ≤ 0 for K_p,
        K · Nδr ≤ 0 for K_r). ``free`` lifts the rule.
    roll_time_constant_min_s : float or None
        An optional lower limit on the roll-mode time constant T_R [s], for designs
        prone to roll ratchet (MIL-F-8785C sets none).
    robust : RobustConfig or None
        Design against perturbed plants too (see :class:`RobustConfig`).
    interpolation : str
        ``qbar`` (a per_condition schedule is tabulated over q̄, the default) or
        ``altitude_mach`` (over altitude and Mach, see :mod:`fcs_design.design.schedule`;
        then Level 1 is also checked between the design points).
    max_added_points : int
        With ``altitude_mach``: how many failing midpoints may be added as design
        points, in all, before the envelope design gives up.
    margins_designed : bool
        ``stability_margins.designed`` (default true): the loop-at-a-time stability
        margins (6 dB, 45 deg, moved out by ``margin``) are constraints of the design
        problem, as return-difference disks on a frequency grid
        (:mod:`fcs_design.design.margin_constraints`); false: they are only checked.
    margin_frequencies : int
        ``stability_margins.frequencies``: grid points per loop from 0.06 Hz up.
    designer : str
        ``designer`` (default ``pole_matching``): a name of :mod:`fcs_design.design.designers`.
        Its own settings come from the section named after it (``pole_matching: {max_iter:
        300}``; the top-level ``max_iter`` is the same setting, kept for older files).
    bandwidth_designed : bool
        ``pitch_bandwidth.designed`` (default false): MIL-STD-1797A 4.2.1.2's pitch-attitude
        phase bandwidth is a constraint of the design problem (the phase of θ per pilot input
        at the Level 1 bandwidth plus ``margin`` above −135 deg, re-solved with a raised
        frequency where the independent check falls short: :mod:`fcs_design.design.bandwidth_constraints`),
        where the criterion is graded and the category has a boundary; false: checked only.
        Off by default: the shipped dampers of q alone cannot reach Category A's 6.5 rad/s.
    lateral_response_designed : bool
        ``lateral_response.designed`` (default false): where MIL-F-8785C 3.3.2.2's p_osc/p_av or
        3.3.2.3's φ_osc/φ_av fails the check, the Dutch-roll damping target is raised at that
        condition and the design re-solved (:func:`fcs_design.design.run._with_bank_oscillation`).
    """

    schedule: str = "per_condition"
    objective: str = "min_effort"
    margin: float = 0.10
    gains: tuple = ("K_q", "K_p", "K_r")
    limits: dict = field(default_factory=dict)
    smoothness: float = 1.0
    weights: dict = field(default_factory=dict)
    max_iter: int = 500
    signs: str = "damping"
    roll_time_constant_min_s: float | None = None
    robust: RobustConfig | None = None
    interpolation: str = "qbar"
    max_added_points: int = 12
    margins_designed: bool = True
    margin_frequencies: int = 40
    designer: str = "pole_matching"    # fcs_design.design.designers: the registry entry that designs
    designer_settings: dict = field(default_factory=dict)   # the designer's own section, as given
    # every registered designer's section the file has (name -> sorted (setting, value) pairs):
    # what a designer named in place of ``designer`` (compare, fd.solve(p, designer=...)) reads
    designer_sections: dict = field(default_factory=dict)
    bandwidth_designed: bool = False   # pitch_bandwidth.designed: the pitch-attitude bandwidth posed
    lateral_response_designed: bool = False   # lateral_response.designed: re-solved for 3.3.2.2 / 3.3.2.3

    def structure_key(self):
        """Every field, hashable: what keys a designer's cached problem built for this config."""
        import dataclasses

        return tuple((f.name, tuple(sorted(v.items())) if isinstance(v, dict) else v)
                     for f in dataclasses.fields(self) for v in (getattr(self, f.name),))

    def limit(self, gain):
        return self.limits.get(gain, LAWS[gain].limits)

    def weight(self, gain):
        return self.weights.get(gain, 1.0)

    def gains_of(self, axis):
        return tuple(g for g in self.gains if LAWS[g].axis == axis)


def parse_design(f):
    """Validate a ``design`` section (a :class:`~fcs_design.fields.Fields`)."""
    schedule = f.string("schedule", default="per_condition", choices=SCHEDULES)
    objective = f.string("objective", default="min_effort", choices=OBJECTIVES)
    margin = f.number("margin", default=0.10, low=0.0, high=0.45)
    gains = []
    fb = f.mapping("feedback", tuple(LOOPS), default=None)
    for loop in LOOPS:
        options = {law.signal: law.gain for law in laws_of_loop(loop)}
        states = _DEFAULT_FEEDBACK[loop] if fb is None else fb.raw(loop, default=_DEFAULT_FEEDBACK[loop])
        where = (fb or f), (f"feedback.{loop}" if fb is None else loop)
        if not isinstance(states, list) or any(not isinstance(s, str) or s not in options for s in states):
            raise where[0].error(where[1], f"expected a list of states from {', '.join(options)}, "
                                           f"got {excerpt(states)}")
        if len(set(states)) != len(states):
            raise where[0].error(where[1], f"expected each state once, got {excerpt(states)}")
        gains += [options[s] for s in states]
    if not gains:
        loops = "; ".join(f"{loop}: {', '.join(law.signal for law in laws_of_loop(loop))}" for loop in LOOPS)
        raise f.error("feedback", f"expected at least one state fed back ({loops}), got none")
    limits = {}
    lim = f.mapping("limits", tuple(LAWS), default=None)
    for gain in LAWS if lim is not None else ():
        if not lim.has(gain):
            continue
        pair = lim.raw(gain)
        if not (isinstance(pair, list) and len(pair) == 2
                and all(real_number(v) is not None and abs(v) <= LIMIT_MAX for v in pair)):
            raise lim.error(gain, f"expected [min, max] in {LAWS[gain].gain_unit}, finite, within "
                                  f"+-{LIMIT_MAX:g}, got {excerpt(pair)}")
        low, high = float(pair[0]), float(pair[1])
        if low > high:
            raise lim.error(gain, f"expected min <= max, got [{low:g}, {high:g}]")
        if gain not in gains:
            raise lim.error(gain, f"a limit for a gain not fed back; gains designed: {', '.join(gains)}")
        limits[gain] = (low, high)
    weights = {}
    w = f.mapping("weights", tuple(LAWS), default=None)
    for gain in LAWS if w is not None else ():
        if w.has(gain):
            weights[gain] = w.number(gain, low=0.0, low_inclusive=False)
    smoothness = f.number("smoothness", default=1.0, low=0.0)
    designer, settings, sections = _parse_designer(f)
    max_iter = settings.get("max_iter", f.integer("max_iter", default=500, low=1, high=100000))
    signs = f.string("signs", default="damping", choices=SIGN_RULES)
    t_roll_min = f.number("roll_time_constant_min_s", default=None, low=0.0, low_inclusive=False, high=10.0,
                          unit="s")
    robust = _parse_robust(f.mapping("robust", ROBUST_KEYS)) if f.has("robust") else None
    interpolation = f.string("interpolation", default="qbar", choices=INTERPOLATIONS)
    if interpolation == "altitude_mach" and schedule != "per_condition":
        raise f.error("interpolation", f"altitude_mach interpolates a per_condition schedule, got schedule {schedule}")
    added = f.number("max_added_points", default=12, low=0, high=MAX_ADDED_POINTS)
    if added != int(added):
        raise f.error("max_added_points", f"expected a whole number in [0, {MAX_ADDED_POINTS}], got {added:g}")
    designed, frequencies = _parse_margins(f.mapping("stability_margins", MARGIN_KEYS, default=None))
    bandwidth = _parse_bandwidth(f.mapping("pitch_bandwidth", BANDWIDTH_KEYS, default=None))
    lateral = _parse_bandwidth(f.mapping("lateral_response", BANDWIDTH_KEYS, default=None))
    return DesignConfig(schedule=schedule, objective=objective, margin=margin, gains=tuple(gains),
                        limits=limits, smoothness=smoothness, weights=weights, max_iter=int(max_iter),
                        signs=signs, roll_time_constant_min_s=t_roll_min, robust=robust,
                        interpolation=interpolation, max_added_points=int(added),
                        margins_designed=designed, margin_frequencies=frequencies, designer=designer,
                        designer_settings=settings, designer_sections=sections, bandwidth_designed=bandwidth,
                        lateral_response_designed=lateral)


def _parse_designer(f):
    """``designer: NAME`` and that designer's own section ``NAME: {setting: value}``."""
    from fcs_design.design.designers import designer_entry, designers

    name = f.string("designer", default="pole_matching", choices=tuple(d.name for d in designers()))
    settings = _designer_section(f, designer_entry(name)) or {}
    sections = {}
    for entry in designers():
        if entry.name != name and isinstance(f.data, dict) and f.data.get(entry.name) is not None:
            sections[entry.name] = tuple(sorted(_designer_section(f, entry).items()))
    if settings:
        sections[name] = tuple(sorted(settings.items()))
    return name, settings, sections


def _designer_section(f, entry):
    """The settings of ``entry``'s own section ``NAME: {setting: value}``, checked; None where absent."""
    own = f.data.get(entry.name) if isinstance(f.data, dict) else None
    if own is None:
        return None
    settings = {}
    section = f.mapping(entry.name, tuple(entry.settings))
    for key, (default, low, high) in entry.settings.items():
        if section.has(key) and isinstance(default, bool):    # a switch
            value = section.raw(key)
            if not isinstance(value, bool):
                raise section.error(key, f"expected true or false, got {excerpt(value)}")
            settings[key] = value
        elif section.has(key) and isinstance(default, float):   # a real-valued setting
            settings[key] = float(section.number(key, low=low, high=high))
        elif section.has(key):
            settings[key] = int(section.integer(key, low=low, high=high))
    return settings


def _parse_margins(f):
    """``stability_margins: {designed: true, frequencies: 40}``."""
    default = DesignConfig()
    if f is None:
        return default.margins_designed, default.margin_frequencies
    designed = f.raw("designed", default=default.margins_designed)
    if not isinstance(designed, bool):
        raise f.error("designed", "expected true or false")
    frequencies = f.integer("frequencies", default=default.margin_frequencies, low=4, high=400)
    return designed, int(frequencies)


def _parse_bandwidth(f):
    """``pitch_bandwidth: {designed: true}`` (and ``lateral_response``, alike)."""
    if f is None:
        return DesignConfig().bandwidth_designed
    designed = f.raw("designed", default=DesignConfig().bandwidth_designed)
    if not isinstance(designed, bool):
        raise f.error("designed", "expected true or false")
    return designed


def _parse_robust(f):
    from fcs_design.plant.aero_tables import LATERAL_COLUMNS, LONGITUDINAL_COLUMNS

    default = RobustConfig()
    derivatives = f.raw("derivatives", default=list(default.derivatives))
    known = tuple(LONGITUDINAL_COLUMNS) + tuple(LATERAL_COLUMNS)
    if (not isinstance(derivatives, list) or not derivatives or len(set(map(str, derivatives))) != len(derivatives)
            or any(d not in known for d in derivatives)):
        raise f.error("derivatives", f"expected a list of distinct table columns from {', '.join(known)}")
    vertices = f.raw("vertices", default=False)
    if not isinstance(vertices, bool):
        raise f.error("vertices", "expected true or false")
    from fcs_design.plant.perturbation import MAX_DESIGN_VERTICES

    if vertices and 2 ** len(derivatives) > MAX_DESIGN_VERTICES:
        limit = MAX_DESIGN_VERTICES.bit_length() - 1
        raise f.error("vertices", f"2^{len(derivatives)} vertices is more than {MAX_DESIGN_VERTICES}: perturb at most "
                                  f"{limit} derivatives by vertices, or use samples")
    check_vertices = f.raw("check_vertices", default=True)
    if not isinstance(check_vertices, bool):
        raise f.error("check_vertices", "expected true or false")
    whole = dict(low=1, high=1000)
    return RobustConfig(
        perturbation=f.number("perturbation", default=default.perturbation, low=0.0, low_inclusive=False,
                              high=0.5),
        derivatives=tuple(derivatives), vertices=vertices,
        samples=f.integer("samples", default=default.samples, **whole),      # 2.5 is refused, not truncated
        seed=f.integer("seed", default=default.seed, low=0, high=2**32 - 1),
        check_samples=f.integer("check_samples", default=default.check_samples, low=1, high=10000),
        check_seed=f.integer("check_seed", default=default.check_seed, low=0, high=2**32 - 1),
        margin=f.number("margin", default=None, low=0.0, high=0.45), check_vertices=check_vertices)
