"""A JSBSim aircraft as the source of a problem's models: trim, linearise, inject.

``aircraft: {jsbsim: NAME}`` (a stock aircraft) or ``{jsbsim: path/to/NAME.xml,
root: DIR}`` names the aircraft. Nothing of it is ever edited: every use works on
a copy (:func:`injected_copy`) in which

* each surface position the aerodynamics reads (``fcs/elevator-pos-rad``,
  ``fcs/left-aileron-pos-rad``, ...) is replaced, in ``<aerodynamics>`` only, by
  ``fcs-design/surface/<property>`` = the aircraft's own position (after its own
  gearing, limits and mixing) + the injection ``fcs-design/inject/<surface>-rad``
  times the sign with which the pilot's command moves that surface. The
  toolkit's inputs δe, δa, δr are these injections, per radian of surface, so a
  gain acts linearly whichever side of zero the trim sits and however
  asymmetric the aircraft's gearing; the magnitude property
  ``fcs/mag-elevator-pos-rad`` is recomputed from the injected elevator;
* the components named in ``remove`` (existing augmentation) output zero;
* the designed ``<system>`` (when flying) writes the SAS command, faded in by
  ``fcs-design/sas-engage`` through ``fcs-design/sas-fade``.

Each condition (altitude, Mach) is trimmed straight and level by JSBSim
(``do_trim(1)``, piston engines started with ``propulsion/set-running=-1``),
then linearised by central differences of JSBSim's state derivatives (body
accelerations and the Euler kinematics, evaluated with integration suspended,
three passes so that α̇ terms see their own α̇) in the states [V, α, β, p, q, r,
φ, θ] with p, r body axes; :func:`fglinearization` gives JSBSim's own
FGLinearization at the same trim as the independent cross-check
(:data:`CROSS_CHECK_TOLERANCE`). Units: JSBSim's ft, slug, lbf are converted
here, once; everything returned is SI and radians.

Axes: JSBSim's p and r are body axes; the models handed to the toolkit are in
its stability axes (x along the trim velocity, rotated by the trim α about y):
p_s = p cos α0 + r sin α0, r_s = -p sin α0 + r cos α0
(:func:`fcs_design.plant.state_space_input.body_to_stability`).
"""

from __future__ import annotations

import contextlib
import math
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


# JSBSim integrator codes (simulation/integrator/...): 0 none, 1 rectangular Euler,
# 2 trapezoidal, 3 Adams-Bashforth 2, 4 AB3, 5 AB4, 6 Buss 1, 8 Buss 2
INTEGRATORS = {"rectangular": 1, "trapezoidal": 2, "ab2": 3, "ab3": 4, "ab4": 5}
_INTEGRATOR_PROPS = ("simulation/integrator/rate/rotational", "simulation/integrator/rate/translational",
                     "simulation/integrator/position/rotational", "simulation/integrator/position/translational")

__all__ = ["CROSS_CHECK_TOLERANCE", "SURFACE_NAMES", "JSBSimSource", "SurfaceMap", "JSBSimTrim", "Linearisation",
           "TrimError", "SourceError", "available_aircraft", "resolve_source", "injected_copy", "open_copy",
           "trim_condition", "linearise", "fglinearization", "detect_augmentation", "quiet", "import_conditions"]

FT = 0.3048
SLUG_FT3 = 515.378818
PA_PER_PSF = 47.88025898
N_PER_LBF = 4.4482216152605
R_RANKINE = 5.0 / 9.0

#: Entries that matter (|a_ij| above 1 % of the row's largest) of our central differences and
#: FGLinearization agree within this, relatively, or a warning says which do not.
CROSS_CHECK_TOLERANCE = 0.02
_MATTERS = 0.01

SURFACE_NAMES = ("elevator", "aileron", "rudder")
INJECT = {s: f"fcs-design/inject/{s}-rad" for s in SURFACE_NAMES}
TEST_INPUT = {s: f"fcs-design/{s}-input-rad" for s in SURFACE_NAMES}
SAS_COMMAND = {s: f"fcs-design/sas/{s}-rad" for s in SURFACE_NAMES}
SAS_ENGAGE = "fcs-design/sas-engage"
SAS_FADE = "fcs-design/sas-fade"
FADE_IN_S = 1.0          # the engaged SAS command ramps in over this time: engaging moves no surface in a step
_MAG_ELEVATOR = "fcs/mag-elevator-pos-rad"

# central-difference steps, in the state's own unit (V relative)
_STEP = {"V": 1e-3, "alpha": 1e-4, "beta": 1e-4, "p": 1e-4, "q": 1e-4, "r": 1e-4, "phi": 1e-4, "theta": 1e-4}
_INPUT_STEP_RAD = 1e-4
STATES = ("V", "alpha", "beta", "p", "q", "r", "phi", "theta")


