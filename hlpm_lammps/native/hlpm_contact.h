/* -*- c++ -*- ----------------------------------------------------------
   hlpm_lammps plugin: the pairs fix hlpm/break broke since the last neighbour-list build, watched
   for contact.  The pair lists leave bonded pairs out, so a broken pair has no contact term until
   the next rebuild; a pair that comes within the contact cut-off before then asks for one.
------------------------------------------------------------------------- */

#ifndef LMP_HLPM_CONTACT_H
#define LMP_HLPM_CONTACT_H

#include "pointers.h"

#include <array>
#include <vector>

namespace LAMMPS_NS {
namespace HLPM {

  class ContactWatch : protected Pointers {
   public:
    ContactWatch(LAMMPS *lmp) : Pointers(lmp) {}

    // a pair of local or ghost atoms broken now (at a check, or in the force pass when fused)
    void broke(int i1, int i2);
    // a neighbour-list build (fix hlpm/break's post_neighbor and setup_post_neighbor): every pair
    // broken before it is in the pair lists now, and their local indices are stale; dropped
    void rebuilt();
    // at the start of a step's look: the pairs broken since join the pending ones
    void start();
    // whether any rank's pending pair is closer than sqrt(cutsq) (at the positions as they are)
    bool near(double cutsq);
    // near(), after a forward comm of the positions when any rank has a pending pair (between two
    // Verlet comms: the ghosts' positions are the last step's)
    bool near_after_comm(double cutsq);
    double memory_usage() const;

   private:
    std::vector<std::array<int, 2>> pending;  // broken pairs (local indices) since the last rebuild
    std::vector<std::array<int, 2>> fresh;    // broken pairs not yet in pending

    void merge_fresh();
  };

}    // namespace HLPM
}    // namespace LAMMPS_NS

#endif
