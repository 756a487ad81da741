"""The design's fallbacks cost one failed solve each: a problem posing what may be out of reach
(the pitch bandwidth, the margin disks) fails once and the design without it follows, with no
restart or repeat of a problem that cannot change its verdict."""
import dataclasses

import numpy as np
import pytest

from conftest import ROOT

COMBAT_FULL = ROOT / "problems" / "seed_fighter_combat_full.yaml"


@dataclasses.dataclass(frozen=True)
class _Result:
    success: bool
    report: dict
    summary: str = "IPOPT Infeasible_Problem_Detected in 9 iterations"


class _Counting:
    """A designer whose first design fails (with or without margin disks posed) and whose design
    without the disks succeeds: it records the configs it is called with."""

    def __init__(self, report):
        self.report, self.calls, self.fallbacks = report, [], []

    def design(self, plants, targets, config, relaxed=False, fallback=False):
        self.calls.append(config.margins_designed)
        self.fallbacks.append(fallback)
        return _Result(not config.margins_designed, self.report if config.margins_designed else {})


@pytest.mark.parametrize("report, calls", [({}, [True]), ({"margin_rounds": 0, "margin_points": 0}, [True]),
                                           ({"margin_rounds": 2, "margin_points": 5}, [True, False])])
def test_the_design_without_margin_disks_is_tried_only_where_disks_were_posed(report, calls):
    """A first solve that failed before the exchange posed any disk is the design without them:
    solving it again cannot change the verdict. Where disks were posed, the design without them
    is tried and a warning says the margins are checked, not designed."""
    from fcs_design.design.config import DesignConfig
    from fcs_design.design.run import _design_with_margins

    designer = _Counting(report)
    config = DesignConfig(gains=("K_q",), margins_designed=True)
    design, warnings = _design_with_margins(designer, None, None, config)
    assert designer.calls == calls
    assert design.success == (len(calls) == 2)
    assert bool(warnings) == (len(calls) == 2)
    assert all("checked, not designed" in w for w in warnings)


def test_posing_the_bandwidth_the_design_is_told_it_has_a_fallback_and_the_design_without_it_is_not():
    """run._design_posing_bandwidth: the posed problem's failure falls back on the design without the
    bandwidth, so the posed one is solved with ``fallback=True`` (no restart); the design without
    it has nothing behind it (``fallback=False``: IPOPT may restart)."""
    import dataclasses as dc

    from fcs_design.design.config import DesignConfig
    from fcs_design.design.run import _design_posing_bandwidth

    @dc.dataclass(frozen=True)
    class P:
        bandwidth: object

    class Designer:
        fallbacks = []

        def design(self, plants, targets, config, relaxed=False, fallback=False):
            self.fallbacks.append((plants.bandwidth is not None, fallback))
            return _Result(plants.bandwidth is None, {})

    designer = Designer()
    config = DesignConfig(gains=("K_q",), margins_designed=False)
    design, warnings, plants = _design_posing_bandwidth(designer, P(bandwidth="posed"), None, config)
    assert designer.fallbacks == [(True, True), (False, False)]
    assert design.success and plants.bandwidth is None
    assert any("bandwidth posed has no solution" in w for w in warnings)
    designer.fallbacks.clear()
    _design_posing_bandwidth(designer, P(bandwidth=None), None, config)
    assert designer.fallbacks == [(False, False)]


@pytest.mark.slow
def test_an_unreachable_pitch_bandwidth_fails_once_without_the_adaptive_restart():
    """seed_fighter_combat_full with the pitch damper alone (K_q, no K_alpha) cannot reach the
    posed phase bandwidth (6.5 rad/s x 1.1): IPOPT's infeasibility verdict is taken as it is, since
    the design without the bandwidth follows (run._design_posing_bandwidth); the adaptive barrier's
    restart (kept for false verdicts where nothing follows) is not run."""
    import fcs_design as fd
    from fcs_design.design.pole_matching import PoleMatching
    from fcs_design.design.run import bandwidth_design, build_plants, modelled_axes_only
    from fcs_design.design.targets import design_targets
    from fcs_design.qualities.analysis import analyze_problem
    from fcs_design.qualities.flying_qualities import level_bounds

    problem = fd.load_problem(COMBAT_FULL)
    analysis = analyze_problem(problem)
    config = dataclasses.replace(modelled_axes_only(problem.design, analysis), margins_designed=False,
                                 gains=("K_q", "K_p", "K_r"))
    spec = problem.flying_qualities
    targets = design_targets(level_bounds(spec, 1), config.margin, config.roll_time_constant_min_s, spec)
    plants = build_plants(analysis, config)
    posed = dataclasses.replace(plants, bandwidth=bandwidth_design(problem, config, plants))
    assert np.allclose(posed.bandwidth.omega_radps, 6.5 * 1.1)
    result = PoleMatching().design(posed, targets, config, fallback=True)   # as _design_posing_bandwidth asks
    assert not result.success
    assert "Infeasible_Problem_Detected" in result.summary
    assert "restarted" not in result.summary and "restarted_after" not in result.report
    alone = PoleMatching().design(plants, targets, config)     # the fallback: the same loops solve
    assert alone.success
