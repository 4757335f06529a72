"""The pictures hlpm report draws for every run, whatever the case asked for: the fracture-density
field (and a spall run's spall plane), the energy terms against time, a fracture run's crack-tip
history, an impact run's load curves.

Drawn from the run directory's files into a folder of the report's, so the run stays as it was.
:func:`save` ends every figure of the analysis and the report.
"""

from ..io.dump import first_frame, last_frame, read_series
from ..loads import FACE_AXIS


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path, margins=None):
    """Lay the figure out, write it to path (PNG, zlib level 1: a third of level 6's time for
    files ~1.3 times larger) and close it.  margins: (left, bottom, right, top) in inches around
    the subplot grid, for a figure whose labels are known to fit them (no text measured); else
    tight_layout, which leaves the figure a placeholder layout engine, for which savefig would
    draw the figure once more to no effect on the picture: it is dropped first."""
    import matplotlib.pyplot as plt

    if margins:
        w, h = fig.get_size_inches()
        left, bottom, right, top = margins
        fig.subplots_adjust(left=left / w, bottom=bottom / h, right=1 - right / w, top=1 - top / h)
    else:
        fig.tight_layout()
        fig.set_layout_engine(None)
    fig.savefig(path, pil_kwargs={"compress_level": 1})
    plt.close(fig)


def energy_plot(path, rundir, title):
    """KE, PE, released energy, the loads' work and the balance E = KE + PE + R - W against time."""
    import h5py

    with h5py.File(rundir / "results.h5") as h5:
        g = h5["series"]
        t, ke, pe = g["time_s"][:], g["kinetic_J"][:], g["potential_J"][:]
        rel, work = g["released_by_breaks_J"][:], g["work_of_loads_J"][:]
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    for y, label in ((ke, "kinetic"), (pe, "potential"), (rel, "released by breaks"), (work, "work of the loads"),
                     (ke + pe + rel - work, "balance KE + PE + R - W")):
        ax.plot(t * 1e6, y, lw=1, label=label)
    ax.set_xlabel("time (us)")
    ax.set_ylabel("energy (J)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    save(fig, path)


def _spall_line(rundir, info, case, depth):
    """(axis, coordinate m, label) of the spall plane: depth inside the spall body's rear face."""
    out = case["outputs"]
    body = next(b for b in info["bodies"] if b["name"] == out["spall_body"])
    axis, side = FACE_AXIS[out.get("spall_rear", "bottom")]
    name = "xyz"[axis]
    coord = first_frame(rundir / "dump.lammpstrj", (name,))[2][name][body["first_id"] - 1: body["last_id"]]
    rear = coord.min() if side < 0 else coord.max()
    return axis, rear - side * depth, f"spall plane, {depth * 1e3:.3g} mm from the rear face"


def _tips_plot(path, rundir, info, case, title):
    """The crack-tip history (cracks.tip_plot) from the tracks results.h5 keeps."""
    import h5py

    from .cracks import read_tips, tip_plot
    from .run import material_speeds

    with h5py.File(rundir / "results.h5") as h5:
        tips = read_tips(h5["cracks"])
    tip_plot(path, tips, material_speeds(case, info)[2], title)


def draw(rundir, out, summary, info, case):
    """Every picture the run supports, into folder out; returns their paths."""
    from .fracture import fracture_image
    from .impact import impact_plots
    from .run import when

    out.mkdir(parents=True, exist_ok=True)
    name, r0, paths = summary["case"], info["r0_m"], []
    frame = last_frame(rundir / "dump.lammpstrj")
    if frame is not None and info.get("breaking"):
        depth = summary["metrics"].get("spall_depth_m")
        lines = [_spall_line(rundir, info, case, depth)] if depth is not None else []
        paths.append(out / "fracture_density.png")
        fracture_image(paths[-1], frame, f"{name}: fracture density {when(frame[0], info)}", r0, lines)
    if frame is not None and info.get("thermal"):
        from .thermal import thermal_images

        paths += thermal_images(rundir, out, info, frame)
    if (rundir / "results.h5").exists():
        paths.append(out / "energy.png")
        energy_plot(paths[-1], rundir, f"{name}: energy balance")
    if "max_crack_tip_speed_m_s" in summary["metrics"] and (rundir / "results.h5").exists():
        paths.append(out / "crack_tips.png")
        _tips_plot(paths[-1], rundir, info, case, f"{name}: crack tips")
    if info.get("impactor") and summary["metrics"].get("contact_time_s") is not None:
        impact_plots(out, read_series(rundir / "series.dat"), info, name, summary["metrics"])
        paths += [out / "load_time.png", out / "load_deflection.png"]
    return [p for p in paths if p.exists()]
