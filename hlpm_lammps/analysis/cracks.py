"""Crack tips from the broken-bond log: tip tracks per crack branch, tip speeds, branching events
and crack length (docs/outputs.md#crack-tips).

A crack is a connected set of broken bonds: their midpoints, at the initial positions, linked
when closer than LINK r0.  Every SAMPLE_R0 r0 / c_R of simulated time (c_R the material's Rayleigh
speed: a tip at c_R advances about SAMPLE_R0 r0 per sample) the cracks formed so far are found,
and in each the tips: broken bonds whose path distance from the crack's first break (shortest
path through linked midpoints) is the largest within TIP_RADIUS r0 and at least TIP_RADIUS r0.
Tips are linked from sample to sample into tracks, one per branch: each tip continues the
nearest track tip of the previous sample in the same crack that it can have reached (at most
c_L x the interval plus TIP_RADIUS r0 away), and a tip that continues none starts a track.  A
track that starts in a crack that already had one is a branch; it counts as a branching event
when it lasts BRANCH_SAMPLES samples, at the broken bond where its path from the crack's first break parts
from its parent's (that bond's break time and midpoint).  A track's tip
velocity is the least-squares slope of its positions over FIT consecutive samples (a window of
(FIT - 1) samples, 16 r0 of travel at c_R, stated in the metrics), the speed its norm, at the
window's centre time.  The
crack length is, per crack, the longest shortest path between two of its broken bonds, summed
over the cracks (side branches off that path not counted).

All of it is engine-neutral: both engines log the exact step of every break.
"""

from dataclasses import dataclass, field

import math

import numpy as np

LINK = 1.5  # r0: broken-bond midpoints closer than this belong to one crack
SAMPLE_R0 = 2.0  # r0 a tip at the Rayleigh speed advances per sample
TIP_RADIUS = 3.0  # r0: a tip is the farthest broken bond along the crack within this radius
BRANCH_SAMPLES = 5  # samples a branch must last to count as a branching event
# samples per speed fit: a window of (FIT - 1) x SAMPLE_R0 = 16 r0 of travel at c_R.  A tip that
# links a bond broken up to LINK r0 ahead of it (damage nucleating ahead of the tip) jumps by up
# to 1.5 r0 in one sample; over 16 r0 that moves the fitted speed by under 10 %, where 8 r0 (5
# samples) let such jumps read as 1.15 c_R on poisson_fracture_0443, whose lattice's own c_R is the
# material's (its calibrated E and nu give 940.8 m/s against 940.9)
FIT = 9


def rayleigh_speed(E, nu, rho, plane_stress):
    """(c_L, c_T, c_R) in m/s of an isotropic solid: plane stress (a 2D lattice, the default) or
    plane strain and 3D; c_R solves (2 - x^2)^2 = 4 sqrt(1 - x^2) sqrt(1 - x^2 c_T^2 / c_L^2),
    x = c_R / c_T."""
    from scipy.optimize import brentq

    c_t = np.sqrt(E / (2.0 * rho * (1.0 + nu)))
    c_l = np.sqrt(E / (rho * (1.0 - nu * nu))) if plane_stress else np.sqrt(E * (1 - nu) / (rho * (1 + nu) * (1 - 2 * nu)))
    k = (c_t / c_l) ** 2
    f = lambda x: (2 - x * x) ** 2 - 4 * np.sqrt(1 - x * x) * np.sqrt(1 - k * x * x)  # noqa: E731
    return float(c_l), float(c_t), float(brentq(f, 0.5, 1.0 - 1e-12) * c_t)


def material_speeds(case, info):
    """(c_L, c_T, c_R) m/s of the case's material (case.toml as a dict, model.json): plane stress
    for a 2D lattice unless lattice.plane = "strain", else the 3D (plane strain) speeds."""
    mat = case["material"]
    stress = info["dimension"] == 2 and case.get("lattice", {}).get("plane", "stress") == "stress"
    return rayleigh_speed(mat["E"], mat["nu"], mat["rho"], stress)


