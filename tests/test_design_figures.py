"""Tests of the design figures (poles, CAP–ζsp, Dutch roll, gains against q̄)."""

import copy
import math
import os
from pathlib import Path
from types import SimpleNamespace

from fcs_design.plotting import design as plotting
from fcs_design.report.render import png


def design_figures(*args):
    """The figures as the report renders them: PNG bytes."""
    return [(name, caption, png(fig)) for name, caption, fig in plotting.design_figures(*args)]

NAMES = ["poles.png", "cap_zeta.png", "dutch_roll.png", "gains_qbar.png"]


def _bounds(**kw):
    fields = dict(
        short_period_damping_min=None, short_period_damping_max=None, cap_min=None, cap_max=None,
        short_period_frequency_min_radps=None, phugoid_damping_min=None, roll_time_constant_max_s=None,
        dutch_roll_damping_min=None, dutch_roll_zeta_omega_min_radps=None,
        dutch_roll_frequency_min_radps=None, spiral_time_to_double_min_s=None,
    )
    fields.update(kw)
    return SimpleNamespace(**fields)


# MIL-F-8785C, Class IV, Category A (stand-ins for flying_qualities.level_bounds)
BOUNDS = {
    1: _bounds(short_period_damping_min=0.35, short_period_damping_max=1.30, cap_min=0.28, cap_max=3.6,
               short_period_frequency_min_radps=1.0, phugoid_damping_min=0.04, roll_time_constant_max_s=1.0,
               dutch_roll_damping_min=0.19, dutch_roll_zeta_omega_min_radps=0.35,
               dutch_roll_frequency_min_radps=1.0, spiral_time_to_double_min_s=12.0),
    2: _bounds(short_period_damping_min=0.25, short_period_damping_max=2.0, cap_min=0.16, cap_max=10.0,
               short_period_frequency_min_radps=0.6, phugoid_damping_min=0.0, roll_time_constant_max_s=1.4,
               dutch_roll_damping_min=0.02, dutch_roll_zeta_omega_min_radps=0.05,
               dutch_roll_frequency_min_radps=0.4, spiral_time_to_double_min_s=8.0),
    3: _bounds(short_period_damping_min=0.15, cap_min=0.16, roll_time_constant_max_s=10.0,
               dutch_roll_damping_min=0.0, dutch_roll_frequency_min_radps=0.4, spiral_time_to_double_min_s=4.0),
}


def _pair(zeta, omega):
    re, im = -zeta * omega, omega * math.sqrt(max(1 - zeta ** 2, 0.0))
    return [[re, im], [re, -im]]


def _loop(sp, ph, t_roll, dr, spiral):
    (z_sp, w_sp, cap), (z_ph, w_ph), (z_d, w_d) = sp, ph, dr
    return {
        "short_period": {"natural_frequency_radps": w_sp, "damping_ratio": z_sp, "cap": cap, "level": 1},
        "phugoid": {"natural_frequency_radps": w_ph, "damping_ratio": z_ph, "level": 1},
        "roll_subsidence": {"time_constant_s": t_roll, "level": 1},
        "dutch_roll": {"natural_frequency_radps": w_d, "damping_ratio": z_d, "zeta_omega_radps": z_d * w_d,
                       "level": 1},
        "spiral": {"eigenvalue": spiral, "time_to_double_s": (math.log(2) / spiral if spiral > 0 else None),
                   "level": 1},
        "level": 1,
        "eigenvalues": {"longitudinal": _pair(z_sp, w_sp) + _pair(z_ph, w_ph),
                        "lateral": _pair(z_d, w_d) + [[-1 / t_roll, 0.0], [spiral, 0.0]]},
    }


