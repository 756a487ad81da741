"""Table loading, validation, interpolation and the three extrapolation policies."""

import math
from pathlib import Path

import pytest

from fcs_design.plant.aero_tables import LATERAL_COLUMNS, load_table
from fcs_design.errors import InputError

DEG = 180.0 / math.pi
LAT = "data/seed_fighter/lateral.csv"
LON = "data/seed_fighter/longitudinal.csv"


def write_table(tmp_path, rows, header=None):
    header = header or ["H_km", "Mach", *LATERAL_COLUMNS]
    text = ",".join(header) + "\n" + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n"
    path = tmp_path / "t.csv"
    path.write_text(text)
    return path


def small(tmp_path, value_at):
    """A 2x2-altitude lateral table whose every column is value_at(h, mach)."""
    rows = [[h, m] + [value_at(h, m)] * len(LATERAL_COLUMNS) for h in (0.0, 2.0) for m in (0.5, 0.9)]
    return load_table(write_table(tmp_path, rows), "lateral", angle_unit="rad")


def test_grid_points_are_exact_and_converted_per_radian():
    table = load_table(LAT, "lateral")
    v = table.lookup(5000.0, 0.8).values
    assert v["Cl_da"] == pytest.approx(-0.001096 * DEG, rel=1e-12)   # per degree in the file
    assert v["Cl_p"] == pytest.approx(-0.182699, rel=1e-12)         # rate derivative: unchanged


def test_interpolates_mach_then_altitude_on_each_altitudes_own_grid():
    table = load_table(LON, "longitudinal")
    # 8 km has Mach 0.7, 0.85; 5 km has 0.7, 0.8: at (6.5 km, 0.8) each altitude uses its own grid
    at5 = -0.008086
    at8 = -0.008726 + (-0.008649 + 0.008726) * (0.8 - 0.7) / 0.15
    expected = (at5 + (at8 - at5) * 0.5) * DEG
    assert table.lookup(6500.0, 0.8).values["Cm_de"] == pytest.approx(expected, rel=1e-12)


def test_linear_policy_continues_the_slope(tmp_path):
    table = small(tmp_path, lambda h, m: 1.0 + 2.0 * m + 0.5 * h)
    result = table.lookup(3000.0, 1.1, "linear")
    assert result.values["Cl_p"] == pytest.approx(1.0 + 2.2 + 1.5)
    assert result.extrapolation.extrapolated
    assert result.extrapolation.mach_beyond == pytest.approx(0.2)
    assert result.extrapolation.altitude_beyond_km == pytest.approx(1.0)


def test_clamp_policy_holds_the_edge(tmp_path):
    table = small(tmp_path, lambda h, m: 1.0 + 2.0 * m + 0.5 * h)
    result = table.lookup(3000.0, 1.1, "clamp")
    assert result.values["Cl_p"] == pytest.approx(1.0 + 1.8 + 1.0)
    assert result.extrapolation.policy == "clamp" and result.extrapolation.extrapolated


def test_error_policy_refuses_with_the_valid_range(tmp_path):
    table = small(tmp_path, lambda h, m: 1.0)
    with pytest.raises(ValueError, match=r"altitude 0-2 km.*Mach 0.5-0.9; got 3 km, Mach 0.7"):
        table.lookup(3000.0, 0.7, "error")
    assert not table.lookup(1000.0, 0.7, "error").extrapolation.extrapolated


def test_sign_change_against_nearest_tabulated_value_is_flagged(tmp_path):
    table = small(tmp_path, lambda h, m: 0.2 - 0.2 * m)   # 0.1 at 0.5, 0.02 at 0.9
    result = table.lookup(1000.0, 1.5, "linear")           # -0.1: opposite to the 0.02 nearest
    assert set(result.extrapolation.sign_changes) == set(LATERAL_COLUMNS)
    assert "sign differs" in result.extrapolation.describe()
    assert table.lookup(1000.0, 1.5, "clamp").extrapolation.sign_changes == ()


