"""What fix hlpm/nve saves (docs/scaling.md): the 2D plates of benchmarks/scaling.py at ~1e5 and
~2e6 particles, each deck run three ways with plain lmp:

- ``lammps``: LAMMPS' fix nve and fix enforce2d, neigh_modify every 1 delay 0 check yes (what the
  decks were before fix hlpm/nve);
- ``one_pass``: fix hlpm/nve without rebuild (one pass per step, enforce2d's work in it), LAMMPS'
  own check every step;
- ``deck``: the deck as hlpm writes it (fix hlpm/nve rebuild, LAMMPS' check off).

Loop time per atom-step, best of two runs each (the machine is shared), and each size's cost over
the smaller size's: cost_flatness as scaling.py takes it, for each way.

Usage: python benchmarks/integrator.py      Last line of output: one JSON object.
"""

import json
import re
import sys
import tempfile
from pathlib import Path

from scaling import DUMP_EVERY, WORK_ATOM_STEPS, deck_of, lmp, log, no_step0_frame, plate_case

OURS = re.compile(r"^fix +integrate all hlpm/nve rebuild.*$", re.M)
EVERY_STEP = CHECK = "neigh_modify    every 1 delay 0 check yes"  # the deck's: fix hlpm/nve rebuild decides for it


def variants(deck):
    """{way: deck text} (each with one dump frame per DUMP_EVERY steps and none at step 0)."""
    deck = no_step0_frame(deck)
    if not (OURS.search(deck) and CHECK in deck):
        sys.exit("the deck has no fix hlpm/nve rebuild line: this benchmark is out of date")
    return {"lammps": OURS.sub("fix             integrate all nve\nfix             plane all enforce2d", deck).replace(CHECK, EVERY_STEP),
            "one_pass": OURS.sub("fix             integrate all hlpm/nve", deck).replace(CHECK, EVERY_STEP),
            "deck": deck}


def main():
    work = Path(tempfile.mkdtemp(prefix="hlpm-integrator-"))
    rows = {}
    for n in (int(1e5), int(2e6)):
        steps = int(min(20000, max(DUMP_EVERY, WORK_ATOM_STEPS / n)) // DUMP_EVERY * DUMP_EVERY)
        model, d = deck_of(work, f"plate_{n}", plate_case(n, steps, extra=(f"outputs.dump_every={DUMP_EVERY}",)))
        decks = variants((d / "in.lmp").read_text())
        best = {way: float("inf") for way in decks}
        for _ in range(2):  # the ways alternate, so that a neighbour's job slows each alike
            for way, text in decks.items():
                (d / "in.lmp").write_text(text)
                best[way] = min(best[way], lmp(d)[0])
                for f in [*d.glob("*.dump"), *d.glob("dump.*")]:
                    f.unlink()
        rows[model.n_particles] = {way: t / (model.n_particles * steps) for way, t in best.items()}
        log(f"{model.n_particles} particles: " + ", ".join(f"{w} {v:.3e}" for w, v in rows[model.n_particles].items())
            + " s per atom-step")
    small, large = sorted(rows)
    out = {"s_per_atom_step": rows,
           "flatness": {way: rows[large][way] / rows[small][way] for way in rows[small]},
           "speedup_over_lammps": {n: {way: r["lammps"] / r[way] for way in r} for n, r in rows.items()}}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