def seed_fighter_records():
    """The seed fighter's three conditions before and after augmentation: the figures that
    ``python -m fcs_design.analyze`` / ``solve problems/seed_fighter.yaml`` print
    (tests/golden/solve_seed_fighter.txt), q-bar from the conditions (C1 5 km M 0.8,
    C2 8 km M 0.8, C3 14 km M 1.4 in the report's atmosphere)."""
    return [
        {"name": "C1", "dynamic_pressure_pa": 24192.45,
         "gains": {"K_q": 0.0677, "K_p": 0.0865, "K_r": 0.1888},
         "open_loop": _loop((0.3039, 3.2338, 0.3944), (0.0849, 0.0525), 0.3697, (0.0710, 3.5268), -0.0547),
         "closed_loop": _loop((0.5050, 3.4664, 0.4531), (0.0912, 0.0489), 0.1335, (0.2090, 3.5451), -0.0457)},
        {"name": "C2", "dynamic_pressure_pa": 15939.43,
         "gains": {"K_q": 0.1128, "K_p": 0.1119, "K_r": 0.2509},
         "open_loop": _loop((0.2670, 2.6232, 0.3850), (0.0586, 0.0550), 0.5070, (0.0410, 3.0271), -0.0625),
         "closed_loop": _loop((0.5617, 2.8583, 0.4571), (0.0637, 0.0504), 0.1584, (0.2090, 3.0437), -0.0564)},
        {"name": "C3", "dynamic_pressure_pa": 19344.74,
         "gains": {"K_q": 0.2331, "K_p": 0.1639, "K_r": 0.3855},
         "open_loop": _loop((0.0960, 5.2320, 1.4190), (0.0705, 0.0335), 0.6613, (0.0371, 2.7637), -0.0377),
         "closed_loop": _loop((0.4450, 5.3957, 1.5092), (0.0719, 0.0324), 0.1744, (0.2090, 2.7849), -0.0327)},
    ]


def test_seed_fighter_records_are_the_seeds_printed_figures():
    """The records above against the golden solve output (wn, zeta, CAP of each mode)."""
    golden = (Path(__file__).parent / "golden" / "solve_seed_fighter.txt").read_text().splitlines()
    printed = {(line.split()[0], line.split()[1]): line.split() for line in golden if line[:1] == "C"}
    for r in seed_fighter_records():
        sp, dr = r["closed_loop"]["short_period"], r["closed_loop"]["dutch_roll"]
        row = printed[(r["name"], "short_period")]
        assert (float(row[5]), float(row[6]), float(row[8])) == (sp["natural_frequency_radps"],
                                                                 sp["damping_ratio"], sp["cap"])
        row = printed[(r["name"], "dutch_roll")]
        assert (float(row[5]), float(row[6])) == (dr["natural_frequency_radps"], dr["damping_ratio"])
        assert float(printed[(r["name"], "roll_subsidence")][5]) == r["closed_loop"]["roll_subsidence"]["time_constant_s"]


def _check(figs):
    assert [name for name, _, _ in figs] == NAMES
    for name, caption, data in figs:
        assert isinstance(caption, str) and caption
        assert data[:8] == b"\x89PNG\r\n\x1a\n", name
        assert len(data) > 5000, name