class SourceError(ValueError):
    """The aircraft cannot be a source: one line saying why."""


class TrimError(ValueError):
    """A condition JSBSim does not trim: the reason and where it does."""


@dataclass(frozen=True)
class JSBSimSource:
    """Where the aircraft is: ``aircraft_dir/<name>.xml``, engines and systems under ``root``."""

    name: str
    aircraft_dir: Path
    root: Path
    remove: tuple = ()
    stock: bool = True


@dataclass(frozen=True)
class SurfaceMap:
    """The surface positions the aerodynamics reads, and the injection's sign on each.

    ``properties`` maps surface (elevator, aileron, rudder) to a tuple of
    (JSBSim property, sign): δ of the surface adds sign·δ to that property, the sign
    being the one with which the pilot's positive command moves it.
    """

    properties: dict
    magnitude_elevator: bool = False


@dataclass(frozen=True)
class JSBSimTrim:
    """JSBSim's straight-and-level trim at one condition (SI, rad)."""

    altitude_m: float
    mach: float
    airspeed_mps: float
    alpha_rad: float
    theta_rad: float
    density_kgpm3: float
    dynamic_pressure_pa: float
    temperature_K: float
    pressure_Pa: float
    speed_of_sound_mps: float
    gravity_mps2: float
    surfaces_rad: dict                 # the aircraft's own surface positions at trim
    throttle: tuple
    residuals: dict                    # udot, wdot [m/s^2], qdot [rad/s^2]


@dataclass(frozen=True)
class Linearisation:
    """One condition's small-perturbation model (SI, rad), p and r in body axes.

    ``jacobian`` is d(ẋ)/dx over :data:`STATES` (V in m/s), ``inputs`` d(ẋ)/dδ per rad of
    each injected surface; ``cross_check`` the worst relative disagreement with
    FGLinearization per axis and the entries beyond the tolerance.
    """

    trim: JSBSimTrim
    jacobian: np.ndarray
    inputs: dict                       # surface -> column over STATES
    cross_check: dict = field(default_factory=dict)
    augmentation: tuple = ()           # (surface, signal, rad per unit) found moving

    def longitudinal(self):
        """(states, A, B, inputs): states [u (m/s), alpha, q, theta], input elevator."""
        idx = [STATES.index(s) for s in ("V", "alpha", "q", "theta")]
        return (("u", "alpha", "q", "theta"), self.jacobian[np.ix_(idx, idx)],
                np.array([self.inputs["elevator"][idx]]).T, ("elevator",))

    def lateral(self):
        """(states, A, B, inputs): states [beta, phi, p, r] (body p, r), inputs aileron, rudder."""
        idx = [STATES.index(s) for s in ("beta", "phi", "p", "r")]
        return (("beta", "phi", "p", "r"), self.jacobian[np.ix_(idx, idx)],
                np.column_stack([self.inputs["aileron"][idx], self.inputs["rudder"][idx]]), ("aileron", "rudder"))


@contextlib.contextmanager
def quiet():
    """JSBSim's console (C++ stdout and stderr) captured; yields a list that receives the text."""
    import sys

    captured = []
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            yield captured
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            _flush_c_stdio()          # JSBSim's C++ streams write through C stdio's buffers
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            sink.seek(0)
            captured.append(sink.read().decode("utf-8", "replace"))


def _flush_c_stdio():
    import ctypes

    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


def _default_root():
    import jsbsim

    return Path(jsbsim.get_default_root_dir())


def available_aircraft(root=None):
    """The stock aircraft names: folders of ``root/aircraft`` holding ``<name>/<name>.xml``."""
    folder = Path(root or _default_root()) / "aircraft"
    return sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.xml").is_file())


def resolve_source(name, root=None, base_dir=".", remove=()):
    """The :class:`JSBSimSource` for a stock name or a path to an aircraft XML.

    Raises
    ------
    SourceError
        Unknown stock name (listing the ones available) or a missing file.
    """
    text = str(name)
    if text.endswith(".xml") or "/" in text or os.sep in text:
        path = Path(base_dir) / text
        if not path.is_file():
            raise SourceError(f"expected an aircraft XML file, found none at {path}")
        top = Path(base_dir) / root if root is not None else _default_root()
        return JSBSimSource(path.stem, path.parent.resolve(), top.resolve(), tuple(remove), stock=False)
    top = Path(base_dir) / root if root is not None else _default_root()
    names = available_aircraft(top)
    if text not in names:
        raise SourceError(f"expected a JSBSim aircraft from {top / 'aircraft'}, got {text!r}; available: "
                          + ", ".join(names))
    return JSBSimSource(text, (top / "aircraft" / text).resolve(), top.resolve(), tuple(remove), stock=root is None)


