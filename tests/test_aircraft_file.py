"""The aircraft file's refusals, field by field: each names the file, the field's full path,
its valid range and unit (README, "What it refuses and why": mass <= 2000 t, wing area
<= 5000 m^2, span and chord <= 200 m, inertias <= 1e10 kg m^2, Ixz^2 < Ix Iz), and each
bound is exactly where the README puts it (a value on an inclusive bound is accepted).

Written against the plant mutation part's survivors (benchmarks/mutation.sh plant): a
bound, unit or field name changed in plant/aircraft.py was seen by no test."""

import pytest
import yaml

from fcs_design.errors import InputError
from fcs_design.plant.aircraft import load_aircraft

from conftest import SEED_AIRCRAFT


def write(tmp_path, change):
    data = yaml.safe_load(SEED_AIRCRAFT.read_text())
    for kind in ("longitudinal", "lateral"):
        data["tables"][kind] = str(SEED_AIRCRAFT.parent / data["tables"][kind])
    change(data)
    path = tmp_path / "a.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def refusal(tmp_path, change):
    path = write(tmp_path, change)
    with pytest.raises(InputError) as info:
        load_aircraft(path)
    return str(info.value).replace(str(path), "<file>")


def setter(section, key, value):
    return lambda data: data[section].update({key: value})


# (section, key, refused value, the line): every bound of every number, one side each
REFUSED = [
    ("geometry", "wing_area_m2", 0.0, "expected 0 < wing_area_m2 <= 5000 m^2, got 0"),
    ("geometry", "wing_area_m2", 5000.1, "expected 0 < wing_area_m2 <= 5000 m^2, got 5000.1"),
    ("geometry", "span_m", 0.0, "expected 0 < span_m <= 200 m, got 0"),
    ("geometry", "span_m", 200.5, "expected 0 < span_m <= 200 m, got 200.5"),
    ("geometry", "mean_chord_m", 0.0, "expected 0 < mean_chord_m <= 200 m, got 0"),
    ("geometry", "mean_chord_m", 201.0, "expected 0 < mean_chord_m <= 200 m, got 201"),
    ("mass", "mass_kg", 0.0, "expected 0 < mass_kg <= 2e+06 kg, got 0"),
    ("mass", "mass_kg", 2.1e6, "expected 0 < mass_kg <= 2e+06 kg, got 2.1e+06"),
    ("mass", "mass_kg", "heavy", "expected a finite number (0 < mass_kg <= 2e+06 kg), got 'heavy'"),
    ("mass", "Ix_kgm2", 0.0, "expected 0 < Ix_kgm2 <= 1e+10 kg m^2, got 0"),
    ("mass", "Ix_kgm2", 2e10, "expected 0 < Ix_kgm2 <= 1e+10 kg m^2, got 2e+10"),
    ("mass", "Iy_kgm2", 0.0, "expected 0 < Iy_kgm2 <= 1e+10 kg m^2, got 0"),
    ("mass", "Iy_kgm2", 2e10, "expected 0 < Iy_kgm2 <= 1e+10 kg m^2, got 2e+10"),
    ("mass", "Iz_kgm2", 0.0, "expected 0 < Iz_kgm2 <= 1e+10 kg m^2, got 0"),
    ("mass", "Iz_kgm2", 2e10, "expected 0 < Iz_kgm2 <= 1e+10 kg m^2, got 2e+10"),
    ("mass", "Ixz_kgm2", 2e10, "expected -1e+10 <= Ixz_kgm2 <= 1e+10 kg m^2, got 2e+10"),
    ("mass", "Ixz_kgm2", -2e10, "expected -1e+10 <= Ixz_kgm2 <= 1e+10 kg m^2, got -2e+10"),
    ("mass", "Ixz_kgm2", 20000.0,
     "expected Ixz^2 < Ix Iz = 2.07907e+08 (a positive-definite inertia), got Ixz = 20000"),
    ("mass", "Ixz_kgm2", -20000.0,
     "expected Ixz^2 < Ix Iz = 2.07907e+08 (a positive-definite inertia), got Ixz = -20000"),
    ("drag_polar", "CD0", -0.01, "expected 0 <= CD0 <= 1, got -0.01"),
    ("drag_polar", "CD0", 1.01, "expected 0 <= CD0 <= 1, got 1.01"),
    ("drag_polar", "k", -0.1, "expected 0 <= k <= 1, got -0.1"),
    ("drag_polar", "k", 1.5, "expected 0 <= k <= 1, got 1.5"),
    ("tables", "angle_unit", "grad", "expected one of deg, rad, got 'grad'"),
]


@pytest.mark.parametrize("section, key, value, line", REFUSED, ids=[f"{s}.{k}={v}" for s, k, v, _ in REFUSED])
def test_a_value_out_of_range_is_refused_naming_file_field_range_and_unit(tmp_path, section, key, value, line):
    assert refusal(tmp_path, setter(section, key, value)) == f"<file>: {section}.{key}: {line}"


