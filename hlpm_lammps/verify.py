"""Cross-engine agreement: the LAMMPS engine against the independent NumPy reference (``hlpm verify``).

Both engines compute the same model with sums in different orders, so they agree to round-off,
and an elastic run stays there.  Fracture is different: once fragments form, motion is chaotic
and any difference, round-off included, grows exponentially (x10 per ~200 steps on
``poisson_fracture_021``), so the final positions of a full-length run need not agree.  verify
therefore separates the two:

- **agreement horizon**: the first dump frame at which the whole-field difference
  max |u_ref - u_lammps| exceeds :data:`DISPLACEMENT_LIMIT` of the run's largest displacement
  (None: the runs agree to the end);
- **breaks**: every break (its step and particle ids, broken_bonds.dat) identical up to the
  horizon; the whole-run sets are reported too;
- **bonded body**: the same difference over the particles that keep at least half of their
  bonds in both runs, with its own horizon;
- **round-off twin**: a second LAMMPS run whose particles start displaced at random by
  :data:`TWIN_DISPLACEMENT` r0, round-off sized.  Past the horizon the engines' difference must
  stay within :data:`CHAOS_FACTOR` of the twin's difference from the first LAMMPS run at every
  frame: it is then no larger than what round-off alone grows into.  A real difference (a changed
  spring constant, a missed force, another break) is orders of magnitude above the twin's from the
  first frames on.

- **temperatures** (thermal runs): max |T_ref - T_lammps| over the largest rise, up to the
  horizon, within :data:`TEMPERATURE_LIMIT`.

``ok``: the breaks agree up to the horizon, the temperatures agree (thermal runs), and there is
no horizon or the difference past it is round-off's (within CHAOS_FACTOR of the twin's).
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .analysis.bonds import broken_bond_log
from .errors import CaseError
from .io.dump import iter_dump, read_series

# max |u_a - u_b| over the specimen / the largest |u| of the run (the engines agree to round-off;
# a real difference, a changed force or a different break, is orders of magnitude above)
DISPLACEMENT_LIMIT = 1e-8
# max |f_a - f_b| / max |f_a| over the forces at step 0 (loads applied, constraints zeroed)
FORCE_LIMIT = 1e-9
# thermal runs: max |T_a - T_b| / the largest temperature rise, up to the horizon (the same
# forward-Euler sums in another order)
TEMPERATURE_LIMIT = 1e-10
# softening bonds: max |D_a - D_b| / the larger D, up to the horizon (the same per-bond drops summed
# in another order, on positions that agree to DISPLACEMENT_LIMIT)
DISSIPATION_LIMIT = 1e-6
TWIN_DISPLACEMENT = 1e-12  # the round-off twin's initial random displacement, in r0
CHAOS_FACTOR = 100.0  # past the horizon: engines' difference <= this x the twin's (each >= the limit)
BODY_BONDS = 0.5  # the bonded body: particles with fracture density <= this in both runs
RUNS = ("reference", "lammps", "lammps_twin")


def displacement_diff_rel(x0, x_a, x_b):
    """max |u_b - u_a| / max |u_a| with u = x - x0 (absolute, in m, when nothing moved)."""
    u_a, u_b = np.asarray(x_a) - x0, np.asarray(x_b) - x0
    return float(np.max(np.abs(u_a - u_b))) / (float(np.max(np.abs(u_a))) or 1.0)


def force_diff_rel(f_a, f_b):
    """max |f_b - f_a| / max |f_a| (absolute, in N, when every force is zero)."""
    scale = float(np.max(np.abs(f_a)))
    return float(np.max(np.abs(np.asarray(f_b) - f_a))) / (scale or 1.0)


def _frames(rundir, n):
    """(steps, positions (frames, n, 3), fracture density (frames, n), temperatures (frames, n) K
    or None) of a run's specimen."""
    steps, xs, fds, Ts = [], [], [], []
    for step, _, col in iter_dump(Path(rundir) / "dump.lammpstrj"):
        steps.append(step)
        xs.append(np.column_stack([col["x"], col["y"], col["z"]])[:n])
        fds.append(col["v_fd"][:n])
        if "d_T" in col:
            Ts.append(col["d_T"][:n])
    return np.array(steps), np.array(xs), np.array(fds), (np.array(Ts) if Ts else None)


