"""The designer registry: every designer a problem file can name in ``design.designer``.

A designer is anything with a ``name`` and a ``design(plants, targets, config,
relaxed=False, fallback=False)`` method (:class:`fcs_design.design.designer.Designer`). Its entry here
says what it can do, so that a problem asking for more is refused before any work,
naming the field, instead of being half-done silently:

* ``schedules``: the ``fixed`` and ``qbar`` gain schedules besides ``per_condition``;
* ``robust``: a design set of perturbed plants (``design.robust``);
* ``margins``: the stability margins as design constraints (``design.stability_margins.designed``);
* ``relaxed``: a relaxed solve (a slack on every bound) that names what fails where;
* ``envelope``: ``interpolation: altitude_mach`` with points added where a point between fails.

``settings`` are the designer's own options, read from the problem file's
``design.<designer name>:`` section (e.g. ``design: {pole_matching: {max_iter: 300}}``).

Examples
--------
>>> entry = designer_entry("pole_matching")
>>> sorted(entry.capabilities)
['envelope', 'margins', 'relaxed', 'robust', 'schedules']
>>> entry.settings["max_iter"]
(500, 1, 100000)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from fcs_design.errors import InputError

__all__ = ["CAPABILITIES", "DesignerEntry", "register_designer", "designer_entry", "designers", "make_designer"]

CAPABILITIES = ("schedules", "robust", "margins", "relaxed", "envelope")


@dataclass(frozen=True)
class DesignerEntry:
    """One designer: its name, how to make it, what it can do and its own settings.

    Attributes
    ----------
    name : str
    factory : callable
        () -> a designer (imported lazily: CasADi loads only when a design runs).
    capabilities : frozenset of str
        From :data:`CAPABILITIES`.
    description : str
        One line for the report ("CasADi/IPOPT pole matching").
    settings : dict
        setting -> (default, min, max) of the designer's own settings: whole numbers, or
        real numbers where the default is a float.
    """

    name: str
    factory: Callable
    capabilities: frozenset
    description: str
    settings: dict


_DESIGNERS: dict = {}


def register_designer(entry):
    """Add a designer to the registry (``design.designer: <entry.name>`` then selects it)."""
    unknown = set(entry.capabilities) - set(CAPABILITIES)
    if unknown:
        raise ValueError(f"designer {entry.name}: unknown capabilities {sorted(unknown)} (known: {CAPABILITIES})")
    _DESIGNERS[entry.name] = entry
    return entry


def designers():
    """Every registered designer entry, in registry order."""
    return tuple(_DESIGNERS.values())


def designer_entry(name):
    try:
        return _DESIGNERS[name]
    except KeyError:
        raise InputError(f"expected a designer one of {', '.join(_DESIGNERS)}, got {name!r}") from None


def _needs(config):
    """(capability, field, what) a config asks of its designer."""
    asked = []
    if config.schedule != "per_condition":
        asked.append(("schedules", "design.schedule", f"the {config.schedule} schedule"))
    if config.robust is not None:
        asked.append(("robust", "design.robust", "a robust design set"))
    if config.interpolation == "altitude_mach":
        asked.append(("envelope", "design.interpolation", "the altitude x Mach envelope"))
    return asked


def make_designer(config, file=None):
    """The designer ``config.designer`` names, refused with the field if it cannot do what ``config`` asks.

    Returns (designer, entry). Stability margins a designer cannot pose are checked only
    (the caller says so); everything else it lacks is bad input.
    """
    entry = designer_entry(config.designer)
    for capability, field, what in _needs(config):
        if capability not in entry.capabilities:
            raise InputError(f"the {entry.name} designer cannot do {what}", file=file, field=field)
    return entry.factory(), entry


def _pole_matching():
    from fcs_design.design.pole_matching import PoleMatching

    return PoleMatching()


register_designer(DesignerEntry("pole_matching", _pole_matching, frozenset(CAPABILITIES),
                                "CasADi/IPOPT pole matching with the Level 1 bounds of all conditions as constraints",
                                {"max_iter": (500, 1, 100000)}))


def _lazy(module, cls):
    """A factory importing ``module`` only when the designer is made."""
    def factory():
        import importlib

        return getattr(importlib.import_module(module), cls)()
    return factory


def _settings(module, name):
    import importlib

    return getattr(importlib.import_module(module), name)


# The textbook's methods (chapters 3 and 5): per condition only, nothing they cannot pose
register_designer(DesignerEntry("lqr", _lazy("fcs_design.design.lqr", "LQR"), frozenset(), "LQR with Bryson's weights, the laws' gain by output-feedback LQR (Levine-Athans)", _settings("fcs_design.design.lqr", "LQR_SETTINGS")))
register_designer(DesignerEntry("eigenstructure", _lazy("fcs_design.design.eigenstructure", "Eigenstructure"), frozenset(), "output-feedback eigenstructure assignment (Andry, Shapiro & Chung 1983) on the laws declared", {}))
register_designer(DesignerEntry("lqg_ltr", _lazy("fcs_design.design.lqg_ltr", "LQGLTR"), frozenset(), "LQG/LTR: a Kalman-filter compensator on the laws' measured signals, the LQR loop recovered at the plant input (a dynamic compensator per condition)", _settings("fcs_design.design.lqg_ltr", "LQG_SETTINGS")))
