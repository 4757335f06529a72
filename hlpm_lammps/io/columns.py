"""The series.dat layout in one place: named columns that carry their units.

Both engines write these columns in this order (LAMMPS through ``fix ave/time``, the reference
engine by name through :class:`SeriesRow`); the analysis reads them by name.  ``dim`` is the
column's dimension for :class:`hlpm_lammps.units.DeckUnits` (how a rescaled deck's value becomes
SI), ``unit`` its SI unit.  docs/outputs.md lists them.
"""

from dataclasses import dataclass

import numpy as np

from ..units import deck_number

UNITS = {"time": "s", "energy": "J", "count": "1", "length": "m", "velocity": "m/s", "force": "N",
         "temperature": "K"}


@dataclass(frozen=True)
class Column:
    name: str  # the series.dat header name (LAMMPS' own: c_, f_, v_ prefixes)
    dim: str  # time, energy, count, length, velocity, force
    meaning: str
    command: str | None = None  # the deck's variable command defining it (None: a compute or fix)

    @property
    def unit(self):
        return UNITS[self.dim]


def _variable(name, expr):
    return f"variable        {name} equal {expr}"


def probe_columns(model):
    """Displacement and velocity of each probe particle."""
    axes = "xyz"[: 3 if model.dimension == 3 else 2]
    out = []
    for p, probe in enumerate(model.probes):
        pid = probe.index + 1
        for a, ax in enumerate(axes):
            pos = deck_number(probe.position[a], "length", model.units)
            out.append(Column(f"v_pr{p}u{ax}", "length", f"probe {probe.name} displacement {ax}",
                              _variable(f"pr{p}u{ax}", f"{ax}[{pid}]-({pos})")))
        for ax in axes:
            out.append(Column(f"v_pr{p}v{ax}", "velocity", f"probe {probe.name} velocity {ax}",
                              _variable(f"pr{p}v{ax}", f"v{ax}[{pid}]")))
    return out


def load_columns(model):
    """Traction fix energies (-sum x.F) and constraint reaction sums of the loads."""
    cols = []
    for i, load in enumerate(model.loads):
        if load.kind == "traction":
            cols.append(Column(f"f_load{i}", "energy", f"load {load.name}: fix addforce energy -sum x.F"))
        elif load.kind == "velocity" and np.any(load.velocity != 0):
            cols += [Column(f"f_load{i}[{a + 1}]", "force", f"load {load.name}: internal force on the group, {ax}")
                     for a, ax in enumerate("xyz")]
            cols.append(Column(f"v_work{i}", "energy", f"load {load.name}: its work so far, summed step by step",
                               "\n".join(work_commands(i, load.velocity, model.units))))
    return cols


def work_commands(i, velocity, units):
    """The deck lines of v_work<i>, the work of prescribed-velocity load i: its power
    P = -F_int.v (F_int the internal force on the group, fix setforce's sum) at every step, summed
    by the trapezoid rule, dt (sum_0^n P_k - (P_0 + P_n) / 2).  fix hlpm/sum (the plugin's; it
    carries over a restart) keeps the sum and P_0 (the engines' series rows come every
    series_every steps only, too coarse for a breaking plate's ringing:
    docs/physics.md#energy-balance)."""
    v = [deck_number(c, "velocity", units) for c in velocity]
    power = "-(" + "+".join(f"f_load{i}[{a + 1}]*({v[a]})" for a in range(3)) + ")"
    return [_variable(f"pow{i}", power),
            f"fix             wsum{i} all hlpm/sum v_pow{i}",
            _variable(f"work{i}", f"dt*(f_wsum{i}[1]-0.5*(f_wsum{i}[2]+v_pow{i}))")]


def impactor_columns(model):
    """The impactor's displacement, velocity and total force, and its gravity fix's energy."""
    if model.impactor is None:
        return []
    pid = model.n_particles + 1
    imp = model.impactor
    out = []
    for a, ax in enumerate("xyz"[: model.dimension]):
        pos = deck_number(imp.position[a], "length", model.units)
        out.append(Column(f"v_impu{ax}", "length", f"impactor displacement {ax}", _variable(f"impu{ax}", f"{ax}[{pid}]-({pos})")))
        out.append(Column(f"v_impv{ax}", "velocity", f"impactor velocity {ax}", _variable(f"impv{ax}", f"v{ax}[{pid}]")))
        out.append(Column(f"v_impf{ax}", "force", f"total force on the impactor {ax}", _variable(f"impf{ax}", f"f{ax}[{pid}]")))
    out.append(Column("f_impg", "energy", "gravity on the impactor: fix addforce energy -x.M g"))
    return out