@pytest.mark.parametrize("mutate, message", [
    (lambda h, r: (h[:-1], [x[:-1] for x in r]), "missing column 'Cl_r'"),
    (lambda h, r: (h + ["Cl_q"], [x + [0.0] for x in r]), "unknown column 'Cl_q'"),
    (lambda h, r: (h, [r[0][:2] + ["nan"] + r[0][3:]] + r[1:]), "expected a finite number, got 'nan'"),
    (lambda h, r: (h, [r[0][:2] + ["abc"] + r[0][3:]] + r[1:]), "got 'abc'"),
    (lambda h, r: (h, [r[1], r[0]] + r[2:]), "Mach strictly increasing"),
    (lambda h, r: (h, r[:1] + r[2:]), "at least 2 Mach points"),
    (lambda h, r: (h, r[:2]), "at least 2 altitudes"),
    (lambda h, r: (h, [r[0][:5]] + r[1:]), "expected 13 values, got 5"),
])
def test_bad_tables_are_refused_naming_file(tmp_path, mutate, message):
    header = ["H_km", "Mach", *LATERAL_COLUMNS]
    rows = [[h, m] + [0.001] * len(LATERAL_COLUMNS) for h in (0.0, 2.0) for m in (0.5, 0.9)]
    header, rows = mutate(header, rows)
    path = write_table(tmp_path, rows, header)
    with pytest.raises(InputError, match=message) as info:
        load_table(path, "lateral")
    assert str(info.value).startswith(str(path))


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read lateral table"):
        load_table(tmp_path / "nope.csv", "lateral")


@pytest.mark.parametrize("altitude_m, mach", [(3000.0, 0.959), (5000.0, 1.265), (3000.0, 1.018)])
def test_a_tabulated_point_is_not_extrapolated_by_the_other_altitudes_grid(altitude_m, mach):
    # 3 km reaches Mach 1.018 and 5 km 1.265, 0 km only 0.89: the row that brackets
    # the altitude with weight zero must not make a tabulated point "extrapolated"
    for path, kind in ((LON, "longitudinal"), (LAT, "lateral")):
        lookup = load_table(path, kind).lookup(altitude_m, mach, "error")
        assert not lookup.extrapolation.extrapolated
    # between the altitudes the other grid is used, and reported
    assert load_table(LON, "longitudinal").lookup(altitude_m - 500.0, mach).extrapolation.extrapolated


# Every refusal of a table file, its whole line: file, field (row, column) and what was
# expected (written against the plant mutation part's survivors in load_table).
_SEED_LONG = (Path(__file__).resolve().parents[1] / "data" / "seed_fighter" / "longitudinal.csv").read_text().splitlines()


def _cells(line):
    return line.split(",")


def _table_refusal(tmp_path, lines):
    path = tmp_path / "t.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as info:
        load_table(path, "longitudinal")
    return info.value.field, str(info.value).replace(str(path), "<file>")