# --- the injected copy -------------------------------------------------------------------------------------

def _aerodynamics(root, source):
    aero = root.find("aerodynamics")
    if aero is None:
        raise SourceError(f"{source.name}: expected an <aerodynamics> section, found none")
    if aero.get("file"):
        path = source.aircraft_dir / (aero.get("file") if aero.get("file").endswith(".xml")
                                      else aero.get("file") + ".xml")
        inline = ET.parse(path).getroot()
        aero.clear()
        aero.extend(list(inline))
    return aero


def _property_texts(element):
    return [e for e in element.iter() if e.tag in ("property", "independentVar") and e.text]


def _surface_of(prop):
    """Which surface a surface-position property is (None when it is not one of ours)."""
    p = prop.strip().lower()
    if not p.startswith("fcs/") or "-pos-" not in p:
        return None
    for surface in SURFACE_NAMES:
        if surface in p.split("/")[-1]:
            return surface
    return None


def surface_map(root, source):
    """The :class:`SurfaceMap` of an aircraft, from what its aerodynamics reads.

    Raises
    ------
    SourceError
        When a surface is read only normalised (``-pos-norm``) or in degrees, or a
        surface is read by no coefficient, or the aerodynamics reads a pilot command.
    """
    aero = _aerodynamics(root, source)
    read = sorted({e.text.strip() for e in _property_texts(aero)})
    commands = [p for p in read if p.startswith("fcs/") and "-cmd-" in p]
    if commands:
        raise SourceError(f"{source.name}: the aerodynamics reads the command {commands[0]}, which no injection at "
                          "the surface can reach (expected surface positions fcs/...-pos-rad)")
    found = {}
    for prop in read:
        surface = _surface_of(prop)
        if surface is None or prop == _MAG_ELEVATOR:
            continue
        if not prop.endswith("-pos-rad"):
            raise SourceError(f"{source.name}: the aerodynamics reads {prop}, the {surface} in normalised or "
                              "degree units only; injection per radian of surface needs -pos-rad positions")
        found.setdefault(surface, []).append(prop)
    missing = [s for s in SURFACE_NAMES if s not in found]
    if missing:
        raise SourceError(f"{source.name}: no aerodynamic coefficient reads a {missing[0]} position in rad "
                          f"(read: {', '.join(p for p in read if p.startswith('fcs/')) or 'none'})")
    return found, _MAG_ELEVATOR in read


def _component_output(component):
    out = component.find("output")
    if out is not None and out.text:
        return out.text.strip()
    name = (component.get("name") or "").strip().lower().replace(" ", "-")
    return f"fcs/{name}" if name else None


_COMPONENT_TAGS = {"summer", "pure_gain", "scheduled_gain", "aerosurface_scale", "lag_filter", "lead_lag_filter",
                   "washout_filter", "second_order_filter", "integrator", "deadband", "switch", "kinematic",
                   "fcs_function", "actuator", "sensor", "pid", "distributor", "gain", "filter", "accelerometer",
                   "gyro", "magnetometer", "angle", "waypoint_heading", "waypoint_distance", "linear_actuator"}


def _components(root):
    for section in [root.find("flight_control")] + root.findall("system") + root.findall("autopilot"):
        if section is None:
            continue
        for channel in section.findall("channel"):
            for component in list(channel):
                if component.tag in _COMPONENT_TAGS:
                    yield channel, component


def _remove_components(root, source):
    """Each named component (by its output property) replaced by a zero of the same name and output."""
    left = list(source.remove)
    for channel, component in list(_components(root)):
        out = _component_output(component)
        if out in left:
            left.remove(out)
            index = list(channel).index(component)
            zero = ET.Element("pure_gain", name=component.get("name") or out.split("/")[-1])
            first = component.find("input")
            _sub(zero, "input", first.text.strip() if first is not None and first.text else "velocities/p-rad_sec")
            _sub(zero, "gain", "0")
            if component.find("output") is not None:
                _sub(zero, "output", out)
            channel.remove(component)
            channel.insert(index, zero)
    if left:
        raise SourceError(f"{source.name}: remove: no flight-control component outputs {left[0]} "
                          "(expected a property such as fcs/yaw-damper-final)")


def _sub(parent, tag, text=None, **attributes):
    element = ET.SubElement(parent, tag, attributes)
    if text is not None:
        element.text = text
    return element


def _engine_paths(_root, source):
    """The folder JSBSim finds engines in: the aircraft's own Engines/ or the root's engine/."""
    own = source.aircraft_dir / "Engines"
    return own if own.is_dir() else source.root / "engine"


