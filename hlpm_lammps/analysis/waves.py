"""Wave arrival times and speed from probe velocity histories.

Arrival of a step front at a probe is the time its particle velocity (component along the
loaded axis) first reaches half its plateau, by linear interpolation between output samples:
the front's midpoint.  A lattice is dispersive, so a step front carries a fast, small precursor;
timing a low displacement threshold would measure the precursor, not the front (docs/physics.md#timing-a-wave-front).

The plateau is the median velocity, within the window before any reflection can reach the
probe, of the samples above half the window's peak (robust to the ringing behind the front).
"""

import numpy as np


def median(a):
    """np.median of a finite 1D array, written out: np.median imports numpy.ma on its first call
    (7 ms, most of a small run's analysis)."""
    s = np.sort(np.asarray(a, float).ravel())
    n = s.size
    return float(0.5 * (s[(n - 1) // 2] + s[n // 2])) if n else float("nan")


def arrival_time(t, v, t_window):
    """Midpoint arrival time (s) of a step front in v(t) before t_window; NaN if none."""
    t = np.asarray(t)
    v = np.asarray(v)
    w = t <= t_window
    tw, vw = t[w], v[w]
    if tw.size < 3:
        return float("nan")
    sign = 1.0 if abs(vw.max()) >= abs(vw.min()) else -1.0
    s = sign * vw
    peak = s.max()
    if peak <= 0:
        return float("nan")
    plateau = median(s[s >= 0.5 * peak])
    half = 0.5 * plateau
    above = np.flatnonzero(s >= half)
    k = above[0]
    if k == 0:
        return float(tw[0])
    t0, t1, s0, s1 = tw[k - 1], tw[k], s[k - 1], s[k]
    return float(t0 + (half - s0) * (t1 - t0) / (s1 - s0))


def wave_speed(series, info, axis=0):
    """Wave speed (m/s) from the L4 and L2 probes; returns (speed, t_L4, t_L2).

    The window ends at 1.25 L / c_lattice (L the body length along the axis, c_lattice the
    lattice's long-wave speed, its fastest signal), before the wave reflected at the far end
    can come back to the L/2 probe (at >= 1.5 L / c).
    """
    probes = {p["name"]: p for p in info["probes"]}
    lo, hi = np.asarray(info["bbox_m"][0]), np.asarray(info["bbox_m"][1])
    length = hi[axis] - lo[axis]
    t_window = 1.25 * length / info["lattice_wave_speed_m_s"]
    ax = "xyz"[axis]
    t = series["v_t"]
    times = []
    for name in ("L4", "L2"):
        p = probes[name]
        times.append(arrival_time(t, series[p["columns"][f"v{ax}"]], t_window))
    dx = abs(probes["L2"]["position_m"][axis] - probes["L4"]["position_m"][axis])
    speed = dx / (times[1] - times[0]) if np.all(np.isfinite(times)) and times[1] > times[0] else float("nan")
    return speed, times[0], times[1]
