/* -*- c++ -*- ----------------------------------------------------------
   hlpm_lammps plugin: command hlpm/write_restart FILE, the driver's checkpoint.  LAMMPS'
   write_restart FILE without noinit changes the live system: lmp->init() (Neighbor::init() sets
   neighbor->ncalls to 0), domain->reset_box() (a new shrink-wrapped box, which the dumps print),
   comm->exchange() and borders() (atoms and ghosts renumbered, under the neighbour lists that a
   following run ... pre no keeps): the run then differs from one that wrote no checkpoint.  With
   noinit it changes nothing, but stores the box of the last rebuild, out of which atoms may have
   moved since (read_restart then loses them).  This command writes write_restart FILE noinit
   with the box that write_restart would store (domain->reset_box() around the atoms as they
   are) and puts the live box back, bit for bit, after it: the system and the run go on untouched.
   Orthogonal boxes only; in a periodic dimension every atom must be inside the box (noinit
   applies no pbc()).
------------------------------------------------------------------------- */

#ifndef LMP_HLPM_WRITE_RESTART_H
#define LMP_HLPM_WRITE_RESTART_H

#include "command.h"

namespace LAMMPS_NS {

class HlpmWriteRestart : public Command {
 public:
  HlpmWriteRestart(LAMMPS *lmp) : Command(lmp) {}
  void command(int, char **) override;
};

}    // namespace LAMMPS_NS

#endif
