"""Tests for fcs_design.plant.atmosphere: US1976 against the published tables, REPORT
against the founding report's printed numbers."""

from __future__ import annotations

import dataclasses
import math
from decimal import Decimal

import pytest

from fcs_design.plant.atmosphere import (
    MODELS,
    REPORT,
    US1976,
    Atmosphere,
    AtmosphereState,
    get_model,
)

_ATTR = {
    "T": "temperature_K",
    "p": "pressure_Pa",
    "rho": "density_kgpm3",
    "a": "speed_of_sound_mps",
}


def _last_digit(printed: str) -> float:
    """One unit in the last printed place of a table entry, e.g. '1.2111e4' -> 1."""
    return 10.0 ** Decimal(printed).as_tuple().exponent


# U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562, NASA-TM-X-74335), Table I,
# geometric altitude, SI units. Values are kept as printed strings so the
# tolerance follows the printed digits. Sources checked against: the values
# given in the project brief (0, 5, 11, 20, 32 km), the Table I rows quoted in
# the test suite of COESA.jl (15, 25, 40, 50, 60, 75, 86 km; its speeds of
# sound are Table I rounded to 5 figures), a us1976 table in a public MATLAB
# script (1 km) and the PDAS reproduction of Table I (80 km).
#
# The tolerance is one unit in the last printed digit, not half: the table's
# pressures are truncated rather than rounded (every pressure here lies 0 to
# 0.9 units above its printed figure, e.g. 15 km: 12111.8 printed 1.2111e4),
# and a few other last digits sit just past half a unit.
US1976_TABLE_I = {
    0.0: {"T": "288.150", "p": "1.01325e5", "rho": "1.2250", "a": "340.294"},
    1000.0: {"T": "281.651", "p": "8.9876e4", "rho": "1.1117"},
    5000.0: {"T": "255.676", "p": "5.4048e4", "rho": "7.3643e-1", "a": "320.545"},
    11000.0: {"T": "216.774", "p": "2.2700e4", "rho": "3.6480e-1"},
    15000.0: {"T": "216.650", "p": "1.2111e4", "rho": "1.9476e-1", "a": "295.07"},
    20000.0: {"T": "216.650", "p": "5.5293e3", "rho": "8.8910e-2"},
    25000.0: {"T": "221.552", "p": "2.5492e3", "rho": "4.0084e-2", "a": "298.39"},
    32000.0: {"T": "228.490", "p": "8.8906e2", "rho": "1.3555e-2"},
    40000.0: {"T": "250.350", "p": "2.8714e2", "rho": "3.9957e-3", "a": "317.19"},
    50000.0: {"T": "270.650", "p": "7.9779e1", "rho": "1.0269e-3", "a": "329.80"},
    60000.0: {"T": "247.021", "p": "2.1958e1", "rho": "3.0968e-4", "a": "315.07"},
    75000.0: {"T": "208.399", "p": "2.3881", "rho": "3.9921e-5", "a": "289.40"},
    # Sources disagree on the last digit of the 80 km pressure (1.0524 / 1.0525),
    # so it is left out.
    80000.0: {"T": "198.639", "rho": "1.8458e-5"},
    # Temperature at 86 km is the kinetic one (186.87 K), which the module
    # deliberately does not model; pressure and density do not depend on it.
    86000.0: {"p": "3.7338e-1", "rho": "6.958e-6"},
}

TABLE_I_CASES = [
    pytest.param(z, q, printed, id=f"{z / 1000:g}km-{q}")
    for z, row in US1976_TABLE_I.items()
    for q, printed in row.items()
]


@pytest.mark.parametrize("altitude_m, quantity, printed", TABLE_I_CASES)
def test_us1976_matches_table_i(altitude_m, quantity, printed):
    value = getattr(US1976.state(altitude_m), _ATTR[quantity])
    assert value == pytest.approx(float(printed), rel=0, abs=_last_digit(printed))


# Pressure and density at the layer bases, by geopotential altitude, as given in
# the 1976 standard (reproduced in poliastro's coesa76 documentation). These
# check that the layers chain correctly all the way up.
LAYER_BASES = [
    (11000.0, "2.2632e4", "3.6392e-1"),
    (20000.0, "5.4748e3", "8.8035e-2"),
    (32000.0, "8.6801e2", "1.3225e-2"),
    (47000.0, "1.1090e2", "1.4275e-3"),
    (51000.0, "6.6938e1", "8.6160e-4"),
    (71000.0, "3.9564", "6.4211e-5"),
    (84852.0, "3.7338e-1", "6.958e-6"),
]