def injected_copy(source, dest, signs, system_xml=None):
    """Write the copy of the aircraft with the surface-level injection into ``dest/aircraft/<name>/``.

    ``signs`` maps each aerodynamic surface property to the sign with which the
    pilot's command moves it (:func:`command_signs`); ``system_xml`` is a designed
    ``<system>`` (its text) installed as ``fcs_sas.xml``, its commands
    (:data:`fcs_design.io.export.JSBSIM_OUTPUTS`, ``fcs/sas/<surface>-cmd-rad``) faded in and
    injected. Returns the aircraft folder (the ``aircraft_path`` JSBSim loads from).
    """
    tree = ET.parse(source.aircraft_dir / f"{source.name}.xml")
    root = tree.getroot()
    found, magnitude = surface_map(root, source)
    _remove_components(root, source)
    aero = _aerodynamics(root, source)
    for e in _property_texts(aero):
        prop = e.text.strip()
        if prop in signs:
            e.text = f"fcs-design/surface/{prop}"
        elif prop == _MAG_ELEVATOR and magnitude:
            e.text = f"fcs-design/surface/{_MAG_ELEVATOR}"
    # JSBSim runs every <system> (in file order), then <autopilot>, then <flight_control>: the injection
    # goes last in <flight_control>, or, for an aircraft whose control system is all <system>s, in a
    # <system> after them; the SAS (reading only the state) in a <system> before it
    fcs = root.find("flight_control")
    if fcs is None:
        fcs = ET.Element("system", name="fcs-design injection")
        root.append(fcs)
    if system_xml is not None:
        systems = [e for e in root.findall("system") if e is not fcs]
        index = list(root).index(systems[-1]) + 1 if systems else list(root).index(fcs)
        root.insert(index, ET.Element("system", file="fcs_sas"))
    channel = _sub(fcs, "channel", name="fcs-design injection")
    declared = [SAS_ENGAGE] + list(TEST_INPUT.values()) + list(SAS_COMMAND.values())
    for k, prop_name in enumerate(declared):     # set from outside (or by the SAS), 0 until then
        element = ET.Element("property", value="0")
        element.text = prop_name
        fcs.insert(k, element)
    fade = _sub(channel, "actuator", name="fcs-design sas fade")
    _sub(fade, "input", SAS_ENGAGE)
    _sub(fade, "rate_limit", repr(1.0 / FADE_IN_S))
    clip = _sub(fade, "clipto")
    _sub(clip, "min", "0")
    _sub(clip, "max", "1")
    _sub(fade, "output", SAS_FADE)
    from fcs_design.laws.registry import SURFACE_COMMANDS as JSBSIM_OUTPUTS

    for surface in SURFACE_NAMES:
        sas = JSBSIM_OUTPUTS[surface]
        if system_xml is not None and sas in system_xml:
            faded = _sub(channel, "fcs_function", name=f"fcs-design {surface} sas faded")
            product = _sub(_sub(faded, "function"), "product")
            _sub(product, "property", sas)
            _sub(product, "property", SAS_FADE)
            _sub(faded, "output", SAS_COMMAND[surface])
        summer = _sub(channel, "summer", name=f"fcs-design {surface} injection")
        _sub(summer, "input", TEST_INPUT[surface])
        _sub(summer, "input", SAS_COMMAND[surface])
        _sub(summer, "output", INJECT[surface])
        for prop in found[surface]:
            component = _sub(channel, "fcs_function", name=f"fcs-design {prop.split('/')[-1]}")
            s = _sub(_sub(component, "function"), "sum")
            _sub(s, "property", prop)
            p = _sub(s, "product")
            _sub(p, "value", repr(float(signs[prop])))
            _sub(p, "property", INJECT[surface])
            _sub(component, "output", f"fcs-design/surface/{prop}")
            if surface == "elevator" and magnitude and prop == found["elevator"][0]:
                mag = _sub(channel, "fcs_function", name="fcs-design mag elevator")
                _sub(_sub(_sub(mag, "function"), "abs"), "property", f"fcs-design/surface/{prop}")
                _sub(mag, "output", f"fcs-design/surface/{_MAG_ELEVATOR}")
    folder = Path(dest) / "aircraft" / source.name
    if folder.exists():
        shutil.rmtree(folder)
    shutil.copytree(source.aircraft_dir, folder, ignore=shutil.ignore_patterns("*.xml.bak"))
    ET.indent(root, space="  ")
    text = '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
    (folder / f"{source.name}.xml").write_text(text)
    if system_xml is not None:
        (folder / "fcs_sas.xml").write_text(system_xml)
    return folder.parent