@dataclass
class Track:
    """One branch's tip: sample times (s) and positions (m); parent: the track it split from."""

    crack: int
    parent: int | None
    times: list = field(default_factory=list)
    points: list = field(default_factory=list)
    nodes: list = field(default_factory=list)
    junction: int = -1  # a branch's node where it split from its parent


@dataclass(frozen=True)
class CrackTips:
    """What crack_tips found: the tracks, the fitted tip speeds (track, time s, speed m/s), the
    branching events (time s, x, y, z m), the crack length (m) at each sample."""

    tracks: list
    speeds: np.ndarray
    branching: np.ndarray
    sample_times: np.ndarray
    length: np.ndarray
    window_s: float

    def metrics(self, c_r):
        fastest = float(self.speeds[:, 2].max()) if len(self.speeds) else None
        return {"max_crack_tip_speed_m_s": fastest, "crack_tip_speed_window_s": self.window_s,
                "rayleigh_speed_m_s": c_r, "max_tip_speed_over_rayleigh": None if fastest is None else fastest / c_r,
                "crack_tips": len(self.tracks), "branching_events": int(len(self.branching)),
                "crack_length_m": float(self.length[-1]) if len(self.length) else 0.0}


def _graph(points, r0):
    import scipy.sparse as sp
    from scipy.spatial import cKDTree

    pairs = cKDTree(points).query_pairs(LINK * r0, output_type="ndarray")
    w = np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1)
    n = len(points)
    return sp.coo_matrix((np.r_[w, w], (np.r_[pairs[:, 0], pairs[:, 1]], np.r_[pairs[:, 1], pairs[:, 0]])), shape=(n, n)).tocsr()


def _crack(graph, nodes, first, points, r0):
    """One crack: the broken bonds ``nodes`` (sorted), its first break nodes[first].  Returns
    (each node's predecessor on its shortest path from the first break, -1 there; the crack's tip
    nodes; its longest path m)."""
    from scipy.sparse.csgraph import dijkstra
    from scipy.spatial import cKDTree

    g = graph[nodes][:, nodes]
    d, before = dijkstra(g, indices=first, return_predecessors=True)
    pred = np.where(before >= 0, nodes[np.maximum(before, 0)], -1)
    length = float(dijkstra(g, indices=int(np.argmax(d))).max())
    pairs = cKDTree(points[nodes]).query_pairs(TIP_RADIUS * r0, output_type="ndarray")
    around = d.copy()  # the largest path distance within TIP_RADIUS
    np.maximum.at(around, pairs[:, 0], d[pairs[:, 1]])
    np.maximum.at(around, pairs[:, 1], d[pairs[:, 0]])
    tie = np.zeros(len(d), bool)  # an equal neighbour of lower index takes the tip
    eq = d[pairs[:, 0]] == d[pairs[:, 1]]
    tie[np.maximum(pairs[eq, 0], pairs[eq, 1])] = True
    return pred, nodes[(d >= TIP_RADIUS * r0) & (d >= around) & ~tie].tolist(), length


def _tips(graph, points, active, rank, r0, known):
    """The cracks among the active nodes: ({first node: (tip nodes, longest path m)}, each node's
    crack as its first node (-1 if inactive), each node's predecessor on its shortest path from
    its crack's first node (-1 at the first node)); rank: each node's place in break order.

    known: {(first node, size): _crack's answer} of the cracks seen at earlier samples, filled
    here.  Cracks only grow, so a crack of the same first node and size is the same set of
    broken bonds, and its answer is reused."""
    from scipy.sparse.csgraph import connected_components

    idx = np.flatnonzero(active)
    n_c, lab = connected_components(graph[idx][:, idx], directed=False)
    sizes = np.bincount(lab, minlength=n_c)
    crack_of = np.full(len(active), -1)
    pred = np.full(len(active), -1)
    out = {}
    for nodes in np.split(idx[np.argsort(lab, kind="stable")], np.cumsum(sizes)[:-1]):  # by label
        first = int(np.argmin(rank[nodes]))
        key = (int(nodes[first]), len(nodes))
        if key not in known:
            known[key] = _crack(graph, nodes, first, points, r0)
        pred[nodes], tips, length = known[key]
        crack_of[nodes] = key[0]
        out[key[0]] = (tips, length)
    return out, crack_of, pred


