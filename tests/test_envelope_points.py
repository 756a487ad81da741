"""The points checked between design points: their names, what they lie between, and the
rows with no common Mach range (fast, for the mutation run of design/envelope.py)."""

from fcs_design.design.envelope import Midpoint, midpoints, neighbour_pairs


def test_midpoints_are_named_by_kind_altitude_in_km_and_mach_and_say_what_they_lie_between():
    points = midpoints([0.0, 0.0, 1000.0, 1000.0], [0.6, 0.8, 0.7, 0.9], names=["A", "B", "C", "D"])
    rows = ("0 m", "1000 m")
    assert points == [Midpoint("mach_H0_M0.7", "mach", 0.0, 0.7, ("A", "B")),
                      Midpoint("altitude_H0.5_M0.7", "altitude", 500.0, 0.7, rows),
                      Midpoint("altitude_H0.5_M0.8", "altitude", 500.0, 0.8, rows),
                      Midpoint("cell_H0.5_M0.75", "cell", 500.0, 0.75, rows),
                      Midpoint("mach_H1_M0.8", "mach", 1000.0, 0.8, ("C", "D"))]


def test_unnamed_points_are_numbered():
    [p] = midpoints([0.0, 0.0], [0.6, 0.8])
    assert p.between == ("#0", "#1") and p.name == "mach_H0_M0.7"


def test_rows_without_a_common_mach_range_are_checked_halfway_along_their_neighbour_edges():
    """0 m at Mach 0.6 and 0.65, 2000 m at Mach 0.9 and 1.0: no Mach both rows cover, so the
    altitude points are the midpoints of the edges between the rows."""
    h, m = [0.0, 0.0, 2000.0, 2000.0], [0.6, 0.65, 0.9, 1.0]
    edges = [(i, j) for i, j in neighbour_pairs(h, m) if h[i] != h[j]]
    assert edges == [(0, 2), (1, 2), (1, 3)]           # 1.0's nearest below is 0.65
    points = midpoints(h, m, names=list("ABCD"))
    between = [p for p in points if p.kind == "altitude"]
    assert [(p.altitude_m, p.mach, p.between) for p in between] == [
        (1000.0, 0.75, ("A", "C")), (1000.0, 0.775, ("B", "C")), (1000.0, 0.825, ("B", "D"))]
    assert not [p for p in points if p.kind == "cell"]
    assert [(p.altitude_m, p.mach) for p in points if p.kind == "mach"] == [(0.0, 0.625), (2000.0, 0.95)]


def test_a_repeated_design_point_adds_no_midpoint_and_coincident_midpoints_merge():
    # two points at 0 m, Mach 0.7: no Mach midpoint between them
    assert [p.mach for p in midpoints([0.0, 0.0, 0.0], [0.6, 0.7, 0.7]) if p.kind == "mach"] == [0.65]
    # 0.1 + 0.2 is not 0.3 in floating point: rounded to 9 digits, one point
    points = midpoints([0.0, 0.0, 1000.0, 1000.0], [0.2, 0.4, 0.1 + 0.2, 0.4])
    assert sum(1 for p in points if p.kind == "altitude" and abs(p.mach - 0.3) < 1e-9) == 1


def test_a_row_given_out_of_mach_order_is_walked_in_mach_order():
    points = midpoints([0.0, 0.0, 0.0], [0.9, 0.6, 0.7])
    assert [(p.kind, p.mach) for p in points] == [("mach", 0.65), ("mach", 0.8)]
    assert neighbour_pairs([0.0, 0.0, 0.0], [0.9, 0.6, 0.7]) == ((0, 2), (1, 2))


def test_one_point_rows_and_three_rows_each_pair_with_the_row_above():
    """The seed's three conditions: one point per altitude, each pair of neighbouring rows
    has its altitude midpoint at the edge's middle, named after both rows' altitudes."""
    points = midpoints([5000.0, 8000.0, 14000.0], [0.8, 0.8, 1.4], names=["C1", "C2", "C3"])
    assert [(p.kind, p.altitude_m, p.mach, p.between) for p in points] == [
        ("altitude", 6500.0, 0.8, ("5000 m", "8000 m")), ("altitude", 11000.0, 1.1, ("C2", "C3"))]


def test_a_wider_lower_row_bounds_the_common_range_by_its_last_point():
    points = midpoints([0.0, 0.0, 0.0, 1000.0, 1000.0], [0.6, 0.7, 0.9, 0.6, 0.9])
    assert sorted(p.mach for p in points if p.kind == "altitude") == [0.6, 0.7, 0.9]
    assert sorted(p.mach for p in points if p.kind == "cell") == [0.65, 0.8]


def test_midpoint_altitudes_keep_their_fraction_of_a_metre():
    points = midpoints([0.0, 1001.0], [0.8, 0.8])
    assert [p.altitude_m for p in points] == [500.5]


def test_midpoints_closer_than_rounding_are_one_point():
    # the lower row has 0.3, the upper 0.1 + 0.2 (0.30000000000000004): one altitude point,
    # and no cell of zero width between them
    points = midpoints([0.0, 0.0, 0.0, 1000.0, 1000.0, 1000.0], [0.2, 0.3, 0.4, 0.2, 0.1 + 0.2, 0.4])
    assert sum(1 for p in points if p.altitude_m == 500.0 and p.mach == 0.3) == 1
    assert len(points) == len({(p.altitude_m, p.mach) for p in points})


def test_as_arrays_reads_altitude_and_mach():
    from fcs_design.design.envelope import as_arrays

    h, m = as_arrays(midpoints([0.0, 0.0], [0.6, 0.8]) + midpoints([0.0, 1000.0], [0.6, 0.6]))
    assert h.tolist() == [0.0, 500.0] and m.tolist() == [0.7, 0.6]
