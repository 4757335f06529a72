"""Issue 22's bad inputs, each run through a given checkout's ``hlpm``: what it answers.

Every row is one command of the issue's list (``hlpm run`` of a shipped case with ``--set``, or a
``calibrate`` / ``verify`` option), run in a folder of its own with ``--out`` there (the case-name
row runs without ``--out``, from a working directory of its own, to see where its run lands).
Each child runs under a 4 GiB address-space limit (the 1e9-point bond table once took the whole
machine) and a wall-clock limit (default 60 s: a row still running then was not refused).

Prints a markdown table, a row per input: exit code, seconds, whether stderr held a traceback,
its number of lines and its last line, and what the folder holds afterwards (a summary.json that
says complete, or nothing). Run it with the python of the checkout under test, or point
``--hlpm`` at another checkout's executable (the issue's "before" is commit d854188):

    python benchmarks/bad_inputs.py                       # this checkout
    python benchmarks/bad_inputs.py --hlpm OLD/.venv/bin/hlpm --cases OLD/cases --skip-unsafe
"""

import argparse
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
LIMIT_AS = 4 << 30  # bytes of address space a child may take

W2, NY, MW, EP = "wave_2d_dynamic", "nylon66_indentation", "microwave_pyrite_calcite", "epoxy_plate_holes"
ROWS = [
    # (row, case, --set overrides, other arguments, unsafe: may start more processes than cores)
    ("NaN heating table", MW, ["thermal.source_table=[[0.0, nan]]"], [], False),
    ("loads.1.dofs = 'z' on a 2D lattice", W2, ["loads.1.dofs='z'"], [], False),
    ("overlapping bodies", W2, ["geometry.bodies=[{name='a', size=[0.127, 0.01213]}, {name='b', size=[0.05, 0.01213]}]"], [], False),
    ("random_holes that cannot fit", EP, ["geometry.bodies.0.random_holes.radius_min=0.05",
                                          "geometry.bodies.0.random_holes.radius_max=0.06"], [], False),
    ("hole outside the body", W2, ["geometry.bodies.0.holes=[{center=[1.0, 1.0], radius=0.001}]"], [], False),
    ("notch outside the body", W2, ["geometry.bodies.0.notches=[[1.0, 1.1, 1.0, 1.1]]"], [], False),
    ("phase outside the body", MW, ["phases.0.circles=[[0.5, 0.5, 0.001]]"], [], False),
    ("3-component size on a 2D lattice", W2, ["geometry.bodies.0.size=[0.127, 0.01213, 0.01]"], [], False),
    ("duration and n_steps", W2, ["protocol={duration=1e-4, n_steps=100}"], [], False),
    ("duplicate load names", W2, ["loads.1.name='push'"], [], False),
    ("size = [nan, 0.01]", W2, ["geometry.bodies.0.size=[nan, 0.01]"], [], False),
    ("origin = [inf, 0]", W2, ["geometry.bodies.0.origin=[inf, 0]"], [], False),
    ("loads.0.velocity = [nan, 0, 0]", W2, ["loads.0={kind='velocity', where='left', velocity=[nan, 0, 0]}"], [], False),
    ("impactor.velocity = [0, -inf]", NY, ["impactor.velocity=[0, -inf]"], [], False),
    ("impactor.gravity = [0, inf]", NY, ["impactor.gravity=[0, inf]"], [], False),
    ("supports.0.center = [nan, 0]", NY, ["supports.0.center=[nan, 0]"], [], False),
    ("probe at nan", W2, ["outputs.probes.0={name='L4', at=[nan, 0]}"], [], False),
    ("force_table with nan", W2, ["interaction.law='table'", "interaction.force_table=[[-0.1, -0.1], [0, 0], [0.1, nan]]"], [], False),
    ("loads.0.stress = 1e30", W2, ["loads.0.stress=1e30"], [], False),
    ("impactor.position = [100, 100]", NY, ["impactor.position=[100, 100]"], [], False),
    ("outputs.dump_every = 1e12", W2, ["outputs.dump_every=1000000000000"], [], False),
    ("300-character name", W2, ["name='" + "x" * 300 + "'"], [], False),
    ("NUL in the name", W2, ['name="a\\u0000b"'], [], False),
    ("name = '../../x'", W2, ["name='../../x'"], ["(no --out)"], False),
    ("interaction.table_points = 1e9", W2, ["interaction.law='lj'", "interaction.table_points=1000000000"], [], False),
    ("--checkpoint-every -5", W2, [], ["--checkpoint-every", "-5"], False),
    ("calibrate --rows 100000", W2, [], ["calibrate", "--rows", "100000"], False),
    ("verify --ranks 0", W2, [], ["verify", "--ranks", "0"], False),
    ("verify --ranks -1", W2, [], ["verify", "--ranks", "-1"], False),
    ("verify --ranks 64 (2 cores)", W2, [], ["verify", "--ranks", "64"], True),
]