def _junction(pred, a, b):
    """The node where the shortest paths from a crack's first node to nodes a and b part."""
    on_a = set()
    while a >= 0:
        on_a.add(a)
        a = pred[a]
    while b not in on_a:
        b = pred[b]
    return b


DIRECTION_MIN_BONDS = 10  # a crack of fewer broken bonds has no direction worth reporting
DIRECTIONS_MAX = 10  # the largest cracks' directions are reported, at most this many


def crack_directions(log, x0, r0):
    """Each crack's mean direction, degrees in [0, 180) from +x (in the x-y plane), largest crack
    first: the principal axis of its broken bonds' midpoints (at the initial positions), for the
    cracks (connected sets, as in crack_tips) of at least DIRECTION_MIN_BONDS broken bonds."""
    from scipy.sparse.csgraph import connected_components

    if len(log) < DIRECTION_MIN_BONDS:
        return []
    points = 0.5 * (x0[log[:, 1] - 1] + x0[log[:, 2] - 1])
    _, label = connected_components(_graph(points, r0), directed=False)
    sizes = np.bincount(label)
    out = []
    for c in np.argsort(-sizes, kind="stable")[:DIRECTIONS_MAX]:
        if sizes[c] < DIRECTION_MIN_BONDS:
            break
        p = points[label == c, :2]
        p = p - p.mean(axis=0)
        w, v = np.linalg.eigh(p.T @ p)
        axis = v[:, np.argmax(w)]
        out.append(float(np.degrees(np.arctan2(axis[1], axis[0])) % 180.0))
    return out


def crack_tips(log, x0, dt, r0, c_l, c_r):
    """:class:`CrackTips` of a broken-bond log ((k, 3) step, id1, id2) at initial positions x0."""
    empty = CrackTips([], np.zeros((0, 3)), np.zeros((0, 4)), np.zeros(0), np.zeros(0), 0.0)
    if len(log) == 0:
        return empty
    points = 0.5 * (x0[log[:, 1] - 1] + x0[log[:, 2] - 1])
    steps = log[:, 0]
    rank = np.empty(len(steps), int)
    rank[np.argsort(steps, kind="stable")] = np.arange(len(steps))
    graph = _graph(points, r0)
    every = max(1, int(round(SAMPLE_R0 * r0 / (c_r * dt))))
    samples = np.arange(steps.min() + every, steps.max() + 2 * every, every)
    reach = c_l * every * dt + TIP_RADIUS * r0
    tracks, live, lengths = [], {}, []  # live: crack first node -> [track indices]
    known, seen, state = {}, -1, None
    for s in samples:
        breaks = int(np.count_nonzero(steps <= s))
        if breaks != seen:  # the cracks change only where a bond broke since the last sample
            state, seen = _tips(graph, points, steps <= s, rank, r0, known), breaks
        found, crack_of, pred = state
        lengths.append(sum(length for _, length in found.values()))
        now = {}
        for first, (tips, _) in found.items():
            # this crack's previous tracks: those of every earlier crack that merged into it
            old = [k for f, ks in live.items() if crack_of[f] == first for k in ks]
            taken, mine = set(), []
            for t in sorted(tips, key=lambda t: steps[t]):
                p = points[t]
                dist = {k: math.dist(tracks[k].points[-1], p) for k in old}
                best = min((k for k in old if k not in taken), default=None, key=dist.get)
                if best is not None and dist[best] <= reach:
                    taken.add(best)
                    k = best
                else:
                    parent = min(old, key=dist.get, default=None)
                    tracks.append(Track(first, parent))
                    k = len(tracks) - 1
                    if parent is not None:  # where it split off: the node its path shares last with the parent's
                        tracks[k].junction = _junction(pred, t, tracks[parent].nodes[-1])
                tracks[k].times.append(s * dt)
                tracks[k].points.append(p)
                tracks[k].nodes.append(t)
                mine.append(k)
            now[first] = mine
        live = now
    branching = [(steps[tr.junction] * dt, *points[tr.junction]) for tr in tracks
                 if tr.parent is not None and len(tr.times) >= BRANCH_SAMPLES]
    return CrackTips(tracks, np.array(_tip_speeds(tracks)).reshape(-1, 3), np.array(branching).reshape(-1, 4),
                     samples * dt, np.array(lengths), (FIT - 1) * every * dt)