_HEADER, _ROWS = _SEED_LONG[0], _SEED_LONG[1:]
_H0 = _cells(_ROWS[0])[0]
_REQUIRED_LONG = "CL_alpha, Cm_CL, Cm_de, CL_de, Cm_q, Cm_alphadot, Cm_alpha, Cm0"
TABLE_REFUSALS = [
    ("duplicate column", [_HEADER + ",Cm_CL"] + [r + ",1" for r in _ROWS],
     None, "duplicate column 'Cm_CL' in the header"),
    ("missing column", [_HEADER.replace("CL_alpha,", "")] + [",".join(_cells(r)[:2] + _cells(r)[3:]) for r in _ROWS],
     None, f"missing column 'CL_alpha'; a longitudinal table needs H_km, Mach, {_REQUIRED_LONG}"),
    ("no header", [], None, f"missing column 'H_km'; a longitudinal table needs H_km, Mach, {_REQUIRED_LONG}"),
    ("unknown column", [_HEADER + ",Cz_wat"] + [r + ",1" for r in _ROWS],
     None, f"unknown column 'Cz_wat'; expected H_km, Mach and {_REQUIRED_LONG}, CL_q, CD_de, CL_u, CD_u, Cm_u"),
    ("row length", [_HEADER, _ROWS[0], _ROWS[1] + ",3"] + _ROWS[2:], "row 3", "expected 10 values, got 11"),
    ("not a number", [_HEADER, _ROWS[0], ",".join(_cells(_ROWS[1])[:4] + ["x"] + _cells(_ROWS[1])[5:])] + _ROWS[2:],
     "row 3, column Cm_de", "expected a finite number, got 'x'"),
    ("infinite", [_HEADER, _ROWS[0], ",".join(_cells(_ROWS[1])[:4] + ["inf"] + _cells(_ROWS[1])[5:])] + _ROWS[2:],
     "row 3, column Cm_de", "expected a finite number, got 'inf'"),
    ("one altitude", [_HEADER] + [r for r in _ROWS if _cells(r)[0] == _H0], "H_km", "expected at least 2 altitudes, got 1"),
    ("one Mach", [_HEADER, _ROWS[0]] + [r for r in _ROWS if _cells(r)[0] != _H0],
     "Mach", "expected at least 2 Mach points at H_km = 0, got 1"),
    ("Mach order", [_HEADER, _ROWS[1], _ROWS[0]] + _ROWS[2:], "Mach",
     "expected Mach strictly increasing within H_km = 0 (rows of one altitude together), "
     "got [0.65, 0.6, 0.7, 0.75, ...] (a list of 7 items)"),
    ("Mach repeated", [_HEADER, _ROWS[0], ",".join(["0.0", "0.6"] + _cells(_ROWS[1])[2:])] + _ROWS[2:], "Mach",
     "expected Mach strictly increasing within H_km = 0 (rows of one altitude together), "
     "got [0.6, 0.6, 0.7, 0.75, ...] (a list of 7 items)"),
    ("Mach zero", [_HEADER, ",".join(["0.0", "0.0"] + _cells(_ROWS[0])[2:])] + _ROWS[1:], "Mach",
     "expected Mach > 0, got 0"),
]


@pytest.mark.parametrize("case, lines, field, line", TABLE_REFUSALS, ids=[c[0] for c in TABLE_REFUSALS])
def test_every_table_refusal_names_the_file_and_the_field(tmp_path, case, lines, field, line):
    got_field, text = _table_refusal(tmp_path, lines)
    assert got_field == field
    assert text == (f"<file>: {field}: {line}" if field else f"<file>: {line}")


def test_rows_of_one_altitude_apart_are_refused(tmp_path):
    other = [r for r in _ROWS if _cells(r)[0] != _H0]
    first = [r for r in _ROWS if _cells(r)[0] == _H0]
    field, text = _table_refusal(tmp_path, [_HEADER, first[0]] + other[:1] + first[1:] + other[1:])
    assert field == "Mach" and "rows of one altitude together" in text


def test_per_degree_columns_are_converted_and_the_others_kept(tmp_path):
    """angle_unit deg: the derivatives per degree (CL_alpha, Cm_de, ...) x 180/π, while Cm0,
    Cm_CL, Cm_q and Cm_alphadot (per unit, per radian of the rate) are kept as written."""
    import math

    path = Path(__file__).resolve().parents[1] / "data" / "seed_fighter" / "longitudinal.csv"
    deg, rad = load_table(path, "longitudinal", "deg"), load_table(path, "longitudinal", "rad")
    written = dict(zip(_cells(_HEADER), map(float, _cells(_ROWS[0]))))
    for name in ("CL_alpha", "Cm_de", "CL_de", "Cm_alpha"):
        assert deg.data[name][0][0] == pytest.approx(written[name] * 180.0 / math.pi, rel=1e-12), name
        assert rad.data[name][0][0] == written[name], name
    for name in ("Cm0", "Cm_CL", "Cm_q", "Cm_alphadot"):
        assert deg.data[name][0][0] == written[name] == rad.data[name][0][0], name
    assert deg.path == str(path) and deg.kind == "longitudinal" and deg.altitudes_km[0] == float(_H0)


# A two-altitude, two-Mach table whose values are known everywhere (bilinear), for the
# lookup's extrapolation record, clamping and sign changes (plant part survivors).
_LONG_COLUMNS = ("CL_alpha", "Cm_CL", "Cm_de", "CL_de", "Cm_q", "Cm_alphadot", "Cm_alpha", "Cm0")


