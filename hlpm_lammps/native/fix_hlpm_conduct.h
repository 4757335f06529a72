/* -*- c++ -*- */
// fix ID group hlpm/conduct Nevery dt mC G1 [G2 ...] [source Q] [convection hA T_gas]
//     [scale N t1 f1 ... tN fN]: thermal
// conduction along the bonds (docs/physics.md#thermal-lattice).  At the start of every block of
// Nevery mechanical steps, i.e. in initial_integrate of steps 1, Nevery+1, 2 Nevery+1, ... (the
// steps n with (n - 1) % Nevery == 0, n the new step's number), each atom of the group advances
// its temperature, the per-atom property d_T (fix property/atom d_T ghost yes), by one
// forward-Euler step of dt (s): T += dt (sum_j G_t (T_j - T_i) + Q + hA (T_gas - T_i)) / mC, over
// its intact bonds of type t (a broken bond conducts nothing), every term from the temperatures
// before the step; atoms outside the group keep theirs (held).  The ghosts get the new
// temperatures at once (forward comm), so that bond_style hlpm/thermal's force pass of that same
// step and fix hlpm/break's check see them.  mC (J/K) is the atom's heat capacity, G_t (W/K) each
// bond type's conductance, Q (W) a heat source on each atom of the group (volumetric heating P_d
// times the atom's volume), hA (W/K) each atom's convection to a gas at T_gas (K; a face exposed
// to a fire: h_c times its tributary area).  mC, Q and hA are numbers or per-atom properties
// d_name (fix property/atom d_name; mC then > 0 on every atom of the group), so that one fix
// carries every flux of a step from the same temperatures (two fixes would split the step).
// scale: the sources' time table; heat step k (k = 1, 2, ...) multiplies every Q by f(t), t =
// (k - 1) dt the heating time at its start, f linear between the points (t increasing, s) and
// constant beyond them (a microwave switched on and off; forward Euler takes the rate at the
// step's start).  The reference engine's kernel is hlpm_lammps/thermal.py's Conduction; tests/test_thermal.py compares
// the two.

#ifndef LMP_FIX_HLPM_CONDUCT_H
#define LMP_FIX_HLPM_CONDUCT_H

#include "fix.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixHlpmConduct : public Fix {
 public:
  FixHlpmConduct(LAMMPS *, int, char **);
  ~FixHlpmConduct() override;
  int setmask() override;
  void initial_integrate(int) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

 private:
  double dt, mC, source, hA, gas;
  std::vector<double> G;                 // per bond type: the conductance (W/K)
  std::vector<double> scale_t, scale_f;  // the sources' time table (heating time s, factor)
  std::string source_name, hA_name, mC_name;  // per-atom properties in place of the numbers
  double *T = nullptr, *heat = nullptr;
  int nmax = 0;

  double source_factor(double t) const;
  void value(const char *arg, const char *what, double &number, std::string &name);
  double *per_atom(const std::string &name);
};

}    // namespace LAMMPS_NS

#endif
