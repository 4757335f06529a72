"""A thermal run's figures (docs/outputs.md#thermal-metrics): the hottest temperature, the heating
time of the first break, where the bonds broke (grain boundaries, between phases), the burned
share, the relaxation check, and the temperature and radial pictures."""

import numpy as np

RELAX_TOL = 0.05  # the relaxation residual a quasi-static row may keep, in units of the weakest bond's failure force


def _arrays(rundir, info):
    with np.load(rundir / info["thermal"]["arrays"]) as z:
        return {k: z[k] for k in z.files}


def heating_time(step, th):
    """The heating time (s) of mechanical steps, from model.json's thermal block (thermal.heating_time)."""
    from ..thermal import heating_time as of_steps

    return of_steps(step, th["relax_steps"], th["dt_thermal_s"])


def thermal_metrics(rundir, info, series, log):
    """max_temperature_K, time_of_first_break_s, interface_break_fraction (broken bonds with an end
    on a grain-boundary particle), interphase_break_fraction (broken bonds joining two phases),
    burned_fraction (burned particles over those that can burn), breaks per phase pair, and
    first_breaks_interphase_fraction (of the breaks of the first heat step that broke any, the
    share joining two phases: where cracking starts)."""
    th = info["thermal"]
    arrays = _arrays(rundir, info)
    phase, boundary = arrays["phase"], arrays["grain_boundary"]
    out = {"max_temperature_K": float(np.max(series["c_Tmax"])),  # of the particles not burned
           "heating_time_s": float(th["n_thermal"] * th["dt_thermal_s"]),
           "time_of_first_break_s": float(heating_time(log[:, 0].min(), th)) if len(log) else None,
           "burned_fraction": float(series["c_nburn"][-1]) / max(int(np.sum(arrays["T_burn"] > 0)), 1)}
    if len(log):
        i, j = log[:, 1].astype(int) - 1, log[:, 2].astype(int) - 1
        out["interface_break_fraction"] = float(np.mean(boundary[i] | boundary[j]))
        out["interphase_break_fraction"] = float(np.mean(phase[i] != phase[j]))
        step_t = heating_time(log[:, 0], th)
        first = step_t == step_t.min()  # the breaks of the first heat step that broke any
        out["first_breaks_interphase_fraction"] = float(np.mean(phase[i[first]] != phase[j[first]]))
        names = th["phases"]
        a, b = np.minimum(phase[i], phase[j]), np.maximum(phase[i], phase[j])
        out["breaks_by_phase_pair"] = {f"{names[p]}-{names[q]}": int(np.sum((a == p) & (b == q)))
                                       for p, q in sorted(set(zip(a.tolist(), b.tolist())))}
    else:
        out["interface_break_fraction"] = out["interphase_break_fraction"] = None
        out["first_breaks_interphase_fraction"] = None
    return out


def relaxation_check(series, info):
    """(value, bound, what) of the quasi-static check: the largest relaxation residual at the end
    of a thermal step's relaxation (series rows come once a thermal step) over a force scale, on
    the rows whose relaxation broke no bond (a breaking row is dynamic).  The scale: the weakest
    bond's failure force when bonds break, else the force of the stiffest bond held against the
    largest heating, k r0 |alpha| (T_max - T0) (a strain of 1e-9 at least)."""
    th = info["thermal"]
    broken = np.asarray(series[info["series_columns"][3]], float)
    quiet = np.r_[False, np.diff(broken) == 0]
    fres = np.asarray(series["c_fres"], float)[quiet]
    scale = th["failure_force_N"]
    if scale is None:
        rise = max(float(np.max(series["c_Tmax"])) - th["T0_K"], 1.0)
        # a strain of 1e-9 at least: without expansion there is no thermal force to compare with
        strain = max(max(abs(a) for a in th["alpha_per_K"]) * rise, 1e-9)
        scale = max(info["k_N_per_m"]) * info["r0_m"] * strain
    value = float(fres.max() / scale) if fres.size else 0.0
    return value, RELAX_TOL, "largest residual force at the end of a relaxation without breaks / force scale"


def temperature_image(path, frame, title, r0, burned=None):
    """PNG of the final configuration coloured by temperature (K); burned: a mask of the
    particles drawn as burned (grey crosses)."""
    from .fracture import field_axes, save_field

    _, _, cols = frame
    x, y, T = cols["x"], cols["y"], cols["d_T"]
    fig, ax, size = field_axes(x, y, r0)
    live = np.ones(len(x), bool) if burned is None else ~burned
    sc = ax.scatter(x[live], y[live], c=T[live], s=size, cmap="inferno", linewidths=0)
    if burned is not None and burned.any():
        ax.scatter(x[burned], y[burned], s=size, marker="x", color="0.6", linewidths=0.6, label="burned")
        ax.legend(fontsize=8, loc="upper right")
    save_field(fig, ax, sc, title, "temperature (K)", path)