def _small_table(tmp_path, cm0, cm_q=None):
    """H_km 0 and 10, Mach 0.6 and 1.0; every column 1 (per unit, not scaled: angle_unit rad)
    except Cm0 (and Cm_q when given), given per (H, Mach) corner."""
    given = {"Cm0": cm0, "Cm_q": cm_q}
    lines = ["H_km,Mach," + ",".join(_LONG_COLUMNS)]
    for h in (0.0, 10.0):
        for m in (0.6, 1.0):
            lines.append(f"{h},{m}," + ",".join(repr(given[c][(h, m)]) if given.get(c) else "1" for c in _LONG_COLUMNS))
    path = tmp_path / "small.csv"
    path.write_text("\n".join(lines) + "\n")
    return load_table(path, "longitudinal", "rad")


def test_inside_the_table_nothing_is_beyond(tmp_path):
    table = _small_table(tmp_path, {(0.0, 0.6): 0.1, (0.0, 1.0): 0.2, (10.0, 0.6): 0.3, (10.0, 1.0): 0.4})
    e = table.lookup(5000.0, 0.8).extrapolation
    assert (e.mach_beyond, e.altitude_beyond_km, e.extrapolated, e.policy) == (0.0, 0.0, False, "linear")
    assert table.lookup(5000.0, 0.8).values["Cm0"] == pytest.approx(0.25, rel=1e-12)
    # below the lowest Mach and above the highest altitude: how far, each
    e = table.lookup(12500.0, 0.5).extrapolation
    assert e.mach_beyond == pytest.approx(0.1, abs=1e-12) and e.altitude_beyond_km == 2.5
    assert e.describe() == "longitudinal table extrapolated (linear) 0.100 Mach and 2.50 km beyond its data"
    e = table.lookup(12500.0, 0.8).extrapolation
    assert e.mach_beyond == 0.0 and e.describe() == "longitudinal table extrapolated (linear) 2.50 km beyond its data"
    e = table.lookup(5000.0, 1.3).extrapolation
    assert e.describe() == "longitudinal table extrapolated (linear) 0.300 Mach beyond its data"


def test_clamp_holds_the_edge_values_and_linear_extends_the_slope(tmp_path):
    table = _small_table(tmp_path, {(0.0, 0.6): 0.1, (0.0, 1.0): 0.2, (10.0, 0.6): 0.3, (10.0, 1.0): 0.4})
    # Cm0 = 0.1 + 0.25 (M - 0.6) + 0.02 H_km, bilinear (here linear in each)
    for h_m, mach in ((15000.0, 0.8), (5000.0, 1.4), (15000.0, 1.4), (0.0, 0.3)):
        h_km = h_m / 1000.0
        linear = table.lookup(h_m, mach).values["Cm0"]
        assert linear == pytest.approx(0.1 + 0.25 * (mach - 0.6) + 0.02 * h_km, rel=1e-12)
        clamped = table.lookup(h_m, mach, "clamp").values["Cm0"]
        hc, mc = min(max(h_km, 0.0), 10.0), min(max(mach, 0.6), 1.0)
        assert clamped == pytest.approx(0.1 + 0.25 * (mc - 0.6) + 0.02 * hc, rel=1e-12)
        assert table.lookup(h_m, mach, "clamp").extrapolation.policy == "clamp"


