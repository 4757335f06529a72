"""Impact metrics from the impactor's series (paper Section 3.2; docs/cases.md#impact-cases, docs/design.md#metrics).

RF(t), the reaction force, is the contact force on the impactor along -g (positive when the
specimen pushes back): total force on the impactor minus its weight.  Time and deflection are
counted from first contact (RF > 0), as a drop-weight test's record starts:
peak_load_N = max RF; time_of_peak_s; deflection_at_peak_m = impactor travel along g since
contact; impact_energy_J = energy the specimen absorbed from contact to the end of the run,
M V_c^2 / 2 - M V_end^2 / 2 + M g d (V_c at contact, d the travel since contact).
time_of_first_break_s, deflection_at_first_break_m and load_at_first_break_N: the same at the
first bond broken after contact (None without one).  A peak before it is not caused by bond
failure (on the beams: contact ringing).

Filtered load, as instrumented-impact practice filters a load cell's record: RF through the
channel-frequency-class filter of SAE J211-1 / ISO 6487, CFC 600 (LOAD_CFC): a two-pole
Butterworth low pass with its corner at 2.0775 x CFC Hz, run forward and backward (four poles,
no phase shift; -3 dB at 1000 Hz).  Why CFC 600: the raw RF of these runs rings with the
contact (the beam loses and regains contact with the nose; on vinylester_indentation the load's
spectrum peaks near 4 kHz), while the load pulse itself lasts 1-2 ms (its fundamental below
500 Hz); 1 kHz lies between.  filtered_peak_load_N and time_of_filtered_peak_s are the filtered
record's maximum; filtered_load_at_first_break_N its value at the first break.
"""

import numpy as np

from .waves import median


def _dim(info):
    return info["dimension"]


def impactor_vector(series, q, info):
    """(rows, dim) series of the impactor's displacement (q = "u", m), velocity ("v", m/s) or total
    force ("f", N)."""
    return np.column_stack([series[f"v_imp{q}{ax}"] for ax in "xyz"[: _dim(info)]])


def down(info):
    """The impact axis of a run (model.json's impactor): gravity, or the launch velocity."""
    from ..rigid import impact_axis

    d = _dim(info)
    return impact_axis(info["impactor"]["gravity_m_s2"][:d], info["impactor"]["velocity_m_s"][:d])


def reaction_force(series, info):
    axis = down(info)
    imp = info["impactor"]
    f = impactor_vector(series, "f", info)
    weight = imp["mass_kg"] * np.asarray(imp["gravity_m_s2"][: _dim(info)])
    return -((f - weight) @ axis)


LOAD_CFC = 600  # SAE J211-1 channel frequency class of the filtered load


def filtered_load(t, rf, cfc=LOAD_CFC):
    """RF through the CFC filter (four-pole phaseless Butterworth, -3 dB at 5/3 x cfc Hz); RF
    unchanged when the series is sampled too coarsely for it (corner at or above Nyquist)."""
    fs = 1.0 / median(np.diff(t))
    corner = 2.0775 * cfc
    if len(rf) < 16 or corner >= 0.5 * fs:
        return rf.copy()
    return _filtfilt(*_butter2(corner, fs), rf)


# _butter2, _filtfilt and _lfilter2 are scipy.signal's butter(2, corner, fs=fs), filtfilt(b, a, x)
# and lfilter(b, a, x, zi=z)[0] for this filter, operation for operation: importing scipy.signal
# takes 0.4 s (it loads scipy.stats), more than the rest of an impact run's analysis
# (tests/test_impact.py holds them to scipy.signal's results, bit for bit).


def _butter2(corner, fs):
    """(b, a) of the second-order Butterworth low pass at corner Hz, sampled at fs Hz: the analog
    prototype's poles scaled to the pre-warped corner, then the bilinear transform (zeros at
    Nyquist)."""
    unit = 2.0  # the design's sampling frequency
    wo = float(2 * unit * np.tan(np.pi * (np.asarray(corner, dtype=np.float64) / (fs / 2)) / unit))
    p = wo * -np.exp(1j * np.pi * np.arange(-1.0, 2.0, 2.0) / 4)
    k = 1.0 * wo**2 * np.real(1.0 / np.prod(2 * unit - p))
    return k * np.poly(-np.ones(2)), np.poly((2 * unit + p) / (2 * unit - p))


def _filtfilt(b, a, x):
    """x filtered forward and backward, extended at each end by an odd reflection of 3 len(a)
    samples; each pass starts from the filter's steady state for a step of its first sample."""
    edge = 3 * len(a)
    ext = np.concatenate((2 * x[0:1] - x[edge:0:-1], x, 2 * x[-1:] - x[-2:-(edge + 2):-1]))
    companion = np.array([-a[1:] / (1.0 * a[0:1]), [1.0, 0.0]])
    zi = np.linalg.solve(np.eye(2) - companion.T, b[1:] - a[1:] * b[0])
    y = _lfilter2(b, a, ext, zi * ext[0:1])
    return _lfilter2(b, a, y[::-1], zi * y[-1:])[::-1][edge:-edge]


def _lfilter2(b, a, x, z):
    """x through the filter (b, a), a[0] = 1, from state z: the direct form II transposed
    recursion."""
    (b0, b1, b2), (a1, a2), (z0, z1) = b.tolist(), a[1:].tolist(), z.tolist()
    y = []
    for xn in x.tolist():  # a recursion: each output feeds the next state
        yn = z0 + b0 * xn
        z0, z1 = z1 + xn * b1 - yn * a1, xn * b2 - yn * a2
        y.append(yn)
    return np.array(y)


