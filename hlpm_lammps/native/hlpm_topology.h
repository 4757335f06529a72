/* -*- c++ -*- ----------------------------------------------------------
   hlpm_lammps plugin: the topology edits of a bond or angle removal (fix hlpm/break), in place:
   the atoms' bond and angle arrays (with fix hlpm/damage's per-slot history), the 1-2 special
   lists and the neighbour angle list.
------------------------------------------------------------------------- */

#ifndef LMP_HLPM_TOPOLOGY_H
#define LMP_HLPM_TOPOLOGY_H

#include "pointers.h"

#include <functional>
#include <vector>

namespace LAMMPS_NS {
namespace HLPM {

  class Topology : protected Pointers {
   public:
    Topology(LAMMPS *lmp) : Pointers(lmp) {}

    // the bond of type btype to atom t out of local atom i's topology (if i stores it) and t out
    // of i's 1-2 specials (an error unless the 1-3 and 1-4 lists are the 1-2 list: special_bonds
    // weights of 1 for 1-3 and 1-4); a fix hlpm/damage's history shifts with the bond slots
    void forget_bond(int i, tagint t, int btype);

    // every rank learns every pair (lower ID first) in mypairs, this rank's removed bonds of type
    // btype: the owners of both ends forget the bond, the angle lists drop the angles on it (an
    // angle may sit on a rank that holds neither the bond nor its end atoms); returns those
    // angles' energy plus half kick (remove_angles_where), counts them in counted
    double forget_pairs(const std::vector<tagint> &mypairs, int btype, double **vel, double half_dt, double &counted);

    // whether an angle list entry's angle at its centre atom lies outside [lo, hi] (radians)
    bool angle_outside(const int *a, double lo, double hi) const;

    // the angle (t1, t2, t3) out of local atom i's topology, if i stores it
    void forget_angle(int i, tagint t1, tagint t2, tagint t3);

    // the angles whose neighbour-list entry hit(entry) picks, out of the angle list and the
    // topology; returns their energy at the positions plus half_dt times their forces' power on
    // the velocities vel (weighted as the angle style weights them), adds their count to counted
    double remove_angles_where(double **vel, double half_dt, double &counted,
                               const std::function<bool(const int *)> &hit);

    // sum F.v of an angle's forces on the velocities vel: -dU/dt along the arms' relative
    // velocities, by a central difference of Angle::single over 1e-6 of the shorter arm
    double angle_power(double **vel, int type, int a1, int a2, int a3);
  };

}    // namespace HLPM
}    // namespace LAMMPS_NS

#endif