def open_copy(source, aircraft_path, dt_s=1.0 / 1000.0, integrator=None):
    """A quiet JSBSim executive with the copy at ``aircraft_path`` loaded."""
    import jsbsim

    jsbsim.FGJSBBase().debug_lvl = 0
    with quiet() as out:
        fdm = jsbsim.FGFDMExec(str(source.root), None)
        fdm.set_debug_level(0)
        fdm.set_aircraft_path(str(Path(aircraft_path).resolve()))
        fdm.set_engine_path(str(_engine_paths(None, source)))
        fdm.set_systems_path(str(source.root / "systems"))
        fdm.set_dt(dt_s)
        ok = fdm.load_model(source.name)
    if not ok:
        raise SourceError(f"JSBSim could not load {source.name}: {_last_line(out)}")
    fdm.set_dt(dt_s)
    if integrator is not None:
        for prop in _INTEGRATOR_PROPS:
            fdm[prop] = INTEGRATORS[integrator]
    return fdm


def _last_line(out):
    lines = [ln.strip() for ln in "".join(out).splitlines() if ln.strip()]
    import re

    lines = [re.sub(r"\x1b\[[0-9;]*m", "", ln) for ln in lines]
    return lines[-1] if lines else "no reason given"


def command_signs(source):
    """{aerodynamic surface property: sign of its motion for a positive pilot command}, from the stock file.

    Evaluated on the unmodified aircraft: each pilot command (``fcs/elevator-cmd-norm``,
    ``fcs/aileron-cmd-norm``, ``fcs/rudder-cmd-norm``) nudged by ±0.05 about zero.
    """
    root = ET.parse(source.aircraft_dir / f"{source.name}.xml").getroot()
    found, _ = surface_map(root, source)
    with tempfile.TemporaryDirectory(prefix="fcs-jsbsim-") as tmp:
        folder = Path(tmp) / "aircraft" / source.name
        shutil.copytree(source.aircraft_dir, folder)
        fdm = open_copy(source, folder.parent)
        signs = {}
        with quiet():
            fdm["ic/h-sl-ft"] = 5000.0
            fdm["ic/vc-kts"] = 150.0
            fdm.run_ic()
            for surface in SURFACE_NAMES:
                moved = _command_motion(fdm, surface, found[surface], suspended=True)
                if any(abs(d) < 1e-9 for d in moved):
                    # an actuator with a lag or rate limit moves only as time passes
                    fdm.run_ic()
                    moved = _command_motion(fdm, surface, found[surface], suspended=False)
                for prop, d in zip(found[surface], moved):
                    if abs(d) < 1e-9:
                        raise SourceError(f"{source.name}: {prop} does not move with fcs/{surface}-cmd-norm")
                    signs[prop] = 1.0 if d > 0.0 else -1.0
    return signs


def _command_motion(fdm, surface, props, suspended):
    """Each property's change between pilot commands +0.05 and -0.05 (frozen in time, or over 0.5 s)."""
    values = []
    for command in (0.05, -0.05):
        fdm[f"fcs/{surface}-cmd-norm"] = command
        if suspended:
            fdm.suspend_integration()
            for _ in range(3):
                fdm.run()
            fdm.resume_integration()
        else:
            for _ in range(int(round(0.5 / fdm.get_delta_t()))):
                fdm.run()
        values.append([fdm[p] for p in props])
    fdm[f"fcs/{surface}-cmd-norm"] = 0.0
    return [up - down for up, down in zip(*values)]


# --- trim ---------------------------------------------------------------------------------------------------

def _set_condition(fdm, altitude_m, mach, properties=None):
    for prop, value in (properties or {}).items():
        fdm[prop] = value
    for surface in SURFACE_NAMES:
        fdm[TEST_INPUT[surface]] = 0.0
    fdm[SAS_ENGAGE] = 0.0
    fdm["fcs/sas/engage"] = 0.0           # the export's switch (fcs_design.io.export.ENGAGE_PROPERTY)
    fdm["ic/h-sl-ft"] = altitude_m / FT
    fdm["ic/mach"] = mach
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/psi-true-deg"] = 0.0
    fdm["ic/beta-deg"] = 0.0
    fdm["ic/phi-deg"] = 0.0
    fdm["ic/p-rad_sec"] = fdm["ic/q-rad_sec"] = fdm["ic/r-rad_sec"] = 0.0
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1     # every engine; a piston engine given engine[i] alone stays at 0 rpm


def trim_condition(fdm, altitude_m, mach, surfaces, properties=None):
    """Trim straight and level at (altitude, Mach); returns a :class:`JSBSimTrim`.

    Raises
    ------
    TrimError
        With JSBSim's reason (its trim report's failed controls), when its trim fails.
    """
    import jsbsim

    with quiet() as out:
        _set_condition(fdm, altitude_m, mach, properties)
        # JSBSim writes its trim report (which control failed on which acceleration) only above level 0
        jsbsim.FGJSBBase().debug_lvl = 1
        fdm.set_debug_level(1)
        try:
            fdm.do_trim(1)
            failed = None
        except Exception as exc:    # JSBSim's TrimFailureError
            failed = str(exc) or "trim failed"
        finally:
            jsbsim.FGJSBBase().debug_lvl = 0
            fdm.set_debug_level(0)
    if failed is not None:
        raise TrimError(_trim_reason(out, failed, fdm))
    return _trim_record(fdm, altitude_m, mach, surfaces)