def temperature_differences(frames_a, frames_b, T0):
    """Per common dump frame: (steps, max |T_a - T_b| / max |T_a - T0|) of two thermal runs."""
    common, ia, ib = np.intersect1d(frames_a[0], frames_b[0], return_indices=True)
    T_a, T_b = frames_a[3][ia], frames_b[3][ib]
    scale = float(np.max(np.abs(T_a - T0))) or 1.0
    return common, np.max(np.abs(T_a - T_b), axis=1) / scale


def frame_differences(frames_a, frames_b):
    """Per common dump frame of two runs' :func:`_frames`: (steps, whole-field difference,
    bonded-body difference), both relative to the largest specimen displacement of run a."""
    (s_a, x_a, fd_a, _), (s_b, x_b, fd_b, _) = frames_a, frames_b
    common, ia, ib = np.intersect1d(s_a, s_b, return_indices=True)
    x_a, x_b, fd_a, fd_b = x_a[ia], x_b[ib], fd_a[ia], fd_b[ib]
    scale = float(np.max(np.abs(x_a - x_a[:1]))) or 1.0
    d = np.max(np.abs(x_a - x_b), axis=2)  # (frames, n)
    body = (fd_a <= BODY_BONDS) & (fd_b <= BODY_BONDS)
    return common, d.max(axis=1) / scale, np.where(body, d, 0.0).max(axis=1) / scale


def _horizon(steps, diff):
    """The first frame's step at which diff exceeds the limit (None: never)."""
    over = np.flatnonzero(diff > DISPLACEMENT_LIMIT)
    return int(steps[over[0]]) if over.size else None


def _breaks(rundir):
    return {tuple(r) for r in broken_bond_log(Path(rundir)).tolist()}


def compare_rundirs(dirs):
    """Agreement of finished run directories of one case: {label: run directory}, the baseline
    first, then the run compared with it, then (optional) its round-off twin."""
    labels = list(dirs)
    a, b = (Path(dirs[k]) for k in labels[:2])
    info = json.loads((a / "model.json").read_text())
    n, dt = info["n_particles"], info["dt_s"]
    frames_a, frames_b = _frames(a, n), _frames(b, n)  # read once: b is compared with a and with the twin
    steps, whole, body = frame_differences(frames_a, frames_b)
    horizon, body_horizon = _horizon(steps, whole), _horizon(steps, body)
    br_a, br_b = _breaks(a), _breaks(b)
    upto = np.inf if horizon is None else max([s for s in steps if s < horizon], default=-1)
    early = ({e for e in br_a if e[0] <= upto}, {e for e in br_b if e[0] <= upto})
    differing = sorted(e[0] for e in br_a ^ br_b)
    summaries = {k: json.loads((Path(d) / "summary.json").read_text()) for k, d in dirs.items()}
    out = {
        "displacement_diff_rel": float(whole[-1]),
        "body_diff_rel": float(body[-1]),
        "displacement_limit": DISPLACEMENT_LIMIT,
        "horizon_step": horizon,
        "horizon_s": None if horizon is None else horizon * dt,
        "body_horizon_step": body_horizon,
        "n_steps": int(steps[-1]),
        "breaks_identical_to_horizon": early[0] == early[1],
        "broken_sets_identical": br_a == br_b,
        "first_break_difference_step": differing[0] if differing else None,
        "bonds_broken": {k: summaries[k]["bonds_broken"] for k in labels[:2]},
        "twin": None,
        "chaos_ratio_max": None,
        "metrics": {k: summaries[k]["metrics"] for k in labels[:2]},
    }
    temperatures_agree = True
    if frames_a[3] is not None:  # thermal: the temperatures agree up to the horizon (breaks cut conduction)
        t_steps, t_diff = temperature_differences(frames_a, frames_b, info["thermal"]["T0_K"])
        before = t_diff[t_steps <= upto]
        out["temperature_diff_rel"] = float(before.max()) if before.size else 0.0
        out["temperature_limit"] = TEMPERATURE_LIMIT
        temperatures_agree = out["temperature_diff_rel"] <= TEMPERATURE_LIMIT
    damage_agrees = _damage(a, b, upto, out)
    chaotic = horizon is None
    if len(labels) > 2:
        t_steps, t_whole, _ = frame_differences(frames_b, _frames(dirs[labels[2]], n))
        t = np.interp(steps, t_steps, t_whole)
        past = (whole > DISPLACEMENT_LIMIT)
        ratio = whole[past] / np.maximum(t[past], DISPLACEMENT_LIMIT)
        out["twin"] = {"displacement": TWIN_DISPLACEMENT, "horizon_step": _horizon(t_steps, t_whole),
                       "displacement_diff_rel": float(t_whole[-1])}
        if ratio.size:
            out["chaos_ratio_max"] = float(ratio.max())
            chaotic = bool(ratio.max() <= CHAOS_FACTOR)
    out["chaos_factor"] = CHAOS_FACTOR
    out["ok"] = bool(out["breaks_identical_to_horizon"] and chaotic and temperatures_agree and damage_agrees)
    return out


