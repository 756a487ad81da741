"""``python -m fcs_design.import_jsbsim NAME --cond C1,3048,0.6 ... -o problems/x.yaml``.

Trims and linearises a JSBSim aircraft at each condition (as ``aircraft: {jsbsim: NAME}``
does inside ``solve``) and writes the models as a reviewable bring-your-own problem:
each condition with its ``state_space`` blocks (longitudinal [u, alpha, q, theta] along the
trim velocity; lateral [beta, phi, p, r] with JSBSim's body p, r declared ``axes: body``
with the trim alpha), JSBSim's trim airspeed and density, and comments on where each
number came from. ``solve`` on a JSBSim problem needs no such step: this is for editing
or archiving the models.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fcs_design.commands import cli
from fcs_design.errors import InputError

__all__ = ["main", "problem_text"]


def _condition(text):
    parts = text.split(",")
    try:
        if len(parts) != 3:
            raise ValueError
        return parts[0].strip(), float(parts[1]), float(parts[2])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NAME,ALTITUDE_M,MACH, got {text!r}") from None


def _matrix(rows):
    return "[" + ", ".join("[" + ", ".join(f"{float(x):.10g}" for x in row) + "]" for row in rows) + "]"


def problem_text(name, aircraft, fq_class, category, problem, command):
    """The YAML text of the imported problem (``problem``: the loaded JSBSim problem)."""
    from fcs_design.sources.jsbsim_problem import model_blocks

    src = problem.source
    lines = [f"# Imported from JSBSim's {aircraft} by: {command}",
             "# Each condition trimmed straight and level by JSBSim and linearised by central differences at the",
             "# surfaces its aerodynamics reads (after its own gearing): inputs per radian of surface,",
             "# " + "; ".join(f"{s} = " + ", ".join(f"{'+' if src.signs[p] > 0 else '-'}{p}" for p in ps)
                             for s, ps in src.surfaces.items()) + ".",
             "# Longitudinal u is the airspeed change [m/s] (stability axes); lateral p, r are JSBSim's body rates.",
             f"name: {name}",
             f"flying_qualities: {{class: {fq_class}, category: {category}}}",
             "conditions:"]
    lines[1:1] = [f"# Removed from the aircraft: {', '.join(src.source.remove)}."] if src.source.remove else []
    for line in src.notes:
        lines.insert(len(lines) - 3, f"# {line}")
    for spec, item in zip(problem.conditions, src.conditions):
        t = item.linearisation.trim
        lon, lat = model_blocks(item)
        lines += [f"  - name: {spec.name}",
                  f"    altitude_m: {spec.condition.altitude_m:.10g}",
                  f"    mach: {spec.condition.mach:.10g}",
                  "    state_space:",
                  f"      airspeed_mps: {t.airspeed_mps:.10g}     # JSBSim's trim",
                  f"      density_kgpm3: {t.density_kgpm3:.10g}"]
        for block in (lon, lat):
            lines += [f"      {block['axis']}:",
                      f"        states: [{', '.join(block['states'])}]",
                      f"        inputs: [{', '.join(block['inputs'])}]",
                      f"        axes: {block['axes']}"]
            if block["axes"] == "body":
                lines.append(f"        trim_alpha_rad: {block['trim_alpha_rad']:.10g}")
            lines += [f"        A: {_matrix(block['A'])}", f"        B: {_matrix(block['B'])}"]
            n_alpha = spec.state_space[block["axis"]].n_alpha_g_per_rad
            if n_alpha is not None:
                lines.append(f"        n_alpha: {n_alpha:.10g}   # (U0/g)/T_theta2 with JSBSim's g")
    return "\n".join(lines) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m fcs_design.import_jsbsim",
                                description="Write a JSBSim aircraft's models as a bring-your-own problem.")
    p.exit = lambda status=0, message=None: (sys.stderr.write(message or ""), sys.exit(cli.EXIT_BAD_INPUT
                                                                                          if status else 0))
    p.add_argument("aircraft", help="a stock JSBSim aircraft name, or path/to/NAME.xml")
    p.add_argument("--root", help="with a path: the JSBSim root (engine/, systems/)")
    p.add_argument("--cond", action="append", type=_condition, required=True, metavar="NAME,ALTITUDE_M,MACH")
    p.add_argument("--remove", action="append", default=[], metavar="PROPERTY",
                   help="existing augmentation to take out (a component's output property)")
    p.add_argument("--class", dest="fq_class", default="IV", help="MIL-F-8785C class (default IV)")
    p.add_argument("--category", default="A", help="flight-phase category (default A)")
    p.add_argument("--name", help="problem name (default: the output file's name)")
    p.add_argument("-o", "--output", required=True, help="the problem file to write")
    args = p.parse_args(argv)
    from fcs_design.io.problem import load_problem

    out = Path(args.output)
    name = args.name or out.stem
    aircraft = {"jsbsim": args.aircraft, "remove": args.remove}
    if args.root:
        aircraft["root"] = args.root
    data = {"name": name, "aircraft": aircraft,
            "flying_qualities": {"class": args.fq_class, "category": args.category},
            "conditions": [{"name": n, "altitude_m": h, "mach": m} for n, h, m in args.cond]}
    try:
        problem = load_problem(data, base_dir=Path.cwd())
    except InputError as exc:       # no file yet: name the command line's aircraft and option
        where = {"aircraft": "aircraft", "conditions": "--cond"}
        field = exc.field or ""
        raise InputError(exc.message, file=f"import_jsbsim {args.aircraft}",
                         field=where.get(field.split(".")[0].split("[")[0], field) + field[len(field.split(".")[0]):]
                         if field else None) from None
    command = "python -m fcs_design.import_jsbsim " + " ".join(sys.argv[1:] if argv is None else argv)
    text = problem_text(name, args.aircraft, args.fq_class, args.category, problem, command)
    if out.exists() and not out.is_file():
        raise InputError("expected a file to write, got a folder", file=out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(out)
    print(f"wrote {out}: {len(problem.conditions)} conditions of JSBSim's {args.aircraft} as state-space models")
    return cli.EXIT_OK