def _trim_reason(out, failed, fdm=None):
    """JSBSim's failed trim controls, in its own units (deg, ft/s^2, rad/s^2), from its trim report.

    Without the report (JSBSim wrote it elsewhere), what its trim left: α, throttle and
    elevator against the accelerations, read from the executive (SI).
    """
    import re

    text = re.sub(r"\x1b\[[0-9;]*m", "", "".join(out))
    rows = re.findall(r"^\s*([A-Za-z][A-Za-z ]+?)\s*:\s*(\S+)\s+(\w+)\s*:\s*(\S+)\s+Tolerance:\s*(\S+)\s+Failed",
                      text, flags=re.M)
    if not rows:
        if fdm is None:
            return failed
        throttle = fdm["fcs/throttle-cmd-norm[0]"]
        return (f"not converged: alpha {fdm['aero/alpha-deg']:.3g} deg, throttle {throttle:.3g}"
                f"{' (full)' if throttle >= 0.999 else ''}, pitch trim {fdm['fcs/pitch-trim-cmd-norm']:.3g} leave "
                f"udot {fdm['accelerations/udot-ft_sec2'] * FT:.3g} m/s^2, wdot {fdm['accelerations/wdot-ft_sec2'] * FT:.3g}"
                f" m/s^2, qdot {fdm['accelerations/qdot-rad_sec2']:.3g} rad/s^2")
    return "not converged: " + ", ".join(f"{control.strip().lower()} {value} leaves {acc} {residual} "
                                         f"(tolerance {tol})" for control, value, acc, residual, tol in rows) \
        + " (JSBSim's units: deg, ft/s^2, rad/s^2)"


def _trim_record(fdm, altitude_m, mach, surfaces):
    engines = fdm.get_propulsion().get_num_engines()
    throttle = tuple(float(fdm[f"fcs/throttle-cmd-norm[{i}]"]) for i in range(engines))
    return JSBSimTrim(
        altitude_m=float(altitude_m), mach=float(fdm["velocities/mach"]),
        airspeed_mps=fdm["velocities/vt-fps"] * FT, alpha_rad=fdm["aero/alpha-rad"],
        theta_rad=fdm["attitude/theta-rad"], density_kgpm3=fdm["atmosphere/rho-slugs_ft3"] * SLUG_FT3,
        dynamic_pressure_pa=fdm["aero/qbar-psf"] * PA_PER_PSF, temperature_K=fdm["atmosphere/T-R"] * R_RANKINE,
        pressure_Pa=fdm["atmosphere/P-psf"] * PA_PER_PSF, speed_of_sound_mps=fdm["atmosphere/a-fps"] * FT,
        gravity_mps2=fdm["accelerations/gravity-ft_sec2"] * FT,
        surfaces_rad={p: float(fdm[p]) for ps in surfaces.values() for p in ps}, throttle=throttle,
        residuals={"udot_mps2": fdm["accelerations/udot-ft_sec2"] * FT,
                   "wdot_mps2": fdm["accelerations/wdot-ft_sec2"] * FT,
                   "qdot_radps2": fdm["accelerations/qdot-rad_sec2"]})


def trim_band(fdm, altitude_m, mach, surfaces, properties=None, machs=None):
    """(low, high) Mach at this altitude where the aircraft trims, from a coarse scan (None if nowhere)."""
    machs = machs if machs is not None else sorted({round(m, 2) for m in np.linspace(0.05, 0.95, 19)} | {mach})
    ok = []
    for m in machs:
        try:
            trim_condition(fdm, altitude_m, m, surfaces, properties)
            ok.append(m)
        except TrimError:
            pass
    return (min(ok), max(ok)) if ok else None


# --- linearisation ------------------------------------------------------------------------------------------

def _state(fdm):
    return {"V": fdm["velocities/vt-fps"], "alpha": fdm["aero/alpha-rad"], "beta": fdm["aero/beta-rad"],
            "p": fdm["velocities/p-rad_sec"], "q": fdm["velocities/q-rad_sec"], "r": fdm["velocities/r-rad_sec"],
            "phi": fdm["attitude/phi-rad"], "theta": fdm["attitude/theta-rad"],
            "psi": fdm["attitude/psi-rad"], "h": fdm["position/h-sl-ft"]}


