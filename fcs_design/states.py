"""The canonical states of the linear models, their units and sign conventions: declared once, at the bottom.

Longitudinal ``[Δu/U0, α, q, θ]``, lateral ``[β, φ, p, r]``: small perturbations about
straight and level trim, stability axes, SI and radians (u dimensionless, angles in rad,
rates in rad/s). Models, mode identification, control laws and results all name their
states from here; a user's model is converted to these at the edge
(:mod:`fcs_design.plant.state_space_input`).
"""

__all__ = ["LONGITUDINAL_STATES", "LATERAL_STATES", "STATE_UNITS"]

LONGITUDINAL_STATES = ("u", "alpha", "q", "theta")
LATERAL_STATES = ("beta", "phi", "p", "r")

# state -> unit of its value in the models
STATE_UNITS = {"u": "1 (Δu/U0)", "alpha": "rad", "q": "rad/s", "theta": "rad",
               "beta": "rad", "phi": "rad", "p": "rad/s", "r": "rad/s"}
