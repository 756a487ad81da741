"""Reading an exported fcs_jsbsim.xml back in the tests (shared by the compensator tests)."""

import numpy as np


def gain_at(channel, name, qbar_psf):
    """(the component named ``name`` in ``channel`` or None, its gain at ``qbar_psf``: a ``pure_gain``'s
    constant or a ``scheduled_gain``'s table over aero/qbar-psf interpolated; 0 where it is absent)."""
    comp = next((e for e in channel if e.get("name") == name), None)
    if comp is None:
        return None, 0.0
    if comp.tag == "pure_gain":
        return comp, float(comp.findtext("gain"))
    data = np.array(comp.findtext("table/tableData").split(), dtype=float).reshape(-1, 2)
    return comp, float(np.interp(qbar_psf, data[:, 0], data[:, 1]))