def _evaluate(fdm, x, inject):
    """ẋ over STATES (V in ft/s) at state x and injections, integration suspended."""
    V, a, b = x["V"], x["alpha"], x["beta"]
    u, v, w = V * math.cos(a) * math.cos(b), V * math.sin(b), V * math.sin(a) * math.cos(b)
    for prop, value in (("ic/h-sl-ft", x["h"]), ("ic/phi-rad", x["phi"]), ("ic/theta-rad", x["theta"]),
                        ("ic/psi-true-rad", x["psi"]), ("ic/u-fps", u), ("ic/v-fps", v), ("ic/w-fps", w),
                        ("ic/p-rad_sec", x["p"]), ("ic/q-rad_sec", x["q"]), ("ic/r-rad_sec", x["r"])):
        fdm[prop] = value
    for surface, value in inject.items():
        fdm[TEST_INPUT[surface]] = value
    fdm.run_ic()
    fdm.suspend_integration()
    for _ in range(3):        # α̇ and β̇ terms read the accelerations of the previous pass
        fdm.run()
    fdm.resume_integration()
    ud, vd, wd = (fdm[f"accelerations/{k}dot-ft_sec2"] for k in "uvw")
    Vd = (u * ud + v * vd + w * wd) / V
    ad = (u * wd - w * ud) / (u * u + w * w)
    bd = (V * vd - v * Vd) / (V * V * math.cos(b))
    p, q, r, phi, th = x["p"], x["q"], x["r"], x["phi"], x["theta"]
    phid = p + (q * math.sin(phi) + r * math.cos(phi)) * math.tan(th)
    thd = q * math.cos(phi) - r * math.sin(phi)
    return np.array([Vd, ad, bd, fdm["accelerations/pdot-rad_sec2"], fdm["accelerations/qdot-rad_sec2"],
                     fdm["accelerations/rdot-rad_sec2"], phid, thd])


def linearise(fdm, trim, surfaces, augmentation_signals=True):
    """Central differences of JSBSim's state derivatives at the current trim (SI, rad).

    The trim state is read first and restored last (JSBSim's initial conditions),
    so the executive can be trimmed again or linearised by FGLinearization after.
    """
    with quiet():
        x0 = _state(fdm)
        zero = {s: 0.0 for s in SURFACE_NAMES}
        J = np.zeros((len(STATES), len(STATES)))
        for j, name in enumerate(STATES):
            h = _STEP[name] * (x0["V"] if name == "V" else 1.0)
            plus, minus = dict(x0), dict(x0)
            plus[name] += h
            minus[name] -= h
            J[:, j] = (_evaluate(fdm, plus, zero) - _evaluate(fdm, minus, zero)) / (2 * h)
        B = {}
        for surface in SURFACE_NAMES:
            up, down = dict(zero), dict(zero)
            up[surface], down[surface] = _INPUT_STEP_RAD, -_INPUT_STEP_RAD
            B[surface] = (_evaluate(fdm, x0, up) - _evaluate(fdm, x0, down)) / (2 * _INPUT_STEP_RAD)
        augmentation = detect_augmentation(fdm, x0, surfaces) if augmentation_signals else ()
        _evaluate(fdm, x0, zero)
    # V row and column to SI: V̇ [ft/s^2] per V [ft/s] is unit-free; others per ft/s -> per m/s
    J[0, 1:] *= FT
    J[1:, 0] /= FT
    for surface in B:
        B[surface][0] *= FT
    return Linearisation(trim, J, B, {}, augmentation)


_SIGNALS = (("p", "p", 1e-3), ("q", "q", 1e-3), ("r", "r", 1e-3), ("alpha", "alpha", 1e-3),
            ("beta", "beta", 1e-3))


def detect_augmentation(fdm, x0, surfaces):
    """Which surfaces the aircraft's own flight control moves with p, q, r, α, β (central differences).

    Returns a tuple of (surface property, signal, derivative [rad per rad/s or rad/rad]) for each
    derivative above 1e-4.
    """
    zero = {s: 0.0 for s in SURFACE_NAMES}
    props = [p for ps in surfaces.values() for p in ps]
    out = []
    for signal, state, h in _SIGNALS:
        plus, minus = dict(x0), dict(x0)
        plus[state] += h
        minus[state] -= h
        _evaluate(fdm, plus, zero)
        up = [fdm[p] for p in props]
        _evaluate(fdm, minus, zero)
        down = [fdm[p] for p in props]
        for prop, a, b in zip(props, up, down):
            d = (a - b) / (2 * h)
            if abs(d) > 1e-4:
                out.append((prop, signal, float(d)))
    return tuple(out)