def test_a_sign_change_is_against_the_nearest_tabulated_point(tmp_path):
    """A value extrapolated to a sign its nearest tabulated point does not have is named; the
    nearest point is the nearest altitude, then the nearest Mach of that altitude."""
    # Cm0 +0.4 at 0 km, -0.2 at 10 km: at 13 km -0.38, negative as 10 km is (0 km is not nearest)
    by_altitude = _small_table(tmp_path, {(0.0, 0.6): 0.4, (0.0, 1.0): 0.4, (10.0, 0.6): -0.2, (10.0, 1.0): -0.2})
    high = by_altitude.lookup(13000.0, 0.8)
    assert high.values["Cm0"] == pytest.approx(-0.38, rel=1e-12) and high.extrapolation.sign_changes == ()
    # at 10 km +0.3 at Mach 0.6, -0.1 at Mach 1.0: at Mach 1.5 -0.6, negative as Mach 1.0 is
    by_mach = _small_table(tmp_path, {(0.0, 0.6): 0.3, (0.0, 1.0): -0.1, (10.0, 0.6): 0.3, (10.0, 1.0): -0.1})
    fast = by_mach.lookup(10000.0, 1.5)
    assert fast.values["Cm0"] == pytest.approx(-0.6, rel=1e-12) and fast.extrapolation.sign_changes == ()
    # +0.3 at Mach 0.6, +0.02 at Mach 1.0: at Mach 1.5 -0.33 against +0.02: named
    turned = _small_table(tmp_path, {(0.0, 0.6): 0.3, (0.0, 1.0): 0.02, (10.0, 0.6): 0.3, (10.0, 1.0): 0.02})
    e = turned.lookup(10000.0, 1.5).extrapolation
    assert turned.lookup(10000.0, 1.5).values["Cm0"] == pytest.approx(-0.33, rel=1e-12)
    assert e.sign_changes == ("Cm0",)
    assert e.describe() == ("longitudinal table extrapolated (linear) 0.500 Mach beyond its data; "
                            "sign differs from nearest tabulated value for Cm0")


def test_a_tabulated_zero_has_no_sign_to_change(tmp_path):
    table = _small_table(tmp_path, {(0.0, 0.6): 0.3, (0.0, 1.0): 0.0, (10.0, 0.6): 0.3, (10.0, 1.0): 0.0})
    beyond = table.lookup(5000.0, 1.4)
    assert beyond.values["Cm0"] < 0 and beyond.extrapolation.sign_changes == ()


def test_an_altitude_beyond_is_kept_to_its_decimals(tmp_path):
    table = _small_table(tmp_path, {(0.0, 0.6): 0.1, (0.0, 1.0): 0.2, (10.0, 0.6): 0.3, (10.0, 1.0): 0.4})
    e = table.lookup(14750.0, 0.8).extrapolation
    assert e.altitude_beyond_km == 4.75 and isinstance(e.altitude_beyond_km, float)


def test_every_sign_change_is_named(tmp_path):
    corners = {(0.0, 0.6): 0.3, (0.0, 1.0): 0.02, (10.0, 0.6): 0.3, (10.0, 1.0): 0.02}
    table = _small_table(tmp_path, corners, cm_q=corners)
    e = table.lookup(10000.0, 1.5).extrapolation
    assert e.sign_changes == ("Cm_q", "Cm0") or e.sign_changes == ("Cm0", "Cm_q")
    assert e.describe().endswith("sign differs from nearest tabulated value for " + ", ".join(e.sign_changes))


def test_an_empty_table_file_names_the_columns_it_needs(tmp_path):
    path = tmp_path / "t.csv"
    path.write_bytes(b"")
    with pytest.raises(InputError) as info:
        load_table(path, "longitudinal")
    assert str(info.value) == f"{path}: missing column 'H_km'; a longitudinal table needs H_km, Mach, {_REQUIRED_LONG}"


def test_a_long_column_name_is_cut_to_40_characters(tmp_path):
    from fcs_design.errors import excerpt

    name = "C" + "x" * 59
    assert excerpt(name, 40) != excerpt(name, 41) and excerpt(name, 40) != excerpt(name)
    for header, line in ((_HEADER + "," + name + "," + name, f"duplicate column {excerpt(name, 40)} in the header"),
                         (_HEADER + "," + name, f"unknown column {excerpt(name, 40)}; expected H_km, Mach and "
                                                f"{_REQUIRED_LONG}, CL_q, CD_de, CL_u, CD_u, Cm_u")):
        extra = header.count(",") - _HEADER.count(",")
        field, text = _table_refusal(tmp_path, [header] + [r + ",1" * extra for r in _ROWS])
        assert text == f"<file>: {line}"


def test_a_cell_too_large_for_the_csv_reader_is_one_line(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("H_km,Mach," + "x" * 140000 + "\n")
    with pytest.raises(InputError) as info:
        load_table(path, "longitudinal")
    assert info.value.field is None
    assert str(info.value) == f"{path}: not a readable CSV file: field larger than field limit (131072)"