@pytest.mark.parametrize("H, p, rho", LAYER_BASES, ids=lambda v: str(v))
def test_us1976_layer_bases(H, p, rho):
    r0 = 6356766.0
    z = min(r0 * H / (r0 - H), US1976.max_altitude_m)  # 84852 m is 85999.95 m
    s = US1976.state(z)
    assert s.pressure_Pa == pytest.approx(float(p), rel=0, abs=_last_digit(p))
    assert s.density_kgpm3 == pytest.approx(float(rho), rel=0, abs=_last_digit(rho))


def test_us1976_is_continuous_across_layer_bases():
    r0 = 6356766.0
    for H in (11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0):
        z = r0 * H / (r0 - H)
        below, above = US1976.state(z - 1e-6), US1976.state(z + 1e-6)
        assert above.temperature_K == pytest.approx(below.temperature_K, rel=1e-9)
        assert above.pressure_Pa == pytest.approx(below.pressure_Pa, rel=1e-9)


def test_us1976_constants():
    assert US1976.name == "us1976"
    assert US1976.gas_constant == pytest.approx(287.053, abs=5e-4)
    assert US1976.gamma == 1.4
    assert US1976.gravity_mps2 == 9.80665
    assert (US1976.min_altitude_m, US1976.max_altitude_m) == (0.0, 86000.0)
    assert US1976.state(3000.0).gravity_mps2 == 9.80665


# The founding report's printed values (p, a, V to 2 decimals; rho to 4).
REPORT_PRINTED = [
    # H [m], T [K], p [Pa], a [m/s], Mach, V [m/s]
    (5000.0, 255.65, 54001.01, 320.50, 0.8, 256.40),
    (8000.0, 236.15, 35579.09, 308.03, 0.8, 246.43),
    (14000.0, 216.65, 14099.67, 295.04, 1.4, 413.06),
]


@pytest.mark.parametrize("H, T, p, a, mach, V", REPORT_PRINTED)
def test_report_matches_printed_values(H, T, p, a, mach, V):
    s = REPORT.state(H)
    half_cent = 0.005 + 1e-9
    assert s.temperature_K == pytest.approx(T, rel=0, abs=half_cent)
    assert s.pressure_Pa == pytest.approx(p, rel=0, abs=half_cent)
    assert s.speed_of_sound_mps == pytest.approx(a, rel=0, abs=half_cent)
    assert mach * s.speed_of_sound_mps == pytest.approx(V, rel=0, abs=half_cent)
    assert s.density_kgpm3 == pytest.approx(s.pressure_Pa / (287.0 * s.temperature_K))


def test_report_density_at_5000m():
    assert REPORT.state(5000.0).density_kgpm3 == pytest.approx(0.7360, abs=5e-5)


def test_report_constants():
    assert REPORT.name == "report"
    assert (REPORT.gas_constant, REPORT.gamma, REPORT.gravity_mps2) == (287.0, 1.4, 9.807)
    assert (REPORT.min_altitude_m, REPORT.max_altitude_m) == (0.0, 20000.0)
    assert REPORT.state(14000.0).gravity_mps2 == 9.807


# How far the two models' densities are apart at the same altitude_m. The report
# takes altitude as geopotential H, US1976 as geometric z; since z(H) = r0 H/(r0 - H)
# lies above H, the report's density is US1976's at z(H), lower by
# 1 - rho(z(H))/rho(H), which US1976 itself predicts (about 0.06, 0.16, 0.48 % at
# 5, 8, 14 km). The remainder is the report's rounded constants (R = 287,
# g = 9.807): below 5e-4, as the next test shows.
@pytest.mark.parametrize("H", [5000.0, 8000.0, 14000.0])
def test_models_density_gap_at_same_altitude(H):
    gap = 1.0 - REPORT.state(H).density_kgpm3 / US1976.state(H).density_kgpm3
    r0 = 6356766.0
    predicted = 1.0 - US1976.state(r0 * H / (r0 - H)).density_kgpm3 / US1976.state(H).density_kgpm3
    assert predicted > 0.0
    assert gap == pytest.approx(predicted, abs=5e-4)