def _damage(a, b, upto, out):
    """Softening bonds: up to the horizon, the same number of damaged bonds at every series row,
    and the energy dissipated within DISSIPATION_LIMIT of the larger (relative); recorded in out."""
    sa, sb = read_series(Path(a) / "series.dat"), read_series(Path(b) / "series.dat")
    if "f_damage[1]" not in sa or "f_damage[1]" not in sb:
        return True
    rows = (sa["TimeStep"] <= upto) & np.isin(sa["TimeStep"], sb["TimeStep"])
    mine = np.isin(sb["TimeStep"], sa["TimeStep"][rows])
    da, db = sa["f_damage[1]"][rows], sb["f_damage[1]"][mine]
    scale = max(float(np.max(np.abs(da), initial=0.0)), float(np.max(np.abs(db), initial=0.0)), 1e-300)
    out["damaged_identical_to_horizon"] = bool(np.array_equal(sa["f_damage[2]"][rows], sb["f_damage[2]"][mine]))
    out["dissipated_diff_rel"] = float(np.max(np.abs(da - db), initial=0.0) / scale)
    out["dissipation_limit"] = DISSIPATION_LIMIT
    return out["damaged_identical_to_horizon"] and out["dissipated_diff_rel"] <= DISSIPATION_LIMIT


def check_ranks(ranks, force=False):
    """CaseError unless 1 <= ranks <= the cores (os.cpu_count()); force: past the cores (ranks
    beyond them share cores and crawl)."""
    cores = os.cpu_count() or 1
    if ranks < 1:
        raise CaseError(f"--ranks {ranks}: must be >= 1 (MPI ranks of the LAMMPS run)")
    if ranks > cores and not force:
        raise CaseError(f"--ranks {ranks}: above the {cores} cores here (ranks beyond them share cores and crawl); "
                        "pass --force-ranks if you mean it")


def _die_with_parent():
    """In the child, before exec: SIGTERM when its parent dies (Linux' PR_SET_PDEATHSIG), so a
    killed hlpm verify takes its mpiexec with it."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # not Linux: the process group (below) still ends it with verify
        pass


def _end(child):
    """SIGTERM to the child's process group (mpiexec and its ranks), SIGKILL after 10 s."""
    for sig, wait in ((signal.SIGTERM, 10), (signal.SIGKILL, None)):
        try:
            os.killpg(child.pid, sig)
        except ProcessLookupError:  # the group is gone
            return
        try:
            child.wait(wait)
            return
        except subprocess.TimeoutExpired:
            continue


def run_child(cmd, capture):
    """``cmd`` in its own process group, ended with its parent: on any exception (Ctrl-C, SIGTERM
    under :func:`terminable`, a failure) its whole group is killed; it dies with a killed parent
    too.  Returns (returncode, stderr or None)."""
    pipe = subprocess.PIPE if capture else None
    child = subprocess.Popen(cmd, stdout=pipe, stderr=pipe, text=True, start_new_session=True,
                             preexec_fn=_die_with_parent)
    try:
        _, err = child.communicate()
    except BaseException:
        _end(child)
        raise
    if child.returncode != 0:
        _end(child)  # any rank mpiexec left behind
    return child.returncode, err