def fglinearization(fdm):
    """JSBSim's FGLinearization at the current trim: {state: row} of d(ẋ)/dx over STATES (SI, body p, r).

    Its states are Vt, Alpha, Theta, Q, Beta, Phi, P, Psi, R (and engine, position
    states, dropped here); returned as a matrix over :data:`STATES`.
    """
    import jsbsim

    with quiet():
        lin = jsbsim.FGLinearization(fdm)
        A = np.array(lin.system_matrix)
        names = list(lin.x_names)
    ours = {"V": "Vt", "alpha": "Alpha", "beta": "Beta", "p": "P", "q": "Q", "r": "R", "phi": "Phi",
            "theta": "Theta"}
    idx = [names.index(ours[s]) for s in STATES]
    J = A[np.ix_(idx, idx)].copy()
    J[0, 1:] *= FT
    J[1:, 0] /= FT
    return J


def cross_check(ours, theirs, rows=STATES):
    """Worst relative disagreement of entries that matter, and those above the tolerance.

    An entry matters when |a_ij| exceeds 1 % of the largest of its row (in the other's
    values); its disagreement is |ours - theirs| / |theirs|.
    """
    worst, beyond = 0.0, []
    for i in range(ours.shape[0]):
        scale = np.max(np.abs(theirs[i]))
        for j in range(ours.shape[1]):
            if scale == 0.0 or abs(theirs[i, j]) <= _MATTERS * scale:
                continue
            d = abs(ours[i, j] - theirs[i, j]) / abs(theirs[i, j])
            worst = max(worst, d)
            if d > CROSS_CHECK_TOLERANCE:
                beyond.append((rows[i], rows[j], float(ours[i, j]), float(theirs[i, j])))
    return float(worst), beyond


@dataclass(frozen=True)
class ImportedCondition:
    """A condition imported: its name, the linearisation, the FGLinearization matrix and the warnings."""

    name: str
    linearisation: Linearisation
    fglinearization: np.ndarray
    warnings: tuple
    properties: dict = field(default_factory=dict)    # set before its trim


def has_piston_engine(source):
    """Whether any engine of the aircraft is a piston engine (its file's root element)."""
    root = ET.parse(source.aircraft_dir / f"{source.name}.xml").getroot()
    folder = _engine_paths(root, source)
    for engine in root.iter("engine"):
        path = folder / f"{engine.get('file')}.xml"
        try:
            if ET.parse(path).getroot().tag == "piston_engine":
                return True
        except (OSError, ET.ParseError):
            continue
    return False


def import_conditions(source, conditions, cross=True):
    """Trim and linearise every (name, altitude_m, mach, properties) of ``conditions`` on an injected copy.

    ``properties`` (JSBSim property -> value: weight, CG, configuration) are set before the trim.

    Returns ``(surface_map, signs, [ImportedCondition])``.

    Raises
    ------
    SourceError, TrimError
        TrimError's message names the condition, JSBSim's reason and the Mach band where it trims.
    """
    signs = command_signs(source)
    root = ET.parse(source.aircraft_dir / f"{source.name}.xml").getroot()
    found, _ = surface_map(root, source)
    out = []
    with tempfile.TemporaryDirectory(prefix="fcs-jsbsim-") as tmp:
        path = injected_copy(source, tmp, signs)
        fdm = open_copy(source, path)
        for name, altitude_m, mach, properties in conditions:
            try:
                trim = trim_condition(fdm, altitude_m, mach, found, properties)
            except TrimError as exc:
                band = trim_band(fdm, altitude_m, mach, found, properties)
                hint = (f"; at {altitude_m:g} m it trims between Mach {band[0]:g} and {band[1]:g} (scanned 0.05-0.95)"
                        if band else f"; it trims nowhere between Mach 0.05 and 0.95 at {altitude_m:g} m")
                raise TrimError(f"condition '{name}' ({altitude_m:g} m, Mach {mach:g}) does not trim in JSBSim: "
                                f"{exc}{hint}") from None
            lin = linearise(fdm, trim, found)
            warnings = []
            theirs = fglinearization(fdm) if cross else None
            if cross:
                checks = {}
                for axis, keep in (("longitudinal", ("V", "alpha", "q", "theta")),
                                   ("lateral", ("beta", "phi", "p", "r"))):
                    idx = [STATES.index(s) for s in keep]
                    worst, beyond = cross_check(lin.jacobian[np.ix_(idx, idx)], theirs[np.ix_(idx, idx)], keep)
                    checks[axis] = {"worst_relative": worst, "beyond": beyond}
                    for row, col, a, b in beyond:
                        warnings.append(f"{name}: d{row}/d{col} {a:.5g} by central differences against "
                                        f"{b:.5g} by FGLinearization (more than {100 * CROSS_CHECK_TOLERANCE:g} %)")
                lin = Linearisation(lin.trim, lin.jacobian, lin.inputs, checks, lin.augmentation)
            out.append(ImportedCondition(name, lin, theirs, tuple(warnings), dict(properties or {})))
    return found, signs, out
