"""results.json written in pieces (io.results.JsonDocument): the same bytes as json.dumps of the record."""

import json

import pytest

from fcs_design.io.outputs import write_all
from fcs_design.io.results import INDENTED_MAX_CONDITIONS, JsonDocument, to_json


def _condition(i):
    # the shapes a record holds: nested dicts and lists deeper than the levels written by hand,
    # empty containers, None, tuples, non-ASCII and escaped text, keys json must convert
    return {"name": f"C{i}", "altitude_m": 1000.0 + i / 3, "mach": 0.7, "level": None if i % 3 else 1,
            "eigenvalues": [[-1.25e-3 * i, 2.5], (-0.5, -0.0)], "notes": [], "extra": {},
            "text": "ζ = 0.7\nline \"two\"\t\\", "by_index": {1: "one", 2.5: "two", None: "none", True: "t"},
            "deep": {"a": {"b": {"c": [1, [2, {"d": [3, {}]}]]}}}, "flag": i % 2 == 0}


def _record(n):
    return {"problem": "p", "units": "SI", "conditions": [_condition(i) for i in range(n)],
            "design": {"gains": {"K_q": [0.1, 0.2]}, "empty": [], "solver": {"iterations": 41}},
            "warnings": ["one", "two"], "nothing": None, "pairs": [[1, 2], []], "envelope": None}


def _dumped(record, compact):
    if compact:
        return json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n"
    return json.dumps(record, indent=2, allow_nan=False) + "\n"


@pytest.mark.parametrize("n, compact", [(0, False), (1, False), (3, False), (INDENTED_MAX_CONDITIONS, False),
                                        (INDENTED_MAX_CONDITIONS + 1, True), (250, True)])
def test_the_streamed_file_is_json_dumps_of_the_record(tmp_path, n, compact):
    record = _record(n)
    expected = _dumped(record, compact)
    assert to_json(record) == expected and str(JsonDocument(record)) == expected
    write_all(tmp_path / "out", {"results.json": JsonDocument(record)})
    assert (tmp_path / "out" / "results.json").read_bytes() == expected.encode("utf-8")


def test_small_chunks_write_the_same_bytes(tmp_path):
    import io

    record = _record(INDENTED_MAX_CONDITIONS + 5)
    stream = io.BytesIO()
    JsonDocument(record).write_to(stream, chunk_chars=7)
    assert stream.getvalue() == _dumped(record, compact=True).encode("utf-8")


def test_a_value_json_refuses_leaves_the_previous_set(tmp_path):
    out = tmp_path / "out"
    write_all(out, {"results.json": "old"})
    record = _record(2)
    record["conditions"][1]["deep"]["a"]["b"]["c"].append(float("nan"))
    with pytest.raises(ValueError):
        write_all(out, {"results.json": JsonDocument(record), "report.md": "new"})
    assert sorted(p.name for p in out.iterdir()) == [".fcs-design", "results.json"]
    assert (out / "results.json").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".out.lock", "out"]   # no temporary folder left