def particle_stress(rundir, info, frame):
    """(n, 2, 2) Pa: each specimen particle's bond virial stress in the frame, (1 / V) sum over its
    intact bonds of f r n n / 2 (V the cell's volume), f = k f(Tbar) (r - r_t) from the frame's
    temperatures, as bond_style hlpm/thermal computes it (2D lattices)."""
    from ..thermal import thermal_bond_state
    from .bonds import broken_bond_log, broken_index, data_bonds

    th, n = info["thermal"], info["n_particles"]
    types, pairs = data_bonds(rundir)
    keep = np.ones(len(pairs), bool)
    log = broken_bond_log(rundir)
    if len(log):
        keep[broken_index(pairs, log)] = False
    t, ij = types[keep] - 1, pairs[keep] - 1
    i, j = ij[:, 0], ij[:, 1]
    _, _, cols = frame
    x = np.column_stack([cols["x"], cols["y"]])[:n]
    rest, k = thermal_bond_state(np.asarray(th["bond_r0_m"])[t], np.asarray(info["k_N_per_m"])[t], t, ij,
                                 cols["d_T"][:n], th["alpha_per_K"], th["soften"], th["T0_K"])
    d = x[j] - x[i]
    r = np.linalg.norm(d, axis=1)
    e = d / r[:, None]
    w = (k * (r - rest) * r)[:, None, None] * np.einsum("ka,kb->kab", e, e)
    per = np.zeros((n, 2, 2))
    np.add.at(per, i, 0.5 * w)
    np.add.at(per, j, 0.5 * w)
    return per / th["cell_volume_m3"]


def radial_profile(rundir, info, frame, bins=40):
    """(r m, T K, sigma_rr Pa, sigma_tt Pa) against the distance from the first phase's first
    circle, averaged over rings of width r0 out to 3 radii (Fig. 5a-b of the paper)."""
    cx, cy, a = info["thermal"]["first_circle_m"]
    _, _, cols = frame
    n = info["n_particles"]
    x, y, T = cols["x"][:n] - cx, cols["y"][:n] - cy, cols["d_T"][:n]
    s = particle_stress(rundir, info, frame)
    r = np.hypot(x, y)
    c, sn = np.divide(x, r, out=np.ones_like(r), where=r > 0), np.divide(y, r, out=np.zeros_like(r), where=r > 0)
    srr = s[:, 0, 0] * c * c + s[:, 1, 1] * sn * sn + 2 * s[:, 0, 1] * c * sn
    stt = s[:, 0, 0] * sn * sn + s[:, 1, 1] * c * c - 2 * s[:, 0, 1] * c * sn
    edges = np.arange(0.0, 3.0 * a + info["r0_m"], info["r0_m"])
    which = np.digitize(r, edges) - 1
    ok = (which >= 0) & (which < len(edges) - 1)
    count = np.bincount(which[ok], minlength=len(edges) - 1)
    mean = lambda v: np.bincount(which[ok], v[ok], len(edges) - 1) / np.maximum(count, 1)  # noqa: E731
    mid = 0.5 * (edges[1:] + edges[:-1])
    has = count > 0
    return mid[has], mean(T)[has], mean(srr)[has], mean(stt)[has]


def radial_plot(path, profile, a, title):
    from .figures import pyplot, save

    plt = pyplot()

    r, T, srr, stt = profile
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), dpi=120, sharex=True)
    ax1.plot(r * 1e3, T, "C3")
    ax1.set_ylabel("temperature (K)")
    ax2.plot(r * 1e3, srr / 1e6, label="radial")
    ax2.plot(r * 1e3, stt / 1e6, label="hoop")
    ax2.set_ylabel("thermal stress (MPa)")
    ax2.set_xlabel("distance from the grain's centre (mm)")
    ax2.legend(fontsize=8)
    for ax in (ax1, ax2):
        ax.axvline(a * 1e3, color="0.5", ls="--", lw=1)
    ax1.set_title(title)
    save(fig, path)


def thermal_images(rundir, out, info, frame):
    """temperature.png (the last frame's field) and, with a circular phase in 2D, radial.png
    (temperature and thermal stress against the distance from its first circle) into folder
    out; returns the paths."""
    from .figures import when

    path = out / "temperature.png"
    Tb = _arrays(rundir, info)["T_burn"]
    T = frame[2]["d_T"][: len(Tb)]
    burned = np.r_[(Tb > 0) & (T >= Tb), np.zeros(len(frame[2]["d_T"]) - len(Tb), bool)]
    temperature_image(path, frame, f"{info['case']}: temperature {when(frame[0], info)}", info["r0_m"], burned)
    paths = [path]
    circle = info["thermal"].get("first_circle_m")
    if circle is not None and info["dimension"] == 2:
        paths.append(out / "radial.png")
        radial_plot(paths[-1], radial_profile(rundir, info, frame), circle[2],
                    f"{info['case']}: {when(frame[0], info)}")
    return paths
