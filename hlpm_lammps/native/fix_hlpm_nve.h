/* -*- c++ -*- */
// fix ID group hlpm/nve [rebuild] [unseen fixID ...]: fix nve's velocity Verlet (per-type masses),
// the same arithmetic to the last bit, in one pass over the atoms per step instead of two: the
// step's arrays stream from memory once, which is most of an elastic step's cost past the cache
// (docs/scaling.md).
// - The second half kick of step n, v += dt/2 f/m, is put off to the first of step n + 1 (v +=
//   dt/2 f/m twice, then the drift x += dt v), unless step n is one at which something may read the
//   velocities: the last step of a run, an output step (thermo, dump or restart: Output::next), or
//   a step at which some fix's end_of_step runs, other than the fixes named after unseen (whose
//   end_of_step reads no velocity).  Everything within a step (post_integrate, the force pass,
//   post_force) sees what it sees under fix nve: x at n + 1 and v at n + 1/2.  A run that stops
//   before its last step (a time-out) gets the owed half kick in post_run.
// - In 2D it also does fix enforce2d's work on its group (f_z and v_z zeroed before each kick, z
//   not drifted), so that a 2D deck needs no enforce2d pass.
// - rebuild (group all only): the fix makes LAMMPS' decision of neigh_modify every 1 delay 0 check
//   yes (rebuild the step some atom is more than half the skin from where it was at the last
//   build) at the same steps, without its pass over x and the positions at that build at every step:
//   the sum over the drifts since the last build (or since the last exact look) of dt max|v| bounds
//   every atom's displacement, so LAMMPS' own comparison (Neighbor::check_distance's arithmetic)
//   runs only at a step where that bound passes half the skin, and then sets the bound to the
//   largest displacement it found; and at the first step of every run (run pre no skips the
//   set-up: atoms moved between runs, by set or by write_restart's exchange, are seen there as
//   LAMMPS' check sees them).  Each drift adds DBL_EPSILON times the box's largest coordinate (plus
//   the skin) to the bound, the most its round-off can move an atom beyond dt |v|.
// - The rebuild contract: the deck says neigh_modify every 1 delay 0 check yes, the decisions this
//   fix makes (init() refuses any other every, delay or check), so that a deck whose integrator is
//   swapped for another fix still rebuilds as it says.  While the fix exists it sets
//   neighbor->every to a value no run reaches, which turns LAMMPS' own per-step check off but
//   keeps its copy of the positions at each build; its destructor (unfix) gives the deck's value
//   back.  Nothing else may move atoms (no other time-integrating fix).

#ifndef LMP_FIX_HLPM_NVE_H
#define LMP_FIX_HLPM_NVE_H

#include "fix.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixHlpmNve : public Fix {
 public:
  FixHlpmNve(LAMMPS *, int, char **);
  ~FixHlpmNve() override;
  int setmask() override;
  void init() override;
  void reset_dt() override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void post_run() override;

 private:
  double dtv = 0.0, dtf = 0.0;
  bool flat = false, rebuild = false;
  bool owed = false;                 // step n's second half kick waits for step n + 1
  bigint built = -1;                 // neighbor->lastcall at the last drift
  double moved = 0.0;                // a bound on every atom's displacement since that build
  double slop = 0.0;                 // the most a drift's round-off adds beyond dt |v|, for that build's box
  int deck_every = 0;                // the deck's neigh_modify every, given back by the destructor (0: not taken)
  std::vector<std::string> unseen;   // fixes whose end_of_step reads no velocity
  std::vector<Fix *> watched;        // every other fix with an end_of_step

  bool seen(bigint n) const;
  template <int KICKS> double step();
  void look();
  void kick();
};

}    // namespace LAMMPS_NS

#endif