def load_filter_note(cfc=LOAD_CFC):
    return f"SAE J211-1 CFC {cfc}: 2-pole Butterworth at {2.0775 * cfc:.0f} Hz forward and backward (-3 dB at {5 * cfc / 3:.0f} Hz)"


def impact_metrics(series, info):
    t = series["v_t"]
    rf = reaction_force(series, info)
    axis = down(info)
    imp = info["impactor"]
    M, g = imp["mass_kg"], float(np.linalg.norm(imp["gravity_m_s2"]))
    travel = impactor_vector(series, "u", info) @ axis
    speed = impactor_vector(series, "v", info) @ axis
    touching = np.flatnonzero(rf > 0)
    if touching.size == 0:
        return {"peak_load_N": 0.0, "time_of_peak_s": None, "deflection_at_peak_m": None, "impact_energy_J": 0.0,
                "contact_time_s": None, "time_of_first_break_s": None, "deflection_at_first_break_m": None,
                "load_at_first_break_N": None, "filtered_peak_load_N": 0.0, "time_of_filtered_peak_s": None,
                "filtered_load_at_first_break_N": None, "load_filter": load_filter_note()}
    c = touching[0]
    k = int(np.argmax(rf))
    rf_f = filtered_load(t, rf)
    kf = int(np.argmax(rf_f))
    broken = series[info["series_columns"][3]]  # deck.broken_column: cumulative broken bonds
    b = np.flatnonzero(broken[c:] > (broken[c - 1] if c > 0 else 0))
    b = c + int(b[0]) if b.size else None
    return {
        "peak_load_N": float(rf[k]),
        "time_of_peak_s": float(t[k] - t[c]),
        "deflection_at_peak_m": float(travel[k] - travel[c]),
        "impact_energy_J": float(0.5 * M * speed[c] ** 2 - 0.5 * M * speed[-1] ** 2 + M * g * (travel[-1] - travel[c])),
        "contact_time_s": float(t[c]),
        "time_of_first_break_s": None if b is None else float(t[b] - t[c]),
        "deflection_at_first_break_m": None if b is None else float(travel[b] - travel[c]),
        "load_at_first_break_N": None if b is None else float(rf[b]),
        "filtered_peak_load_N": float(rf_f[kf]),
        "time_of_filtered_peak_s": float(t[kf] - t[c]),
        "filtered_load_at_first_break_N": None if b is None else float(rf_f[b]),
        "load_filter": load_filter_note(),
    }


# the paper's experiment (docs/cases.md#impact-cases): time of peak (s), deflection at peak (m), energy (J), peak (N)
EXPERIMENT = {
    "nylon66_indentation": {"time_of_peak_s": 1.70e-3, "deflection_at_peak_m": 3.03e-3, "impact_energy_J": 1.2,
                            "paper_hlpm": "1.66 ms, 3.0 mm, 1.2 J"},
    "vinylester_indentation": {"time_of_peak_s": 1.38e-3, "deflection_at_peak_m": 2.60e-3, "impact_energy_J": 0.7,
                               "paper_hlpm": "1.42 ms, 2.66 mm, 0.76 J"},
    "vinylester_punch_shear": {"peak_load_N": 10000.0, "deflection_at_peak_m": 2.1e-3,
                               "paper_hlpm": "12,800 N at 1.6 mm"},
}


def impact_plots(rundir, series, info, case_name, m):
    """load_time.png and load_deflection.png, with the experiment's peak drawn in (m: the run's
    impact_metrics)."""
    from .figures import pyplot, save

    plt = pyplot()

    if m["contact_time_s"] is None:
        return
    t = series["v_t"]
    rf = reaction_force(series, info)
    axis = down(info)
    travel = impactor_vector(series, "u", info) @ axis
    c = int(np.flatnonzero(rf > 0)[0])
    filtered = filtered_load(t, rf)
    tc, dc = t[c:] - t[c], travel[c:] - travel[c]
    exp = EXPERIMENT.get(case_name, {})
    for name, x, xlabel, xscale, key in (("load_time.png", tc, "time since contact (ms)", 1e3, "time_of_peak_s"),
                                         ("load_deflection.png", dc, "impactor travel since contact (mm)", 1e3,
                                          "deflection_at_peak_m")):
        fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
        ax.plot(x * xscale, rf[c:], lw=0.8, color="C0", alpha=0.6, label="HLPM (this run), raw")
        ax.plot(x * xscale, filtered[c:], lw=1.4, color="C1", label=f"filtered, CFC {LOAD_CFC}")
        ax.plot([m[key] * xscale], [m["peak_load_N"]], "o", color="C0")
        if m.get("time_of_first_break_s") is not None:
            at = m["time_of_first_break_s"] if key == "time_of_peak_s" else m["deflection_at_first_break_m"]
            ax.plot([at * xscale], [m["load_at_first_break_N"]], "x", color="k", label="first break")
        if key in exp:
            ax.axvline(exp[key] * xscale, color="C3", ls="--", label=f"experiment: peak at {exp[key] * xscale:.3g}")
        if "peak_load_N" in exp:
            ax.axhline(exp["peak_load_N"], color="C3", ls=":", label=f"experiment: peak {exp['peak_load_N']:.0f} N")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("reaction force RF (N)")
        ax.set_title(case_name)
        ax.legend(fontsize=8)
        save(fig, rundir / name)