def _check_drawn(figs):
    """The figures made and drawn once on the Agg canvas, every artist of them (what fails on
    a value a chart cannot show fails here), without the report's PNG encoding and its
    tight-box layout pass (the report's own path, :func:`design_figures`, is
    test_seed_fighter_figures'): about half the CPU of a rendering."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    assert [name for name, _, _ in figs] == NAMES
    for name, caption, fig in figs:
        assert isinstance(caption, str) and caption
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        pixels = np.asarray(canvas.buffer_rgba())[..., :3]
        assert (pixels < 128).mean() > 0.005, name          # drawn: axes, text, curves


def test_seed_fighter_figures():
    figs = design_figures(seed_fighter_records(), BOUNDS, "A", ["K_q", "K_p", "K_r"])
    _check(figs)
    out = os.environ.get("FCS_DESIGN_FIGURES_DIR")
    if out:
        # for looking at the figures: FCS_DESIGN_FIGURES_DIR=/tmp/figs pytest tests/test_design_figures.py
        Path(out).mkdir(parents=True, exist_ok=True)
        for name, _, data in figs:
            (Path(out) / name).write_bytes(data)


def test_single_condition():
    _check_drawn(plotting.design_figures(seed_fighter_records()[:1], BOUNDS, "B", ["K_q", "K_p", "K_r"]))


def test_optional_gains_and_default_gain_names():
    records = seed_fighter_records()
    for i, r in enumerate(records):
        r["gains"]["K_alpha"] = 0.4 + 0.1 * i
        r["gains"]["K_beta"] = -0.2 - 0.05 * i
    # the gains are drawn on gains_qbar.png alone: that one rendered (the other three, the
    # seed's own, are rendered by test_seed_fighter_figures), all four made
    for names in (["K_q", "K_p", "K_r", "K_alpha", "K_beta"], None):
        figs = plotting.design_figures(records, BOUNDS, "A", names)
        assert [name for name, _, _ in figs] == NAMES and all(caption for _, caption, _ in figs)
        name, caption, fig = figs[-1]
        panels = [ax.get_ylabel() for ax in fig.axes]       # one panel per gain, the optional ones too
        assert len(panels) == 5 and any(r"K_\alpha" in y for y in panels) and any(r"K_\beta" in y for y in panels)
        _check_one(name, caption, png(fig))


def _check_one(name, caption, data):
    assert isinstance(caption, str) and caption
    assert data[:8] == b"\x89PNG\r\n\x1a\n", name
    assert len(data) > 5000, name


def test_none_fields_are_skipped():
    records = seed_fighter_records()
    a, b, c = records
    a["open_loop"]["short_period"]["cap"] = None               # n/alpha not given
    a["closed_loop"]["dutch_roll"]["damping_ratio"] = None
    b["open_loop"]["eigenvalues"]["lateral"] = None
    b["closed_loop"]["eigenvalues"] = {"longitudinal": None, "lateral": None}
    b["closed_loop"]["phugoid"] = {"natural_frequency_radps": None, "damping_ratio": None}
    b["gains"]["K_p"] = None
    c["dynamic_pressure_pa"] = None                            # left off the gains figure
    c["closed_loop"]["spiral"]["eigenvalue"] = None
    c["open_loop"]["short_period"] = {"natural_frequency_radps": None, "damping_ratio": None, "cap": None}
    _check_drawn(plotting.design_figures(records, BOUNDS, "C", ["K_q", "K_p", "K_r"]))


def test_nothing_identified():
    empty = {"short_period": {}, "phugoid": {}, "roll_subsidence": {}, "dutch_roll": {}, "spiral": {},
             "level": None, "eigenvalues": {"longitudinal": None, "lateral": None}}
    records = [{"name": "X", "dynamic_pressure_pa": None, "gains": {},
                "open_loop": copy.deepcopy(empty), "closed_loop": copy.deepcopy(empty)}]
    _check_drawn(plotting.design_figures(records, BOUNDS, "A", ["K_q"]))


def test_unstable_and_missing_levels():
    # an unstable short period (zeta < 0) cannot go on the log CAP axis; a Level 3 missing from the bounds
    records = seed_fighter_records()
    records[2]["open_loop"] = _loop((-0.05, 4.0, 0.9), (0.02, 0.06), 0.5, (-0.02, 2.5), 0.03)
    _check_drawn(plotting.design_figures(records, {1: BOUNDS[1], 2: BOUNDS[2]}, "A", ["K_q", "K_p", "K_r"]))


def test_captions_name_category():
    # the captions are made with the figures, before any is rendered: none is drawn here
    figs = plotting.design_figures(seed_fighter_records(), BOUNDS, "C", ["K_q"])
    assert [name for name, _, _ in figs] == NAMES
    assert all("Category C" in caption for _, caption, _ in figs[:3])


def test_figures_leave_pyplot_alone_and_draw_on_given_axes():
    """A notebook user's backend and open figures survive; ``ax=`` draws where asked."""
    import matplotlib
    import matplotlib.pyplot as plt

    backend = matplotlib.get_backend()
    mine = plt.figure()
    figs = plotting.design_figures(seed_fighter_records(), BOUNDS, "A", ["K_q", "K_p", "K_r"])
    assert matplotlib.get_backend() == backend and plt.fignum_exists(mine.number)
    assert plt.get_fignums() == [mine.number]          # none of ours registered with pyplot
    ax = mine.add_subplot()
    fig = plotting.cap_figure(seed_fighter_records(), BOUNDS, "A", ax=ax)
    assert fig is mine and ax.get_xscale() == "log" and len(ax.lines) + len(ax.collections) > 0
    plt.close(mine)
    assert all(f.axes for _, _, f in figs)