def _tip_speeds(tracks):
    """(track, time s, speed m/s) rows, track by track, window by window: the norm of the
    least-squares slope of the tip's positions over FIT consecutive samples, at their mean time.
    Every window at once, by the slope's closed form sum (t - t_mean)(p - p_mean) / sum (t - t_mean)^2."""
    long = [(k, tr) for k, tr in enumerate(tracks) if len(tr.times) >= FIT]
    if not long:
        return []
    window = np.lib.stride_tricks.sliding_window_view
    t = np.concatenate([window(np.asarray(tr.times), FIT) for _, tr in long])  # (windows, FIT)
    p = np.concatenate([window(np.asarray(tr.points), FIT, axis=0) for _, tr in long])  # (windows, 3, FIT)
    mid = t.mean(axis=1)
    dt = t - mid[:, None]
    slope = np.einsum("wf,wcf->wc", dt, p - p.mean(axis=2, keepdims=True)) / np.einsum("wf,wf->w", dt, dt)[:, None]
    track = np.concatenate([np.full(len(tr.times) - FIT + 1, k) for k, tr in long])
    return list(zip(track.tolist(), mid.tolist(), np.linalg.norm(slope, axis=1).tolist()))


def read_tips(group):
    """The :class:`CrackTips` results.h5 keeps in ``cracks/`` (results_h5._cracks), for plotting
    without tracking again; the tracks' parents and nodes are not stored."""
    rows = group["tips"][:]
    tracks = []
    for k in np.unique(rows[:, 0]).astype(int) if len(rows) else []:
        sel = rows[rows[:, 0] == k]
        tracks.append(Track(-1, None, list(sel[:, 1]), list(sel[:, 2:5])))
    length = group["length"][:]
    return CrackTips(tracks, group["tip_speeds"][:], group["branching"][:], length[:, 0], length[:, 1],
                     float(group["tip_speeds"].attrs["window_s"]))


def tip_plot(path, tips, c_r, title):
    """PNG: each track's distance from its first sample and its fitted speed against time, with
    the Rayleigh speed and the branching events."""
    from .figures import pyplot, save

    plt = pyplot()

    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), dpi=120, sharex=True)
    for k, tr in enumerate(tips.tracks):
        if len(tr.times) < 2:
            continue
        p = np.array(tr.points)
        a.plot(np.array(tr.times) * 1e6, np.linalg.norm(p - p[0], axis=1) * 1e3, lw=1, label=f"tip {k}" if k < 8 else None)
        sel = tips.speeds[:, 0] == k
        b.plot(tips.speeds[sel, 1] * 1e6, tips.speeds[sel, 2], lw=1)
    for t in tips.branching[:, 0]:
        for ax in (a, b):
            ax.axvline(t * 1e6, color="0.6", ls=":", lw=0.8)
    b.axhline(c_r, color="k", ls="--", lw=1, label=f"Rayleigh speed {c_r:.0f} m/s")
    a.set_ylabel("tip distance from its start (mm)")
    b.set_ylabel(f"tip speed (m/s), fit over {tips.window_s * 1e6:.2g} us")
    b.set_xlabel("time (us)")
    a.set_title(title)
    if tips.tracks:
        a.legend(fontsize=7, ncol=2)
    b.legend(fontsize=7)
    save(fig, path, margins=(0.75, 0.5, 0.15, 0.3))  # the tick labels, axis labels and title fit
