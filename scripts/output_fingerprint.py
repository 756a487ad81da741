"""Every number the commands print on every shipped problem, captured for a diff.

Issue 18 asks that a refactor change no number printed by ``analyze``, ``solve``,
``check`` and ``fly`` on any problem of ``problems/``. This script runs each command on
each problem into ``OUT/<command>-<problem>/`` and keeps what it printed (stdout and
stderr, with wall-clock times masked) and ``results.json`` without its timings, so that
two checkouts can be compared with ``diff -r``::

    python scripts/output_fingerprint.py /tmp/before          # on main before a change
    python scripts/output_fingerprint.py /tmp/after           # after it
    diff -r /tmp/before /tmp/after

``--no-fly`` leaves out the JSBSim flights (the slow part); ``--problems`` picks some.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# wall-clock figures: "0.15 s", "in 0.071 s", "(1.2 s)"; IPOPT iteration counts are kept
_TIME = re.compile(r"\d+(?:\.\d+)?(?:e[-+]?\d+)? ?(?:s|ms)\b")
_TIMING_KEYS = {"timings", "timings_s", "elapsed_s", "seconds", "time_s", "wall_time_s", "solve_time_s",
                "time_in_solver_s", "build_s", "solve_s", "verify_s", "models_s"}


def _strip(node):
    if isinstance(node, dict):
        return {k: _strip(v) for k, v in node.items() if k not in _TIMING_KEYS and not k.endswith("_time_s")}
    if isinstance(node, list):
        return [_strip(v) for v in node]
    if isinstance(node, str):
        return re.sub(r"/tmp/[^/ ]+/", "<tmp>/", node)
    return node


def _run(cmd, out, label):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-m", *cmd], cwd=ROOT, env=env, capture_output=True, text=True)
    text = _TIME.sub("<t>", proc.stdout + "\n--- stderr\n" + proc.stderr)
    text = re.sub(r"/tmp/[^/ ]+/", "<tmp>/", text)         # the temporary output folder
    (out / f"{label}.txt").write_text(f"exit {proc.returncode}\n{text}")
    return proc.returncode


def _keep_results(folder, out, label):
    results = folder / "results.json"
    if results.is_file():
        data = _strip(json.loads(results.read_text()))
        (out / f"{label}.results.json").write_text(json.dumps(data, indent=1, sort_keys=True))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", type=Path)
    p.add_argument("--no-fly", action="store_true")
    p.add_argument("--problems", nargs="*")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    problems = sorted((ROOT / "problems").glob("*.yaml"))
    if args.problems:
        problems = [q for q in problems if q.stem in args.problems]
    with tempfile.TemporaryDirectory() as tmp:
        for prob in problems:
            rel = str(prob.relative_to(ROOT))
            name = prob.stem
            a = Path(tmp) / f"analyze-{name}"
            _run(["fcs_design.analyze", rel, "--out", str(a)], args.out, f"analyze-{name}")
            _keep_results(a, args.out, f"analyze-{name}")
            s = Path(tmp) / f"solve-{name}"
            _run(["fcs_design.solve", rel, "--out", str(s), "--no-report"], args.out, f"solve-{name}")
            _keep_results(s, args.out, f"solve-{name}")
            if (s / "gains.json").is_file():
                c = Path(tmp) / f"check-{name}"
                _run(["fcs_design.check", rel, str(s / "gains.json"), "--out", str(c)], args.out, f"check-{name}")
                _keep_results(c, args.out, f"check-{name}")
            if not args.no_fly and name in {"seed_fighter", "seed_fighter_full"}:
                f = Path(tmp) / f"fly-{name}"
                _run(["fcs_design.fly", rel, "--out", str(f)], args.out, f"fly-{name}")
                fj = f / "fly.json"
                if fj.is_file():
                    (args.out / f"fly-{name}.fly.json").write_text(
                        json.dumps(_strip(json.loads(fj.read_text())), indent=1, sort_keys=True))
            print(f"{name}: done", flush=True)


if __name__ == "__main__":
    main()