def _limit():
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT_AS, LIMIT_AS))


def command(hlpm, cases, case, sets, extra, folder):
    """The row's argv and the folder its run would land in."""
    path = str(Path(cases) / f"{case}.toml")
    over = [a for s in sets for a in ("--set", s)]
    if extra[:1] in (["calibrate"], ["verify"]):
        return [hlpm, extra[0], path, *over, *extra[1:], *(["--quiet"] if extra[0] == "verify" else [])], None
    if extra == ["(no --out)"]:
        return [hlpm, "run", path, *over, "--quiet"], folder
    return [hlpm, "run", path, *over, "--out", str(folder / "run"), "--quiet", *extra], folder / "run"


def left_behind(folder, cwd):
    """What the row left: a summary.json's complete flag, or the folders made outside cwd/runs."""
    found = list(Path(cwd).parent.rglob("summary.json"))
    if not found:
        return "no run"
    done = []
    for f in found:
        try:
            s = json.loads(f.read_text())
            where = f.parent.relative_to(Path(cwd).parent)
            done.append(f"{where}: complete {s.get('complete')}, {s.get('bonds_broken')} broken")
        except (ValueError, OSError):
            done.append(f"{f.parent.name}: unreadable summary")
    return "; ".join(done)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hlpm", default=str(Path(sys.executable).parent / "hlpm"), help="the hlpm executable to try")
    ap.add_argument("--cases", default=str(HERE / "cases"), help="the checkout's cases/ folder")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds a row may run (s)")
    ap.add_argument("--skip-unsafe", action="store_true", help="skip the rows that may start more ranks than cores")
    ap.add_argument("--json", help="also write the rows as JSON here")
    args = ap.parse_args()
    rows = []
    print("| input | exit | s | traceback | lines | last line | left behind |\n|---|---|---|---|---|---|---|")
    for name, case, sets, extra, unsafe in ROWS:
        if unsafe and args.skip_unsafe:
            print(f"| {name} | (not run) | | | | | |")
            continue
        with tempfile.TemporaryDirectory(prefix="hlpm-bad-") as tmp:
            cwd = Path(tmp) / "a" / "b"
            cwd.mkdir(parents=True)
            argv, _ = command(args.hlpm, args.cases, case, sets, extra, cwd)
            env = os.environ | {"TMPDIR": tmp}
            t0 = time.perf_counter()
            child = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd, env=env,
                                     preexec_fn=_limit, start_new_session=True)
            try:
                _, err = child.communicate(timeout=args.timeout)
                code = child.returncode
            except subprocess.TimeoutExpired:
                os.killpg(child.pid, signal.SIGKILL)  # the child and whatever it started (mpiexec's ranks)
                _, err = child.communicate()
                code = f"still running at {args.timeout:g} s"
            took = time.perf_counter() - t0
            lines = [ln for ln in err.splitlines() if ln.strip()]
            last = (lines[-1] if lines else "").replace(str(cwd), "CWD").replace(tmp, "TMP").replace("|", "/")[:110]
            row = {"input": name, "exit": code, "s": round(took, 1), "traceback": "Traceback" in err,
                   "lines": len(lines), "last": last, "left": left_behind(cwd, cwd)}
        rows.append(row)
        print(f"| {name} | {row['exit']} | {row['s']} | {'yes' if row['traceback'] else 'no'} | {row['lines']} | "
              f"`{row['last']}` | {row['left']} |", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
