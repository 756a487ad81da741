"""Perturbed aerodynamic derivatives: the plants a design must survive.

Wind-tunnel and estimation errors of ±20 % on the damping and control derivatives
are usual. A perturbation scales whole columns of the aircraft's derivative tables
by factors (1 + δ), |δ| ≤ fraction, and rebuilds the linear models with the
package's own equations (:func:`fcs_design.plant.models.build_models`), so a
perturbed plant is exactly the plant the tables would give had they been measured
with that error. The aircraft and its tables are never mutated: perturbed copies
are built.

The perturbations are the 2^k vertices of the box when that is at most
``max_vertices``, otherwise ``samples`` points drawn uniformly in the box by
``numpy.random.default_rng(seed)`` (Monte Carlo).

Grading gains on the perturbed plants is the design layer's
(:func:`fcs_design.design.robustness.robustness`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from fcs_design.errors import InputError

__all__ = ["DEFAULT_DERIVATIVES", "MAX_CHECK_VERTICES", "MAX_DESIGN_VERTICES", "PerturbationSpec", "perturbation_factors",
           "vertex_factors", "perturbed_aircraft", "perturbed_problem", "perturbed_models"]

DEFAULT_DERIVATIVES = ("Cm_alpha", "Cm_q", "Cm_de", "Cn_beta", "Cn_r", "Cl_p", "Cl_beta", "Cn_dr", "Cl_da")
# Every vertex is checked up to 2^12 per condition (the nine defaults' 512 take about a second a
# condition, benchmarks/bench_robust.py); beyond, the samples alone (the report says so).
MAX_CHECK_VERTICES = 4096
# A design on the vertices poses every vertex plant in one NLP: 2^9 = 512 per condition is what
# design.robust {vertices: true} allows (see fcs_design.design.config.RobustConfig for its cost).
MAX_DESIGN_VERTICES = 512


@dataclass(frozen=True)
class PerturbationSpec:
    """Which derivatives are perturbed, how much, and how they are sampled.

    Attributes
    ----------
    derivatives : tuple of str
        Table column names (e.g. ``Cm_q``).
    fraction : float
        Relative half-width of the box: each factor lies in [1 - fraction, 1 + fraction].
    max_vertices : int
        Use the 2^k vertices when 2^k is at most this; Monte Carlo otherwise.
    samples : int
        Number of Monte Carlo samples.
    seed : int
        Seed of ``numpy.random.default_rng``.
    """

    derivatives: tuple = DEFAULT_DERIVATIVES
    fraction: float = 0.20
    max_vertices: int = 64
    samples: int = 200
    seed: int = 0

    def __post_init__(self):
        if not 0.0 <= self.fraction < 1.0:
            raise ValueError(f"expected 0 <= fraction < 1, got {self.fraction}")
        if not self.derivatives or len(set(self.derivatives)) != len(self.derivatives):
            raise ValueError(f"expected distinct derivative names, got {self.derivatives}")
        if self.samples < 1 or self.max_vertices < 1:
            raise ValueError(f"expected samples >= 1 and max_vertices >= 1, got {self.samples}, "
                             f"{self.max_vertices}")

    @property
    def method(self):
        """``vertices`` or ``monte_carlo``."""
        return "vertices" if 2 ** len(self.derivatives) <= self.max_vertices else "monte_carlo"


def perturbation_factors(spec):
    """Scale factors, one row per perturbed plant, one column per derivative.

    >>> perturbation_factors(PerturbationSpec(("Cm_q", "Cl_p"), 0.2, max_vertices=4)).tolist()
    [[0.8, 0.8], [0.8, 1.2], [1.2, 0.8], [1.2, 1.2]]
    """
    k = len(spec.derivatives)
    if spec.method == "vertices":
        return vertex_factors(spec.derivatives, spec.fraction)
    rng = np.random.default_rng(spec.seed)
    return 1.0 + rng.uniform(-spec.fraction, spec.fraction, size=(spec.samples, k))


def vertex_factors(derivatives, fraction):
    """The 2^k vertices of the box, one row per plant, in binary order (the last derivative fastest).

    >>> vertex_factors(("Cm_q", "Cl_p"), 0.2).tolist()
    [[0.8, 0.8], [0.8, 1.2], [1.2, 0.8], [1.2, 1.2]]
    """
    k = len(derivatives)
    corners = (np.arange(2 ** k)[:, None] >> np.arange(k - 1, -1, -1)[None, :]) & 1
    return 1.0 + fraction * (2.0 * corners.astype(float) - 1.0)


def _scaled_table(table, factors):
    scaled = {name: tuple(np.asarray(v) * factors[name] for v in values) if name in factors else values
              for name, values in table.data.items()}
    return dataclasses.replace(table, data=scaled)


def perturbed_aircraft(aircraft, factors):
    """A copy of ``aircraft`` with derivative columns scaled (the original is untouched).

    Parameters
    ----------
    aircraft : fcs_design.plant.aircraft.Aircraft
    factors : dict
        derivative name -> factor. Every name must be a column of one of its tables.

    Raises
    ------
    ValueError
        For a name in neither table, listing the columns there are.
    """
    tables = [t for t in (aircraft.longitudinal_table, aircraft.lateral_table) if t is not None]
    columns = {name for t in tables for name in t.data}
    unknown = [name for name in factors if name not in columns]
    if unknown:
        raise ValueError(f"cannot perturb {', '.join(unknown)}: not a column of the aircraft's tables "
                         f"(columns: {', '.join(sorted(columns))})")
    replace = {}
    for attribute in ("longitudinal_table", "lateral_table"):
        table = getattr(aircraft, attribute)
        if table is not None and any(name in table.data for name in factors):
            replace[attribute] = _scaled_table(table, factors)
    return dataclasses.replace(aircraft, **replace)


def perturbed_problem(problem, factors):
    """A copy of ``problem`` whose aircraft has the scaled derivative tables."""
    return dataclasses.replace(problem, aircraft=perturbed_aircraft(problem.aircraft, factors))


def _require_tables(problem, cspec):
    if problem.aircraft is None or cspec.state_space:
        raise InputError(f"condition '{cspec.name}' brings its own state_space model: its derivatives "
                         "cannot be perturbed (perturbation needs the aircraft's derivative tables)",
                         file=problem.path, field=cspec.field_path)


def perturbed_models(problem, cspec, spec):
    """(factors, longitudinal, lateral) of every perturbed plant of one condition.

    Raises
    ------
    InputError
        When the condition's models come from a user ``state_space`` block.
    """
    from fcs_design.plant.models import build_models

    _require_tables(problem, cspec)
    out = []
    for row in perturbation_factors(spec):
        factors = dict(zip(spec.derivatives, (float(f) for f in row)))
        lon, lat, *_ = build_models(perturbed_problem(problem, factors), cspec)
        out.append((factors, lon, lat))
    return out
