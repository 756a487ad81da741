"""The authority records made over a whole flown block equal the row-by-row definitions."""

import math

import numpy as np

from fcs_design.qualities import authority
from fcs_design.qualities.time_response import Manoeuvre, Response, SurfaceHistory


def _row_by_row(flown, k):
    """The record as the functions it is defined by compute it, one row alone."""
    t = flown.time_s
    rec = {"surfaces": {}}
    for s, h in flown.surfaces.items():
        rate = None if h.rate_radps is None else h.rate_radps[k]
        rec["surfaces"][s] = {
            "peak_deg": authority._round(math.degrees(np.max(np.abs(h.deflection_rad[k])))),
            "peak_rate_degps": None if rate is None else authority._round(math.degrees(np.max(np.abs(rate)))),
            "position_limit_deg": None if h.position_limit_rad is None else authority._round(math.degrees(h.position_limit_rad)),
            "rate_limit_degps": None if h.rate_limit_radps is None else authority._round(math.degrees(h.rate_limit_radps)),
            "time_on_position_limit_s": authority._round(authority.time_on_limit_s(t, h.deflection_rad[k],
                                                                                   h.position_limit_rad, 1e-9)),
            "time_on_rate_limit_s": authority._round(authority.time_on_limit_s(t, rate, h.rate_limit_radps))}
    if "phi" in flown.states:
        rec["time_to_bank_s"] = {f"{b:g}": (None if (v := authority.time_to_bank_s(t, flown.states["phi"][k], b)) is None
                                           else round(v, 6)) for b in authority.BANK_ANGLES_DEG}
    for name, unit in authority._PEAKED:
        if name in flown.states:
            x = flown.states[name][k]
            rec[f"peak_{name}_{unit}"] = authority._round(math.degrees(np.max(np.abs(x))))
            rec[f"final_{name}_{unit}"] = authority._round(math.degrees(x[-1]))
    return rec


def _flown(rows=7, samples=301):
    rng = np.random.default_rng(3)
    t = np.arange(samples) * 0.02
    # rolls of different rates (some never reach 360 deg, one reaches 30 deg at the first sample),
    # a diverged row (NaN from halfway) and one that starts beyond every bank angle
    phi = np.outer(rng.uniform(0.1, 2.0, rows), t) * rng.choice([-1.0, 1.0], rows)[:, None]
    phi[2, 150:] = np.nan
    phi[3] = math.radians(400.0)
    p = np.gradient(phi, t, axis=1)
    limit, rate_limit = math.radians(20.0), math.radians(60.0)
    aileron = np.clip(rng.normal(0.0, 0.3, (rows, samples)), -limit, limit)
    rate = np.clip(rng.normal(0.0, 1.2, (rows, samples)), -rate_limit, rate_limit)
    surfaces = {"aileron": SurfaceHistory("aileron", aileron, rate, limit, rate_limit),
                "rudder": SurfaceHistory("rudder", rng.normal(0.0, 0.1, (rows, samples)), None, None, None)}
    m = Manoeuvre("full_stick_roll", "lateral", "aileron", "step", limit, 0.0, t[-1])
    return Response(m, t, {"phi": phi, "p": p, "beta": 0.1 * p, "r": -0.2 * p}, {}, surfaces)


def test_every_row_of_a_block_is_its_row_by_row_record():
    flown = _flown()
    records = [authority._flown_record(flown, k) for k in range(7)]
    assert records == [_row_by_row(flown, k) for k in range(7)]
    assert records[3]["time_to_bank_s"]["360"] == 0.0 and records[2]["time_to_bank_s"]["360"] is None
    assert any(r["surfaces"]["aileron"]["time_on_position_limit_s"] > 0 for r in records)
    assert authority._LAST_BLOCK[0] is None          # the block is let go after its last row


def test_rows_asked_out_of_order_or_of_another_block_are_the_same():
    a, b = _flown(), _flown(rows=4, samples=120)
    assert authority._flown_record(a, 5) == _row_by_row(a, 5)
    assert authority._flown_record(b, 1) == _row_by_row(b, 1)
    assert authority._flown_record(a, 0) == _row_by_row(a, 0)