@contextmanager
def terminable():
    """SIGTERM raises KeyboardInterrupt in the block, as Ctrl-C does, so hlpm verify's children are
    ended and its temporary folder removed on either (main thread only; restored after)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise KeyboardInterrupt(f"stopped by {signal.Signals(signum).name}")

    before = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, before)


def _lammps_ranks(base, ranks, progress, overwrite):
    """`mpiexec -n ranks hlpm run` of the case (the resolved case.toml of the reference run) into
    base/lammps: the verify process itself is serial; mpiexec runs in its own process group, ended
    with verify (:func:`run_child`)."""
    mpiexec = Path(sys.executable).parent / "mpiexec"
    exe = shutil.which("hlpm", path=str(Path(sys.executable).parent)) or "hlpm"
    cmd = [str(mpiexec), "-n", str(ranks), exe, "run", str(Path(base) / "reference" / "case.toml"),
           "--engine", "lammps", "--out", str(Path(base) / "lammps")] + ([] if progress else ["--quiet"])
    cmd += ["--overwrite"] if overwrite else []
    code, err = run_child(cmd, capture=not progress)
    if code != 0:
        said = [ln for ln in (err or "").splitlines() if ln.strip()]
        last = f": {said[-1].strip()}" if said else " (its output is above)"
        raise CaseError(f"verify: the LAMMPS run on {ranks} ranks (mpiexec -n {ranks} hlpm run) exited {code}{last}")


def compare(case, base, progress=False, ranks=1, overwrite=False, force_ranks=False):
    """Run the reference engine, LAMMPS (on ``ranks`` MPI ranks, at most the cores unless
    force_ranks) and LAMMPS' round-off twin on the case into base/reference, base/lammps and
    base/lammps_twin (dumps at 17 digits, whatever outputs.dump_digits says); returns
    :func:`compare_rundirs`.  SIGTERM stops it as Ctrl-C does (:func:`terminable`)."""
    check_ranks(ranks, force_ranks)
    with terminable():
        return _compare(case, Path(base), progress, ranks, overwrite)


def _compare(case, base, progress, ranks, overwrite):
    from .case import Case
    from .runner import run_case

    if case.outputs.dump_digits != 17:  # the frames are compared to round-off
        d = case.to_dict()
        d["outputs"]["dump_digits"] = 17
        case = Case.from_dict(d)
    base.mkdir(parents=True, exist_ok=True)
    run_case(case, engine="reference", outdir=base / "reference", progress=progress, overwrite=overwrite)
    if ranks > 1:
        _lammps_ranks(base, ranks, progress, overwrite)
    else:
        run_case(case, engine="lammps", outdir=base / "lammps", progress=progress, overwrite=overwrite)
    run_case(case, engine="lammps", outdir=base / "lammps_twin", progress=progress, overwrite=overwrite,
             perturb=TWIN_DISPLACEMENT)
    return compare_rundirs({k: base / k for k in RUNS})


def report_lines(out):
    """The human-readable lines ``hlpm verify`` prints to stderr."""
    h = out["horizon_step"]
    lines = [
        f"max |u_ref - u_lammps| / max |u| at the end = {out['displacement_diff_rel']:.3e} "
        f"(bonded body {out['body_diff_rel']:.3e}; limit {DISPLACEMENT_LIMIT:g})",
        "agreement horizon: none, the engines agree to the end" if h is None else
        f"agreement horizon: step {h} of {out['n_steps']} ({out['horizon_s']:.4g} s); bonded body: "
        f"{'none' if out['body_horizon_step'] is None else 'step %d' % out['body_horizon_step']}",
        f"bonds broken: reference {out['bonds_broken']['reference']}, lammps {out['bonds_broken']['lammps']}; "
        f"identical breaks (step and ids) up to the horizon: {out['breaks_identical_to_horizon']}, "
        f"over the whole run: {out['broken_sets_identical']}",
    ]
    if "temperature_diff_rel" in out:
        lines.append(f"max |T_ref - T_lammps| / largest rise, up to the horizon = {out['temperature_diff_rel']:.3e} "
                     f"(limit {TEMPERATURE_LIMIT:g})")
    if h is not None and out["chaos_ratio_max"] is not None:
        lines.append(f"past the horizon the difference is {out['chaos_ratio_max']:.3g} x at most the round-off twin's "
                     f"(limit {CHAOS_FACTOR:g}): {'round-off grown by chaos' if out['chaos_ratio_max'] <= CHAOS_FACTOR else 'a real difference'}")
    return lines