# on each inclusive bound (and just inside each exclusive one): accepted, the value kept in SI
ACCEPTED = [
    ("geometry", "wing_area_m2", 5000.0, "wing_area_m2"), ("geometry", "wing_area_m2", 1e-6, "wing_area_m2"),
    ("geometry", "span_m", 200.0, "span_m"), ("geometry", "mean_chord_m", 200.0, "mean_chord_m"),
    ("mass", "mass_kg", 2.0e6, "mass_kg"), ("mass", "Iy_kgm2", 1e10, "Iy_kgm2"),
    ("mass", "Ixz_kgm2", 14000.0, "Ixz_kgm2"), ("mass", "Ixz_kgm2", -14000.0, "Ixz_kgm2"),
    ("drag_polar", "CD0", 0.0, "drag_cd0"), ("drag_polar", "CD0", 1.0, "drag_cd0"),
    ("drag_polar", "k", 0.0, "drag_k"), ("drag_polar", "k", 1.0, "drag_k"),
]


@pytest.mark.parametrize("section, key, value, field", ACCEPTED, ids=[f"{s}.{k}={v}" for s, k, v, _ in ACCEPTED])
def test_a_value_on_its_bound_is_accepted(tmp_path, section, key, value, field):
    assert getattr(load_aircraft(write(tmp_path, setter(section, key, value))), field) == value


def test_inertias_on_their_upper_bound_are_accepted(tmp_path):
    ac = load_aircraft(write(tmp_path, lambda d: d["mass"].update(Ix_kgm2=1e10, Iz_kgm2=1e10)))
    assert (ac.Ix_kgm2, ac.Iz_kgm2) == (1e10, 1e10)


def test_unknown_and_missing_keys_are_named(tmp_path):
    assert refusal(tmp_path, lambda d: d.update(wings=2)) == (
        "<file>: wings: unknown key 'wings'; expected one of name, source, geometry, mass, drag_polar, tables")
    assert refusal(tmp_path, lambda d: d["mass"].update(mass=2)) == (
        "<file>: mass.mass: unknown key 'mass'; expected one of mass_kg, Ix_kgm2, Iy_kgm2, Iz_kgm2, Ixz_kgm2")
    assert refusal(tmp_path, lambda d: d["geometry"].update(area=2)) == (
        "<file>: geometry.area: unknown key 'area'; expected one of wing_area_m2, span_m, mean_chord_m")
    assert refusal(tmp_path, lambda d: d["drag_polar"].update(CD=2)) == (
        "<file>: drag_polar.CD: unknown key 'CD'; expected one of CD0, k")
    assert refusal(tmp_path, lambda d: d["tables"].update(other=2)) == (
        "<file>: tables.other: unknown key 'other'; expected one of angle_unit, longitudinal, lateral")
    assert refusal(tmp_path, lambda d: d.pop("name")) == "<file>: name: required field is missing"
    assert refusal(tmp_path, lambda d: d["mass"].pop("Iy_kgm2")) == "<file>: mass.Iy_kgm2: required field is missing"


def test_the_optional_fields_take_their_defaults_and_the_path_is_kept(tmp_path):
    path = write(tmp_path, lambda d: (d.pop("source"), d["mass"].pop("Ixz_kgm2"), d["tables"].pop("lateral")))
    ac = load_aircraft(path)
    assert ac.source == "" and ac.Ixz_kgm2 == 0.0 and ac.lateral_table is None
    assert ac.longitudinal_table is not None and ac.path == str(path) and ac.name == "seed_fighter"
    seed = load_aircraft(SEED_AIRCRAFT)
    assert seed.source.startswith("NWPU") and seed.path == str(SEED_AIRCRAFT)
    assert (seed.wing_area_m2, seed.span_m, seed.mean_chord_m) == (23.0, 7.15, 4.002)
    assert (seed.mass_kg, seed.Ix_kgm2, seed.Iy_kgm2, seed.Iz_kgm2) == (6000.0, 4312.0, 45374.0, 48216.0)
    assert (seed.drag_cd0, seed.drag_k) == (0.012, 0.07)


def test_radian_tables_are_not_converted(tmp_path):
    deg = load_aircraft(SEED_AIRCRAFT)
    rad = load_aircraft(write(tmp_path, lambda d: d["tables"].update(angle_unit="rad")))
    h, m = deg.longitudinal_table.altitudes_km[0] * 1000.0, 0.8
    a = deg.longitudinal_table.lookup(h, m, "linear").values["Cm_alpha"]
    b = rad.longitudinal_table.lookup(h, m, "linear").values["Cm_alpha"]
    assert b == pytest.approx(a * 3.141592653589793 / 180.0, rel=1e-12)     # per degree read as per radian


def test_an_unreadable_aircraft_file_is_named_as_the_aircraft_file(tmp_path):
    for path, line in ((tmp_path / "none.yaml", "cannot read aircraft file: No such file or directory"),
                       (tmp_path, "cannot read aircraft file: expected a regular file, got a folder")):
        with pytest.raises(InputError) as info:
            load_aircraft(path)
        assert str(info.value) == f"{path}: {line}"


def test_a_singular_inertia_is_refused_on_its_bound(tmp_path):
    """Ixz^2 = Ix Iz exactly (10^4 each): not positive definite, refused; just under, accepted."""
    line = refusal(tmp_path, lambda d: d["mass"].update(Ix_kgm2=1e4, Iz_kgm2=1e4, Ixz_kgm2=1e4))
    assert line == ("<file>: mass.Ixz_kgm2: expected Ixz^2 < Ix Iz = 1e+08 (a positive-definite inertia), "
                    "got Ixz = 10000")
    ok = load_aircraft(write(tmp_path, lambda d: d["mass"].update(Ix_kgm2=1e4, Iz_kgm2=1e4, Ixz_kgm2=9999.0)))
    assert ok.Ixz_kgm2 == 9999.0