def broken_column(model):
    """The column counting broken bonds: fix bond/break's total, their sum over bond types, or a
    zero when breaking is off."""
    if not model.breaking:
        name = "v_nobreak"
    else:
        single = len(model.bond_types) == 1 and model.law.break_lines(model) is None
        name = "f_brk[2]" if single else "v_nbroken"
    return Column(name, "count", "bonds broken so far")


def thermal_columns(model):
    """A thermal model's heating time, hottest particle, burned particles and the relaxation's
    residual (the largest force on a particle: ~0 once the lattice has relaxed)."""
    th = model.thermal
    if th is None:
        return []
    return [Column("v_theat", "time", "heating time ceil(step / relax_steps) dt_thermal",
                   _variable("theat", f"ceil(step/{th.relax_steps})*{th.dt!r}")),
            Column("c_Tmax", "temperature", "highest temperature of a particle that has not burned"),
            Column("c_nburn", "count", "particles at or past their burning temperature"),
            Column("c_fres", "force", "largest force on a particle (relaxation residual)")]


def thermal_commands(model):
    """The deck's computes of thermal_columns."""
    if model.thermal is None:
        return []
    return ["variable        burnt atom (d_Tb>0)*(d_T>=d_Tb)",
            "variable        Tatom atom d_T*(1-v_burnt)  # a burned particle is gone: not the hottest one",
            "compute         Tmax all reduce max v_Tatom",
            "compute         nburn all reduce sum v_burnt",
            "variable        fnorm atom sqrt(fx*fx+fy*fy+fz*fz)",
            "compute         fres all reduce max v_fnorm"]


def wall_axes(model):
    """The axes of the faces its loads hold (loads.Load.wall), in order."""
    return sorted({w[0] for w in (load.wall(model.positions) for load in model.loads) if w is not None})


def health_columns(model):
    """What the health checks read at every series row instead of parsing every dump frame: the
    largest kinetic energy of a specimen particle (its fastest speed, sqrt(2 KE / m)) and, per
    axis of a held face, the specimen's extent along it (docs/outputs.md#health)."""
    spec = "group           hlpm_spec type 1"
    cols = [Column("c_kemax", "energy", "largest kinetic energy of a specimen particle",
                   f"{spec}\ncompute         keatom hlpm_spec ke/atom\ncompute         kemax hlpm_spec reduce max c_keatom")]
    for a in wall_axes(model):
        ax = "xyz"[a]
        cols += [Column(f"c_{ax}lo", "length", f"smallest {ax} of a specimen particle",
                        f"compute         {ax}lo hlpm_spec reduce min {ax}"),
                 Column(f"c_{ax}hi", "length", f"largest {ax} of a specimen particle",
                        f"compute         {ax}hi hlpm_spec reduce max {ax}")]
    return cols


def series_columns(model):
    """Every column of series.dat after TimeStep, in order; v_ncomp counts the bonds broken in
    compression (fix hlpm/break's compress, vector [6])."""
    return ([Column("v_t", "time", "time"), Column("c_ekin", "energy", "kinetic energy"),
             Column("c_epot", "energy", "potential energy"), broken_column(model)]
            + load_columns(model) + probe_columns(model) + impactor_columns(model)
            + ([Column("v_ncomp", "count", "bonds broken in compression")] if model.compressive_failure else [])
            + ([RELEASED] if counts_released(model) else []) + (list(DAMAGE) if model.softening else [])
            + thermal_columns(model) + health_columns(model))


RELEASED = Column("v_released", "energy", "energy the removals took from KE + PE so far (exact, both engines)")
DAMAGE = (Column("f_damage[1]", "energy", "energy the softening bonds dissipated so far (exact, both engines)"),
          Column("f_damage[2]", "count", "bonds past their peak stretch, not yet broken"))


def counts_released(model):
    """Whether the deck counts the energy of its removals (fix hlpm/break; bond_style quartic,
    which breaks bonds itself, does not, and hlpm analyse estimates it)."""
    return model.breaking and model.law.break_lines(model) is None


def series_names(model):
    return [c.name for c in series_columns(model)]


def series_length_powers(model):
    """Power of the deck's length unit in each series column (for outputs_to_si)."""
    return {c.name: model.units.power(c.dim) for c in series_columns(model)}
