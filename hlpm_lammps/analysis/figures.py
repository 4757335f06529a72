"""Figure helpers every picture of the analysis and the report uses: pyplot on the Agg backend,
laying a figure out and saving it, the time of a step in a title.  A leaf of analysis/: it imports
no other analysis module (analysis/pictures.py decides which pictures a run gets)."""


def pyplot():
    """matplotlib.pyplot on the Agg backend (files only, no display)."""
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
    from ..errors import writing

    try:
        with writing(path):  # a full disk or a read-only folder: CaseError naming the picture
            fig.savefig(path, pil_kwargs={"compress_level": 1})
    finally:
        plt.close(fig)


def when(step, info):
    """The time of a step for a picture's title: the run's time (step x model.json's dt_s), or a
    thermal run's heating time (model.json's thermal block)."""
    if info.get("thermal"):
        from ..thermal import heating_time

        th = info["thermal"]
        t = float(heating_time(step, th["relax_steps"], th["dt_thermal_s"]))
        return f"after {t:.4g} s of heating" if t >= 1.0 else f"after {t * 1e3:.3g} ms of heating"
    return f"at t = {step * info['dt_s'] * 1e6:.1f} us"