@pytest.mark.parametrize("H", [5000.0, 8000.0, 14000.0])
def test_models_density_agree_at_same_geopotential_altitude(H):
    r0 = 6356766.0
    z = r0 * H / (r0 - H)
    gap = REPORT.state(H).density_kgpm3 / US1976.state(z).density_kgpm3 - 1.0
    assert abs(gap) < 5e-4


@pytest.mark.parametrize(
    "model, altitude_m",
    [(US1976, -1.0), (US1976, 86001.0), (REPORT, -1.0), (REPORT, 20001.0),
     (US1976, math.nan)],
)
def test_out_of_range_altitude_raises(model, altitude_m):
    lo, hi = f"{model.min_altitude_m:g}", f"{model.max_altitude_m:g}"
    with pytest.raises(ValueError, match=rf"expected {lo} <= altitude_m <= {hi} m, got "):
        model.state(altitude_m)


def test_range_ends_are_accepted():
    # sea level: the standard's own values in both models
    for model in (US1976, REPORT):
        s = model.state(model.min_altitude_m)
        assert s.temperature_K == pytest.approx(288.15, abs=1e-9)
        assert s.pressure_Pa == pytest.approx(101325.0, rel=2e-4)
    # the tops: US1976 at 86 km (Table I: p 3.7338e-1 Pa); the report at 20 km, which it
    # reads as geopotential, US1976's 20 km layer base (5.4748e3 Pa, 216.65 K)
    assert US1976.state(US1976.max_altitude_m).pressure_Pa == pytest.approx(0.37338, abs=1e-4)
    top = REPORT.state(REPORT.max_altitude_m)
    assert top.temperature_K == pytest.approx(216.65, abs=1e-9)
    assert top.pressure_Pa == pytest.approx(5474.8, rel=5e-4)


def test_error_message_exact():
    with pytest.raises(ValueError) as err:
        REPORT.state(20001)
    assert str(err.value) == "expected 0 <= altitude_m <= 20000 m, got 20001.0"


def test_get_model():
    assert MODELS == {"us1976": US1976, "report": REPORT}
    assert get_model("us1976") is US1976
    assert get_model("report") is REPORT
    assert all(isinstance(m, Atmosphere) for m in MODELS.values())


@pytest.mark.parametrize("name", ["x", "US1976", "", None])
def test_get_model_rejects_unknown_names(name):
    with pytest.raises(ValueError) as err:
        get_model(name)
    assert str(err.value) == f"expected one of us1976, report, got {name!r}"


def test_results_are_frozen():
    s = US1976.state(1000.0)
    assert isinstance(s, AtmosphereState)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.density_kgpm3 = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        US1976.gamma = 1.3


def test_the_reports_tropopause_is_at_11_km_exactly():
    """The report's formulas: the troposphere's below 11 000 m, the isothermal layer's from
    11 000 m on (T = 216.65 K, p = 22 631 Pa at its base, exactly as the report writes them)."""
    from fcs_design.plant.atmosphere import REPORT

    base = REPORT.state(11000.0)
    assert (base.altitude_m, base.temperature_K, base.pressure_Pa) == (11000.0, 216.65, 22631.0)
    assert REPORT.state(11000.5).temperature_K == 216.65
    assert REPORT.state(10999.5).temperature_K == pytest.approx(288.15 - 0.0065 * 10999.5, rel=1e-15)


def test_a_flight_condition_carries_its_atmosphere_state():
    from fcs_design.plant.atmosphere import REPORT
    from fcs_design.plant.conditions import flight_condition

    state = REPORT.state(5000.0)
    c = flight_condition("C1", 5000.0, 0.8, REPORT)
    assert (c.name, c.altitude_m, c.mach) == ("C1", 5000.0, 0.8)
    assert (c.temperature_K, c.pressure_Pa, c.density_kgpm3, c.speed_of_sound_mps, c.gravity_mps2) == (
        state.temperature_K, state.pressure_Pa, state.density_kgpm3, state.speed_of_sound_mps, state.gravity_mps2)
    assert c.airspeed_mps == 0.8 * state.speed_of_sound_mps
    assert c.dynamic_pressure_pa == pytest.approx(0.5 * state.density_kgpm3 * c.airspeed_mps ** 2, rel=1e-15)
    assert state.altitude_m == 5000.0
