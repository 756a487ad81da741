"""fly's time-history CSV (fcs_design.sim.campaign.history_csv): the text of every value is the
shortest round-trip repr of the float, as the per-value formatting it replaced wrote it."""

import numpy as np

from fcs_design.sim import campaign
from fcs_design.sim.flight import TimeHistory


def _per_value(history):
    """The former formatting: repr(float(v)) per value, one join per row."""
    names = ["time_s", "test_input_rad"] + list(history.columns)
    data = np.column_stack([history.time_s, history.test_input_rad] + [history.columns[n] for n in history.columns])
    lines = [",".join(names)] + [",".join(repr(float(v)) for v in row) for row in data]
    return "\n".join(lines) + "\n"


def test_the_csv_is_the_per_value_repr_byte_for_byte():
    rng = np.random.default_rng(23)
    n = 400
    t = np.arange(n) * 0.01
    q = rng.standard_normal(n) * 10.0 ** rng.integers(-20, 20, n)
    q[:8] = [0.0, -0.0, 1e-5, 1e16, 123456789.0, np.nan, np.inf, -np.inf]
    columns = {"q_radps": q, "alpha_rad": rng.standard_normal(n).astype(np.float32),
               "gear": np.arange(n)}
    history = TimeHistory("C1", "pitch_doublet", True, 0.01, t, columns, np.where(t < 1.0, 0.02, 0.0))
    text = campaign.history_csv(history)
    assert text == _per_value(history)
    assert text.splitlines()[0] == "time_s,test_input_rad,q_radps,alpha_rad,gear"
    assert "nan" in text and "-0.0" in text and "1e-05" in text
