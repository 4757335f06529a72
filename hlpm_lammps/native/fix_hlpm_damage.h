/* -*- c++ -*- */
// fix ID group hlpm/damage: the per-bond history of bond_style hlpm/softening (a cohesive bond
// that softens past its damage onset), and the energy that damage has dissipated.
//
// History: one double per bond slot of each atom, parallel to its bond_atom / bond_type arrays
// (atom->bond_per_atom slots; every atom, whatever the group): h, the largest stretch r - r0 (m)
// the bond in that slot has reached (0 until it passes d0).  It lives on the atom that stores the
// bond, so newton_bond must be on (with it off each end stores a copy, two histories).  It
// migrates with its atom (exchange, sorting) and goes into restart files with it (restart
// per-atom: define the fix again, same ID, after read_restart).  fix hlpm/break's removals shift
// it with the slots (HLPM::Topology::forget_bond); other commands that edit the bond arrays
// (delete_bonds, fix bond/break, create_bonds after a removal) do not keep it aligned.
//
// Vector (global, intensive): [1] the energy (J) damage has dissipated so far, over every rank
// (restart-able), [2] the number of intact bonds damaged at the last force pass (h > d0), summed
// over the ranks.  The bond style adds each rank's share at each force pass (tally()).
// A bond that fix hlpm/break removes at a step where its stretch has grown past h since the last
// force pass takes that last increment with its energy into fix hlpm/break's [3], not into [1]:
// the sum of the two is the same.

#ifndef LMP_FIX_HLPM_DAMAGE_H
#define LMP_FIX_HLPM_DAMAGE_H

#include "fix.h"

namespace LAMMPS_NS {

class FixHlpmDamage : public Fix {
 public:
  FixHlpmDamage(LAMMPS *, int, char **);
  ~FixHlpmDamage() override;
  int setmask() override;
  void init() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  double memory_usage() override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

  double **hist = nullptr;  // hist[i][m]: the history of the bond in slot m of local atom i
  int maxbond;  // slots per atom (atom->bond_per_atom when the fix was made)

  // this rank's share of a force pass: the energy it dissipated (added) and its damaged bonds
  // (set); every rank calls it at every force pass
  void tally(double dissipated, bigint ndamaged);
  // slot m of atom i out (bond_atom's shift of a removal): slots m+1 .. n-1 down by one, slot
  // n-1 zeroed (n: the atom's bond count before the removal)
  void shift(int i, int m, int n);

 private:
  int nmax = 0;  // rows of hist
  // this rank's energy dissipated so far; after a restart rank 0's starts at the restored total,
  // so that a serial run goes on with the very sum of the run that never stopped
  double dissipated_local = 0.0;
  bigint ndamaged_local = 0;
  double totals[2] = {0.0, 0.0};  // [1] and [2], summed over the ranks ...
  bool reduced = false;  // ... since the last tally() (every rank tallies at the same passes)
};

}    // namespace LAMMPS_NS

#endif
